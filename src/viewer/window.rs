//! A window and what draws into it: the Vulkan context, the surface, the swapchain and the
//! renderer, created together and torn down together ([`State::finish`]). The viewer, `bench
//! --window` and the latency lab each drive one.
//!
//! Each frame: wait for the slot's previous frame → acquire (the slot's semaphore) → record and
//! submit (the blit into the swapchain image waits for the acquire; its end signals the image's
//! semaphore) → present. A resize, OUT_OF_DATE or SUBOPTIMAL recreates the swapchain and the
//! render targets; a minimised (0×0) window renders nothing and waits for events.

use std::collections::HashMap;
use std::time::Instant;

use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle, RawDisplayHandle, RawWindowHandle};
use winit::application::ApplicationHandler;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::Window;

use crate::error::{Error, Result, VkResultExt};
use crate::frame::{Config, FrameParams, FrameStats, Renderer};
use crate::scene::camera_path::CameraPath;
use crate::scene::Scene;
use crate::vk::swapchain::{Acquired, PresentMode, Surface, Swapchain, SwapchainRequest};
use crate::vk::timing::Calibration;
use crate::vk::{Context, ContextDesc, DeviceSelector, ValidationReport};

use super::presentation::Presentation;

/// Tearing pattern speed, pixels per second: fast enough that a tear is a visible break.
const TEARING_PIXELS_PER_SECOND: f32 = 1200.0;
/// How often the title's fps and GPU ms are refreshed, seconds.
const TITLE_INTERVAL: f64 = 0.5;

/// A window-system failure, named by what was asked of it.
fn window_error<E: std::fmt::Display>(what: &'static str) -> impl FnOnce(E) -> Error {
    move |e| Error::Window(format!("{what}: {e}"))
}

/// The event loop of a windowed command, polling (a frame is drawn as soon as the last is);
/// `no_window_system` says what to set when there is no display to connect to.
pub(crate) fn event_loop(no_window_system: &'static str) -> Result<EventLoop<()>> {
    let event_loop = EventLoop::new().map_err(window_error(no_window_system))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    Ok(event_loop)
}

/// Runs `app` until its window closes or it exits.
pub(crate) fn run_app<A: ApplicationHandler>(event_loop: EventLoop<()>, app: &mut A) -> Result<()> {
    event_loop
        .run_app(app)
        .map_err(window_error("the window's event loop"))
}

/// Per-frame timestamps of the latency lab, CLOCK_MONOTONIC ns.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameRecord {
    pub input: u64,
    pub acquire_start: u64,
    pub acquire_end: u64,
    pub submit: u64,
    pub present_start: u64,
    pub present_end: u64,
    /// When the GPU finished the frame, mapped from its last timestamp by calibration.
    pub gpu_done: Option<f64>,
    /// When the compositor showed it (wp_presentation), CLOCK_MONOTONIC ns.
    pub display: Option<f64>,
    /// The frame's GPU work, ms: the sum of its passes' timestamps.
    pub gpu_ms: Option<f64>,
}

/// What the latency lab records while frames are drawn.
pub struct Probe {
    pub records: Vec<FrameRecord>,
    pub cpu_load_ms: f64,
    pub calibration: Option<Calibration>,
    /// Which record each frame slot's in-flight frame is.
    slot_record: Vec<Option<usize>>,
}

impl Probe {
    pub fn new(cpu_load_ms: f64, calibration: Option<Calibration>, slots: usize) -> Probe {
        Probe {
            records: Vec::new(),
            cpu_load_ms,
            calibration,
            slot_record: vec![None; slots],
        }
    }

    pub fn finished_slot(&mut self, slot: usize, tick: Option<u64>) {
        self.finished(slot, tick, None);
    }

    fn finished(&mut self, slot: usize, tick: Option<u64>, gpu_ms: Option<f64>) {
        let Some(record) = self.slot_record[slot].take() else {
            return;
        };
        self.records[record].gpu_ms = gpu_ms;
        if let (Some(tick), Some(c)) = (tick, self.calibration) {
            self.records[record].gpu_done = Some(c.host_ns(tick));
        }
    }
}

/// Busy-waits `ms` milliseconds: synthetic CPU work of a frame's simulation.
fn spin(ms: f64) {
    if ms <= 0.0 {
        return;
    }
    let until = Instant::now() + std::time::Duration::from_secs_f64(ms * 1e-3);
    while Instant::now() < until {
        std::hint::spin_loop();
    }
}

/// The renderer's view along `path` at `time` seconds, fitted to the frame's aspect.
pub fn follow(renderer: &mut Renderer, scene: &Scene, path: &CameraPath, time: f32) {
    // An orthographic scene camera stays orthographic unless the path gives a field.
    let yfov = renderer.view.yfov;
    let mut camera = path.camera(time, yfov);
    if path.yfov_degrees.is_none() {
        camera.ymag = renderer.view.ymag;
    }
    let aspect = renderer.config().width as f32 / renderer.config().height as f32;
    let view = crate::scene::camera::fit(Some(&camera), &scene.bounds, aspect);
    renderer.set_view(scene, view);
}

/// How a window and its renderer are set up (view, bench --window and latency alike).
pub struct WindowOptions {
    pub present_mode: PresentMode,
    pub tearing: bool,
    pub validation: bool,
    pub device: DeviceSelector,
    /// The frame; its size is the window's initial size (the swapchain's extent then rules).
    pub config: Config,
    pub params: FrameParams,
    /// The camera path the frames follow in real time.
    pub camera_path: Option<CameraPath>,
}

/// The window's end: what it presented and what validation said.
pub(crate) struct Finished {
    pub present_mode: PresentMode,
    pub images: usize,
    pub frames: u64,
    pub recreations: u32,
    /// The passes of the last frame.
    pub passes: Vec<String>,
    pub validation: ValidationReport,
}

pub(crate) struct State {
    // Field order is drop order for nothing: teardown is explicit, in `finish`.
    pub(super) window: Window,
    pub(super) context: Option<Context>,
    surface: Option<Surface>,
    swapchain: Option<Swapchain>,
    pub(super) renderer: Option<Renderer>,
    acquired: Vec<vk::Semaphore>,
    pub(super) present_mode: PresentMode,
    pub(super) needs_recreate: bool,
    pub(super) frames: u64,
    recreations: u32,
    started: Instant,
    title_at: Instant,
    title_frames: u64,
    last_gpu_ms: f64,
    /// The camera path the view follows in real time (`--camera-path`).
    camera_path: Option<CameraPath>,
    /// wp_presentation feedback, on Wayland compositors that offer it.
    pub(crate) presentation: Option<Presentation>,
    /// When Some, every finished frame's timings are kept here (`bench --window`).
    pub(super) collected: Option<Vec<FrameStats>>,
    /// The timings of the frame that finished last.
    pub(super) last_stats: Option<FrameStats>,
    /// VK_KHR_present_wait: the last present id, the (id, record) not yet seen shown, and
    /// whether a run used it.
    next_present_id: u64,
    awaiting: Vec<(u64, usize)>,
    /// Record → when its present was seen shown (CLOCK_MONOTONIC ns).
    present_shown: HashMap<usize, f64>,
    pub(crate) used_present_wait: bool,
    /// Frames per second over the title's last interval.
    fps: f64,
}

/// The window, at the frame's size.
fn create_window(event_loop: &ActiveEventLoop, config: &Config) -> Result<Window> {
    let attributes = Window::default_attributes()
        .with_title("avance")
        .with_inner_size(winit::dpi::PhysicalSize::new(config.width, config.height));
    event_loop
        .create_window(attributes)
        .map_err(window_error("creating the window"))
}

/// A context whose instance has the surface extensions of the window's system.
fn create_context(display: RawDisplayHandle, options: &WindowOptions) -> Result<Context> {
    let extensions = ash_window::enumerate_required_extensions(display)
        .map_err(window_error("surface extensions for this window system"))?;
    let mut desc = ContextDesc::from_env(options.validation);
    desc.device = options.device.clone();
    desc.swapchain = true;
    // SAFETY: ash-window returns pointers to static, NUL-terminated extension names.
    desc.instance_extensions = extensions
        .iter()
        .map(|&p| unsafe { std::ffi::CStr::from_ptr(p) })
        .collect();
    Context::new(&desc)
}

/// wp_presentation feedback on the window's surface, on Wayland.
fn presentation_of(display: RawDisplayHandle, handle: RawWindowHandle) -> Option<Presentation> {
    match (display, handle) {
        (RawDisplayHandle::Wayland(d), RawWindowHandle::Wayland(w)) => {
            // SAFETY: the window (and winit's display) outlive State, which owns this.
            unsafe { Presentation::new(d.display.as_ptr(), w.surface.as_ptr()) }
        }
        _ => None,
    }
}

/// The renderer at the window's size, with the options' parameters.
fn create_renderer(
    context: &Context,
    scene: &Scene,
    window: &Window,
    options: &WindowOptions,
) -> Result<Renderer> {
    let size = window.inner_size();
    let config = Config {
        width: size.width.max(1),
        height: size.height.max(1),
        frames_in_flight: options.config.frames_in_flight.max(1),
        ..options.config
    };
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params = options.params;
    renderer.params.tonemap.tearing_pattern = options.tearing.then_some(0.0);
    Ok(renderer)
}

/// One acquire semaphore per frame slot.
fn create_semaphores(context: &Context, count: usize) -> Result<Vec<vk::Semaphore>> {
    (0..count)
        .map(|i| {
            // SAFETY: valid create info on a live device.
            let s = unsafe {
                context
                    .device
                    .raw
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }?;
            context.device.set_name(s, &format!("acquired[{i}]"));
            Ok(s)
        })
        .collect::<std::result::Result<Vec<_>, vk::Result>>()
        .call("vkCreateSemaphore")
}

impl State {
    pub(crate) fn open(
        event_loop: &ActiveEventLoop,
        scene: &Scene,
        options: &WindowOptions,
    ) -> Result<State> {
        let window = create_window(event_loop, &options.config)?;
        let display = window
            .display_handle()
            .map_err(window_error("the window's display handle"))?
            .as_raw();
        let context = create_context(display, options)?;
        let handle = window
            .window_handle()
            .map_err(window_error("the window handle"))?
            .as_raw();
        // SAFETY: the window outlives the surface (State::finish destroys the surface first).
        let surface = unsafe { Surface::new(&context.instance, display, handle) }?;
        let presentation = presentation_of(display, handle);
        let renderer = create_renderer(&context, scene, &window, options)?;
        let acquired = create_semaphores(&context, options.config.frames_in_flight.max(1))?;
        Ok(State {
            window,
            context: Some(context),
            surface: Some(surface),
            swapchain: None,
            renderer: Some(renderer),
            acquired,
            present_mode: options.present_mode,
            needs_recreate: true,
            frames: 0,
            recreations: 0,
            started: Instant::now(),
            title_at: Instant::now(),
            title_frames: 0,
            last_gpu_ms: 0.0,
            camera_path: options.camera_path.clone(),
            presentation,
            collected: None,
            last_stats: None,
            next_present_id: 0,
            awaiting: Vec::new(),
            present_shown: Default::default(),
            used_present_wait: false,
            fps: 0.0,
        })
    }

    pub(crate) fn recreate(&mut self, scene: &Scene, images: u32) -> Result<bool> {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(false);
        }
        let context = self.context.as_ref().unwrap();
        context.device.wait_idle()?;
        let request = SwapchainRequest {
            present_mode: self.present_mode,
            images,
            extent: vk::Extent2D {
                width: size.width,
                height: size.height,
            },
        };
        let old = self.swapchain.take();
        let swapchain = Swapchain::new(
            &context.device,
            &context.instance,
            self.surface.as_ref().unwrap(),
            &request,
            old.as_ref().map_or(vk::SwapchainKHR::null(), |s| s.raw),
        );
        if let Some(old) = old {
            old.destroy(&context.device);
            self.recreations += 1;
        }
        let swapchain = swapchain?;
        self.renderer.as_mut().unwrap().resize(
            context,
            scene,
            swapchain.extent.width,
            swapchain.extent.height,
        )?;
        self.present_mode = swapchain.present_mode;
        self.swapchain = Some(swapchain);
        self.needs_recreate = false;
        Ok(true)
    }

    /// One frame: the scene advanced to now, the slot's previous frame finished, acquire,
    /// submit, present; with a probe, each step's time is recorded.
    pub(crate) fn draw(
        &mut self,
        scene: &Scene,
        images: u32,
        mut probe: Option<&mut Probe>,
    ) -> Result<()> {
        if self.needs_recreate && !self.recreate(scene, images)? {
            return Ok(()); // minimised
        }
        self.advance(scene);
        let slot = self.begin_frame(probe.as_deref_mut())?;
        let now = crate::vk::timing::monotonic_ns;
        let mut record = FrameRecord {
            input: now(),
            ..FrameRecord::default()
        };
        spin(probe.as_deref().map_or(0.0, |p| p.cpu_load_ms));
        record.acquire_start = now();
        let acquired = self
            .swapchain
            .as_ref()
            .unwrap()
            .acquire(self.acquired[slot])?;
        record.acquire_end = now();
        let (index, suboptimal) = match acquired {
            Acquired::OutOfDate => {
                self.needs_recreate = true;
                return Ok(());
            }
            Acquired::Image { index, suboptimal } => (index, suboptimal),
        };
        self.submit(slot, index)?;
        record.submit = now();
        let presented = self.present(slot, index, record, probe)?;
        self.poll_shown();
        self.needs_recreate |= suboptimal || !presented;
        self.frames += 1;
        self.update_title();
        Ok(())
    }

    /// The tearing pattern, the file's animation and the camera path at the time since start.
    fn advance(&mut self, scene: &Scene) {
        let renderer = self.renderer.as_mut().unwrap();
        if let Some(offset) = &mut renderer.params.tonemap.tearing_pattern {
            *offset = self.started.elapsed().as_secs_f32() * TEARING_PIXELS_PER_SECOND;
        }
        // The file's animation plays in real time (looping over its longest channel).
        let time = self.started.elapsed().as_secs_f32();
        renderer.animate(scene, time);
        if let Some(path) = &self.camera_path {
            follow(renderer, scene, path, time);
        }
    }

    /// Waits for the next slot's previous frame and keeps its timings; returns the slot.
    fn begin_frame(&mut self, probe: Option<&mut Probe>) -> Result<usize> {
        let device = &self.context.as_ref().unwrap().device;
        let (slot, stats) = self.renderer.as_mut().unwrap().begin_frame(device)?;
        if let Some(stats) = stats {
            self.last_gpu_ms = stats.passes.iter().filter_map(|p| p.gpu_ms).sum();
            if let Some(probe) = probe {
                let gpu: Vec<f64> = stats.passes.iter().filter_map(|p| p.gpu_ms).collect();
                let gpu = (!gpu.is_empty()).then(|| gpu.iter().sum());
                probe.finished(slot, stats.gpu_end_tick, gpu);
            }
            if let Some(collected) = &mut self.collected {
                collected.push(stats.clone());
            }
            self.last_stats = Some(stats);
        }
        Ok(slot)
    }

    /// Records and submits the slot's frame into swapchain image `index`.
    fn submit(&mut self, slot: usize, index: u32) -> Result<()> {
        let context = self.context.as_ref().unwrap();
        let swapchain = self.swapchain.as_ref().unwrap();
        let target = crate::frame::PresentTarget {
            image: swapchain.images[index as usize],
            extent: swapchain.extent,
            acquired: self.acquired[slot],
            rendered: swapchain.rendered[index as usize],
        };
        let renderer = self.renderer.as_mut().unwrap();
        renderer.submit_frame(context, slot, Some(&target))?;
        Ok(())
    }

    /// Presents image `index`, asking for display feedback when a probe records the frame;
    /// whether the swapchain still matches the window.
    fn present(
        &mut self,
        slot: usize,
        index: u32,
        mut record: FrameRecord,
        probe: Option<&mut Probe>,
    ) -> Result<bool> {
        let now = crate::vk::timing::monotonic_ns;
        let device = &self.context.as_ref().unwrap().device;
        let swapchain = self.swapchain.as_ref().unwrap();
        // Display feedback: the compositor's wp_presentation where there is one (it has the
        // refresh period and counter), else VK_KHR_present_wait where the driver has it.
        let wait = probe.is_some() && self.presentation.is_none() && swapchain.has_present_wait();
        if let (Some(presentation), Some(probe), false) =
            (&mut self.presentation, probe.as_deref(), wait)
        {
            presentation.request(probe.records.len());
        }
        let id = wait.then(|| {
            self.next_present_id += 1;
            self.next_present_id
        });
        record.present_start = now();
        let presented = swapchain.present_with_id(device, index, id)?;
        record.present_end = now();
        if let Some(presentation) = &mut self.presentation {
            presentation.poll();
        }
        if let Some(probe) = probe {
            if let Some(id) = id {
                self.awaiting.push((id, probe.records.len()));
                self.used_present_wait = true;
            }
            probe.slot_record[slot] = Some(probe.records.len());
            probe.records.push(record);
        }
        Ok(presented)
    }

    /// The presents shown by now, every frame (a run's tail frames too): polled, so a display
    /// time is late by up to one iteration of this loop.
    fn poll_shown(&mut self) {
        if self.awaiting.is_empty() {
            return;
        }
        let swapchain = self.swapchain.as_ref().unwrap();
        let shown_at = crate::vk::timing::monotonic_ns() as f64;
        let shown = &mut self.present_shown;
        self.awaiting.retain(|&(id, at)| match swapchain.shown(id) {
            true => {
                shown.insert(at, shown_at);
                false
            }
            false => true,
        });
    }

    /// The title's fps and GPU ms, every [`TITLE_INTERVAL`].
    fn update_title(&mut self) {
        self.title_frames += 1;
        let since = self.title_at.elapsed().as_secs_f64();
        if since >= TITLE_INTERVAL {
            let fps = self.title_frames as f64 / since;
            self.fps = fps;
            self.window.set_title(&format!(
                "avance — {} — {fps:.0} fps — GPU {:.2} ms",
                self.present_mode.name(),
                self.last_gpu_ms
            ));
            (self.title_at, self.title_frames) = (Instant::now(), 0);
        }
    }

    pub(crate) fn context(&self) -> &Context {
        self.context.as_ref().unwrap()
    }

    pub(crate) fn present_mode_now(&self) -> PresentMode {
        self.present_mode
    }

    pub(crate) fn fps(&self) -> f64 {
        self.fps
    }

    /// A creation-time change of the frame (the rest of the frame as it is).
    pub(crate) fn reconfigure(
        &mut self,
        scene: &Scene,
        change: impl FnOnce(&mut Config),
    ) -> Result<()> {
        let context = self.context.as_ref().unwrap();
        let renderer = self.renderer.as_mut().unwrap();
        let mut config = *renderer.config();
        change(&mut config);
        renderer.reconfigure(context, scene, config)?;
        Ok(())
    }

    /// Whether presents of the current run still wait for their display feedback.
    pub(crate) fn feedback_pending(&self, recorded: usize) -> bool {
        match self.used_present_wait {
            true => !self.awaiting.is_empty(),
            false => self
                .presentation
                .as_ref()
                .is_some_and(|p| !p.has_all(recorded)),
        }
    }

    /// The display times VK_KHR_present_wait gave the run's records, forgetting them (and any
    /// present still awaited) for the next run.
    pub(crate) fn take_present_shown(&mut self) -> HashMap<usize, f64> {
        self.awaiting.clear();
        std::mem::take(&mut self.present_shown)
    }

    /// Frames presented so far.
    pub(crate) fn presented(&self) -> u64 {
        self.frames
    }

    /// The swapchain's extent (the window's size before the first one).
    pub(crate) fn extent(&self) -> (u32, u32) {
        match &self.swapchain {
            Some(s) => (s.extent.width, s.extent.height),
            None => {
                let size = self.window.inner_size();
                (size.width, size.height)
            }
        }
    }

    pub(crate) fn image_count(&self) -> usize {
        self.swapchain.as_ref().map_or(0, |s| s.images.len())
    }

    pub(crate) fn set_present_mode(&mut self, mode: PresentMode) {
        self.present_mode = mode;
        self.needs_recreate = true;
    }

    pub(crate) fn request_recreate(&mut self) {
        self.needs_recreate = true;
    }

    pub(crate) fn request_redraw(&self) {
        self.window.request_redraw();
    }

    /// Waits for every frame in flight and keeps their timings (with `collected` on).
    pub(crate) fn finish_collecting(&mut self) -> Result<()> {
        let device = &self.context.as_ref().unwrap().device;
        let stats = self.renderer.as_mut().unwrap().finish(device)?;
        if let Some(collected) = &mut self.collected {
            collected.extend(stats);
        }
        Ok(())
    }

    /// Which window system the window is on: "wayland" or "x11" (else "other").
    pub(crate) fn window_system(&self) -> &'static str {
        match self.window.display_handle().map(|h| h.as_raw()) {
            Ok(RawDisplayHandle::Wayland(_)) => "wayland",
            Ok(RawDisplayHandle::Xlib(_)) | Ok(RawDisplayHandle::Xcb(_)) => "x11",
            _ => "other",
        }
    }

    /// Waits for every frame in flight: (slot, its last GPU tick) of each.
    pub(crate) fn finish_frames(&mut self) -> Result<Vec<(usize, Option<u64>)>> {
        let device = &self.context.as_ref().unwrap().device;
        self.renderer.as_mut().unwrap().finish_slots(device)
    }

    /// Tears everything down, children first, and says what the window did.
    pub(crate) fn finish(mut self) -> Finished {
        let context = self.context.take().unwrap();
        let device = &context.device;
        let _ = device.wait_idle();
        let mut passes = Vec::new();
        if let Some(renderer) = self.renderer.take() {
            passes = renderer
                .graph_report()
                .passes
                .iter()
                .map(|p| p.name.clone())
                .collect();
            let _ = renderer.destroy(device);
        }
        let images = self.swapchain.as_ref().map_or(0, |s| s.images.len());
        if let Some(swapchain) = self.swapchain.take() {
            swapchain.destroy(device);
        }
        for s in self.acquired.drain(..) {
            // SAFETY: the device is idle.
            unsafe { device.raw.destroy_semaphore(s, None) };
        }
        if let Some(surface) = self.surface.take() {
            surface.destroy();
        }
        let validation = context.destroy();
        Finished {
            present_mode: self.present_mode,
            images,
            frames: self.frames,
            recreations: self.recreations,
            passes,
            validation,
        }
    }
}
