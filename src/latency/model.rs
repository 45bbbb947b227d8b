//! The presentation path as stages, simulated frame by frame: the application (its CPU work,
//! its frames in flight, its swapchain images, the WSI's FIFO wait), the compositor (its repaint
//! clock, the latch at each repaint, the delay from the repaint to the presentation time it
//! reports) and the display.
//!
//! The compositor is Weston's repaint scheduler as its source has it (libweston/compositor.c,
//! `weston_output_finish_frame`): the next repaint is `repaint-window` (7 ms by default) before
//! the next refresh after the last presentation time, and an idle output that gets a commit
//! starts its loop at once and repaints one such interval later. On the headless backend the
//! presentation time comes from a 16 ms timer armed at each repaint (`headless_output_repaint`),
//! not from a vblank, so a busy output repaints every 16 + (T − 7) ms, not every T. A DRM
//! output presents at the vblank after the repaint instead (`Compositor::display`).
//!
//! The application is Mesa's Wayland WSI for a CPU (lavapipe) swapchain: vkQueuePresentKHR waits
//! for the frame's rendering (it copies the image into a wl_shm buffer) and, in FIFO, first for
//! the frame callback of the previous commit; MAILBOX commits at once. The compositor keeps the
//! buffer it shows until it latches another; a commit that a newer one replaces before any
//! repaint is released unshown (MAILBOX's dropped frames).
//!
//! Nothing here is fitted to a latency measurement: the compositor's numbers are its
//! configuration and the application's are its own CPU and GPU times.

/// p50 and p99 by nearest rank.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct P50P99 {
    pub p50: f64,
    pub p99: f64,
}

pub fn percentiles(values: &[f64]) -> P50P99 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = |q: f64| {
        sorted
            .get(((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len().max(1)) - 1)
            .copied()
            .unwrap_or(0.0)
    };
    P50P99 {
        p50: rank(0.5),
        p99: rank(0.99),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Compositor {
    /// The output's refresh period T, ms (wp_presentation's `refresh`).
    pub refresh_ms: f64,
    /// How long before the next refresh the compositor repaints (Weston: `repaint-window`).
    pub repaint_window_ms: f64,
    /// From a repaint to the presentation time it reports: the headless backend's timer (ms);
    /// None: the next vblank (a display).
    pub display_delay_ms: Option<f64>,
}

/// Weston's default `repaint-window`, ms.
pub const WESTON_REPAINT_WINDOW_MS: f64 = 7.0;
/// Weston's headless backend: the presentation timer armed at each repaint, ms.
pub const WESTON_HEADLESS_DELAY_MS: f64 = 16.0;

impl Compositor {
    pub fn weston_headless(refresh_ms: f64) -> Compositor {
        Compositor {
            refresh_ms,
            repaint_window_ms: WESTON_REPAINT_WINDOW_MS,
            display_delay_ms: Some(WESTON_HEADLESS_DELAY_MS),
        }
    }

    /// Weston on a display (DRM): the frame is shown at the vblank after its repaint.
    pub fn display(refresh_ms: f64) -> Compositor {
        Compositor {
            refresh_ms,
            repaint_window_ms: WESTON_REPAINT_WINDOW_MS,
            display_delay_ms: None,
        }
    }

    /// A repaint at `r` is presented at…
    fn presented(&self, r: f64) -> f64 {
        match self.display_delay_ms {
            Some(d) => r + d,
            // The vblank after the repaint: repaints are scheduled a window before one.
            None => r + self.repaint_window_ms,
        }
    }

    /// A busy output's repaint period, ms (a refresh shorter than the window repaints as soon
    /// as the last presentation is in).
    pub fn cycle_ms(&self) -> f64 {
        self.presented(0.0) + (self.refresh_ms - self.repaint_window_ms).max(0.0)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    Fifo,
    Mailbox,
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct App {
    pub mode: Mode,
    pub images: usize,
    pub frames_in_flight: usize,
    /// Input to submit when nothing blocks (the simulation, recording, submitting), ms.
    pub cpu_ms: f64,
    /// The frame's GPU work, ms (its timestamps).
    pub gpu_ms: f64,
}

/// Each stage's share of input → display, over the frames the compositor showed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Prediction {
    /// Input to the WSI's commit (CPU work, waits for a frame slot, an image, the GPU, FIFO's
    /// frame callback).
    pub app_ms: P50P99,
    /// Commit to the repaint that latched it.
    pub latch_wait_ms: P50P99,
    /// That repaint to the presentation time.
    pub compositor_ms: P50P99,
    pub input_to_display_ms: P50P99,
    /// Frames committed a second.
    pub fps: f64,
    /// Committed frames the compositor never showed (replaced first).
    pub dropped: usize,
    /// The busy output's repaint period, ms.
    pub cycle_ms: f64,
}

#[derive(Clone, Copy)]
enum Buffer {
    Free,
    /// Rendered or being rendered by the application.
    App,
    /// Committed, not latched yet.
    Committed,
    /// Latched: what the compositor shows.
    Shown,
}

struct Output {
    comp: Compositor,
    /// The next repaint, if one is scheduled.
    next_repaint: Option<f64>,
    /// While a repaint's presentation is pending: when it comes.
    presenting_until: Option<f64>,
    repaint_needed: bool,
    buffers: Vec<Buffer>,
    /// The latest commit not yet latched: (buffer, frame, commit time).
    pending: Option<(usize, usize, f64)>,
    /// Per frame: (repaint time, presentation time) of the repaint that latched it.
    latched: Vec<Option<(f64, f64)>>,
    /// When the frame callback of each frame fired.
    callback: Vec<Option<f64>>,
    dropped: usize,
}

impl Output {
    /// Runs the compositor up to time `t`.
    fn advance(&mut self, t: f64) {
        loop {
            let next_event = match (self.presenting_until, self.next_repaint) {
                (Some(p), Some(r)) => p.min(r),
                (Some(p), None) => p,
                (None, Some(r)) => r,
                (None, None) => return,
            };
            if next_event > t {
                return;
            }
            if self.presenting_until == Some(next_event) {
                // weston_output_finish_frame: the next repaint a window before the next refresh.
                // (At a refresh shorter than the window, that is already past: Weston repaints
                // at once then.)
                self.presenting_until = None;
                self.next_repaint = self.repaint_needed.then(|| {
                    (next_event + self.comp.refresh_ms - self.comp.repaint_window_ms)
                        .max(next_event)
                });
                continue;
            }
            // A repaint: latch the newest commit, release what was shown, fire the callbacks.
            let r = next_event;
            self.next_repaint = None;
            self.repaint_needed = false;
            if let Some((buffer, frame, _)) = self.pending.take() {
                for b in &mut self.buffers {
                    if matches!(b, Buffer::Shown) {
                        *b = Buffer::Free;
                    }
                }
                self.buffers[buffer] = Buffer::Shown;
                self.latched[frame] = Some((r, self.comp.presented(r)));
                for f in 0..=frame {
                    self.callback[f].get_or_insert(r);
                }
            }
            self.presenting_until = Some(self.comp.presented(r));
        }
    }

    fn commit(&mut self, buffer: usize, frame: usize, t: f64) {
        // A commit that replaces one never latched releases its buffer unshown (its frame
        // callback fires with the next repaint's).
        if let Some((old, _, _)) = self.pending.replace((buffer, frame, t)) {
            self.buffers[old] = Buffer::Free;
            self.dropped += 1;
        }
        self.buffers[buffer] = Buffer::Committed;
        self.repaint_needed = true;
        if self.presenting_until.is_none() && self.next_repaint.is_none() {
            // Idle: the loop starts now (a presentation "now"), the repaint a window before the
            // next refresh.
            self.next_repaint =
                Some((t + self.comp.refresh_ms - self.comp.repaint_window_ms).max(t));
        }
    }

    /// The earliest time ≥ `t` at which `ready` holds, advancing the compositor.
    fn wait_until(&mut self, mut t: f64, ready: impl Fn(&Output) -> bool) -> f64 {
        self.advance(t);
        while !ready(self) {
            let next = [self.presenting_until, self.next_repaint]
                .into_iter()
                .flatten()
                .fold(f64::INFINITY, f64::min);
            if !next.is_finite() {
                return f64::INFINITY; // nothing will ever change: a stuck configuration
            }
            t = t.max(next);
            self.advance(t);
        }
        t
    }
}

/// Simulates `frames` frames (after as many again to settle) with the app's median times.
#[cfg(test)]
pub fn simulate(app: App, comp: Compositor, frames: usize) -> Prediction {
    simulate_with(app, comp, frames, &[], &[]).expect("a configuration that runs")
}

/// [`simulate`] with each frame's CPU and GPU times taken in turn from `cpu` and `gpu` (the
/// measured frames, replayed in their order; empty: the medians of `app`). Real frames vary, and
/// with fixed times a client whose period is near a simple ratio of the compositor's locks onto
/// one phase (MAILBOX at 17.3 ms against a 25.7 ms cycle, 3:2, latched almost at once), which
/// the measured jitter breaks up.
pub fn simulate_with(
    app: App,
    comp: Compositor,
    frames: usize,
    cpu: &[f64],
    gpu: &[f64],
) -> Option<Prediction> {
    if frames < 2 {
        return None;
    }
    let total = 2 * frames;
    let mut out = Output::new(comp, app.images, total);
    let (input, commit) = run_app(app, &mut out, total, cpu, gpu)?;
    out.advance(f64::INFINITY.min(commit[total - 1] + 10.0 * comp.cycle_ms()));
    stages(&out, &input, &commit, frames)
}

impl Output {
    /// An idle output with `images` free buffers, for `total` frames.
    fn new(comp: Compositor, images: usize, total: usize) -> Output {
        Output {
            comp,
            next_repaint: None,
            presenting_until: None,
            repaint_needed: false,
            buffers: vec![Buffer::Free; images.max(1)],
            pending: None,
            latched: vec![None; total],
            callback: vec![None; total],
            dropped: 0,
        }
    }
}

/// The application's `total` frames against the compositor `out`: each frame's input and commit
/// times, ms; None when the configuration is stuck.
fn run_app(
    app: App,
    out: &mut Output,
    total: usize,
    cpu: &[f64],
    gpu: &[f64],
) -> Option<(Vec<f64>, Vec<f64>)> {
    let pick = |samples: &[f64], i: usize, median: f64| match samples.len() {
        0 => median,
        n => samples[i % n],
    };
    let (mut t, mut gpu_free) = (0.0f64, 0.0f64);
    let mut gpu_done = vec![0.0f64; total];
    let (mut input, mut commit) = (vec![0.0; total], vec![0.0; total]);
    for i in 0..total {
        // The frame slot's previous frame must be done (begin_frame) before the input is read.
        if i >= app.frames_in_flight.max(1) {
            t = t.max(gpu_done[i - app.frames_in_flight.max(1)]);
        }
        input[i] = t;
        t += pick(cpu, i, app.cpu_ms);
        // vkAcquireNextImageKHR: a buffer the compositor has released.
        t = out.wait_until(t, |o| o.buffers.iter().any(|b| matches!(b, Buffer::Free)));
        if !t.is_finite() {
            return None; // no buffer will ever be released: the configuration is stuck
        }
        let buffer = out
            .buffers
            .iter()
            .position(|b| matches!(b, Buffer::Free))
            .unwrap();
        out.buffers[buffer] = Buffer::App;
        let start = t.max(gpu_free);
        gpu_done[i] = start + pick(gpu, i, app.gpu_ms);
        gpu_free = gpu_done[i];
        // vkQueuePresentKHR: FIFO waits for the previous commit's frame callback; both wait for
        // the rendering (the copy into the shm buffer), then commit.
        if app.mode == Mode::Fifo && i > 0 {
            t = out.wait_until(t, |o| o.callback[i - 1].is_some());
        }
        t = t.max(gpu_done[i]);
        out.advance(t);
        out.commit(buffer, i, t);
        commit[i] = t;
    }
    Some((input, commit))
}

/// Each stage's share over the second half of the frames (the first settles), from what the
/// compositor latched; None when it showed none of them.
fn stages(out: &Output, input: &[f64], commit: &[f64], frames: usize) -> Option<Prediction> {
    let total = input.len();
    let shown: Vec<usize> = (frames..total)
        .filter(|&i| out.latched[i].is_some())
        .collect();
    let stage =
        |f: &dyn Fn(usize) -> f64| percentiles(&shown.iter().map(|&i| f(i)).collect::<Vec<_>>());
    if shown.is_empty() {
        return None;
    }
    let span = commit[total - 1] - commit[frames];
    Some(Prediction {
        app_ms: stage(&|i| commit[i] - input[i]),
        latch_wait_ms: stage(&|i| out.latched[i].unwrap().0 - commit[i]),
        compositor_ms: stage(&|i| out.latched[i].unwrap().1 - out.latched[i].unwrap().0),
        input_to_display_ms: stage(&|i| out.latched[i].unwrap().1 - input[i]),
        fps: if span > 0.0 {
            (frames - 1) as f64 / span * 1e3
        } else {
            0.0
        },
        dropped: (frames..total)
            .filter(|&i| out.latched[i].is_none())
            .count(),
        cycle_ms: out.comp.cycle_ms(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 1000.0 / 60.0;

    fn app(mode: Mode, images: usize, cpu: f64, gpu: f64) -> App {
        App {
            mode,
            images,
            frames_in_flight: 2,
            cpu_ms: cpu,
            gpu_ms: gpu,
        }
    }

    #[test]
    fn a_busy_headless_weston_repaints_every_16_ms_plus_t_minus_the_window() {
        let comp = Compositor::weston_headless(T);
        assert!((comp.cycle_ms() - (16.0 + T - 7.0)).abs() < 1e-9);
        // A fast FIFO client is held to one frame a cycle.
        let p = simulate(app(Mode::Fifo, 3, 0.5, 2.0), comp, 200);
        assert!((p.fps - 1000.0 / comp.cycle_ms()).abs() < 0.01, "{p:?}");
        assert_eq!(p.dropped, 0);
        // Its input is read right after the previous commit: one cycle to its own commit (the
        // wait for the callback), one to the repaint, then the timer.
        let expected = 2.0 * comp.cycle_ms() + 16.0;
        assert!(
            (p.input_to_display_ms.p50 - expected).abs() < 1.0,
            "{p:?} vs {expected}"
        );
        assert!((p.compositor_ms.p50 - 16.0).abs() < 1e-9);
    }

    #[test]
    fn mailbox_commits_freely_and_the_compositor_shows_the_newest() {
        let comp = Compositor::weston_headless(T);
        let p = simulate(app(Mode::Mailbox, 4, 0.5, 11.0), comp, 300);
        assert!(p.fps > 1000.0 / 12.0 && p.fps < 1000.0 / 11.0, "{p:?}");
        assert!(
            p.dropped > 0,
            "faster than the compositor: some frames are never shown"
        );
        // The shown frame waited about half a frame for the repaint (uniform phases).
        assert!(
            p.latch_wait_ms.p50 < 11.5 && p.latch_wait_ms.p99 <= 11.5 + 1e-9,
            "{p:?}"
        );
        assert!(p.input_to_display_ms.p50 < 11.5 + 11.5 + 16.0, "{p:?}");
    }

    #[test]
    fn a_slow_client_finds_the_output_idle_and_waits_one_window() {
        // GPU work longer than the cycle: each commit starts an idle loop (T − 7 to the repaint).
        let comp = Compositor::weston_headless(T);
        let p = simulate(app(Mode::Fifo, 3, 0.5, 40.0), comp, 100);
        assert!((p.latch_wait_ms.p50 - (T - 7.0)).abs() < 1e-6, "{p:?}");
        assert!((p.fps - 1000.0 / 40.0).abs() < 0.5, "{p:?}");
    }

    #[test]
    fn replayed_frame_times_break_a_phase_lock() {
        // 17.3 ms against a 25.7 ms cycle: fixed times lock onto a 3:2 pattern; the same median
        // with a little jitter latches after about half a frame, as uniform phases would.
        let comp = Compositor::weston_headless(T);
        let a = app(Mode::Mailbox, 4, 0.2, 17.1);
        let jitter: Vec<f64> = (0..97)
            .map(|k| 17.1 + ((k * 37 % 97) as f64 / 97.0 - 0.5) * 3.0)
            .collect();
        let fixed = simulate(a, comp, 400);
        let jittered = simulate_with(a, comp, 400, &[], &jitter).unwrap();
        // Fixed times: every shown frame waits the same (one phase); replayed ones spread over
        // the frame like uniform phases, centred near half of it.
        assert!(
            fixed.latch_wait_ms.p99 - fixed.latch_wait_ms.p50 < 0.5,
            "{fixed:?}"
        );
        assert!(
            jittered.latch_wait_ms.p99 - jittered.latch_wait_ms.p50 > 4.0,
            "{jittered:?}"
        );
        assert!(
            (jittered.latch_wait_ms.p50 - 17.3 / 2.0).abs() < 4.0,
            "{jittered:?}"
        );
    }

    #[test]
    fn one_image_is_stuck_and_a_fast_display_never_runs_backwards() {
        let comp = Compositor::weston_headless(T);
        assert!(simulate_with(app(Mode::Fifo, 1, 0.5, 2.0), comp, 50, &[], &[]).is_none());
        assert!(simulate_with(app(Mode::Fifo, 3, 0.5, 2.0), comp, 0, &[], &[]).is_none());
        // 240 Hz: the refresh is shorter than the 7 ms window.
        let p = simulate(
            app(Mode::Mailbox, 4, 0.5, 2.0),
            Compositor::display(1000.0 / 240.0),
            100,
        );
        assert!(p.latch_wait_ms.p50 >= 0.0 && p.app_ms.p50 > 0.0, "{p:?}");
    }

    #[test]
    fn on_a_display_the_cycle_is_the_refresh() {
        let comp = Compositor::display(T);
        assert!((comp.cycle_ms() - T).abs() < 1e-9);
        let p = simulate(app(Mode::Fifo, 3, 0.5, 2.0), comp, 200);
        assert!((p.fps - 60.0).abs() < 0.1, "{p:?}");
    }
}
