//! `avance`: the command line. Thin: parse, call the library, print; anyhow only here and in
//! `cli/`, one file per subcommand.

mod cli;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use avance::vk::{ContextDesc, DeviceSelector};

use cli::with_context;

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
    Render(cli::render::RenderArgs),
    /// The frame graph of a render with the same flags: passes, reads, writes, barriers, targets.
    Graph(cli::render::GraphArgs),
    /// Print the instance, device, driver, limits and optional features.
    Info,
    /// Render N frames and report per-pass GPU ms (median, p95) and CPU record+submit µs.
    Bench(cli::bench::BenchArgs),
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
    /// Every sweep and the whole-frame cost model into one page (docs/REPORT.md); or, with a
    /// subcommand, one of the measured pages on its own.
    #[command(args_conflicts_with_subcommands = true)]
    Report {
        #[command(subcommand)]
        command: Option<ReportCommand>,
        #[command(flatten)]
        all: cli::report_all::ReportAllArgs,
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
    /// Bloom: mip-chain depth and the course's blur σ, per resolution, against the exact
    /// convolution each approximates.
    Bloom(cli::sweep::SweepBloomArgs),
    /// SSAO: estimator × samples × noise × blur × resolution against ray-traced AO.
    Ssao(cli::sweep::SweepSsaoArgs),
    /// Anti-aliasing: none, MSAA, FXAA, TAA, MSAA + TAA against a 16-sample supersampled
    /// reference (whole image, edges, stability, ghosting).
    Aa(cli::sweep::SweepAaArgs),
    /// Motion blur: samples × tile size against the average of sub-frame renders.
    MotionBlur(cli::sweep::SweepMotionBlurArgs),
    /// Depth of field: gather taps against the average of pinhole renders over the aperture.
    Dof(cli::sweep::SweepDofArgs),
    /// God rays: samples against ray-marched single scattering (shape, scale-free).
    GodRays(cli::sweep::SweepGodRaysArgs),
}

#[derive(Subcommand)]
enum ReportCommand {
    /// GPU-vs-CPU error and throughput of the colour conversions, pow 2.2 vs sRGB, colorize.
    Color(cli::report::ReportArgs),
    /// What each term of the frame costs, on and off, with the copy baseline in every row.
    Speed(cli::speed::SpeedArgs),
}

fn main() -> std::process::ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    // The matches are kept: the viewer edits the frame's flags as given on the command line.
    let matches = <Cli as clap::CommandFactory>::command().get_matches();
    let cli = match <Cli as clap::FromArgMatches>::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let view = matches.subcommand_matches("view").cloned();
    match run(cli, view.as_ref()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli, view: Option<&clap::ArgMatches>) -> anyhow::Result<()> {
    let mut desc = ContextDesc::from_env(cli.validate);
    desc.device = cli.device.unwrap_or(DeviceSelector::Best);
    desc.pipeline_cache = !cli.no_pipeline_cache;
    match cli.command {
        Command::Info => cli::info::info(&desc),
        Command::Render(args) => with_context(&desc, |context| cli::render::render(context, &args)),
        Command::Graph(args) => with_context(&desc, |context| cli::render::graph(context, &args)),
        Command::Bench(args) if args.window => {
            let mut scene = cli::load_scene(&args.frame.scene)?;
            for &feature in &args.without {
                avance::report::measure::strip(&mut scene, feature);
            }
            args.frame.check()?;
            cli::bench_window::bench_window(&args, &scene, desc.validation, desc.device.clone())
        }
        Command::Bench(args) if args.startup => cli::startup::startup(&args),
        Command::Bench(args) => with_context(&desc, |context| cli::bench::bench(context, &args)),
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
            let scene = avance::scene::gltf::load(&args.scene_path(cli::default_scene_path()))?;
            cli::latency::latency(args, scene, desc.validation, desc.device.clone())
        }
        Command::View(args) => {
            let scene = avance::scene::gltf::load(&args.scene_path(cli::default_scene_path()))?;
            cli::view::view(args, scene, desc.validation, desc.device.clone(), view)
        }
        Command::Sweep { command } => with_context(&desc, |context| sweep(command, context)),
        Command::Report { command: None, all } => cli::report_all::report_all(&all, &desc),
        Command::Report {
            command: Some(ReportCommand::Color(args)),
            ..
        } => with_context(&desc, |context| cli::report::color_report(&args, context)),
        Command::Report {
            command: Some(ReportCommand::Speed(args)),
            ..
        } => with_context(&desc, |context| cli::speed::speed_report(&args, context)),
    }
}

/// `avance sweep …`: the scene (the default one unless `--scene`), then the sweep.
fn sweep(command: SweepCommand, context: &avance::vk::Context) -> anyhow::Result<()> {
    let load = |path: PathBuf| avance::scene::gltf::load(&path);
    let default = cli::default_scene_path;
    match command {
        SweepCommand::Shadows(args) => {
            cli::sweep::shadows(&args, &load(args.scene_path(default()))?, context)
        }
        SweepCommand::Bloom(args) => {
            cli::sweep::bloom(&args, &load(args.scene_path(default()))?, context)
        }
        SweepCommand::Ssao(args) => {
            cli::sweep::ssao(&args, &load(args.scene_path(default()))?, context)
        }
        SweepCommand::Aa(args) => {
            cli::sweep::aa(&args, &load(args.scene_path(default()))?, context)
        }
        SweepCommand::MotionBlur(args) => {
            cli::sweep::motion_blur(&args, &load(args.scene_path(default()))?, context)
        }
        SweepCommand::Dof(args) => {
            cli::sweep::dof(&args, &load(args.scene_path(default()))?, context)
        }
        SweepCommand::GodRays(args) => {
            cli::sweep::god_rays(&args, &load(args.scene_path(default()))?, context)
        }
    }
}
