//! `avance bench --window`: the frame loop in a window, presentation included, as the classic
//! per-technique examples are measured. Frames per second and frame-time median / p95 / p99
//! (present to present), with the per-pass GPU times of the same frames beside them.

use std::path::PathBuf;
use std::time::Instant;

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::ActiveEventLoop;
use winit::window::WindowId;

use crate::error::{Error, Result};
use crate::frame::{Config, FrameParams};
use crate::report::{self, DeviceReport, PassSummary, SettingsReport, Summary};
use crate::scene::camera_path::CameraPath;
use crate::scene::Scene;
use crate::vk::swapchain::PresentMode;
use crate::vk::{DeviceSelector, ValidationReport};

use super::window::{State, WindowOptions};

/// How the windowed benchmark runs (`bench --window`'s flags).
pub struct BenchOptions {
    pub present_mode: PresentMode,
    /// Swapchain images to ask for.
    pub images: u32,
    /// The frame; its size is the window's initial size.
    pub config: Config,
    pub params: FrameParams,
    /// A camera path the frames follow in real time.
    pub camera_path: Option<PathBuf>,
    /// Seconds measured after the warm-up frames: positive and finite (the command line checks).
    pub seconds: f64,
    /// Presented frames whose timings are dropped before measuring starts.
    pub warmup_frames: usize,
    pub validation: bool,
    pub device: DeviceSelector,
}

/// What `bench --window` measured (its `--json`).
#[derive(serde::Serialize)]
pub struct WindowBenchReport {
    pub device: DeviceReport,
    pub settings: SettingsReport,
    pub scene: String,
    /// "x11" or "wayland".
    pub window_system: &'static str,
    pub present_mode_requested: &'static str,
    pub present_mode: &'static str,
    pub images: usize,
    pub warmup_frames: usize,
    /// Measured seconds (the first measured present to the last).
    pub seconds: f64,
    /// Presented frames measured.
    pub frames: usize,
    pub fps: f64,
    /// Present-to-present intervals, ms.
    pub frame_ms: Option<Summary>,
    /// Per-pass GPU ms of the measured frames (lavapipe: CPU time).
    pub passes: Vec<PassSummary>,
    pub cpu_record_submit_us: Option<Summary>,
    /// Median CPU record+submit over the median frame time.
    pub cpu_record_fraction: Option<f64>,
    pub recreations: u32,
    pub validation: ValidationReport,
}

struct App<'a> {
    options: &'a BenchOptions,
    scene: &'a Scene,
    window: WindowOptions,
    state: Option<State>,
    /// Present times of the measured frames.
    presents: Vec<Instant>,
    error: Option<Error>,
    report: Option<WindowBenchReport>,
}

/// Seconds from the first present of `presents` to the last (0 with fewer than two).
fn span(presents: &[Instant]) -> f64 {
    match (presents.first(), presents.last()) {
        (Some(first), Some(last)) => last.duration_since(*first).as_secs_f64(),
        _ => 0.0,
    }
}

impl App<'_> {
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let warmup = self.options.warmup_frames as u64;
        let state = self.state.as_mut().unwrap();
        let before = state.presented();
        state.draw(self.scene, self.options.images, None)?;
        if state.presented() == before {
            return Ok(()); // minimised or out of date: nothing presented
        }
        if state.presented() == warmup {
            // The warm-up frames' timings are dropped; measuring starts with the next present.
            state.finish_collecting()?;
            state.collected = Some(Vec::new());
            self.presents.clear();
        }
        if state.presented() > warmup {
            self.presents.push(Instant::now());
        }
        if span(&self.presents) >= self.options.seconds && self.presents.len() >= 2 {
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
        let seconds = span(&self.presents);
        let frame_ms = report::summarize(&intervals);
        let cpu: Vec<f64> = stats.iter().map(|f| f.cpu_record_us).collect();
        let cpu_record_submit_us = report::summarize(&cpu);
        let mut passes = report::summarize_passes(&stats);
        report::add_copy_multiples(&mut passes);
        let context = state.context();
        let config = Config {
            width: state.extent().0,
            height: state.extent().1,
            ..self.window.config
        };
        WindowBenchReport {
            device: DeviceReport::new(context),
            settings: SettingsReport::new(&config, &self.window.params),
            scene: self.scene.path.display().to_string(),
            window_system: state.window_system(),
            present_mode_requested: self.options.present_mode.name(),
            present_mode: state.present_mode_now().name(),
            images: state.image_count(),
            warmup_frames: self.options.warmup_frames,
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
        match State::open(event_loop, self.scene, &self.window) {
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
                self.error = Some(Error::Window(
                    "the window was closed before the benchmark finished".into(),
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
            let finished = state.finish();
            report.recreations = finished.recreations;
            report.validation = finished.validation;
            self.report = Some(report);
        }
    }
}

/// Presents frames in a window for `seconds` after the warm-up and measures them.
pub fn bench(options: &BenchOptions, scene: &Scene) -> Result<WindowBenchReport> {
    let event_loop = super::window::event_loop(
        "no window system: set DISPLAY (X11, e.g. Xvfb) or WAYLAND_DISPLAY (e.g. Weston)",
    )?;
    let window = WindowOptions {
        present_mode: options.present_mode,
        tearing: false,
        validation: options.validation,
        device: options.device.clone(),
        config: options.config,
        params: options.params,
        camera_path: options
            .camera_path
            .as_deref()
            .map(CameraPath::load)
            .transpose()?,
    };
    let mut app = App {
        options,
        scene,
        window,
        state: None,
        presents: Vec::new(),
        error: None,
        report: None,
    };
    super::window::run_app(event_loop, &mut app)?;
    if let Some(e) = app.error {
        return Err(e);
    }
    app.report
        .ok_or_else(|| Error::Measurement("the window closed before it rendered".into()))
}
