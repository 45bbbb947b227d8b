//! `avance bench`: N frames with two in flight, per-pass GPU ms (median, p95) and CPU
//! record+submit µs per frame. A benchmark, never a test.

use std::path::PathBuf;

use clap::Args;

use avance::frame::{Baseline, Baselines, Config, FrameParams, FrameStats};
use avance::report::measure::{measure_wall, measure_wall_with, strip, Feature};
use avance::report::scaling::{exponents, ScalingExponent, ScalingReport, ScalingSize};
use avance::report::{self, BenchReport, DeviceReport, SettingsReport, COPY_GOAL};
use avance::scene::camera_path::CameraPath;
use avance::scene::Scene;
use avance::vk::swapchain::PresentMode;
use avance::vk::Context;

use super::args::FrameArgs;
use super::{load_scene, write_json};

/// Frames rendered and discarded before a benchmark measures (the windowed bench's too).
pub use avance::report::measure::WARMUP_FRAMES;

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    #[arg(long, default_value_t = 100)]
    pub frames: usize,
    /// Also time passes that measure the device (comma-separated or repeated): `copy` copies
    /// the HDR target into a same-size image (the `copy` pass), the yardstick bandwidth-bound
    /// passes are stated against; `classic` draws the textbook shadow-mapping frame
    /// (`classic_shadow`, `classic`), the yardstick of the shadow and forward passes.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub baseline: Vec<Baseline>,
    /// Remove a feature from the loaded scene before rendering (repeatable), to time what it
    /// costs against the same scene with it.
    #[arg(long, value_enum)]
    pub without: Vec<Feature>,
    /// Instead of one size, each of these (WxH, comma-separated): per-pass GPU ms at each and
    /// the exponent of each pass's cost against the pixel count (1 = proportional).
    #[arg(long)]
    pub scaling: Option<String>,
    /// A camera path (docs/effects/exposure.md, "Camera paths") the frames follow at 60 frames per second.
    #[arg(long)]
    pub camera_path: Option<PathBuf>,
    /// Run the frame loop in a window (X11 or Wayland), presentation included: frames per
    /// second and frame-time median / p95 / p99 beside the per-pass GPU times.
    #[arg(long)]
    pub window: bool,
    /// With --window: the swapchain's present mode (falls back to FIFO where the surface lacks
    /// it; the JSON says which ran).
    #[arg(long, value_enum, default_value_t = PresentMode::Immediate)]
    pub present_mode: PresentMode,
    /// With --window: swapchain images to ask for.
    #[arg(long, default_value_t = 3)]
    pub images: u32,
    /// With --window: seconds measured after the warm-up frames.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Time process start to the first finished frame, cold (empty pipeline and driver caches)
    /// and warm (both filled by the run before), over `--startup-runs` runs each.
    #[arg(long)]
    pub startup: bool,
    #[arg(long, default_value_t = 3)]
    pub startup_runs: usize,
    /// (Internal, for --startup) render one frame, print when it finished, exit.
    #[arg(long, hide = true)]
    pub first_frame: bool,
    #[arg(long)]
    pub json: Option<PathBuf>,
}

impl BenchArgs {
    /// The baselines `--baseline` names.
    pub fn baselines(&self) -> Baselines {
        Baselines::from(&self.baseline[..])
    }
}

fn parse_sizes(text: &str) -> anyhow::Result<Vec<(u32, u32)>> {
    let sizes: Vec<(u32, u32)> = text
        .split(',')
        .map(|t| {
            let parsed = t.trim().split_once('x').and_then(|(w, h)| {
                let (w, h) = (w.parse::<u32>().ok()?, h.parse::<u32>().ok()?);
                (w > 0 && h > 0).then_some((w, h))
            });
            parsed.ok_or_else(|| anyhow::anyhow!("--scaling: '{t}' is not WIDTHxHEIGHT"))
        })
        .collect::<anyhow::Result<_>>()?;
    anyhow::ensure!(
        sizes.len() >= 2,
        "--scaling needs at least two sizes to fit an exponent"
    );
    Ok(sizes)
}

/// `bench --scaling`: the same frame at each size, and each pass's exponent.
fn scaling(context: &Context, args: &BenchArgs, scene: &Scene, text: &str) -> anyhow::Result<()> {
    let sizes = parse_sizes(text)?;
    let base = Config {
        baseline: args.baselines(),
        ..args.frame.config()
    };
    let params = args.frame.params();
    let mut measured = Vec::new();
    for &(width, height) in &sizes {
        let config = Config {
            width,
            height,
            ..base
        };
        let (frames, wall_ms) = measure_wall(context, scene, config, params, args.frames)?;
        measured.push(ScalingSize::new(width, height, &frames, wall_ms));
    }
    let exponents = exponents(&measured);
    print_scaling(&measured, &exponents);
    let report = ScalingReport {
        device: DeviceReport::new(context),
        settings: SettingsReport::new(&base, &params),
        scene: scene.path.display().to_string(),
        frames: args.frames,
        sizes: measured,
        exponents,
        validation: context.validation_report(),
    };
    if let Some(path) = &args.json {
        write_json(path, &report)?;
    }
    Ok(())
}

/// The scaling table: each pass's median ms at each size (and the frame's wall time), and its
/// exponent.
fn print_scaling(measured: &[ScalingSize], exponents: &[ScalingExponent]) {
    print!("{:<18}", "pass");
    for s in measured {
        print!(" {:>12}", format!("{}x{}", s.width, s.height));
    }
    println!(" {:>9}", "exponent");
    for e in exponents {
        let name = &e.name;
        print!("{name:<18}");
        for s in measured {
            let ms = s.ms(name);
            print!(" {:>12}", ms.map_or("-".into(), |v| format!("{v:.3}")));
        }
        let k = e.exponent;
        println!(" {:>9}", k.map_or("-".into(), |k| format!("{k:.2}")));
    }
    println!("exponent: the slope of ln(ms) against ln(pixels), least squares (1 = proportional)");
}

pub fn bench(context: &Context, args: &BenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.frames > 0, "--frames must be at least 1");
    args.frame.check()?;
    let mut scene = load_scene(&args.frame.scene)?;
    for &feature in &args.without {
        strip(&mut scene, feature);
    }
    if let Some(text) = &args.scaling {
        return scaling(context, args, &scene, text);
    }
    let config = Config {
        baseline: args.baselines(),
        ..args.frame.config()
    };
    let params = args.frame.params();
    if args.first_frame {
        // The child of `bench --startup`.
        return Ok(avance::report::startup::first_frame(
            context, &scene, config, params,
        )?);
    }
    let path = args
        .camera_path
        .as_deref()
        .map(CameraPath::load)
        .transpose()?;
    // With a camera path the frames follow it (frame i at i/60 s).
    let (frames, wall_ms) = measure_wall_with(
        context,
        &scene,
        config,
        params,
        args.frames,
        |renderer, time| {
            if let Some(path) = &path {
                avance::viewer::follow(renderer, &scene, path, time);
            }
        },
    )?;
    let report = bench_report(context, &scene, &config, &params, &frames, wall_ms);
    print_bench(&report, &config);
    if let Some(path) = &args.json {
        write_json(path, &report)?;
    }
    Ok(())
}

/// The report of `frames` measured with `config` and `params` at `wall_ms` a frame: per-pass
/// summaries with their multiples of the baselines, and the CPU's share of the frame.
fn bench_report(
    context: &Context,
    scene: &Scene,
    config: &Config,
    params: &FrameParams,
    frames: &[FrameStats],
    wall_ms: f64,
) -> BenchReport {
    let cpu: Vec<f64> = frames.iter().map(|f| f.cpu_record_us).collect();
    let cpu_record_submit_us = report::summarize(&cpu);
    let mut passes = report::summarize_passes(frames);
    report::add_copy_multiples(&mut passes);
    report::add_classic_multiples(&mut passes);
    report::mark_compute(&mut passes, config);
    BenchReport {
        device: DeviceReport::new(context),
        settings: SettingsReport::new(config, params),
        scene: scene.path.display().to_string(),
        frames: frames.len(),
        warmup_frames: WARMUP_FRAMES,
        passes,
        cpu_record_fraction: cpu_record_submit_us.map(|s| s.median * 1e-3 / wall_ms),
        cpu_record_submit_us,
        frame_wall_ms: wall_ms,
        validation: context.validation_report(),
    }
}

/// What `bench` prints: the frames and device, the passes, the wall clock, the CPU's share.
fn print_bench(report: &BenchReport, config: &Config) {
    println!(
        "{} frames at {}×{} on {} ({})",
        report.frames, config.width, config.height, report.device.name, report.device.driver_info
    );
    print_passes(&report.passes);
    println!(
        "wall clock: {:.3} ms per frame (frames in flight: {})",
        report.frame_wall_ms, config.frames_in_flight
    );
    if let (Some(s), Some(f)) = (report.cpu_record_submit_us, report.cpu_record_fraction) {
        println!(
            "CPU record+submit: median {:.1} µs, p95 {:.1} µs ({:.2} % of the frame's wall time)",
            s.median,
            s.p95,
            f * 100.0
        );
    }
}

/// A pass's name in the table, `(c)` after a compute pass's.
fn label(pass: &report::PassSummary) -> String {
    match pass.compute {
        true => format!("{} (c)", pass.name),
        false => pass.name.clone(),
    }
}

/// The per-pass table: median, p95, p99, with the copy baseline the multiple of the copy
/// (bandwidth-bound passes over the 2× goal are marked), with the classic baseline the shadow
/// and forward passes' multiples of theirs.
pub fn print_passes(passes: &[report::PassSummary]) {
    println!(
        "{:<22} {:>11} {:>11} {:>11} {:>8} {:>9} {:>7}",
        "pass", "median ms", "p95 ms", "p99 ms", "× copy", "× classic", "budget"
    );
    for pass in passes {
        match pass.gpu_ms {
            Some(s) => {
                let ratio = pass.copy_multiple.map_or(String::new(), |c| {
                    let over = pass.bandwidth_bound && c > COPY_GOAL;
                    format!("{c:.2}{}", if over { "!" } else { "" })
                });
                let classic = pass
                    .classic_multiple
                    .map_or(String::new(), |c| format!("{c:.2}"));
                // The budget in copies, ✓ met or ✗ over (with the copy baseline).
                let budget = pass.budget.map_or(String::new(), |b| {
                    let mark = match b.met {
                        Some(true) => " ✓",
                        Some(false) => " ✗",
                        None => "",
                    };
                    format!("≤{}{mark}", b.copies)
                });
                println!(
                    "{:<22} {:>11.3} {:>11.3} {:>11.3} {:>8} {:>9} {:>7}",
                    label(pass),
                    s.median,
                    s.p95,
                    s.p99,
                    ratio,
                    classic,
                    budget
                );
            }
            None => println!("{:<22} {:>11} {:>11} {:>11}", label(pass), "-", "-", "-"),
        }
    }
    if passes.iter().any(|p| p.compute) {
        println!(
            "(c: a compute pass; lavapipe's timestamps do not bracket a dispatch, the wall clock \
             does)"
        );
    }
    if passes.iter().any(|p| p.copy_multiple.is_some()) {
        println!(
            "(! a bandwidth-bound pass over {COPY_GOAL}× the copy; budget: copies the pass may \
             cost, {}× for bandwidth-bound passes, {}× for gathers)",
            report::BANDWIDTH_BUDGET_COPIES,
            report::GATHER_BUDGET_COPIES
        );
    }
}
