//! `avance bench --window`: the frame loop in a window, presentation included, as the classic
//! per-technique examples are measured. Frames per second and frame-time median / p95 / p99
//! (present to present), with the per-pass GPU times of the same frames beside them.

use std::time::Instant;

use anyhow::Context as _;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

use avance::frame::Config;
use avance::report::{self, DeviceReport, PassSummary, SettingsReport, Summary};
use avance::scene::Scene;
use avance::vk::swapchain::PresentMode;

use super::bench::{BenchArgs, WARMUP_FRAMES};
use super::view::{State, WindowOptions};

#[derive(serde::Serialize)]
struct WindowBenchReport {
    device: DeviceReport,
    settings: SettingsReport,
    scene: String,
    /// "x11" or "wayland".
    window_system: &'static str,
    present_mode_requested: &'static str,
    present_mode: &'static str,
    images: usize,
    warmup_frames: usize,
    /// Measured seconds (the first measured present to the last).
    seconds: f64,
    /// Presented frames measured.
    frames: usize,
    fps: f64,
    /// Present-to-present intervals, ms.
    frame_ms: Option<Summary>,
    /// Per-pass GPU ms of the measured frames (lavapipe: CPU time).
    passes: Vec<PassSummary>,
    cpu_record_submit_us: Option<Summary>,
    /// Median CPU record+submit over the median frame time.
    cpu_record_fraction: Option<f64>,
    recreations: u32,
    validation: avance::vk::ValidationReport,
}

struct App<'a> {
    args: &'a BenchArgs,
    scene: &'a Scene,
    options: Option<WindowOptions>,
    state: Option<State>,
    /// Present times of the measured frames.
    presents: Vec<Instant>,
    error: Option<anyhow::Error>,
    report: Option<WindowBenchReport>,
    requested: PresentMode,
}

impl App<'_> {
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let state = self.state.as_mut().unwrap();
        let before = state.presented();
        state.draw(self.scene, self.args.images, None)?;
        if state.presented() == before {
            return Ok(()); // minimised or out of date: nothing presented
        }
        if state.presented() == WARMUP_FRAMES as u64 {
            // The warm-up frames' timings are dropped; measuring starts with the next present.
            state.finish_collecting()?;
            state.collected = Some(Vec::new());
            self.presents.clear();
        }
        if state.presented() > WARMUP_FRAMES as u64 {
            self.presents.push(Instant::now());
        }
        let measured = match (self.presents.first(), self.presents.last()) {
            (Some(first), Some(last)) => last.duration_since(*first).as_secs_f64(),
            _ => 0.0,
        };
        if measured >= self.args.seconds && self.presents.len() >= 2 {
            state.finish_collecting()?;
            event_loop.exit();
        }
        Ok(())
    }

    fn summarise(&mut self, state: &mut State) -> WindowBenchReport {
        let stats = state.collected.take().unwrap_or_default();
        let intervals: Vec<f64> = self
            .presents
            .windows(2)
            .map(|w| w[1].duration_since(w[0]).as_secs_f64() * 1e3)
            .collect();
        let seconds = match (self.presents.first(), self.presents.last()) {
            (Some(first), Some(last)) => last.duration_since(*first).as_secs_f64(),
            _ => 0.0,
        };
        let frame_ms = report::summarize(&intervals);
        let cpu: Vec<f64> = stats.iter().map(|f| f.cpu_record_us).collect();
        let cpu_record_submit_us = report::summarize(&cpu);
        let options = self.options.as_ref().unwrap();
        let mut passes = report::summarize_passes(&stats);
        report::add_copy_multiples(&mut passes);
        let context = state.context();
        let config = Config {
            width: state.extent().0,
            height: state.extent().1,
            ..options.config
        };
        WindowBenchReport {
            device: DeviceReport::new(context),
            settings: SettingsReport::new(&config, &options.params),
            scene: self.scene.path.display().to_string(),
            window_system: state.window_system(),
            present_mode_requested: self.requested.name(),
            present_mode: state.present_mode_now().name(),
            images: state.image_count(),
            warmup_frames: WARMUP_FRAMES,
            seconds,
            frames: intervals.len(),
            fps: if seconds > 0.0 {
                intervals.len() as f64 / seconds
            } else {
                0.0
            },
            cpu_record_fraction: report::fraction_of(cpu_record_submit_us, frame_ms),
            frame_ms,
            passes,
            cpu_record_submit_us,
            recreations: 0,
            validation: Default::default(),
        }
    }
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match State::open(event_loop, self.scene, self.options.as_ref().unwrap()) {
            Ok(mut state) => {
                state.collected = Some(Vec::new());
                self.state = Some(state);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(state) = &mut self.state else { return };
        match event {
            WindowEvent::CloseRequested => {
                self.error = Some(anyhow::anyhow!(
                    "the window was closed before the benchmark finished"
                ));
                event_loop.exit();
            }
            WindowEvent::Resized(_) => state.request_recreate(),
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
        if let Some(mut state) = self.state.take() {
            let mut report = self.summarise(&mut state);
            let view = state.finish(self.requested);
            report.recreations = view.recreations;
            report.validation = view.validation;
            self.report = Some(report);
        }
    }
}

pub fn bench_window(
    args: &BenchArgs,
    scene: &Scene,
    validation: bool,
    device: avance::vk::DeviceSelector,
) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.seconds > 0.0 && args.seconds.is_finite(),
        "--seconds {}: must be a positive number",
        args.seconds
    );
    anyhow::ensure!(
        args.scaling.is_none(),
        "--scaling measures offscreen frames; it does not combine with --window"
    );
    let event_loop = EventLoop::new().context(
        "no window system: set DISPLAY (X11, e.g. Xvfb) or WAYLAND_DISPLAY (e.g. Weston)",
    )?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let requested = args.present_mode;
    let options = WindowOptions {
        present_mode: requested,
        tearing: false,
        validation,
        device,
        config: Config {
            baseline: args.baselines(),
            ..args.frame.config()
        },
        params: args.frame.params(),
        camera_path: args
            .camera_path
            .as_deref()
            .map(avance::scene::camera_path::CameraPath::load)
            .transpose()?,
    };
    let mut app = App {
        args,
        scene,
        options: Some(options),
        state: None,
        presents: Vec::new(),
        error: None,
        report: None,
        requested,
    };
    event_loop
        .run_app(&mut app)
        .context("the window's event loop")?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let report = app.report.context("the window closed before it rendered")?;
    print(&report);
    if let Some(path) = &args.json {
        super::write_json(path, &report)?;
    }
    anyhow::ensure!(
        report.validation.errors == 0,
        "the validation layer reported {} errors",
        report.validation.errors
    );
    Ok(())
}

fn print(report: &WindowBenchReport) {
    println!(
        "{} frames in {:.2} s at {}×{} in a {} window, present mode {} (asked {}), {} images, on {} ({})",
        report.frames,
        report.seconds,
        report.settings.width,
        report.settings.height,
        report.window_system,
        report.present_mode,
        report.present_mode_requested,
        report.images,
        report.device.name,
        report.device.driver_info
    );
    if let Some(f) = report.frame_ms {
        println!(
            "{:.2} fps; frame time median {:.3} ms, p95 {:.3} ms, p99 {:.3} ms",
            report.fps, f.median, f.p95, f.p99
        );
    }
    super::bench::print_passes(&report.passes);
    if let (Some(s), Some(fraction)) = (report.cpu_record_submit_us, report.cpu_record_fraction) {
        println!(
            "CPU record+submit: median {:.1} µs ({:.2} % of the median frame)",
            s.median,
            fraction * 100.0
        );
    }
}
