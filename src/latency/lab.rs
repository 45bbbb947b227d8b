//! The latency lab: one run per configuration (present mode, image count, GPU load) in the same
//! process and window, with per-frame timestamps (CLOCK_MONOTONIC) from input to present, GPU
//! completion mapped onto the CPU clock by VK_EXT_calibrated_timestamps, and the queueing
//! prediction beside the measurement ([`super::predict`]).
//!
//! Display time needs presentation feedback (VK_KHR_present_wait, or Wayland's wp_presentation);
//! without it (lavapipe offers no present_wait) `feedback` is "none" and no display time is
//! reported: one is never invented.

use std::io::Write as _;
use std::path::Path;

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::ActiveEventLoop;
use winit::window::WindowId;

use crate::error::{Error, Result};
use crate::plot::{self, Axis, Panel, Series, Style};
use crate::report::summarize;
use crate::scene::Scene;
use crate::viewer::window::{State, WindowOptions};
use crate::viewer::{FrameRecord, Probe};
use crate::vk::swapchain::PresentMode;
use crate::vk::timing::Calibration;
use crate::vk::{DeviceSelector, ValidationReport};

use super::model::{percentiles, P50P99};
use super::run::{ms, Run};

/// Frames dropped at the start of each run: swapchain creation and the first pipelines' lazy
/// compilation are not steady state.
pub const WARMUP_FRAMES: usize = 10;
/// Frames presented after a run's last measured one, while its last feedback events arrive.
const MAX_TAIL_FRAMES: usize = 60;

/// One measured configuration.
#[derive(Clone, Copy, Debug)]
pub struct Setup {
    pub mode: PresentMode,
    pub images: u32,
    /// GPU load, ms (Some) or in refresh periods (to be resolved once T is known).
    pub load_ms: Option<f32>,
    pub load_t: Option<f64>,
}

impl Setup {
    /// A load given in refresh periods, in ms at refresh period `t` (a load in ms stays).
    pub fn resolve(&mut self, t: f64) {
        if let Some(k) = self.load_t {
            self.load_ms = (k > 0.0).then_some((k * t) as f32);
        }
    }
}

/// How the lab runs (`avance latency`'s flags).
pub struct Options {
    /// The configurations to measure, in order (loads outermost, so that T is known from the
    /// first, unloaded, runs' feedback before a load in periods is needed).
    pub setups: Vec<Setup>,
    /// Measured frames per configuration (after [`WARMUP_FRAMES`]).
    pub frames: usize,
    pub frames_in_flight: usize,
    /// Synthetic CPU work per frame (the "simulation"), ms.
    pub cpu_load_ms: f64,
    pub width: u32,
    pub height: u32,
    /// The compositor the model predicts: "weston-headless" (presentation times from a 16 ms
    /// timer after each repaint) or "display" (the vblank after the repaint).
    pub compositor: String,
    pub validation: bool,
    pub device: DeviceSelector,
}

/// The runs, each with its prediction, and what validation said.
pub struct LabReport {
    pub runs: Vec<Run>,
    pub validation: Option<ValidationReport>,
}

/// The run's feedback ("none", "present_wait", "wp_presentation"), the refresh period it gave,
/// and each record's display time (into `all`) and refresh counter; the feedback is then
/// forgotten for the next run.
fn take_feedback(
    state: &mut State,
    all: &mut [FrameRecord],
) -> (&'static str, Option<f64>, Vec<Option<u64>>) {
    let mut seqs = vec![None; all.len()];
    if state.used_present_wait {
        // Display times from VK_KHR_present_wait (polled each frame); no refresh period.
        let shown = state.take_present_shown();
        for (i, record) in all.iter_mut().enumerate() {
            record.display = shown.get(&i).copied();
        }
        return ("present_wait", None, seqs);
    }
    let Some(presentation) = &mut state.presentation else {
        return ("none", None, seqs);
    };
    for (i, record) in all.iter_mut().enumerate() {
        record.display = presentation.display_ns(i);
        seqs[i] = presentation.seq(i);
    }
    let refresh_ms = presentation.refresh_ms();
    presentation.reset();
    ("wp_presentation", refresh_ms, seqs)
}

/// Per record: its refresh counter and which repaint showed it (the distinct display times in
/// order).
fn latched_of(records: &[FrameRecord], seqs: &[Option<u64>]) -> Vec<(Option<u64>, Option<usize>)> {
    let mut shown: Vec<i64> = records
        .iter()
        .filter_map(|r| r.display.map(|d| d as i64))
        .collect();
    shown.sort_unstable();
    shown.dedup();
    records
        .iter()
        .zip(seqs)
        .map(|(r, &seq)| {
            let repaint = r
                .display
                .and_then(|d| shown.binary_search(&(d as i64)).ok());
            (seq, repaint)
        })
        .collect()
}

/// The largest number of earlier frames still unfinished on the GPU when a frame's input was
/// sampled (at most the frames in flight and one).
fn max_queue_depth(records: &[FrameRecord], frames_in_flight: usize) -> usize {
    (0..records.len())
        .map(|i| {
            records[..i]
                .iter()
                .filter(|r| r.gpu_done.is_none_or(|g| g > records[i].input as f64))
                .count()
                .min(frames_in_flight + 1)
        })
        .max()
        .unwrap_or(0)
}

/// The p50 and p99 of `f` over the records.
fn over(records: &[FrameRecord], f: impl Fn(&FrameRecord) -> f64) -> P50P99 {
    percentiles(&records.iter().map(f).collect::<Vec<_>>())
}

fn run_of(setup: Setup, state: &mut State, probe: Probe, frames_in_flight: usize) -> Run {
    let mut all = probe.records;
    let (feedback, refresh_ms, seqs) = take_feedback(state, &mut all);
    let records: Vec<FrameRecord> = all.into_iter().skip(WARMUP_FRAMES).collect();
    let seqs: Vec<Option<u64>> = seqs.into_iter().skip(WARMUP_FRAMES).collect();
    let latched = latched_of(&records, &seqs);
    let to_display: Vec<f64> = records
        .iter()
        .filter_map(|r| Some((r.display? - r.input as f64) * 1e-6))
        .collect();
    let frame_ms: Vec<f64> = records
        .windows(2)
        .map(|w| ms(w[0].present_end, w[1].present_end))
        .collect();
    let span = records
        .last()
        .map_or(0.0, |l| ms(records[0].present_end, l.present_end));
    let render: Vec<f64> = records
        .iter()
        .filter_map(|r| Some((r.gpu_done? - r.input as f64) * 1e-6))
        .collect();
    Run {
        present_mode_requested: setup.mode.name(),
        present_mode: state.present_mode_now().name(),
        images: state.image_count(),
        frames_in_flight,
        feedback,
        frames: records.len(),
        fps: if span > 0.0 {
            (records.len() - 1) as f64 / span * 1e3
        } else {
            0.0
        },
        frame_ms: percentiles(&frame_ms),
        input_to_present_ms: over(&records, |r| ms(r.input, r.present_end)),
        input_to_display_ms: (!to_display.is_empty()).then(|| percentiles(&to_display)),
        refresh_ms,
        predicted_input_to_display_ms: None,
        acquire_block_ms: over(&records, |r| ms(r.acquire_start, r.acquire_end)),
        max_queue_depth: max_queue_depth(&records, frames_in_flight),
        render_ms: summarize(&render).map(|s| s.median),
        images_requested: setup.images,
        gpu_load_ms: setup.load_ms,
        prediction: None,
        measured_stages: None,
        error_in_refreshes: None,
        p99_error_in_refreshes: None,
        records,
        latched,
    }
}

struct LatencyApp<'a> {
    scene: Scene,
    window: WindowOptions,
    setups: Vec<Setup>,
    /// Measured frames per run, and the synthetic CPU work of each.
    frames: usize,
    cpu_load_ms: f64,
    current: usize,
    /// Unrecorded frames presented so far after the current run's last measured one.
    tail: usize,
    state: Option<State>,
    probe: Option<Probe>,
    runs: Vec<Run>,
    error: Option<Error>,
    validation: Option<ValidationReport>,
    /// Told each run as it ends: (its index, the number of runs, the run).
    on_run: &'a mut dyn FnMut(usize, usize, &Run),
}

impl LatencyApp<'_> {
    fn new_probe(&self, state: &State) -> Result<Probe> {
        let calibration = Calibration::take(&state.context().device)?;
        Ok(Probe::new(
            self.cpu_load_ms,
            calibration,
            self.window.config.frames_in_flight.max(1),
        ))
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let state = self.state.as_mut().unwrap();
        let wanted = WARMUP_FRAMES + self.frames;
        let recorded = self.probe.as_ref().unwrap().records.len();
        let images = self.setups[self.current].images;
        if recorded < wanted {
            return state.draw(&self.scene, images, self.probe.as_mut());
        }
        if self.tail == 0 {
            // The measured frames' GPU completion, before any tail frame reuses their slots:
            // read later, a slot's tick is the tail frame's, which gave the last measured frames
            // GPU times of 43–91 ms (their completion 30–95 ms after their own present returned)
            // and, replayed by the model, a MAILBOX p99 1.4 T too long.
            let stats = state.finish_frames()?;
            let probe = self.probe.as_mut().unwrap();
            for (slot, tick) in stats {
                probe.finished_slot(slot, tick);
            }
        }
        // Keep presenting (unrecorded) until the run's last feedback events have come in.
        let feedback_missing = state.feedback_pending(recorded);
        if feedback_missing && self.tail < MAX_TAIL_FRAMES {
            self.tail += 1;
            return state.draw(&self.scene, images, None);
        }
        self.tail = 0;
        // The tail frames finish too (their slots no longer point at a record: nothing kept).
        state.finish_frames()?;
        self.end_run();
        if self.current == self.setups.len() {
            event_loop.exit();
            return Ok(());
        }
        self.start_next_run()
    }

    /// The current run's measurement, kept (and told to `on_run`).
    fn end_run(&mut self) {
        let state = self.state.as_mut().unwrap();
        let probe = self.probe.take().unwrap();
        let setup = self.setups[self.current];
        let run = run_of(setup, state, probe, self.window.config.frames_in_flight);
        (self.on_run)(self.current, self.setups.len(), &run);
        self.runs.push(run);
        self.current += 1;
    }

    /// The next configuration: its load (resolved in periods of the refresh now known), its
    /// image count, its mode.
    fn start_next_run(&mut self) -> Result<()> {
        let state = self.state.as_mut().unwrap();
        let setup = self.setups[self.current - 1];
        let refresh = state
            .presentation
            .as_ref()
            .and_then(|p| p.refresh_ms())
            .or_else(|| {
                self.runs
                    .iter()
                    .find(|r| r.present_mode == "fifo")
                    .map(|r| r.frame_ms.p50)
            })
            .unwrap_or(1000.0 / 60.0);
        self.setups[self.current].resolve(refresh);
        let next = self.setups[self.current];
        if next.load_ms != setup.load_ms {
            state.reconfigure(&self.scene, |c| c.gpu_load_ms = next.load_ms)?;
        }
        if next.images != setup.images {
            state.request_recreate();
        }
        state.set_present_mode(next.mode);
        let probe = self.new_probe(self.state.as_ref().unwrap())?;
        self.probe = Some(probe);
        Ok(())
    }
}

impl ApplicationHandler for LatencyApp<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        let opened = State::open(event_loop, &self.scene, &self.window).and_then(|state| {
            let probe = self.new_probe(&state)?;
            Ok((state, probe))
        });
        match opened {
            Ok((state, probe)) => {
                self.state = Some(state);
                self.probe = Some(probe);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if self.state.is_none() {
            return;
        }
        match event {
            WindowEvent::CloseRequested => {
                self.error = Some(Error::Window(
                    "the window was closed before the runs finished".into(),
                ));
                event_loop.exit();
            }
            WindowEvent::Resized(_) => self.state.as_mut().unwrap().request_recreate(),
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame(event_loop) {
                    self.error = Some(e);
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(state) = &self.state {
            state.request_redraw();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(state) = self.state.take() {
            self.validation = Some(state.finish().validation);
        }
    }
}

/// The lab's window: the scene's forward pass and tonemap, no post pass, and the first
/// configuration's mode and synthetic GPU load.
fn window_options(options: &Options, first: &Setup) -> WindowOptions {
    WindowOptions {
        present_mode: first.mode,
        tearing: false,
        validation: options.validation,
        device: options.device.clone(),
        config: crate::frame::Config {
            width: options.width,
            height: options.height,
            frames_in_flight: options.frames_in_flight,
            gpu_load_ms: first.load_ms,
            ..crate::frame::Config::default()
        },
        params: crate::frame::FrameParams::default(),
        camera_path: None,
    }
}

/// Every configuration of `options`, one run after the other in one window, each with its
/// prediction; `on_run` is told each run as it ends (its index, the number of runs, the run).
pub fn run(
    options: &Options,
    scene: Scene,
    mut on_run: impl FnMut(usize, usize, &Run),
) -> Result<LabReport> {
    let mut setups = options.setups.clone();
    let Some(first) = setups.first_mut() else {
        return Err(Error::InvalidArgument(
            "the latency lab has no configuration to measure".into(),
        ));
    };
    // A first load in refresh periods before any feedback: T taken as 1/60 s until it is known.
    first.resolve(1000.0 / 60.0);
    let event_loop = crate::viewer::window::event_loop(
        "no window system: set DISPLAY (X11, e.g. Xvfb) or WAYLAND_DISPLAY (e.g. Weston)",
    )?;
    let window = window_options(options, &setups[0]);
    let mut app = LatencyApp {
        scene,
        window,
        setups,
        frames: options.frames,
        cpu_load_ms: options.cpu_load_ms,
        current: 0,
        tail: 0,
        state: None,
        probe: None,
        runs: Vec::new(),
        error: None,
        validation: None,
        on_run: &mut on_run,
    };
    crate::viewer::window::run_app(event_loop, &mut app)?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let mut runs = std::mem::take(&mut app.runs);
    super::predict::predict(&mut runs, &options.compositor, options.frames);
    Ok(LabReport {
        runs,
        validation: app.validation,
    })
}

/// Every measured frame of every run, a row each (`avance latency --csv`).
pub fn write_csv(path: &Path, runs: &[Run]) -> Result<()> {
    crate::viewer::create_parent(path)?;
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    csv_rows(&mut out, runs)
        .and_then(|()| out.flush())
        .map_err(io)
}

fn csv_rows(out: &mut impl std::io::Write, runs: &[Run]) -> std::io::Result<()> {
    writeln!(out, "present_mode,images,gpu_load_ms,frame,input_ns,acquire_start_ns,acquire_end_ns,submit_ns,present_start_ns,present_end_ns,gpu_done_ns,display_ns,gpu_ms,seq,repaint")?;
    let opt_ns = |v: Option<f64>| v.map_or(String::new(), |g| format!("{g:.0}"));
    for run in runs {
        for (i, (r, (seq, repaint))) in run.records.iter().zip(&run.latched).enumerate() {
            writeln!(
                out,
                "{},{},{},{i},{},{},{},{},{},{},{},{},{},{},{}",
                run.present_mode,
                run.images,
                run.gpu_load_ms.unwrap_or(0.0),
                r.input,
                r.acquire_start,
                r.acquire_end,
                r.submit,
                r.present_start,
                r.present_end,
                opt_ns(r.gpu_done),
                opt_ns(r.display),
                r.gpu_ms.map_or(String::new(), |g| format!("{g:.4}")),
                seq.map_or(String::new(), |s| s.to_string()),
                repaint.map_or(String::new(), |k| k.to_string()),
            )?;
        }
    }
    Ok(())
}

/// Input → present of each run, cumulative (`avance latency --plot`).
pub fn plot(path: &Path, runs: &[Run]) -> Result<()> {
    let series: Vec<Series> = runs
        .iter()
        .map(|run| {
            let mut latencies: Vec<f64> = run
                .records
                .iter()
                .map(|r| ms(r.input, r.present_end))
                .collect();
            latencies.sort_by(f64::total_cmp);
            let n = latencies.len().max(1) as f64;
            Series {
                name: run.present_mode.to_string(),
                points: latencies
                    .iter()
                    .enumerate()
                    .map(|(i, &l)| (l, (i + 1) as f64 / n))
                    .collect(),
                style: Style::Line,
            }
        })
        .collect();
    let max = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold(1.0f64, f64::max);
    plot::panels(
        path,
        &[Panel {
            title: "input → present, cumulative",
            x_label: "ms",
            y_label: "fraction of frames",
            x: Axis::Linear(0.0, max * 1.05),
            y: (0.0, 1.0),
            series: &series,
        }],
    )
}

/// Measured against predicted, a row a run: the sweep's table for docs/latency-sweep.md
/// (`avance latency --markdown`).
pub fn markdown(runs: &[Run]) -> String {
    let mut md = String::from(
        "| mode | images | GPU load ms | fps | input→present p50 / p99 | predicted app | \
         present→display p50 / p99 | predicted latch + compositor | input→display p50 / p99 | \
         predicted p50 / p99 | error (T) | p99 error (T) |\n| --- | ---: | ---: | ---: | ---: | ---: | \
         ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    let pair =
        |p: Option<P50P99>| p.map_or("—".into(), |p| format!("{:.1} / {:.1}", p.p50, p.p99));
    for r in runs {
        let (app, path, total) = match &r.prediction {
            Some(m) => (
                format!("{:.1}", m.stages.app_ms.p50),
                format!(
                    "{:.1}",
                    m.stages.latch_wait_ms.p50 + m.stages.compositor_ms.p50
                ),
                pair(Some(m.stages.input_to_display_ms)),
            ),
            None => ("—".into(), "—".into(), "—".into()),
        };
        md += &format!(
            "| {} | {} | {:.1} | {:.1} | {} | {app} | {} | {path} | {} | {total} | {} | {} |\n",
            r.present_mode,
            r.images,
            r.gpu_load_ms.unwrap_or(0.0),
            r.fps,
            pair(Some(r.input_to_present_ms)),
            pair(r.measured_stages.as_ref().map(|m| m.present_to_display_ms)),
            pair(r.input_to_display_ms),
            r.error_in_refreshes
                .map_or("—".into(), |e| format!("{e:+.2}")),
            r.p99_error_in_refreshes
                .map_or("—".into(), |e| format!("{e:+.2}")),
        );
    }
    md
}
