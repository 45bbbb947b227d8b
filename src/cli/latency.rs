//! `avance latency`: one run per present mode in the same process and window, with per-frame
//! timestamps (CLOCK_MONOTONIC) from input to present, GPU completion mapped onto the CPU clock
//! by VK_EXT_calibrated_timestamps, and the queueing prediction beside the measurement.
//!
//! Display time needs presentation feedback (VK_KHR_present_wait, or Wayland's wp_presentation);
//! without it (lavapipe offers no present_wait) `feedback` is "none" and no display time is
//! reported: one is never invented.

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

use avance::plot::{self, Axis, Panel, Series, Style};
use avance::report::summarize;
use avance::scene::Scene;
use avance::vk::swapchain::PresentMode;
use avance::vk::timing::Calibration;

use super::view::{FrameRecord, Probe, State, WindowOptions};

#[derive(Args, Clone)]
pub struct LatencyArgs {
    #[arg(long)]
    scene: Option<PathBuf>,
    /// all, or one mode.
    #[arg(long, default_value = "all")]
    present_mode: String,
    /// Measured frames per mode (after WARMUP_FRAMES).
    #[arg(long, default_value_t = 300)]
    frames: usize,
    #[arg(long, default_value_t = 3)]
    images: u32,
    #[arg(long, default_value_t = 2)]
    frames_in_flight: usize,
    /// Synthetic CPU work per frame (the "simulation"), ms.
    #[arg(long, default_value_t = 0.0, value_parser = super::args::finite_f64)]
    cpu_load: f64,
    /// Synthetic GPU work per frame, ms (a calibrated compute dispatch before the forward pass).
    #[arg(long, value_parser = super::args::finite_f32)]
    gpu_load: Option<f32>,
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 360)]
    height: u32,
    #[arg(long)]
    csv: Option<PathBuf>,
    #[arg(long)]
    plot: Option<PathBuf>,
    #[arg(long)]
    json: Option<PathBuf>,
    /// Every image count of --sweep-images × GPU load of --sweep-loads × FIFO and MAILBOX (or
    /// the one --present-mode), in one window.
    #[arg(long)]
    sweep: bool,
    #[arg(long, default_value = "2,3,4")]
    sweep_images: String,
    /// GPU loads in refresh periods T (0.5: half a refresh of synthetic GPU work a frame).
    #[arg(long, default_value = "0,0.5,1.5")]
    sweep_loads: String,
    /// The compositor the model predicts: Weston's headless backend (presentation times from a
    /// 16 ms timer after each repaint) or Weston on a display (the vblank after the repaint).
    #[arg(long, value_parser = ["weston-headless", "display"], default_value = "weston-headless")]
    compositor: String,
    /// The sweep's table (Markdown, measured against predicted) to this file.
    #[arg(long)]
    markdown: Option<PathBuf>,
}

/// One measured configuration.
#[derive(Clone, Copy, Debug)]
struct Setup {
    mode: PresentMode,
    images: u32,
    /// GPU load, ms (Some) or in refresh periods (to be resolved once T is known).
    load_ms: Option<f32>,
    load_t: Option<f64>,
}

impl Setup {
    /// A load given in refresh periods, in ms at refresh period `t` (a load in ms stays).
    fn resolve(&mut self, t: f64) {
        if let Some(k) = self.load_t {
            self.load_ms = (k > 0.0).then_some((k * t) as f32);
        }
    }
}

impl LatencyArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }

    /// The configurations to measure, in order (loads outermost, so that T is known from the
    /// first, unloaded, runs' feedback before a load in periods is needed).
    fn setups(&self) -> anyhow::Result<Vec<Setup>> {
        if !self.sweep {
            return Ok(self
                .modes()?
                .into_iter()
                .map(|mode| Setup {
                    mode,
                    images: self.images,
                    load_ms: self.gpu_load.filter(|&ms| ms > 0.0),
                    load_t: None,
                })
                .collect());
        }
        let list = |text: &str, what: &str| -> anyhow::Result<Vec<f64>> {
            text.split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite() && *x >= 0.0)
                        .with_context(|| format!("{what} '{v}' is not a number ≥ 0"))
                })
                .collect()
        };
        let images = list(&self.sweep_images, "--sweep-images")?;
        let loads = list(&self.sweep_loads, "--sweep-loads")?;
        anyhow::ensure!(
            images.iter().all(|&n| n >= 1.0 && n.fract() == 0.0),
            "--sweep-images takes whole numbers ≥ 1"
        );
        let modes = match self.present_mode.as_str() {
            "all" => vec![PresentMode::Fifo, PresentMode::Mailbox],
            _ => self.modes()?,
        };
        let mut setups = Vec::new();
        for &load in &loads {
            for &n in &images {
                for &mode in &modes {
                    setups.push(Setup {
                        mode,
                        images: n as u32,
                        load_ms: None,
                        load_t: Some(load),
                    });
                }
            }
        }
        Ok(setups)
    }

    fn modes(&self) -> anyhow::Result<Vec<PresentMode>> {
        if self.present_mode == "all" {
            return Ok(PresentMode::ALL.to_vec());
        }
        PresentMode::ALL
            .into_iter()
            .find(|m| m.name() == self.present_mode)
            .map(|m| vec![m])
            .with_context(|| {
                format!(
                    "--present-mode takes all, fifo, fifo-relaxed, mailbox or immediate, not '{}'",
                    self.present_mode
                )
            })
    }
}

/// Frames dropped at the start of each run: swapchain creation and the first pipelines' lazy
/// compilation are not steady state.
const WARMUP_FRAMES: usize = 10;
/// Frames presented after a run's last measured one, while its last feedback events arrive.
const MAX_TAIL_FRAMES: usize = 60;

use super::latency_model::{self as model, P50P99};

#[derive(serde::Serialize)]
struct Run {
    present_mode_requested: &'static str,
    present_mode: &'static str,
    images: usize,
    frames_in_flight: usize,
    feedback: &'static str,
    frames: usize,
    fps: f64,
    frame_ms: P50P99,
    input_to_present_ms: P50P99,
    input_to_display_ms: Option<P50P99>,
    refresh_ms: Option<f64>,
    predicted_input_to_display_ms: Option<f64>,
    acquire_block_ms: P50P99,
    /// Largest number of earlier frames still unfinished on the GPU when a frame's input was sampled.
    max_queue_depth: usize,
    /// Median input → GPU completion, ms (calibrated timestamps), when available.
    render_ms: Option<f64>,
    /// Images asked for (`images` is what the WSI made).
    images_requested: u32,
    /// The synthetic GPU work a frame, ms (None: none).
    gpu_load_ms: Option<f32>,
    /// The model's stages (with a compositor's feedback): its inputs and each stage's share.
    prediction: Option<Modelled>,
    /// The measured side of the same stages: input → present (the WSI's commit), present →
    /// display.
    measured_stages: Option<MeasuredStages>,
    /// (predicted − measured) p50 input → display, in refresh periods.
    error_in_refreshes: Option<f64>,
    /// (predicted − measured) p99 input → display, in refresh periods.
    p99_error_in_refreshes: Option<f64>,
    #[serde(skip)]
    records: Vec<FrameRecord>,
    /// Per record: the output's refresh counter at its display, and which repaint of the run
    /// showed it (0 = the first repaint that showed a measured frame).
    #[serde(skip)]
    latched: Vec<(Option<u64>, Option<usize>)>,
}

#[derive(serde::Serialize)]
struct Modelled {
    model: &'static str,
    compositor: model::Compositor,
    app: model::App,
    #[serde(flatten)]
    stages: model::Prediction,
}

#[derive(serde::Serialize)]
struct MeasuredStages {
    app_ms: P50P99,
    present_to_display_ms: P50P99,
    /// Refreshes (of the busy output's repaint period) between present and display, p50.
    repaints_waited_p50: f64,
}

use model::percentiles;

fn ms(a: u64, b: u64) -> f64 {
    (b as f64 - a as f64) * 1e-6
}

fn run_of(setup: Setup, state: &mut State, probe: Probe, frames_in_flight: usize) -> Run {
    let requested = setup.mode;
    let mut all = probe.records;
    let mut feedback = "none";
    let mut refresh_ms = None;
    let mut seqs = vec![None; all.len()];
    if state.used_present_wait {
        // Display times from VK_KHR_present_wait (polled each frame); no refresh period.
        feedback = "present_wait";
        let shown = state.take_present_shown();
        for (i, record) in all.iter_mut().enumerate() {
            record.display = shown.get(&i).copied();
        }
    } else if let Some(presentation) = &mut state.presentation {
        for (i, record) in all.iter_mut().enumerate() {
            record.display = presentation.display_ns(i);
            seqs[i] = presentation.seq(i);
        }
        feedback = "wp_presentation";
        refresh_ms = presentation.refresh_ms();
        presentation.reset();
    }
    let records: Vec<FrameRecord> = all.into_iter().skip(WARMUP_FRAMES).collect();
    let seqs: Vec<Option<u64>> = seqs.into_iter().skip(WARMUP_FRAMES).collect();
    // Which repaint showed each frame: the distinct display times in order.
    let mut shown: Vec<i64> = records
        .iter()
        .filter_map(|r| r.display.map(|d| d as i64))
        .collect();
    shown.sort_unstable();
    shown.dedup();
    let latched = records
        .iter()
        .zip(&seqs)
        .map(|(r, &seq)| {
            let repaint = r
                .display
                .and_then(|d| shown.binary_search(&(d as i64)).ok());
            (seq, repaint)
        })
        .collect();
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
    let queue_depth = (0..records.len())
        .map(|i| {
            records[..i]
                .iter()
                .filter(|r| r.gpu_done.is_none_or(|g| g > records[i].input as f64))
                .count()
                .min(frames_in_flight + 1)
        })
        .max()
        .unwrap_or(0);
    let render: Vec<f64> = records
        .iter()
        .filter_map(|r| Some((r.gpu_done? - r.input as f64) * 1e-6))
        .collect();
    Run {
        present_mode_requested: requested.name(),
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
        input_to_present_ms: percentiles(
            &records
                .iter()
                .map(|r| ms(r.input, r.present_end))
                .collect::<Vec<_>>(),
        ),
        input_to_display_ms: (!to_display.is_empty()).then(|| percentiles(&to_display)),
        refresh_ms,
        predicted_input_to_display_ms: None,
        acquire_block_ms: percentiles(
            &records
                .iter()
                .map(|r| ms(r.acquire_start, r.acquire_end))
                .collect::<Vec<_>>(),
        ),
        max_queue_depth: queue_depth,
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

/// The application's own times, for the model (medians): CPU input → submit less the acquire's
/// wait, and the frame's GPU work: submit → GPU done on the calibrated clock where there is one
/// (the WSI waits for each frame's rendering before the next is submitted, so the queue is empty
/// at a submit; on lavapipe a compute dispatch escapes its own timestamps, so the passes' sum
/// misses the synthetic load), else the sum of the passes' timestamps.
fn app_times(run: &Run) -> Option<(f64, f64)> {
    let (cpu, gpu) = app_samples(run);
    Some((summarize(&cpu)?.median, summarize(&gpu)?.median))
}

/// Each measured frame's CPU and GPU times (as [`app_times`] takes their medians), in order.
fn app_samples(run: &Run) -> (Vec<f64>, Vec<f64>) {
    let cpu: Vec<f64> = run
        .records
        .iter()
        .map(|r| ms(r.input, r.submit) - ms(r.acquire_start, r.acquire_end))
        .collect();
    let calibrated: Vec<f64> = run
        .records
        .iter()
        .filter_map(|r| Some((r.gpu_done? - r.submit as f64) * 1e-6))
        .filter(|g| *g > 0.0)
        .collect();
    let gpu = match calibrated.is_empty() {
        false => calibrated,
        true => run.records.iter().filter_map(|r| r.gpu_ms).collect(),
    };
    (cpu, gpu)
}

/// The refresh period (from the feedback, else the FIFO run's frame rate) and each run's
/// prediction. With a compositor's feedback, the stage model (`latency_model`) gives each
/// stage's share; without one (Xvfb: no display, no repaint clock) only the old queueing
/// approximation: FIFO ≈ (N − 1)·T for N images, MAILBOX ≈ render + T/2, IMMEDIATE ≈ render.
fn predict(runs: &mut [Run], compositor: &str, frames: usize) {
    let fifo_rate = runs
        .iter()
        .find(|r| r.present_mode == "fifo")
        .map(|r| r.frame_ms.p50);
    for run in runs.iter_mut() {
        // The compositor's refresh period when feedback gave one, else the FIFO frame rate.
        let refresh = run.refresh_ms.or(fifo_rate);
        run.refresh_ms = refresh;
        let render = run.render_ms;
        run.predicted_input_to_display_ms = match (run.present_mode, refresh, render) {
            ("fifo" | "fifo-relaxed", Some(t), _) => Some((run.images as f64 - 1.0) * t),
            ("mailbox", Some(t), Some(r)) => Some(r + t / 2.0),
            ("immediate", _, Some(r)) => Some(r),
            _ => None,
        };
        // wp_presentation: the compositor's model (as --compositor says); VK_KHR_present_wait
        // (a driver's own feedback, no compositor protocol): a display, T from the FIFO rate.
        let (Some(t), Some((cpu, gpu))) = (refresh, app_times(run)) else {
            continue;
        };
        let compositor = match run.feedback {
            "wp_presentation" => compositor,
            "present_wait" => "display",
            _ => continue,
        };
        let comp = match compositor {
            "display" => model::Compositor::display(t),
            _ => model::Compositor::weston_headless(t),
        };
        let app = model::App {
            mode: match run.present_mode {
                "fifo" | "fifo-relaxed" => model::Mode::Fifo,
                _ => model::Mode::Mailbox,
            },
            images: run.images,
            frames_in_flight: run.frames_in_flight,
            cpu_ms: cpu,
            gpu_ms: gpu,
        };
        let (cpu_samples, gpu_samples) = app_samples(run);
        let Some(stages) = model::simulate_with(
            app,
            comp,
            frames.max(50).max(gpu_samples.len()),
            &cpu_samples,
            &gpu_samples,
        ) else {
            continue; // a configuration the model finds stuck (one image): no prediction
        };
        run.predicted_input_to_display_ms = Some(stages.input_to_display_ms.p50);
        let present_to_display: Vec<f64> = run
            .records
            .iter()
            .filter_map(|r| Some((r.display? - r.present_end as f64) * 1e-6))
            .collect();
        let cycle = comp.cycle_ms();
        let waited: Vec<f64> = present_to_display
            .iter()
            .map(|d| (d / cycle).ceil())
            .collect();
        run.measured_stages = Some(MeasuredStages {
            app_ms: run.input_to_present_ms,
            present_to_display_ms: percentiles(&present_to_display),
            repaints_waited_p50: percentiles(&waited).p50,
        });
        run.error_in_refreshes = run
            .input_to_display_ms
            .map(|m| (stages.input_to_display_ms.p50 - m.p50) / t);
        run.p99_error_in_refreshes = run
            .input_to_display_ms
            .map(|m| (stages.input_to_display_ms.p99 - m.p99) / t);
        run.prediction = Some(Modelled {
            model: if compositor == "display" {
                "weston-display"
            } else {
                "weston-headless"
            },
            compositor: comp,
            app,
            stages,
        });
    }
}

struct LatencyApp {
    args: LatencyArgs,
    scene: Scene,
    options: WindowOptions,
    setups: Vec<Setup>,
    current: usize,
    /// Unrecorded frames presented so far after the current run's last measured one.
    tail: usize,
    state: Option<State>,
    probe: Option<Probe>,
    runs: Vec<Run>,
    error: Option<anyhow::Error>,
    validation: Option<avance::vk::ValidationReport>,
}

impl LatencyApp {
    fn new_probe(&self, state: &State) -> anyhow::Result<Probe> {
        let calibration = Calibration::take(&state.context().device)?;
        Ok(Probe::new(
            self.args.cpu_load,
            calibration,
            self.options.config.frames_in_flight.max(1),
        ))
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let state = self.state.as_mut().unwrap();
        let wanted = WARMUP_FRAMES + self.args.frames;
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
        let probe = self.probe.take().unwrap();
        let setup = self.setups[self.current];
        let run = run_of(setup, state, probe, self.options.config.frames_in_flight);
        println!(
            "latency [{}/{}]: {} ({}), {} images, GPU load {} ms: {:.1} fps",
            self.current + 1,
            self.setups.len(),
            run.present_mode_requested,
            run.present_mode,
            run.images,
            setup.load_ms.unwrap_or(0.0),
            run.fps
        );
        self.runs.push(run);
        self.current += 1;
        if self.current == self.setups.len() {
            event_loop.exit();
            return Ok(());
        }
        // The next configuration: its load (resolved in periods of the refresh now known), its
        // image count, its mode.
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

impl ApplicationHandler for LatencyApp {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        let opened = State::open(event_loop, &self.scene, &self.options).and_then(|state| {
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
                self.error = Some(anyhow::anyhow!(
                    "the window was closed before the runs finished"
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
            self.validation = Some(state.finish(self.options.present_mode).validation);
        }
    }
}

pub fn latency(
    args: LatencyArgs,
    scene: Scene,
    validation: bool,
    device: avance::vk::DeviceSelector,
) -> anyhow::Result<()> {
    let mut setups = args.setups()?;
    anyhow::ensure!(args.frames >= 2, "--frames must be at least 2");
    // A first load in refresh periods before any feedback: T taken as 1/60 s until it is known.
    setups[0].resolve(1000.0 / 60.0);
    let event_loop = EventLoop::new().context(
        "no window system: set DISPLAY (X11, e.g. Xvfb) or WAYLAND_DISPLAY (e.g. Weston)",
    )?;
    event_loop.set_control_flow(ControlFlow::Poll);
    // The lab's frame: the scene's forward pass and tonemap, no post pass, and the synthetic
    // GPU load.
    let options = WindowOptions {
        present_mode: setups[0].mode,
        tearing: false,
        validation,
        device,
        config: avance::frame::Config {
            width: args.width,
            height: args.height,
            frames_in_flight: args.frames_in_flight,
            gpu_load_ms: setups[0].load_ms,
            ..avance::frame::Config::default()
        },
        params: avance::frame::FrameParams::default(),
        camera_path: None,
    };
    let mut app = LatencyApp {
        args,
        scene,
        options,
        setups,
        current: 0,
        tail: 0,
        state: None,
        probe: None,
        runs: Vec::new(),
        error: None,
        validation: None,
    };
    event_loop
        .run_app(&mut app)
        .context("the window's event loop")?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let mut runs = std::mem::take(&mut app.runs);
    predict(&mut runs, &app.args.compositor, app.args.frames);
    print_table(&runs);
    if let Some(path) = &app.args.markdown {
        super::create_parent(path)?;
        std::fs::write(path, markdown(&runs))
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    write_outputs(&app.args, &runs)?;
    if let Some(v) = app.validation {
        anyhow::ensure!(
            v.errors == 0,
            "the validation layer reported {} errors",
            v.errors
        );
    }
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}"))
}

fn print_table(runs: &[Run]) {
    println!(
        "{:<13} {:<13} {:>3} {:>7} {:>15} {:>19} {:>15} {:>7} {:>9} {:>9}",
        "requested",
        "in effect",
        "img",
        "fps",
        "frame ms p50/99",
        "input→present p50/99",
        "acquire p50/99",
        "queue",
        "T ms",
        "predicted"
    );
    for r in runs {
        println!(
            "{:<13} {:<13} {:>3} {:>7.1} {:>7.2}/{:<7.2} {:>9.2}/{:<9.2} {:>7.2}/{:<7.2} {:>7} {:>9} {:>9}",
            r.present_mode_requested, r.present_mode, r.images, r.fps, r.frame_ms.p50, r.frame_ms.p99, r.input_to_present_ms.p50, r.input_to_present_ms.p99,
            r.acquire_block_ms.p50, r.acquire_block_ms.p99, r.max_queue_depth, opt(r.refresh_ms), opt(r.predicted_input_to_display_ms)
        );
    }
    for r in runs {
        match r.input_to_display_ms {
            Some(d) => println!(
                "{:<13} input→display p50 {:.2} ms, p99 {:.2} ms ({})",
                r.present_mode_requested, d.p50, d.p99, r.feedback
            ),
            None => println!(
                "{:<13} input→display: not measured (feedback {})",
                r.present_mode_requested, r.feedback
            ),
        }
    }
}

fn write_outputs(args: &LatencyArgs, runs: &[Run]) -> anyhow::Result<()> {
    if let Some(path) = &args.json {
        super::write_json(path, &serde_json::json!({ "runs": runs }))?;
    }
    if let Some(path) = &args.csv {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)?;
        }
        let mut out = std::io::BufWriter::new(
            std::fs::File::create(path).with_context(|| format!("writing {}", path.display()))?,
        );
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
    }
    if let Some(path) = &args.plot {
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
        )?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Measured against predicted, a row a run: the sweep's table for the README.
fn markdown(runs: &[Run]) -> String {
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
