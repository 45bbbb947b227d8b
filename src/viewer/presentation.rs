//! Display times on Wayland from `wp_presentation` feedback on the window's own surface: Weston
//! supports it even though lavapipe's WSI does not expose VK_KHR_present_wait.
//!
//! A second client-side queue on winit's wl_display (libwayland allows several) binds
//! wp_presentation and, right before each vkQueuePresentKHR, asks for feedback on the surface;
//! the WSI's commit inside the present is the content update the feedback reports on. Times come
//! in the compositor's presentation clock (Weston headless: CLOCK_MONOTONIC_RAW) and are mapped
//! to CLOCK_MONOTONIC, the clock of every other timestamp, by an offset sampled at start.

use std::collections::HashMap;

use wayland_client::backend::{Backend, ObjectId};
use wayland_client::protocol::{wl_registry, wl_surface::WlSurface};
use wayland_client::{Connection, Dispatch, EventQueue, Proxy, QueueHandle};
use wayland_protocols::wp::presentation_time::client::wp_presentation::{self, WpPresentation};
use wayland_protocols::wp::presentation_time::client::wp_presentation_feedback::{
    self, WpPresentationFeedback,
};

#[derive(Default)]
struct Feedback {
    presentation: Option<WpPresentation>,
    clock_id: Option<u32>,
    /// frame → presentation time in the presentation clock (ns), or None if discarded.
    presented: HashMap<usize, Option<u64>>,
    /// frame → the output's refresh counter (MSC) at its presentation, when it keeps one.
    seq: HashMap<usize, u64>,
    /// The output's refresh period from the last feedback, ns (0: unknown).
    refresh_ns: u32,
    /// Frames feedback was asked for.
    requested: std::collections::HashSet<usize>,
}

pub struct Presentation {
    connection: Connection,
    queue: EventQueue<Feedback>,
    state: Feedback,
    surface: WlSurface,
    /// Add to a presentation-clock time to get CLOCK_MONOTONIC; known once the clock id came.
    offset_ns: Option<i128>,
}

fn clock_ns(clock: u32) -> Option<i128> {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid pointer; clock ids come from the compositor and are checked by the call.
    let ok = unsafe { libc::clock_gettime(clock as libc::clockid_t, &mut t) } == 0;
    ok.then(|| t.tv_sec as i128 * 1_000_000_000 + t.tv_nsec as i128)
}

impl Presentation {
    /// Starts binding wp_presentation; feedback is asked for once the compositor has announced
    /// it and its clock (a few frames later). None if the surface cannot be wrapped.
    ///
    /// # Safety
    /// `display` and `surface` must be the live wl_display and wl_surface of the window, and
    /// outlive the returned value.
    pub unsafe fn new(
        display: *mut std::ffi::c_void,
        surface: *mut std::ffi::c_void,
    ) -> Option<Presentation> {
        // SAFETY: the caller guarantees a live wl_display; libwayland allows other queues on it.
        let backend = unsafe { Backend::from_foreign_display(display.cast()) };
        let connection = Connection::from_backend(backend);
        let queue = connection.new_event_queue();
        connection.display().get_registry(&queue.handle(), ());
        connection.flush().ok()?;
        // SAFETY: the caller guarantees a live wl_surface of this display.
        let id = unsafe { ObjectId::from_ptr(WlSurface::interface(), surface.cast()) }.ok()?;
        let surface = WlSurface::from_id(&connection, id).ok()?;
        Some(Presentation {
            connection,
            queue,
            state: Feedback::default(),
            surface,
            offset_ns: None,
        })
    }

    /// Whether the compositor offers feedback (known after the first frames).
    pub fn ready(&self) -> bool {
        self.offset_ns.is_some()
    }

    /// Asks for feedback on the next commit of the surface (the present that follows).
    pub fn request(&mut self, frame: usize) {
        if !self.ready() {
            return;
        }
        if let Some(presentation) = &self.state.presentation {
            presentation.feedback(&self.surface, &self.queue.handle(), frame);
            self.state.requested.insert(frame);
            let _ = self.connection.flush();
        }
    }

    /// Handles the feedback events that arrived (winit and the WSI read the socket).
    pub fn poll(&mut self) {
        let _ = self.queue.dispatch_pending(&mut self.state);
        let _ = self.connection.flush(); // the bind request, when the global just arrived
        if self.offset_ns.is_none() {
            if let Some(clock) = self.state.clock_id {
                self.offset_ns = clock_ns(libc::CLOCK_MONOTONIC as u32)
                    .zip(clock_ns(clock))
                    .map(|(m, c)| m - c);
                log::info!(
                    "wp_presentation: clock {clock}, offset to CLOCK_MONOTONIC {:?} ns",
                    self.offset_ns
                );
            }
        }
    }

    /// Whether frames 0..`frames` all have their feedback (presented or discarded).
    pub fn has_all(&self, frames: usize) -> bool {
        self.state
            .requested
            .iter()
            .filter(|&&f| f < frames)
            .all(|f| self.state.presented.contains_key(f))
    }

    /// Display time of `frame` in CLOCK_MONOTONIC ns; None if discarded or not reported.
    pub fn display_ns(&self, frame: usize) -> Option<f64> {
        let t = (*self.state.presented.get(&frame)?)?;
        Some((t as i128 + self.offset_ns?) as f64)
    }

    /// The output's refresh counter when `frame` was shown (0 where the output keeps none).
    pub fn seq(&self, frame: usize) -> Option<u64> {
        self.state.seq.get(&frame).copied()
    }

    pub fn refresh_ms(&self) -> Option<f64> {
        (self.state.refresh_ns > 0).then(|| f64::from(self.state.refresh_ns) * 1e-6)
    }

    /// Forgets the frames of a finished run.
    pub fn reset(&mut self) {
        self.state.presented.clear();
        self.state.requested.clear();
        self.state.seq.clear();
    }
}

impl Dispatch<wl_registry::WlRegistry, ()> for Feedback {
    fn event(
        state: &mut Feedback,
        registry: &wl_registry::WlRegistry,
        event: wl_registry::Event,
        _: &(),
        _: &Connection,
        handle: &QueueHandle<Feedback>,
    ) {
        if let wl_registry::Event::Global {
            name, interface, ..
        } = event
        {
            if interface == WpPresentation::interface().name && state.presentation.is_none() {
                state.presentation =
                    Some(registry.bind::<WpPresentation, _, _>(name, 1, handle, ()));
            }
        }
    }
}

impl Dispatch<WpPresentation, ()> for Feedback {
    fn event(
        state: &mut Feedback,
        _: &WpPresentation,
        event: wp_presentation::Event,
        _: &(),
        _: &Connection,
        _: &QueueHandle<Feedback>,
    ) {
        if let wp_presentation::Event::ClockId { clk_id } = event {
            state.clock_id = Some(clk_id);
        }
    }
}

impl Dispatch<WpPresentationFeedback, usize> for Feedback {
    fn event(
        state: &mut Feedback,
        _: &WpPresentationFeedback,
        event: wp_presentation_feedback::Event,
        frame: &usize,
        _: &Connection,
        _: &QueueHandle<Feedback>,
    ) {
        match event {
            wp_presentation_feedback::Event::Presented {
                tv_sec_hi,
                tv_sec_lo,
                tv_nsec,
                refresh,
                seq_hi,
                seq_lo,
                ..
            } => {
                state
                    .seq
                    .insert(*frame, (u64::from(seq_hi) << 32) | u64::from(seq_lo));
                let seconds = (u64::from(tv_sec_hi) << 32) | u64::from(tv_sec_lo);
                state
                    .presented
                    .insert(*frame, Some(seconds * 1_000_000_000 + u64::from(tv_nsec)));
                state.refresh_ns = refresh;
            }
            wp_presentation_feedback::Event::Discarded => {
                state.presented.insert(*frame, None);
            }
            _ => {}
        }
    }
}
