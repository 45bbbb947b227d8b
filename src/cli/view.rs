//! `avance view`: the scene in a window ([`avance::viewer`]), presented through a swapchain;
//! the flags, then the viewer's summary line and its JSON.

use std::path::PathBuf;
use std::rc::Rc;

use clap::Args;

use avance::frame::Config;
use avance::scene::Scene;
use avance::viewer::settings::Settings;
use avance::viewer::ViewOptions;
use avance::vk::swapchain::PresentMode;

use super::view_settings;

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
    /// Post passes to run as compute kernels: as `render --compute`.
    #[arg(long, default_value = "default", value_parser = avance::passes::tile::Kernels::parse)]
    compute: avance::passes::tile::Kernels,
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
    /// A camera path (docs/effects/exposure.md, "Camera paths") the view follows in real time.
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
    /// Timed actions replayed without a person (docs/effects/present-modes-and-latency.md; src/viewer/script.rs).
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
                compute: self.compute,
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

    /// The viewer's setup from the flags (the frame's as `render` has them).
    fn options(&self, validation: bool, device: avance::vk::DeviceSelector) -> ViewOptions {
        let frame = self.frame_args();
        ViewOptions {
            present_mode: self.present_mode,
            images: self.images,
            tearing: self.pattern == "tearing",
            config: Config {
                frames_in_flight: self.frames_in_flight,
                overlay: self.overlay == "on",
                ..frame.config()
            },
            params: frame.params(),
            frames: self.frames,
            resize_storm: self.resize_storm,
            camera_path: self.camera_path.clone(),
            screenshot: self.screenshot.clone(),
            screenshot_dir: self.screenshot_dir.clone(),
            script: self.script.clone(),
            validation,
            device,
        }
    }
}

pub fn view(
    args: ViewArgs,
    scene: Scene,
    validation: bool,
    device: avance::vk::DeviceSelector,
    matches: Option<&clap::ArgMatches>,
) -> anyhow::Result<()> {
    let parser = Rc::new(view_settings::CommandLine);
    let settings = match matches {
        Some(matches) => Settings::given(parser, view_settings::given(matches)),
        None => Settings::new(parser),
    };
    let options = args.options(validation, device);
    let report = avance::viewer::run(options, scene, settings, |written| {
        let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        println!("screenshot: {}", names.join(", "));
    })?;
    println!(
        "{} frames, present mode {} (asked {}), {} images, {} swapchain recreations",
        report.frames,
        report.present_mode,
        report.present_mode_requested,
        report.images,
        report.recreations
    );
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
