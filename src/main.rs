//! `avance`: the command line. Thin: parse, call the library, print; anyhow only here.

mod cli;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use clap::{Args, Parser, Subcommand};

use avance::color::tonemap::Operator;
use avance::frame::{
    DebugView, DepthBias, FrameStats, Renderer, Settings, ShadowFilter, ShadowSettings, Toon,
};
use avance::passes::tonemap::DisplayEncoding;
use avance::report::{self, BenchReport, DeviceReport, RenderReport};
use avance::scene::Scene;
use avance::vk::{Context, ContextDesc, DeviceSelector};

#[derive(Parser)]
#[command(
    name = "avance",
    version,
    about = "A hand-written Vulkan 1.3 renderer for studying advanced shading"
)]
struct Cli {
    /// Enable VK_LAYER_KHRONOS_validation with synchronization validation (also AVANCE_VALIDATION=1).
    #[arg(long, global = true)]
    validate: bool,
    /// Physical device: index (see `avance info`) or part of its name.
    #[arg(long, global = true)]
    device: Option<DeviceSelector>,
    /// Do not load or save the pipeline cache.
    #[arg(long, global = true)]
    no_pipeline_cache: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render one frame headless and write it as PNG (and optionally the HDR buffer as EXR).
    Render(RenderArgs),
    /// Print the instance, device, driver, limits and optional features.
    Info,
    /// Render N frames and report per-pass GPU ms (median, p95) and CPU record+submit µs.
    Bench(BenchArgs),
    /// Colour-space tools.
    Color {
        #[command(subcommand)]
        command: ColorCommand,
    },
    /// Tone curves of scalars or triples read from stdin, or a plot of every curve.
    Tonemap(cli::color::TonemapArgs),
    /// The course's face colouring of a grey image, as a compute pass, with its Y-spread table.
    Colorize(cli::color::ColorizeArgs),
    /// The scene in a window, presented through a swapchain (X11 or Wayland).
    View(cli::view::ViewArgs),
    /// One run per present mode in one window: per-frame latency from input to present.
    Latency(cli::latency::LatencyArgs),
    /// Parameter sweeps: error against GPU time.
    Sweep {
        #[command(subcommand)]
        command: SweepCommand,
    },
    /// Measured tables, written as markdown.
    Report {
        #[command(subcommand)]
        command: ReportCommand,
    },
}

#[derive(Subcommand)]
enum ColorCommand {
    /// Convert triples read from stdin (one a line) from one space to another.
    Convert(cli::color::ConvertArgs),
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Shadow-map size × bias × normal offset × filter against the ray-traced truth.
    Shadows(cli::sweep::SweepShadowArgs),
}

#[derive(Subcommand)]
enum ReportCommand {
    /// GPU-vs-CPU error and throughput of the colour conversions, pow 2.2 vs sRGB, colorize.
    Color(cli::report::ReportArgs),
}

#[derive(Args, Clone)]
struct SceneArgs {
    /// glTF 2.0 scene (.gltf or .glb); the default scene when omitted.
    #[arg(long)]
    scene: Option<PathBuf>,
    #[arg(long, default_value_t = 1280)]
    width: u32,
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Toon shading: 'course' (the course's four shades), N (N equal bands), or 'off'.
    #[arg(long, default_value = "off")]
    toon: Toon,
    #[arg(long, value_enum, default_value_t = Operator::Hable)]
    tonemap: Operator,
    /// Exposure in stops (EV): HDR values are multiplied by 2^EV before the tone curve.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    exposure: f32,
    /// Where the sRGB encoding happens: in the shader (UNORM target) or in hardware (_SRGB target).
    #[arg(long, value_enum, default_value_t = DisplayEncoding::Shader)]
    encoding: DisplayEncoding,
    #[command(flatten)]
    shadows: ShadowArgs,
}

#[derive(Args, Clone)]
struct ShadowArgs {
    /// Shadow map of the key directional light.
    #[arg(long, value_parser = ["on", "off"], default_value = "on")]
    shadows: String,
    /// Shadow map edge in texels.
    #[arg(long, default_value_t = avance::frame::DEFAULT_SHADOW_SIZE)]
    shadow_size: u32,
    /// Depth bias CONSTANT,SLOPE (vkCmdSetDepthBias units).
    #[arg(long, value_parser = parse_bias, default_value_t = BiasArg(avance::frame::DEFAULT_SHADOW_BIAS))]
    shadow_bias: BiasArg,
    /// Normal offset, in shadow-map texels.
    #[arg(long, default_value_t = avance::frame::DEFAULT_NORMAL_OFFSET)]
    shadow_normal_offset: f32,
    /// Shadow filter.
    #[arg(long, value_enum, default_value_t = avance::frame::DEFAULT_SHADOW_FILTER)]
    pcf: ShadowFilter,
    /// Receiver-plane depth bias: each filter tap compares at the receiver plane's depth.
    #[arg(long)]
    receiver_plane: bool,
}

#[derive(Clone, Copy, Debug)]
struct BiasArg(DepthBias);

impl std::fmt::Display for BiasArg {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{},{}", self.0.constant, self.0.slope)
    }
}

fn parse_bias(text: &str) -> Result<BiasArg, String> {
    let parts: Vec<&str> = text.split(',').collect();
    let number = |p: &str| p.trim().parse::<f32>().ok().filter(|v| v.is_finite());
    match parts.as_slice() {
        [c, s] => match (number(c), number(s)) {
            (Some(constant), Some(slope)) => Ok(BiasArg(DepthBias { constant, slope })),
            _ => Err(format!("'{text}' is not CONSTANT,SLOPE")),
        },
        _ => Err(format!("'{text}' is not CONSTANT,SLOPE")),
    }
}

impl ShadowArgs {
    fn settings(&self) -> ShadowSettings {
        ShadowSettings {
            enabled: self.shadows == "on",
            size: self.shadow_size,
            bias: self.shadow_bias.0,
            normal_offset: self.shadow_normal_offset,
            filter: self.pcf,
            receiver_plane: self.receiver_plane,
        }
    }
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[arg(long, default_value = "out/render.png")]
    out: PathBuf,
    /// Also write the linear HDR buffer (before exposure) as OpenEXR.
    #[arg(long)]
    exr: Option<PathBuf>,
    /// Write a JSON report (device, settings, passes, cpu_record_us, validation).
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the light's depth map or the per-pixel shadow mask instead of the final image.
    #[arg(long, value_enum)]
    debug: Option<DebugView>,
}

#[derive(Args)]
struct BenchArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[arg(long, default_value_t = 100)]
    frames: usize,
    #[arg(long)]
    json: Option<PathBuf>,
}

/// Frames rendered and discarded before a benchmark measures.
const WARMUP_FRAMES: usize = 5;

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let mut desc = ContextDesc::from_env(cli.validate);
    desc.device = cli.device.unwrap_or_default();
    desc.pipeline_cache = !cli.no_pipeline_cache;
    match cli.command {
        Command::Info => info(&desc),
        Command::Render(args) => with_context(&desc, |context| render(context, &args)),
        Command::Bench(args) => with_context(&desc, |context| bench(context, &args)),
        Command::Color {
            command: ColorCommand::Convert(args),
        } => match args.wants_gpu() {
            true => with_context(&desc, |context| {
                cli::color::convert_command(&args, Some(context))
            }),
            false => cli::color::convert_command(&args, None),
        },
        Command::Tonemap(args) => match args.wants_gpu() {
            true => with_context(&desc, |context| {
                cli::color::tonemap_command(&args, Some(context))
            }),
            false => cli::color::tonemap_command(&args, None),
        },
        Command::Colorize(args) => with_context(&desc, |context| {
            cli::color::colorize_command(&args, context)
        }),
        Command::Latency(args) => {
            let scene = avance::scene::gltf::load(&args.scene_path(default_scene_path()))?;
            cli::latency::latency(args, scene, desc.validation, desc.device.clone())
        }
        Command::View(args) => {
            let scene = avance::scene::gltf::load(&args.scene_path(default_scene_path()))?;
            cli::view::view(args, scene, desc.validation, desc.device.clone())
        }
        Command::Sweep {
            command: SweepCommand::Shadows(args),
        } => with_context(&desc, |context| {
            let scene = avance::scene::gltf::load(&args.scene_path(default_scene_path()))?;
            cli::sweep::shadows(&args, &scene, context)
        }),
        Command::Report {
            command: ReportCommand::Color(args),
        } => with_context(&desc, |context| cli::report::color_report(&args, context)),
    }
}

/// Runs `body` with a context and always tears the context down, even on error.
fn with_context(
    desc: &ContextDesc,
    body: impl FnOnce(&Context) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let context = Context::new(desc)?;
    let result = body(&context);
    let validation = context.destroy();
    result?;
    if validation.errors > 0 {
        anyhow::bail!(
            "the validation layer reported {} errors and {} warnings (see the log above)",
            validation.errors,
            validation.warnings
        );
    }
    Ok(())
}

fn default_scene_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/default.glb")
}

fn settings_of(args: &SceneArgs) -> Settings {
    Settings {
        width: args.width,
        height: args.height,
        toon: args.toon,
        tonemap: args.tonemap,
        exposure_ev: args.exposure,
        encoding: args.encoding,
        shadows: args.shadows.settings(),
        ..Settings::default()
    }
}

fn load_scene(args: &SceneArgs) -> anyhow::Result<Scene> {
    let path = args.scene.clone().unwrap_or_else(default_scene_path);
    Ok(avance::scene::gltf::load(&path)?)
}

fn render(context: &Context, args: &RenderArgs) -> anyhow::Result<()> {
    let scene = load_scene(&args.scene)?;
    let device = &context.device;
    let mut settings = settings_of(&args.scene);
    settings.frames_in_flight = 1;
    settings.debug = args.debug;
    if args.debug == Some(DebugView::ShadowMask) {
        // The mask is a visibility in [0, 1]: no exposure, no curve (sRGB-encoded in the PNG).
        settings.tonemap = Operator::None;
        settings.exposure_ev = 0.0;
    }
    let mut renderer = Renderer::new(context, &scene, settings)?;
    let result = (|| -> anyhow::Result<FrameStats> {
        // One frame first to warm the driver up: lavapipe (and others) compile pipelines on
        // first use, which would otherwise count as the pass's GPU time.
        renderer.render(device)?;
        renderer.finish(device)?;
        renderer.render(device)?;
        let stats = renderer
            .finish(device)?
            .pop()
            .context("the frame produced no stats")?;
        create_parent(&args.out)?;
        if args.debug == Some(DebugView::ShadowMap) {
            let (size, depth) = renderer.read_shadow_map(device)?.context(
                "--debug shadow-map: no light casts a shadow (is --shadows off, or is the key light not directional?)",
            )?;
            shadow_map_image(size, &depth)
                .save(&args.out)
                .with_context(|| format!("writing {}", args.out.display()))?;
        } else {
            let image = renderer.read_display(device)?;
            image
                .save(&args.out)
                .with_context(|| format!("writing {}", args.out.display()))?;
        }
        if let Some(exr) = &args.exr {
            let hdr: Vec<f32> = renderer.read_hdr(device)?.into_iter().flatten().collect();
            let image = image::Rgba32FImage::from_raw(settings.width, settings.height, hdr)
                .context("HDR readback size")?;
            create_parent(exr)?;
            image
                .save_with_format(exr, image::ImageFormat::OpenExr)
                .with_context(|| format!("writing {}", exr.display()))?;
        }
        Ok(stats)
    })();
    renderer.destroy(device)?;
    let stats = result?;
    print_table(&stats);
    println!("wrote {}", args.out.display());
    if let Some(path) = &args.json {
        let report = RenderReport {
            device: DeviceReport::new(context),
            settings,
            scene: scene.path.display().to_string(),
            passes: stats.passes,
            cpu_record_us: stats.cpu_record_us,
            validation: context.validation_report(),
        };
        write_json(path, &report)?;
    }
    Ok(())
}

fn bench(context: &Context, args: &BenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.frames > 0, "--frames must be at least 1");
    let scene = load_scene(&args.scene)?;
    let device = &context.device;
    let settings = settings_of(&args.scene);
    let mut renderer = Renderer::new(context, &scene, settings)?;
    let result = (|| -> anyhow::Result<Vec<FrameStats>> {
        let mut frames = Vec::with_capacity(args.frames + WARMUP_FRAMES);
        for _ in 0..args.frames + WARMUP_FRAMES {
            frames.extend(renderer.render(device)?);
        }
        frames.extend(renderer.finish(device)?);
        Ok(frames.split_off(WARMUP_FRAMES))
    })();
    renderer.destroy(device)?;
    let frames = result?;
    let cpu: Vec<f64> = frames.iter().map(|f| f.cpu_record_us).collect();
    let report = BenchReport {
        device: DeviceReport::new(context),
        settings,
        scene: scene.path.display().to_string(),
        frames: frames.len(),
        warmup_frames: WARMUP_FRAMES,
        passes: report::summarize_passes(&frames),
        cpu_record_submit_us: report::summarize(&cpu),
        validation: context.validation_report(),
    };
    println!(
        "{} frames at {}×{} on {} ({})",
        report.frames,
        settings.width,
        settings.height,
        report.device.name,
        report.device.driver_info
    );
    println!("{:<12} {:>12} {:>12}", "pass", "median ms", "p95 ms");
    for pass in &report.passes {
        match pass.gpu_ms {
            Some(s) => println!("{:<12} {:>12.3} {:>12.3}", pass.name, s.median, s.p95),
            None => println!("{:<12} {:>12} {:>12}", pass.name, "-", "-"),
        }
    }
    if let Some(s) = report.cpu_record_submit_us {
        println!(
            "CPU record+submit: median {:.1} µs, p95 {:.1} µs",
            s.median, s.p95
        );
    }
    if let Some(path) = &args.json {
        write_json(path, &report)?;
    }
    Ok(())
}

fn info(desc: &ContextDesc) -> anyhow::Result<()> {
    let instance = avance::vk::Instance::new(&avance::vk::instance::InstanceDesc {
        validation: desc.validation,
        extensions: &[],
    })?;
    let devices = avance::vk::device::list_devices(&instance);
    // SAFETY: plain query on a loaded entry.
    let version = unsafe { instance.entry.try_enumerate_instance_version() }
        .ok()
        .flatten()
        .unwrap_or(ash::vk::API_VERSION_1_0);
    // SAFETY: as above.
    let layers =
        unsafe { instance.entry.enumerate_instance_layer_properties() }.unwrap_or_default();
    let has_validation = layers.iter().any(|l| {
        l.layer_name_as_c_str()
            .is_ok_and(|n| n == c"VK_LAYER_KHRONOS_validation")
    });
    instance.destroy();
    println!(
        "instance: Vulkan {}.{}.{} loader; VK_LAYER_KHRONOS_validation {}",
        ash::vk::api_version_major(version),
        ash::vk::api_version_minor(version),
        ash::vk::api_version_patch(version),
        if has_validation {
            "available"
        } else {
            "not installed (apt-get install vulkan-validationlayers)"
        }
    );
    println!("physical devices:");
    for line in devices? {
        println!("  {line}");
    }
    with_context(desc, |context| {
        let device = &context.device;
        let limits = &device.properties.limits;
        let report = DeviceReport::new(context);
        println!(
            "chosen: {} ({}), Vulkan {}, driver {} {}",
            report.name, report.device_type, report.api_version, report.driver, report.driver_info
        );
        println!(
            "framebuffer colour sample counts: {:?}",
            limits.framebuffer_color_sample_counts
        );
        println!(
            "framebuffer depth sample counts: {:?}",
            limits.framebuffer_depth_sample_counts
        );
        println!(
            "timestamps: valid bits {}, period {} ns, compute and graphics: {}",
            device.timestamp_valid_bits,
            limits.timestamp_period,
            limits.timestamp_compute_and_graphics != 0
        );
        println!(
            "max image dimension 2D: {}, max push constants: {} bytes",
            limits.max_image_dimension2_d, limits.max_push_constants_size
        );
        for (name, format) in [
            ("R8G8B8A8_UNORM", ash::vk::Format::R8G8B8A8_UNORM),
            ("R16G16B16A16_SFLOAT", ash::vk::Format::R16G16B16A16_SFLOAT),
            ("R32G32B32A32_SFLOAT", ash::vk::Format::R32G32B32A32_SFLOAT),
            ("R8G8B8A8_SRGB", ash::vk::Format::R8G8B8A8_SRGB),
        ] {
            // SAFETY: plain query on the chosen physical device.
            let props = unsafe {
                device
                    .instance
                    .get_physical_device_format_properties(device.physical, format)
            };
            let storage = props
                .optimal_tiling_features
                .contains(ash::vk::FormatFeatureFlags::STORAGE_IMAGE);
            println!(
                "storage image {name}: {}",
                if storage { "yes" } else { "no" }
            );
        }
        println!(
            "optional features: {}",
            serde_json::to_string(&device.features)?
        );
        Ok(())
    })
}

/// The shadow map as grey: the depths that hold geometry stretched over 0–254 (the far-plane
/// clear value 1.0 stays white), so the depth steps the lesson is about are visible.
fn shadow_map_image(size: u32, depth: &[f32]) -> image::GrayImage {
    let drawn = depth.iter().copied().filter(|&d| d < 1.0);
    let (lo, hi) = drawn.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    let span = (hi - lo).max(f32::MIN_POSITIVE);
    let pixels = depth
        .iter()
        .map(|&d| {
            if d >= 1.0 {
                255
            } else {
                (((d - lo) / span) * 254.0).round() as u8
            }
        })
        .collect();
    image::GrayImage::from_raw(size, size, pixels).expect("size × size depths")
}

fn print_table(stats: &FrameStats) {
    println!("{:<12} {:>10}", "pass", "GPU ms");
    let mut total = 0.0;
    for pass in &stats.passes {
        match pass.gpu_ms {
            Some(ms) => {
                total += ms;
                println!("{:<12} {:>10.3}", pass.name, ms);
            }
            None => println!("{:<12} {:>10}", pass.name, "-"),
        }
    }
    println!("{:<12} {:>10.3}", "total", total);
    println!("CPU record+submit: {:.1} µs", stats.cpu_record_us);
}

fn create_parent(path: &Path) -> anyhow::Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    Ok(())
}

fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    create_parent(path)?;
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))
}
