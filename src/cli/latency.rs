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
}

impl LatencyArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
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

#[derive(serde::Serialize, Clone, Copy)]
struct P50P99 {
    p50: f64,
    p99: f64,
}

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
    #[serde(skip)]
    records: Vec<FrameRecord>,
}

/// p50/p99 by nearest rank.
fn percentiles(values: &[f64]) -> P50P99 {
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

fn ms(a: u64, b: u64) -> f64 {
    (b as f64 - a as f64) * 1e-6
}

fn run_of(requested: PresentMode, state: &mut State, probe: Probe, frames_in_flight: usize) -> Run {
    let mut all = probe.records;
    let mut feedback = "none";
    let mut refresh_ms = None;
    if let Some(presentation) = &mut state.presentation {
        for (i, record) in all.iter_mut().enumerate() {
            record.display = presentation.display_ns(i);
        }
        feedback = "wp_presentation";
        refresh_ms = presentation.refresh_ms();
        presentation.reset();
    }
    let records: Vec<FrameRecord> = all.into_iter().skip(WARMUP_FRAMES).collect();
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
        records,
    }
}

/// The refresh period from the FIFO run's frame rate (no presentation feedback), and each run's
/// queueing prediction: FIFO ≈ (N − 1)·T for N images, MAILBOX ≈ render + T/2, IMMEDIATE ≈ render.
fn predict(runs: &mut [Run]) {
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
    }
}

struct LatencyApp {
    args: LatencyArgs,
    scene: Scene,
    options: WindowOptions,
    modes: Vec<PresentMode>,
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
        if recorded < wanted {
            return state.draw(&self.scene, self.args.images, self.probe.as_mut());
        }
        // Keep presenting (unrecorded) until the run's last feedback events have come in.
        let feedback_missing = state
            .presentation
            .as_ref()
            .is_some_and(|p| !p.has_all(recorded));
        if feedback_missing && self.tail < MAX_TAIL_FRAMES {
            self.tail += 1;
            return state.draw(&self.scene, self.args.images, None);
        }
        self.tail = 0;
        // Let the last frames finish so that their GPU completion is known.
        let stats = state.finish_frames()?;
        let probe = self.probe.as_mut().unwrap();
        for (slot, tick) in stats {
            probe.finished_slot(slot, tick);
        }
        let probe = self.probe.take().unwrap();
        let requested = self.modes[self.current];
        self.runs.push(run_of(
            requested,
            state,
            probe,
            self.options.config.frames_in_flight,
        ));
        self.current += 1;
        if self.current == self.modes.len() {
            event_loop.exit();
            return Ok(());
        }
        state.set_present_mode(self.modes[self.current]);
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
    let modes = args.modes()?;
    anyhow::ensure!(args.frames >= 2, "--frames must be at least 2");
    let event_loop = EventLoop::new().context(
        "no window system: set DISPLAY (X11, e.g. Xvfb) or WAYLAND_DISPLAY (e.g. Weston)",
    )?;
    event_loop.set_control_flow(ControlFlow::Poll);
    // The lab's frame: the scene's forward pass and tonemap, no post pass, and the synthetic
    // GPU load.
    let options = WindowOptions {
        present_mode: modes[0],
        tearing: false,
        validation,
        device,
        config: avance::frame::Config {
            width: args.width,
            height: args.height,
            frames_in_flight: args.frames_in_flight,
            gpu_load_ms: args.gpu_load.filter(|&ms| ms > 0.0),
            ..avance::frame::Config::default()
        },
        params: avance::frame::FrameParams::default(),
        camera_path: None,
    };
    let mut app = LatencyApp {
        args,
        scene,
        options,
        modes,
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
    predict(&mut runs);
    print_table(&runs);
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
        writeln!(out, "present_mode,frame,input_ns,acquire_start_ns,acquire_end_ns,submit_ns,present_start_ns,present_end_ns,gpu_done_ns,display_ns")?;
        for run in runs {
            for (i, r) in run.records.iter().enumerate() {
                let gpu = r.gpu_done.map_or(String::new(), |g| format!("{g:.0}"));
                writeln!(
                    out,
                    "{},{i},{},{},{},{},{},{},{gpu},",
                    run.present_mode,
                    r.input,
                    r.acquire_start,
                    r.acquire_end,
                    r.submit,
                    r.present_start,
                    r.present_end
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
