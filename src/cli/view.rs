//! `avance view`: the scene in a window (winit, X11 or Wayland), presented through a swapchain.
//!
//! Each frame: wait for the slot's previous frame → acquire (the slot's semaphore) → record and
//! submit (the blit into the swapchain image waits for the acquire; its end signals the image's
//! semaphore) → present. A resize, OUT_OF_DATE or SUBOPTIMAL recreates the swapchain and the
//! render targets; a minimised (0×0) window renders nothing and waits for events.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use ash::vk;
use clap::Args;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use avance::frame::{Config, FrameParams, Renderer, Toon};
use avance::scene::orbit::Orbit;
use avance::scene::Scene;
use avance::vk::swapchain::{Acquired, PresentMode, Surface, Swapchain, SwapchainRequest};
use avance::vk::{Context, ContextDesc};

use super::script;
use super::view_settings::Settings;
use super::view_ui;

#[derive(Args, Clone)]
pub struct ViewArgs {
    #[arg(long)]
    scene: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = PresentMode::Fifo)]
    present_mode: PresentMode,
    /// Swapchain images to ask for (drivers may raise it).
    #[arg(long, default_value_t = 3)]
    images: u32,
    #[arg(long, default_value_t = 2)]
    frames_in_flight: usize,
    #[arg(long, value_parser = ["scene", "tearing"], default_value = "scene")]
    pattern: String,
    #[arg(long, default_value_t = 960)]
    width: u32,
    #[arg(long, default_value_t = 540)]
    height: u32,
    /// Quit after this many presented frames (0: run until closed).
    #[arg(long, default_value_t = 0)]
    frames: u64,
    /// Resize the window on each of the first K frames (exercises swapchain recreation).
    #[arg(long, default_value_t = 0)]
    resize_storm: u32,
    /// Write {present_mode_requested, present_mode, images, frames, recreations, validation}.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    display: super::args::DisplayArgs,
    #[command(flatten)]
    shadows: super::args::ShadowArgs,
    #[command(flatten)]
    msaa: super::args::MsaaArgs,
    #[command(flatten)]
    exposure: super::args::ExposureArgs,
    #[command(flatten)]
    bloom: super::args::BloomArgs,
    #[command(flatten)]
    lens: super::args::LensArgs,
    #[command(flatten)]
    ssao: super::args::SsaoArgs,
    #[command(flatten)]
    outline: super::args::OutlineArgs,
    #[command(flatten)]
    toon: super::args::ToonArgs,
    #[command(flatten)]
    motion_blur: super::args::MotionBlurArgs,
    #[command(flatten)]
    dof: super::args::DofArgs,
    #[command(flatten)]
    god_rays: super::args::GodRaysArgs,
    /// A camera path (README "HDR post chain") the view follows in real time.
    #[arg(long)]
    camera_path: Option<PathBuf>,
    /// The overlay: a panel per effect, the presentation, the camera, per-pass GPU times (F1
    /// shows and hides it).
    #[arg(long, value_parser = ["on", "off"], default_value = "on")]
    overlay: String,
    /// With --frames N: save the last presented frame as the window shows it (PNG, overlay
    /// included).
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Where `S` (and a script's nameless screenshots) write avance-NNNN.png and .exr.
    #[arg(long, default_value = ".")]
    screenshot_dir: PathBuf,
    /// Timed actions replayed without a person (README "The viewer"; src/cli/script.rs).
    #[arg(long)]
    script: Option<PathBuf>,
}

impl ViewArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }

    /// The frame's flags as `render` and `bench` have them (the view's own size defaults).
    pub fn frame_args(&self) -> super::args::FrameArgs {
        super::args::FrameArgs {
            scene: super::args::SceneArgs {
                scene: self.scene.clone(),
                width: self.width,
                height: self.height,
            },
            toon: self.toon.clone(),
            display: self.display.clone(),
            shadows: self.shadows.clone(),
            msaa: self.msaa.clone(),
            exposure: self.exposure.clone(),
            bloom: self.bloom.clone(),
            lens: self.lens.clone(),
            ssao: self.ssao.clone(),
            outline: self.outline.clone(),
            motion_blur: self.motion_blur.clone(),
            dof: self.dof.clone(),
            god_rays: self.god_rays.clone(),
        }
    }
}

/// Tearing pattern speed, pixels per second: fast enough that a tear is a visible break.
const TEARING_PIXELS_PER_SECOND: f32 = 1200.0;
/// How often the title's fps and GPU ms are refreshed, seconds.
const TITLE_INTERVAL: f64 = 0.5;

#[derive(serde::Serialize)]
pub(super) struct ViewReport {
    pub present_mode_requested: &'static str,
    pub present_mode: &'static str,
    pub images: usize,
    pub frames: u64,
    pub recreations: u32,
    /// The passes of the last frame (what the toggles left on).
    pub passes: Vec<String>,
    /// Screenshots written (`S`, a script, `--screenshot`).
    pub screenshots: Vec<String>,
    pub validation: avance::vk::ValidationReport,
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
    pub calibration: Option<avance::vk::timing::Calibration>,
    /// Which record each frame slot's in-flight frame is.
    slot_record: Vec<Option<usize>>,
}

impl Probe {
    pub fn new(
        cpu_load_ms: f64,
        calibration: Option<avance::vk::timing::Calibration>,
        slots: usize,
    ) -> Probe {
        Probe {
            records: Vec::new(),
            cpu_load_ms,
            calibration,
            slot_record: vec![None; slots],
        }
    }

    pub(super) fn finished_slot(&mut self, slot: usize, tick: Option<u64>) {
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

pub(super) struct State {
    // Field order is drop order for nothing: teardown is explicit, in `finish`.
    window: Window,
    context: Option<Context>,
    surface: Option<Surface>,
    swapchain: Option<Swapchain>,
    renderer: Option<Renderer>,
    acquired: Vec<vk::Semaphore>,
    present_mode: PresentMode,
    needs_recreate: bool,
    frames: u64,
    recreations: u32,
    started: Instant,
    title_at: Instant,
    title_frames: u64,
    last_gpu_ms: f64,
    /// The camera path the view follows in real time (`--camera-path`).
    camera_path: Option<avance::scene::camera_path::CameraPath>,
    /// wp_presentation feedback, on Wayland compositors that offer it.
    pub(super) presentation: Option<super::presentation::Presentation>,
    /// When Some, every finished frame's timings are kept here (`bench --window`).
    pub(super) collected: Option<Vec<avance::frame::FrameStats>>,
    /// The timings of the frame that finished last.
    last_stats: Option<avance::frame::FrameStats>,
    /// VK_KHR_present_wait: the last present id, the (id, record) not yet seen shown, and
    /// whether a run used it.
    next_present_id: u64,
    awaiting: Vec<(u64, usize)>,
    /// Record → when its present was seen shown (CLOCK_MONOTONIC ns).
    present_shown: std::collections::HashMap<usize, f64>,
    pub(super) used_present_wait: bool,
    /// Frames per second over the title's last interval.
    fps: f64,
}

/// Where the frame's camera comes from.
enum CameraMode {
    /// The file's first camera (or the default framing), animated and `--camera-path` as given.
    File,
    /// The file's camera number k (`C` cycles them).
    Chosen(usize),
    /// The person's orbit (mouse and keys).
    Orbit(Orbit),
}

/// The mouse as the camera reads it.
#[derive(Default)]
struct Mouse {
    left: bool,
    right: bool,
    shift: bool,
    at: Option<(f64, f64)>,
}

/// Degrees the arrow keys turn the camera, and the fraction of the half height they pan it.
const KEY_TURN_DEGREES: f32 = 5.0;
const KEY_PAN: f32 = 0.05;
const KEY_ZOOM: f32 = 0.9;

struct App {
    args: ViewArgs,
    scene: Scene,
    desc_validation: bool,
    device: avance::vk::DeviceSelector,
    state: Option<State>,
    error: Option<anyhow::Error>,
    report: Option<ViewReport>,
    /// The frame's flags as edited live (the overlay, the script).
    settings: Settings,
    /// The flags the renderer was last given.
    applied: Settings,
    refused: Option<String>,
    overlay_on: bool,
    egui: Option<(egui::Context, egui_winit::State)>,
    history: view_ui::History,
    camera: CameraMode,
    mouse: Mouse,
    script: Vec<script::Step>,
    script_next: usize,
    first_frame_at: Option<Instant>,
    /// Screenshots asked for: written after the next frame is drawn (empty path: a new name).
    shots: Vec<PathBuf>,
    shots_taken: Vec<PathBuf>,
}

pub fn view(
    args: ViewArgs,
    scene: Scene,
    validation: bool,
    device: avance::vk::DeviceSelector,
    matches: Option<&clap::ArgMatches>,
) -> anyhow::Result<()> {
    let script = match &args.script {
        Some(path) => script::load(path)?,
        None => Vec::new(),
    };
    if let Some(path) = &args.screenshot {
        anyhow::ensure!(
            args.frames > 0,
            "--screenshot {} saves the last frame of a run of --frames N: give --frames",
            path.display()
        );
    }
    let settings = matches.map(Settings::from_matches).unwrap_or_default();
    // The flags as given must parse as the command line's (clap has checked each on its own).
    settings.parse(args.width, args.height)?;
    let event_loop = EventLoop::new()
        .context("no window system: set DISPLAY (X11, e.g. Xvfb) or WAYLAND_DISPLAY")?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let overlay_on = args.overlay == "on";
    let mut app = App {
        args,
        scene,
        desc_validation: validation,
        device,
        state: None,
        error: None,
        report: None,
        applied: settings.clone(),
        settings,
        refused: None,
        overlay_on,
        egui: None,
        history: Default::default(),
        camera: CameraMode::File,
        mouse: Mouse::default(),
        script,
        script_next: 0,
        first_frame_at: None,
        shots: Vec::new(),
        shots_taken: Vec::new(),
    };
    event_loop
        .run_app(&mut app)
        .context("the window's event loop")?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let report = app.report.context("the window closed before it rendered")?;
    println!(
        "{} frames, present mode {} (asked {}), {} images, {} swapchain recreations",
        report.frames,
        report.present_mode,
        report.present_mode_requested,
        report.images,
        report.recreations
    );
    if let Some(path) = &app.args.json {
        super::write_json(path, &report)?;
    }
    anyhow::ensure!(
        report.validation.errors == 0,
        "the validation layer reported {} errors",
        report.validation.errors
    );
    Ok(())
}

impl App {
    fn start(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<State> {
        let frame = self.args.frame_args();
        frame.check()?;
        let options = WindowOptions {
            present_mode: self.args.present_mode,
            tearing: self.args.pattern == "tearing",
            validation: self.desc_validation,
            device: self.device.clone(),
            config: Config {
                frames_in_flight: self.args.frames_in_flight,
                overlay: self.overlay_on,
                ..frame.config()
            },
            params: frame.params(),
            camera_path: self
                .args
                .camera_path
                .as_deref()
                .map(avance::scene::camera_path::CameraPath::load)
                .transpose()?,
        };
        let state = State::open(event_loop, &self.scene, &options)?;
        let ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            &state.window,
            Some(state.window.scale_factor() as f32),
            None,
            None,
        );
        self.egui = Some((ctx, egui_state));
        Ok(state)
    }

    /// The frame the flags describe, given to the renderer: a rebuild for a creation-time
    /// change, new parameters otherwise. A refused change is shown and undone.
    fn apply_settings(&mut self) -> anyhow::Result<()> {
        if self.settings == self.applied {
            return Ok(());
        }
        let state = self.state.as_mut().unwrap();
        let (width, height) = state.extent();
        let frame = match self.settings.parse(width, height) {
            Ok(frame) => frame,
            Err(e) => {
                self.refused = Some(format!("{e:#}"));
                self.settings = self.applied.clone();
                return Ok(());
            }
        };
        let renderer = state.renderer.as_mut().unwrap();
        let now = *renderer.config();
        let wanted = Config {
            width: now.width,
            height: now.height,
            frames_in_flight: now.frames_in_flight,
            overlay: self.overlay_on,
            ..frame.config()
        };
        // Compared as the renderer holds it, no more bloom levels than the frame has (else every
        // change in a small window would look like a new bloom); given as asked, so that a larger
        // window gets the levels back.
        let mut compared = wanted;
        if let Some(b) = &mut compared.bloom {
            b.levels = b
                .levels
                .min(avance::passes::bloom::max_levels(now.width, now.height));
        }
        let context = state.context.as_ref().unwrap();
        if serde_json::to_value(compared)? != serde_json::to_value(now)? {
            if let Err(e) = renderer.reconfigure(context, &self.scene, wanted) {
                self.refused = Some(format!("{e}"));
                self.settings = self.applied.clone();
                return Ok(());
            }
        }
        let old = renderer.params;
        let mut params = frame.params();
        params.jitter = old.jitter;
        params.tonemap.tearing_pattern = old.tonemap.tearing_pattern;
        renderer.params = params;
        self.refused = None;
        self.applied = self.settings.clone();
        Ok(())
    }

    fn set_overlay(&mut self, on: bool) -> anyhow::Result<()> {
        if on == self.overlay_on {
            return Ok(());
        }
        self.overlay_on = on;
        let state = self.state.as_mut().unwrap();
        let renderer = state.renderer.as_mut().unwrap();
        let config = Config {
            overlay: on,
            ..*renderer.config()
        };
        let context = state.context.as_ref().unwrap();
        renderer.reconfigure(context, &self.scene, config)?;
        Ok(())
    }

    /// The orbit the camera is at now (made from the current view on the first move).
    fn orbit(&mut self) -> &mut Orbit {
        if !matches!(self.camera, CameraMode::Orbit(_)) {
            let renderer = self.state.as_ref().unwrap().renderer.as_ref().unwrap();
            self.camera = CameraMode::Orbit(Orbit::from_view(&renderer.view, &self.scene.bounds));
        }
        match &mut self.camera {
            CameraMode::Orbit(o) => o,
            _ => unreachable!(),
        }
    }

    fn act(&mut self, action: script::Action, origin: &str) -> anyhow::Result<bool> {
        use script::Action as A;
        match action {
            A::Set(flag, values) => {
                let values: Vec<&str> = values.iter().map(String::as_str).collect();
                self.settings
                    .set(&flag, &values)
                    .with_context(|| origin.to_string())?;
                self.apply_settings()?;
                if let Some(e) = self.refused.take() {
                    anyhow::bail!("{origin}: {e}");
                }
            }
            A::Unset(flag) => {
                self.settings.unset(&flag);
                self.apply_settings()?;
            }
            A::Orbit(yaw, pitch) => self.orbit().rotate(yaw.to_radians(), pitch.to_radians()),
            A::Pan(x, y) => self.orbit().pan(x, y),
            A::Zoom(f) => self.orbit().zoom(f),
            A::ResetCamera => {
                // The file's camera (or the default framing) as the frame began with it; its
                // animation and --camera-path take over again from the next frame.
                self.camera = CameraMode::File;
                let camera = self.scene.camera.clone();
                self.set_camera(camera.as_ref());
            }
            A::NextCamera => {
                // The next of the file's cameras the frame can use: god rays, depth of field
                // and the fisheye need a perspective one.
                let config = *self
                    .state
                    .as_ref()
                    .unwrap()
                    .renderer
                    .as_ref()
                    .unwrap()
                    .config();
                let needs_perspective =
                    config.god_rays.is_some() || config.dof.is_some() || config.fisheye.is_some();
                let count = self.scene.cameras.len();
                let from = match self.camera {
                    CameraMode::Chosen(k) => k,
                    _ => 0,
                };
                let next = (1..=count)
                    .map(|step| (from + step) % count.max(1))
                    .find(|&k| !(needs_perspective && self.scene.cameras[k].ymag.is_some()));
                match next {
                    Some(k) => self.camera = CameraMode::Chosen(k),
                    None if count > 0 => {
                        self.refused = Some(
                            "no other camera of the file is a perspective one, which god rays, \
                             depth of field and the fisheye need"
                                .into(),
                        )
                    }
                    None => {}
                }
            }
            A::PresentMode(mode) => self.state.as_mut().unwrap().set_present_mode(mode),
            A::Images(n) => {
                self.args.images = n;
                self.state.as_mut().unwrap().request_recreate();
            }
            A::Overlay(on) => self.set_overlay(on)?,
            A::Screenshot(path) => self.shots.push(path),
            A::Quit => return Ok(false),
        }
        Ok(true)
    }

    /// The camera the mode asks for, on the renderer (each frame: a resize or the file's
    /// animation would move it otherwise).
    fn place_camera(&mut self) {
        let camera = match &self.camera {
            CameraMode::File => return,
            CameraMode::Chosen(k) => self.scene.cameras[*k].clone(),
            CameraMode::Orbit(o) => o.camera(),
        };
        self.set_camera(Some(&camera));
    }

    /// The frame's view from `camera` (None: the default framing), fitted to the window.
    fn set_camera(&mut self, camera: Option<&avance::scene::Camera>) {
        let state = self.state.as_mut().unwrap();
        let (w, h) = state.extent();
        let aspect = w.max(1) as f32 / h.max(1) as f32;
        let view = avance::scene::camera::fit(camera, &self.scene.bounds, aspect);
        state.renderer.as_mut().unwrap().set_view(&self.scene, view);
    }

    fn camera_label(&self) -> String {
        match &self.camera {
            CameraMode::File => match &self.scene.camera {
                Some(c) => format!("the file's camera '{}'", c.name),
                None => "the default framing".into(),
            },
            CameraMode::Chosen(k) => format!("the file's camera '{}'", self.scene.cameras[*k].name),
            CameraMode::Orbit(o) => format!(
                "orbit: yaw {:.0}°, pitch {:.0}°, distance {:.2}",
                o.yaw.to_degrees(),
                o.pitch.to_degrees(),
                o.distance
            ),
        }
    }

    /// Runs the overlay's UI for this frame and hands its shapes to the renderer.
    fn run_overlay(&mut self, fps: f64) -> anyhow::Result<()> {
        if !self.overlay_on {
            return Ok(());
        }
        let camera = self.camera_label();
        let state = self.state.as_mut().unwrap();
        let (ctx, egui_state) = self.egui.as_mut().unwrap();
        let input = egui_state.take_egui_input(&state.window);
        let renderer = state.renderer.as_ref().unwrap();
        let status = view_ui::Status {
            config: renderer.config(),
            params: &renderer.params,
            present_mode: state.present_mode,
            images: state.image_count(),
            images_asked: self.args.images,
            fps,
            history: &self.history,
            refused: self.refused.as_deref(),
            camera,
            cameras: self.scene.cameras.len(),
        };
        let settings = &mut self.settings;
        let mut actions = Vec::new();
        let output = ctx.run_ui(input, |ui| {
            actions = view_ui::panel(ui.ctx(), settings, &status)
        });
        egui_state.handle_platform_output(&state.window, output.platform_output);
        let primitives = ctx.tessellate(output.shapes, output.pixels_per_point);
        state
            .renderer
            .as_mut()
            .unwrap()
            .set_overlay(avance::passes::overlay::OverlayFrame {
                textures: output.textures_delta,
                primitives,
                pixels_per_point: output.pixels_per_point,
            });
        for action in actions {
            self.act(action, "the overlay")?;
        }
        self.apply_settings()
    }

    /// A new screenshot name in --screenshot-dir: avance-NNNN.png (and .exr) not yet taken.
    fn fresh_name(&self) -> PathBuf {
        let dir = &self.args.screenshot_dir;
        (0..)
            .map(|n| dir.join(format!("avance-{n:04}.png")))
            .find(|p| !p.exists() && !p.with_extension("exr").exists())
            .unwrap()
    }

    /// The last frame as shown (PNG, the overlay in it) and, unless `display_only`, its HDR
    /// image (EXR beside it).
    fn screenshot(&mut self, path: &Path, display_only: bool) -> anyhow::Result<()> {
        let state = self.state.as_mut().unwrap();
        let context = state.context.as_ref().unwrap();
        let device = &context.device;
        let renderer = state.renderer.as_mut().unwrap();
        renderer.finish(device)?;
        super::create_parent(path)?;
        let display = renderer.read_display(device)?;
        display
            .save_with_format(path, image::ImageFormat::Png)
            .with_context(|| format!("writing {}", path.display()))?;
        let mut written = vec![path.to_path_buf()];
        if !display_only {
            let (w, h) = (display.width(), display.height());
            let hdr: Vec<f32> = renderer.read_hdr(device)?.into_iter().flatten().collect();
            let exr = path.with_extension("exr");
            image::Rgba32FImage::from_raw(w, h, hdr)
                .context("HDR readback size")?
                .save_with_format(&exr, image::ImageFormat::OpenExr)
                .with_context(|| format!("writing {}", exr.display()))?;
            written.push(exr);
        }
        let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        println!("screenshot: {}", names.join(", "));
        self.shots_taken.extend(written);
        Ok(())
    }

    /// One frame: the script's due steps, the overlay, the camera, the draw, the screenshots.
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let presented = self.state.as_ref().unwrap().frames;
        let seconds = self
            .first_frame_at
            .map_or(0.0, |t| t.elapsed().as_secs_f64());
        for step in script::due(&self.script, &mut self.script_next, presented, seconds) {
            if !self.act(step.action.clone(), &step.origin)? {
                event_loop.exit();
                return Ok(());
            }
        }
        let fps = self.state.as_ref().unwrap().fps();
        self.run_overlay(fps)?;
        self.place_camera();
        let state = self.state.as_mut().unwrap();
        let before = state.frames;
        state.draw(&self.scene, self.args.images, None)?;
        if state.frames == before {
            return Ok(());
        }
        self.first_frame_at.get_or_insert_with(Instant::now);
        if let Some(stats) = state.last_stats.take() {
            self.history.push(&stats);
        }
        for path in std::mem::take(&mut self.shots) {
            let path = match path.as_os_str().is_empty() {
                true => self.fresh_name(),
                false => path,
            };
            self.screenshot(&path, false)?;
        }
        let state = self.state.as_mut().unwrap();
        // A storm of resizes while rendering: the swapchain must follow every one.
        if state.frames < u64::from(self.args.resize_storm) {
            let (w, h) = if state.frames.is_multiple_of(2) {
                (
                    self.args.width / 2 + 7 * state.frames as u32,
                    self.args.height / 2,
                )
            } else {
                (self.args.width, self.args.height)
            };
            // Wayland applies a requested size at once (Some) and sends no Resized event.
            let size = winit::dpi::PhysicalSize::new(w.max(16), h.max(16));
            if state.window.request_inner_size(size).is_some() {
                state.needs_recreate = true;
            }
        }
        if self.args.frames > 0 && state.frames >= self.args.frames {
            if let Some(path) = self.args.screenshot.clone() {
                self.screenshot(&path, true)?;
            }
            event_loop.exit();
        }
        Ok(())
    }

    /// The person's keys and mouse (what the overlay did not take).
    /// `taken`: the overlay used the event; the buttons, modifiers and cursor are still followed
    /// (a release over the panel ends a drag), but nothing moves.
    fn input(
        &mut self,
        event_loop: &ActiveEventLoop,
        event: &WindowEvent,
        taken: bool,
    ) -> anyhow::Result<()> {
        use winit::event::{MouseButton, MouseScrollDelta};
        match event {
            WindowEvent::ModifiersChanged(m) => self.mouse.shift = m.state().shift_key(),
            WindowEvent::MouseInput { state, button, .. } => {
                // A press on the panel starts no drag.
                let down = *state == ElementState::Pressed && !taken;
                match button {
                    MouseButton::Left => self.mouse.left = down,
                    MouseButton::Right | MouseButton::Middle => self.mouse.right = down,
                    _ => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let at = (position.x, position.y);
                if let (Some(was), false) = (self.mouse.at.replace(at), taken) {
                    let (dx, dy) = ((at.0 - was.0) as f32, (at.1 - was.1) as f32);
                    let h = self.state.as_ref().unwrap().extent().1.max(1) as f32;
                    let panning = self.mouse.right || (self.mouse.left && self.mouse.shift);
                    if panning {
                        // A drag across the window's height moves by two half heights.
                        self.orbit().pan(-2.0 * dx / h, 2.0 * dy / h);
                    } else if self.mouse.left {
                        // A drag across the window's height turns half a turn.
                        let k = std::f32::consts::PI / h;
                        self.orbit().rotate(-dx * k, dy * k);
                    }
                }
            }
            WindowEvent::CursorLeft { .. } => self.mouse.at = None,
            WindowEvent::MouseWheel { delta, .. } if !taken => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.orbit().zoom(KEY_ZOOM.powf(steps));
            }
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && !taken =>
            {
                let turn = KEY_TURN_DEGREES.to_radians();
                let shift = self.mouse.shift;
                let action = match &event.logical_key {
                    Key::Named(NamedKey::Escape) => script::Action::Quit,
                    Key::Named(NamedKey::F1) => script::Action::Overlay(!self.overlay_on),
                    Key::Named(NamedKey::ArrowLeft) if shift => script::Action::Pan(-KEY_PAN, 0.0),
                    Key::Named(NamedKey::ArrowRight) if shift => script::Action::Pan(KEY_PAN, 0.0),
                    Key::Named(NamedKey::ArrowUp) if shift => script::Action::Pan(0.0, KEY_PAN),
                    Key::Named(NamedKey::ArrowDown) if shift => script::Action::Pan(0.0, -KEY_PAN),
                    Key::Named(NamedKey::ArrowLeft) => {
                        script::Action::Orbit(turn.to_degrees(), 0.0)
                    }
                    Key::Named(NamedKey::ArrowRight) => {
                        script::Action::Orbit(-turn.to_degrees(), 0.0)
                    }
                    Key::Named(NamedKey::ArrowUp) => script::Action::Orbit(0.0, turn.to_degrees()),
                    Key::Named(NamedKey::ArrowDown) => {
                        script::Action::Orbit(0.0, -turn.to_degrees())
                    }
                    Key::Character(c) => match c.as_str() {
                        "p" => {
                            let state = self.state.as_ref().unwrap();
                            let i = PresentMode::ALL
                                .iter()
                                .position(|m| *m == state.present_mode)
                                .unwrap_or(0);
                            script::Action::PresentMode(
                                PresentMode::ALL[(i + 1) % PresentMode::ALL.len()],
                            )
                        }
                        "t" => {
                            let renderer = self.state.as_ref().unwrap().renderer.as_ref().unwrap();
                            let next = if renderer.params.toon == Toon::Off {
                                "course"
                            } else {
                                "off"
                            };
                            script::Action::Set("toon".into(), vec![next.into()])
                        }
                        "s" | "S" => script::Action::Screenshot(PathBuf::new()),
                        "r" | "R" => script::Action::ResetCamera,
                        "c" | "C" => script::Action::NextCamera,
                        "+" | "=" => script::Action::Zoom(KEY_ZOOM),
                        "-" | "_" => script::Action::Zoom(1.0 / KEY_ZOOM),
                        _ => return Ok(()),
                    },
                    _ => return Ok(()),
                };
                if !self.act(action, "a key")? {
                    event_loop.exit();
                }
            }
            _ => {}
        }
        Ok(())
    }
}

/// How a window and its renderer are set up (view, bench --window and latency alike).
pub(super) struct WindowOptions {
    pub present_mode: PresentMode,
    pub tearing: bool,
    pub validation: bool,
    pub device: avance::vk::DeviceSelector,
    /// The frame; its size is the window's initial size (the swapchain's extent then rules).
    pub config: Config,
    pub params: FrameParams,
    /// The camera path the frames follow in real time.
    pub camera_path: Option<avance::scene::camera_path::CameraPath>,
}

impl State {
    pub(super) fn open(
        event_loop: &ActiveEventLoop,
        scene: &Scene,
        options: &WindowOptions,
    ) -> anyhow::Result<State> {
        let attributes = Window::default_attributes()
            .with_title("avance")
            .with_inner_size(winit::dpi::PhysicalSize::new(
                options.config.width,
                options.config.height,
            ));
        let window = event_loop
            .create_window(attributes)
            .context("creating the window")?;
        let display = window
            .display_handle()
            .context("the window's display handle")?
            .as_raw();
        let extensions = ash_window::enumerate_required_extensions(display)
            .context("surface extensions for this window system")?;
        let mut desc = ContextDesc::from_env(options.validation);
        desc.device = options.device.clone();
        desc.swapchain = true;
        // SAFETY: ash-window returns pointers to static, NUL-terminated extension names.
        desc.instance_extensions = extensions
            .iter()
            .map(|&p| unsafe { std::ffi::CStr::from_ptr(p) })
            .collect();
        let context = Context::new(&desc)?;
        let handle = window
            .window_handle()
            .context("the window handle")?
            .as_raw();
        // SAFETY: the window outlives the surface (State::finish destroys the surface first).
        let surface = unsafe { Surface::new(&context.instance, display, handle) }?;
        let presentation = match (display, handle) {
            (
                raw_window_handle::RawDisplayHandle::Wayland(d),
                raw_window_handle::RawWindowHandle::Wayland(w),
            ) => {
                // SAFETY: the window (and winit's display) outlive State, which owns this.
                unsafe {
                    super::presentation::Presentation::new(d.display.as_ptr(), w.surface.as_ptr())
                }
            }
            _ => None,
        };
        let size = window.inner_size();
        let config = Config {
            width: size.width.max(1),
            height: size.height.max(1),
            frames_in_flight: options.config.frames_in_flight.max(1),
            ..options.config
        };
        let mut renderer = Renderer::new(&context, scene, config)?;
        renderer.params = options.params;
        renderer.params.tonemap.tearing_pattern = options.tearing.then_some(0.0);
        let acquired = (0..config.frames_in_flight)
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
            .collect::<Result<Vec<_>, vk::Result>>()
            .context("vkCreateSemaphore")?;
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

    pub(super) fn recreate(&mut self, scene: &Scene, images: u32) -> anyhow::Result<bool> {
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

    pub(super) fn draw(
        &mut self,
        scene: &Scene,
        images: u32,
        mut probe: Option<&mut Probe>,
    ) -> anyhow::Result<()> {
        if self.needs_recreate && !self.recreate(scene, images)? {
            return Ok(()); // minimised
        }
        let context = self.context.as_ref().unwrap();
        let device = &context.device;
        let renderer = self.renderer.as_mut().unwrap();
        let swapchain = self.swapchain.as_ref().unwrap();
        if let Some(offset) = &mut renderer.params.tonemap.tearing_pattern {
            *offset = self.started.elapsed().as_secs_f32() * TEARING_PIXELS_PER_SECOND;
        }
        // The file's animation plays in real time (looping over its longest channel).
        let time = self.started.elapsed().as_secs_f32();
        renderer.animate(scene, time);
        if let Some(path) = &self.camera_path {
            super::render::follow(renderer, scene, path, time);
        }
        let (slot, stats) = renderer.begin_frame(device)?;
        if let Some(stats) = stats {
            self.last_gpu_ms = stats.passes.iter().filter_map(|p| p.gpu_ms).sum();
            if let Some(probe) = probe.as_deref_mut() {
                let gpu: Vec<f64> = stats.passes.iter().filter_map(|p| p.gpu_ms).collect();
                let gpu = (!gpu.is_empty()).then(|| gpu.iter().sum());
                probe.finished(slot, stats.gpu_end_tick, gpu);
            }
            if let Some(collected) = &mut self.collected {
                collected.push(stats.clone());
            }
            self.last_stats = Some(stats);
        }
        let now = avance::vk::timing::monotonic_ns;
        let mut record = FrameRecord {
            input: now(),
            ..FrameRecord::default()
        };
        spin(probe.as_deref().map_or(0.0, |p| p.cpu_load_ms));
        record.acquire_start = now();
        let acquired = swapchain.acquire(self.acquired[slot])?;
        record.acquire_end = now();
        let (index, suboptimal) = match acquired {
            Acquired::OutOfDate => {
                self.needs_recreate = true;
                return Ok(());
            }
            Acquired::Image { index, suboptimal } => (index, suboptimal),
        };
        let target = avance::frame::PresentTarget {
            image: swapchain.images[index as usize],
            extent: swapchain.extent,
            acquired: self.acquired[slot],
            rendered: swapchain.rendered[index as usize],
        };
        renderer.submit_frame(context, slot, Some(&target))?;
        record.submit = now();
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
        // The presents shown by now, every frame (a run's tail frames too): polled, so a display
        // time is late by up to one iteration of this loop.
        if !self.awaiting.is_empty() {
            let shown_at = now() as f64;
            let shown = &mut self.present_shown;
            self.awaiting.retain(|&(id, at)| match swapchain.shown(id) {
                true => {
                    shown.insert(at, shown_at);
                    false
                }
                false => true,
            });
        }
        self.needs_recreate |= suboptimal || !presented;
        self.frames += 1;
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
        Ok(())
    }

    /// Tears everything down, children first, and returns the final report.
    pub(super) fn context(&self) -> &Context {
        self.context.as_ref().unwrap()
    }

    pub(super) fn present_mode_now(&self) -> PresentMode {
        self.present_mode
    }

    pub(super) fn fps(&self) -> f64 {
        self.fps
    }

    /// A creation-time change of the frame (the rest of the frame as it is).
    pub(super) fn reconfigure(
        &mut self,
        scene: &Scene,
        change: impl FnOnce(&mut Config),
    ) -> anyhow::Result<()> {
        let context = self.context.as_ref().unwrap();
        let renderer = self.renderer.as_mut().unwrap();
        let mut config = *renderer.config();
        change(&mut config);
        renderer.reconfigure(context, scene, config)?;
        Ok(())
    }

    /// Whether presents of the current run still wait for their display feedback.
    pub(super) fn feedback_pending(&self, recorded: usize) -> bool {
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
    pub(super) fn take_present_shown(&mut self) -> std::collections::HashMap<usize, f64> {
        self.awaiting.clear();
        std::mem::take(&mut self.present_shown)
    }

    /// Frames presented so far.
    pub(super) fn presented(&self) -> u64 {
        self.frames
    }

    /// The swapchain's extent (the window's size before the first one).
    pub(super) fn extent(&self) -> (u32, u32) {
        match &self.swapchain {
            Some(s) => (s.extent.width, s.extent.height),
            None => {
                let size = self.window.inner_size();
                (size.width, size.height)
            }
        }
    }

    pub(super) fn image_count(&self) -> usize {
        self.swapchain.as_ref().map_or(0, |s| s.images.len())
    }

    pub(super) fn set_present_mode(&mut self, mode: PresentMode) {
        self.present_mode = mode;
        self.needs_recreate = true;
    }

    pub(super) fn request_recreate(&mut self) {
        self.needs_recreate = true;
    }

    pub(super) fn request_redraw(&self) {
        self.window.request_redraw();
    }

    /// Waits for every frame in flight and keeps their timings (with `collected` on).
    pub(super) fn finish_collecting(&mut self) -> anyhow::Result<()> {
        let device = &self.context.as_ref().unwrap().device;
        let stats = self.renderer.as_mut().unwrap().finish(device)?;
        if let Some(collected) = &mut self.collected {
            collected.extend(stats);
        }
        Ok(())
    }

    /// Which window system the window is on: "wayland" or "x11" (else "other").
    pub(super) fn window_system(&self) -> &'static str {
        match self.window.display_handle().map(|h| h.as_raw()) {
            Ok(raw_window_handle::RawDisplayHandle::Wayland(_)) => "wayland",
            Ok(raw_window_handle::RawDisplayHandle::Xlib(_))
            | Ok(raw_window_handle::RawDisplayHandle::Xcb(_)) => "x11",
            _ => "other",
        }
    }

    /// Waits for every frame in flight: (slot, its last GPU tick) of each.
    pub(super) fn finish_frames(&mut self) -> anyhow::Result<Vec<(usize, Option<u64>)>> {
        let device = &self.context.as_ref().unwrap().device;
        Ok(self.renderer.as_mut().unwrap().finish_slots(device)?)
    }

    pub(super) fn finish(mut self, requested: PresentMode) -> ViewReport {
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
        ViewReport {
            present_mode_requested: requested.name(),
            present_mode: self.present_mode.name(),
            images,
            frames: self.frames,
            recreations: self.recreations,
            passes,
            screenshots: Vec::new(),
            validation,
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match self.start(event_loop) {
            Ok(state) => self.state = Some(state),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(state) = &mut self.state else { return };
        // The overlay sees every event first; what it takes is not the camera's.
        let taken = match (&mut self.egui, self.overlay_on) {
            (Some((_, egui_state)), true) => {
                egui_state.on_window_event(&state.window, &event).consumed
            }
            _ => false,
        };
        let result = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(_) => {
                state.needs_recreate = true;
                Ok(())
            }
            WindowEvent::RedrawRequested => self.frame(event_loop),
            ref e => self.input(event_loop, e, taken),
        };
        if let Err(e) = result {
            self.error = Some(e);
            event_loop.exit();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(state) = &self.state else { return };
        let size = state.window.inner_size();
        if size.width == 0 || size.height == 0 {
            // Minimised: nothing to draw; sleep until the window system says something.
            event_loop.set_control_flow(ControlFlow::Wait);
        } else {
            event_loop.set_control_flow(ControlFlow::Poll);
            state.window.request_redraw();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(state) = self.state.take() {
            // egui's state refers to the window: gone before it.
            self.egui = None;
            let mut report = state.finish(self.args.present_mode);
            report.screenshots = self
                .shots_taken
                .iter()
                .map(|p| p.display().to_string())
                .collect();
            self.report = Some(report);
        }
    }
}
