//! `avance view`: the scene in a window (winit, X11 or Wayland), presented through a swapchain.
//!
//! Each frame: wait for the slot's previous frame → acquire (the slot's semaphore) → record and
//! submit (the blit into the swapchain image waits for the acquire; its end signals the image's
//! semaphore) → present. A resize, OUT_OF_DATE or SUBOPTIMAL recreates the swapchain and the
//! render targets; a minimised (0×0) window renders nothing and waits for events.

use std::path::PathBuf;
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
use avance::scene::Scene;
use avance::vk::swapchain::{Acquired, PresentMode, Surface, Swapchain, SwapchainRequest};
use avance::vk::{Context, ContextDesc};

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
        self.finished(slot, tick);
    }

    fn finished(&mut self, slot: usize, tick: Option<u64>) {
        if let (Some(record), Some(tick), Some(c)) =
            (self.slot_record[slot].take(), tick, self.calibration)
        {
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
}

struct App {
    args: ViewArgs,
    scene: Scene,
    desc_validation: bool,
    device: avance::vk::DeviceSelector,
    state: Option<State>,
    error: Option<anyhow::Error>,
    report: Option<ViewReport>,
}

pub fn view(
    args: ViewArgs,
    scene: Scene,
    validation: bool,
    device: avance::vk::DeviceSelector,
) -> anyhow::Result<()> {
    let event_loop = EventLoop::new()
        .context("no window system: set DISPLAY (X11, e.g. Xvfb) or WAYLAND_DISPLAY")?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App {
        args,
        scene,
        desc_validation: validation,
        device,
        state: None,
        error: None,
        report: None,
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
        State::open(event_loop, &self.scene, &options)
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
                probe.finished(slot, stats.gpu_end_tick);
            }
            if let Some(collected) = &mut self.collected {
                collected.push(stats);
            }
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
        if let (Some(presentation), Some(probe)) = (&mut self.presentation, probe.as_deref()) {
            presentation.request(probe.records.len());
        }
        record.present_start = now();
        let presented = swapchain.present(device, index)?;
        record.present_end = now();
        if let Some(presentation) = &mut self.presentation {
            presentation.poll();
        }
        if let Some(probe) = probe {
            probe.slot_record[slot] = Some(probe.records.len());
            probe.records.push(record);
        }
        self.needs_recreate |= suboptimal || !presented;
        self.frames += 1;
        self.title_frames += 1;
        let since = self.title_at.elapsed().as_secs_f64();
        if since >= TITLE_INTERVAL {
            let fps = self.title_frames as f64 / since;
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
        if let Some(renderer) = self.renderer.take() {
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
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(_) => state.needs_recreate = true,
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                match event.logical_key {
                    Key::Named(NamedKey::Escape) => event_loop.exit(),
                    Key::Character(c) if c == "p" => {
                        let i = PresentMode::ALL
                            .iter()
                            .position(|m| *m == state.present_mode)
                            .unwrap_or(0);
                        state.present_mode = PresentMode::ALL[(i + 1) % PresentMode::ALL.len()];
                        state.needs_recreate = true;
                    }
                    Key::Character(c) if c == "t" => {
                        let renderer = state.renderer.as_mut().unwrap();
                        renderer.params.toon = if renderer.params.toon == Toon::Off {
                            Toon::Course
                        } else {
                            Toon::Off
                        };
                    }
                    _ => {}
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = state.draw(&self.scene, self.args.images, None) {
                    self.error = Some(e);
                    event_loop.exit();
                    return;
                }
                // A storm of resizes while rendering: the swapchain must follow every one.
                if state.frames < u64::from(self.args.resize_storm) {
                    let (w, h) = if state.frames % 2 == 0 {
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
                    event_loop.exit();
                }
            }
            _ => {}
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
            self.report = Some(state.finish(self.args.present_mode));
        }
    }
}
