//! The viewer: the scene in a window ([`super::window::State`]), the overlay over it, the
//! camera in the person's hands (or a script's), and the frame's flags edited live
//! ([`super::settings`]). [`run`] returns what the window did; the binary prints it.

use std::path::{Path, PathBuf};
use std::time::Instant;

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::WindowId;

use crate::error::{Error, Result};
use crate::frame::{Config, FrameParams};
use crate::scene::camera_path::CameraPath;
use crate::scene::orbit::Orbit;
use crate::scene::Scene;
use crate::vk::swapchain::PresentMode;
use crate::vk::{DeviceSelector, ValidationReport};

use super::overlay;
use super::script;
use super::settings::Settings;
use super::window::{State, WindowOptions};

/// The mouse as the camera reads it.
#[derive(Default)]
pub(super) struct Mouse {
    pub(super) left: bool,
    pub(super) right: bool,
    pub(super) shift: bool,
    pub(super) at: Option<(f64, f64)>,
}

/// How the viewer is set up (`avance view`'s flags).
pub struct ViewOptions {
    /// The present mode asked for (the surface may not offer it).
    pub present_mode: PresentMode,
    /// Swapchain images to ask for (drivers may raise it).
    pub images: u32,
    /// A moving tearing pattern instead of the scene's frame (`--pattern tearing`).
    pub tearing: bool,
    /// The frame: frames in flight, the overlay and the window's initial size included.
    pub config: Config,
    pub params: FrameParams,
    /// Quit after this many presented frames (0: run until closed).
    pub frames: u64,
    /// Resize the window on each of the first K frames (exercises swapchain recreation).
    pub resize_storm: u32,
    /// A camera path the view follows in real time.
    pub camera_path: Option<PathBuf>,
    /// With `frames`: the last presented frame as the window shows it (PNG, overlay included).
    pub screenshot: Option<PathBuf>,
    /// Where a screenshot without a name goes (avance-NNNN.png and .exr).
    pub screenshot_dir: PathBuf,
    /// Timed actions replayed without a person ([`script`]).
    pub script: Option<PathBuf>,
    pub validation: bool,
    pub device: DeviceSelector,
}

/// What the window did (`avance view --json`).
#[derive(serde::Serialize)]
pub struct ViewReport {
    pub present_mode_requested: &'static str,
    pub present_mode: &'static str,
    pub images: usize,
    pub frames: u64,
    pub recreations: u32,
    /// The passes of the last frame (what the toggles left on).
    pub passes: Vec<String>,
    /// Screenshots written (`S`, a script, `--screenshot`).
    pub screenshots: Vec<String>,
    pub validation: ValidationReport,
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

/// The viewer's window, its overlay, camera and script, as the event loop drives them (the keys
/// and the mouse: [`super::input`]).
pub(super) struct App<'a> {
    options: ViewOptions,
    scene: Scene,
    pub(super) state: Option<State>,
    error: Option<Error>,
    report: Option<ViewReport>,
    /// The frame's flags as edited live (the overlay, the script).
    settings: Settings,
    /// The flags the renderer was last given.
    applied: Settings,
    refused: Option<String>,
    pub(super) overlay_on: bool,
    egui: Option<(egui::Context, egui_winit::State)>,
    history: overlay::History,
    camera: CameraMode,
    pub(super) mouse: Mouse,
    script: Vec<script::Step>,
    script_next: usize,
    first_frame_at: Option<Instant>,
    /// Screenshots asked for: written after the next frame is drawn (empty path: a new name).
    shots: Vec<PathBuf>,
    shots_taken: Vec<PathBuf>,
    /// Told the files of each screenshot once written.
    on_screenshot: &'a mut dyn FnMut(&[PathBuf]),
}

/// The viewer until its window closes (or its script, `frames` or a key ends it). `settings`
/// are the frame's flags as given, which must parse; `on_screenshot` is told the files of each
/// screenshot once written.
pub fn run(
    options: ViewOptions,
    scene: Scene,
    settings: Settings,
    mut on_screenshot: impl FnMut(&[PathBuf]),
) -> Result<ViewReport> {
    let script = match &options.script {
        Some(path) => script::load(path)?,
        None => Vec::new(),
    };
    if let Some(path) = &options.screenshot {
        if options.frames == 0 {
            return Err(Error::InvalidArgument(format!(
                "--screenshot {} saves the last frame of a run of --frames N: give --frames",
                path.display()
            )));
        }
    }
    // The flags as given must parse as the command line's (clap has checked each on its own).
    settings.parse(options.config.width, options.config.height)?;
    let event_loop = super::window::event_loop(
        "no window system: set DISPLAY (X11, e.g. Xvfb) or WAYLAND_DISPLAY",
    )?;
    let mut app = App {
        overlay_on: options.config.overlay,
        options,
        scene,
        state: None,
        error: None,
        report: None,
        applied: settings.clone(),
        settings,
        refused: None,
        egui: None,
        history: Default::default(),
        camera: CameraMode::File,
        mouse: Mouse::default(),
        script,
        script_next: 0,
        first_frame_at: None,
        shots: Vec::new(),
        shots_taken: Vec::new(),
        on_screenshot: &mut on_screenshot,
    };
    super::window::run_app(event_loop, &mut app)?;
    if let Some(e) = app.error {
        return Err(e);
    }
    app.report
        .ok_or_else(|| Error::Window("the window closed before it rendered".into()))
}

impl App<'_> {
    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<State> {
        let options = WindowOptions {
            present_mode: self.options.present_mode,
            tearing: self.options.tearing,
            validation: self.options.validation,
            device: self.options.device.clone(),
            config: Config {
                overlay: self.overlay_on,
                ..self.options.config
            },
            params: self.options.params,
            camera_path: self
                .options
                .camera_path
                .as_deref()
                .map(CameraPath::load)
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
    fn apply_settings(&mut self) -> Result<()> {
        if self.settings == self.applied {
            return Ok(());
        }
        let state = self.state.as_mut().unwrap();
        let (width, height) = state.extent();
        let (config, frame_params) = match self.settings.parse(width, height) {
            Ok(frame) => frame,
            Err(e) => {
                self.refused = Some(format!("{e}"));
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
            ..config
        };
        // Compared as the renderer holds it, no more bloom levels than the frame has (else every
        // change in a small window would look like a new bloom); given as asked, so that a larger
        // window gets the levels back.
        let mut compared = wanted;
        if let Some(b) = &mut compared.bloom {
            b.levels = b
                .levels
                .min(crate::passes::bloom::max_levels(now.width, now.height));
        }
        let context = state.context.as_ref().unwrap();
        if !same_config(&compared, &now) {
            if let Err(e) = renderer.reconfigure(context, &self.scene, wanted) {
                self.refused = Some(format!("{e}"));
                self.settings = self.applied.clone();
                return Ok(());
            }
        }
        let old = renderer.params;
        let mut params = frame_params;
        params.jitter = old.jitter;
        params.tonemap.tearing_pattern = old.tonemap.tearing_pattern;
        renderer.params = params;
        self.refused = None;
        self.applied = self.settings.clone();
        Ok(())
    }

    fn set_overlay(&mut self, on: bool) -> Result<()> {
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
    pub(super) fn orbit(&mut self) -> &mut Orbit {
        if !matches!(self.camera, CameraMode::Orbit(_)) {
            let renderer = self.state.as_ref().unwrap().renderer.as_ref().unwrap();
            self.camera = CameraMode::Orbit(Orbit::from_view(&renderer.view, &self.scene.bounds));
        }
        match &mut self.camera {
            CameraMode::Orbit(o) => o,
            _ => unreachable!(),
        }
    }

    /// Does what a script step, a key or the overlay asks (`origin` names it in messages);
    /// false to quit.
    pub(super) fn act(&mut self, action: script::Action, origin: &str) -> Result<bool> {
        use script::Action as A;
        match action {
            A::Set(flag, values) => self.set_flag(&flag, &values, origin)?,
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
            A::NextCamera => self.next_camera(),
            A::PresentMode(mode) => self.state.as_mut().unwrap().set_present_mode(mode),
            A::Images(n) => {
                self.options.images = n;
                self.state.as_mut().unwrap().request_recreate();
            }
            A::Overlay(on) => self.set_overlay(on)?,
            A::Screenshot(path) => self.shots.push(path),
            A::Quit => return Ok(false),
        }
        Ok(true)
    }

    /// `--flag values…` on the frame; a flag the frame lacks or a value it refuses is an error
    /// naming `origin`.
    fn set_flag(&mut self, flag: &str, values: &[String], origin: &str) -> Result<()> {
        let values: Vec<&str> = values.iter().map(String::as_str).collect();
        self.settings
            .set(flag, &values)
            .map_err(|e| Error::InvalidArgument(format!("{origin}: {e}")))?;
        self.apply_settings()?;
        if let Some(e) = self.refused.take() {
            return Err(Error::InvalidArgument(format!("{origin}: {e}")));
        }
        Ok(())
    }

    /// The next of the file's cameras the frame can use: god rays, depth of field and the
    /// fisheye need a perspective one.
    fn next_camera(&mut self) {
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
    fn set_camera(&mut self, camera: Option<&crate::scene::Camera>) {
        let state = self.state.as_mut().unwrap();
        let (w, h) = state.extent();
        let aspect = w.max(1) as f32 / h.max(1) as f32;
        let view = crate::scene::camera::fit(camera, &self.scene.bounds, aspect);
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
    fn run_overlay(&mut self, fps: f64) -> Result<()> {
        if !self.overlay_on {
            return Ok(());
        }
        let camera = self.camera_label();
        let state = self.state.as_mut().unwrap();
        let (ctx, egui_state) = self.egui.as_mut().unwrap();
        let input = egui_state.take_egui_input(&state.window);
        let renderer = state.renderer.as_ref().unwrap();
        let status = overlay::Status {
            config: renderer.config(),
            params: &renderer.params,
            present_mode: state.present_mode,
            images: state.image_count(),
            images_asked: self.options.images,
            fps,
            history: &self.history,
            refused: self.refused.as_deref(),
            camera,
            cameras: self.scene.cameras.len(),
        };
        let settings = &mut self.settings;
        let mut actions = Vec::new();
        let output = ctx.run_ui(input, |ui| {
            actions = overlay::panel(ui.ctx(), settings, &status)
        });
        egui_state.handle_platform_output(&state.window, output.platform_output);
        let primitives = ctx.tessellate(output.shapes, output.pixels_per_point);
        state
            .renderer
            .as_mut()
            .unwrap()
            .set_overlay(crate::passes::overlay::OverlayFrame {
                textures: output.textures_delta,
                primitives,
                pixels_per_point: output.pixels_per_point,
            });
        for action in actions {
            self.act(action, "the overlay")?;
        }
        self.apply_settings()
    }

    /// One frame: the script's due steps, the overlay, the camera, the draw, the screenshots.
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        if !self.run_due_steps()? {
            event_loop.exit();
            return Ok(());
        }
        let fps = self.state.as_ref().unwrap().fps();
        self.run_overlay(fps)?;
        self.place_camera();
        let state = self.state.as_mut().unwrap();
        let before = state.frames;
        state.draw(&self.scene, self.options.images, None)?;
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
        self.resize_storm();
        let presented = self.state.as_ref().unwrap().frames;
        if self.options.frames > 0 && presented >= self.options.frames {
            if let Some(path) = self.options.screenshot.clone() {
                self.screenshot(&path, true)?;
            }
            event_loop.exit();
        }
        Ok(())
    }

    /// The script's steps due before this frame; false when one quits.
    fn run_due_steps(&mut self) -> Result<bool> {
        let presented = self.state.as_ref().unwrap().frames;
        let seconds = self
            .first_frame_at
            .map_or(0.0, |t| t.elapsed().as_secs_f64());
        for step in script::due(&self.script, &mut self.script_next, presented, seconds) {
            if !self.act(step.action.clone(), &step.origin)? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// A storm of resizes while rendering: the swapchain must follow every one.
    fn resize_storm(&mut self) {
        let state = self.state.as_mut().unwrap();
        if state.frames >= u64::from(self.options.resize_storm) {
            return;
        }
        let (width, height) = (self.options.config.width, self.options.config.height);
        let (w, h) = if state.frames.is_multiple_of(2) {
            (width / 2 + 7 * state.frames as u32, height / 2)
        } else {
            (width, height)
        };
        // Wayland applies a requested size at once (Some) and sends no Resized event.
        let size = winit::dpi::PhysicalSize::new(w.max(16), h.max(16));
        if state.window.request_inner_size(size).is_some() {
            state.needs_recreate = true;
        }
    }

    /// A new screenshot name in the screenshot folder: avance-NNNN.png (and .exr) not yet taken.
    fn fresh_name(&self) -> PathBuf {
        let dir = &self.options.screenshot_dir;
        (0..)
            .map(|n| dir.join(format!("avance-{n:04}.png")))
            .find(|p| !p.exists() && !p.with_extension("exr").exists())
            .unwrap()
    }

    /// The last frame as shown (PNG, the overlay in it) and, unless `display_only`, its HDR
    /// image (EXR beside it).
    fn screenshot(&mut self, path: &Path, display_only: bool) -> Result<()> {
        let state = self.state.as_mut().unwrap();
        let context = state.context.as_ref().unwrap();
        let device = &context.device;
        let renderer = state.renderer.as_mut().unwrap();
        renderer.finish(device)?;
        super::create_parent(path)?;
        let display = renderer.read_display(device)?;
        display
            .save_with_format(path, image::ImageFormat::Png)
            .map_err(|source| Error::Image {
                path: path.to_path_buf(),
                source,
            })?;
        let mut written = vec![path.to_path_buf()];
        if !display_only {
            let (w, h) = (display.width(), display.height());
            let hdr: Vec<f32> = renderer.read_hdr(device)?.into_iter().flatten().collect();
            let exr = path.with_extension("exr");
            image::Rgba32FImage::from_raw(w, h, hdr)
                .ok_or_else(|| Error::Measurement("HDR readback size".into()))?
                .save_with_format(&exr, image::ImageFormat::OpenExr)
                .map_err(|source| Error::Image {
                    path: exr.clone(),
                    source,
                })?;
            written.push(exr);
        }
        (self.on_screenshot)(written.as_slice());
        self.shots_taken.extend(written);
        Ok(())
    }
}

/// Whether two configs are the same frame (compared as their JSON: `Config` has no
/// `PartialEq`, and serialising it cannot fail: no maps, only plain fields).
fn same_config(a: &Config, b: &Config) -> bool {
    serde_json::to_value(a).ok() == serde_json::to_value(b).ok()
}

impl ApplicationHandler for App<'_> {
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
            let finished = state.finish();
            self.report = Some(ViewReport {
                present_mode_requested: self.options.present_mode.name(),
                present_mode: finished.present_mode.name(),
                images: finished.images,
                frames: finished.frames,
                recreations: finished.recreations,
                passes: finished.passes,
                screenshots: self
                    .shots_taken
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect(),
                validation: finished.validation,
            });
        }
    }
}
