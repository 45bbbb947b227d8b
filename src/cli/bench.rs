//! `avance bench`: N frames with two in flight, per-pass GPU ms (median, p95) and CPU
//! record+submit µs per frame. A benchmark, never a test.

use std::path::PathBuf;

use clap::Args;

use avance::frame::{Baseline, Baselines, Config, FrameStats, Renderer};
use avance::report::{self, BenchReport, DeviceReport, SettingsReport};
use avance::scene::{LightKind, Scene};
use avance::vk::swapchain::PresentMode;
use avance::vk::Context;

use super::args::FrameArgs;
use super::{load_scene, write_json};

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
    /// A camera path (README "HDR post chain") the frames follow at 60 frames per second.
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

/// One size of a `--scaling` run.
#[derive(serde::Serialize)]
struct ScalingSize {
    width: u32,
    height: u32,
    pixels: u64,
    /// Median GPU ms per pass (None: the device has no timestamps for it).
    passes: Vec<(String, Option<f64>)>,
    /// Each pass's median over the copy's at this size (with `--baseline copy`).
    copy_multiples: Vec<(String, f64)>,
    frame_wall_ms: f64,
    /// Median CPU record+submit over the wall-clock frame time.
    cpu_record_fraction: Option<f64>,
}

/// The exponent k of cost ∝ pixels^k for one pass (or the frame's wall time).
#[derive(serde::Serialize)]
struct ScalingExponent {
    name: String,
    exponent: Option<f64>,
}

#[derive(serde::Serialize)]
struct ScalingReport {
    device: DeviceReport,
    settings: SettingsReport,
    scene: String,
    frames: usize,
    sizes: Vec<ScalingSize>,
    exponents: Vec<ScalingExponent>,
    validation: avance::vk::ValidationReport,
}

/// The least-squares slope of ln(y) against ln(x) (None with fewer than two positive points).
fn log_log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if logs.len() < 2 {
        return None;
    }
    let n = logs.len() as f64;
    let (mx, my) = (
        logs.iter().map(|p| p.0).sum::<f64>() / n,
        logs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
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
        let mut summaries = report::summarize_passes(&frames);
        report::add_copy_multiples(&mut summaries);
        report::add_classic_multiples(&mut summaries);
        let cpu: Vec<f64> = frames.iter().map(|f| f.cpu_record_us).collect();
        measured.push(ScalingSize {
            width,
            height,
            pixels: u64::from(width) * u64::from(height),
            passes: summaries
                .iter()
                .map(|p| (p.name.clone(), p.gpu_ms.map(|s| s.median)))
                .collect(),
            copy_multiples: summaries
                .iter()
                .filter_map(|p| Some((p.name.clone(), p.copy_multiple?)))
                .collect(),
            frame_wall_ms: wall_ms,
            cpu_record_fraction: report::summarize(&cpu).map(|s| s.median * 1e-3 / wall_ms),
        });
    }
    // Passes in the order of the first size; a pass missing at some size is fitted over the
    // sizes that have it.
    let names: Vec<String> = measured[0].passes.iter().map(|p| p.0.clone()).collect();
    let mut exponents: Vec<ScalingExponent> = names
        .iter()
        .map(|name| {
            let points: Vec<(f64, f64)> = measured
                .iter()
                .filter_map(|s| {
                    let ms = s.passes.iter().find(|p| &p.0 == name)?.1?;
                    Some((s.pixels as f64, ms))
                })
                .collect();
            ScalingExponent {
                name: name.clone(),
                exponent: log_log_slope(&points),
            }
        })
        .collect();
    let wall: Vec<(f64, f64)> = measured
        .iter()
        .map(|s| (s.pixels as f64, s.frame_wall_ms))
        .collect();
    exponents.push(ScalingExponent {
        name: "frame_wall".into(),
        exponent: log_log_slope(&wall),
    });
    print!("{:<18}", "pass");
    for s in &measured {
        print!(" {:>12}", format!("{}x{}", s.width, s.height));
    }
    println!(" {:>9}", "exponent");
    for (i, name) in names
        .iter()
        .chain(std::iter::once(&"frame_wall".to_string()))
        .enumerate()
    {
        print!("{name:<18}");
        for s in &measured {
            let ms = match name.as_str() {
                "frame_wall" => Some(s.frame_wall_ms),
                _ => s.passes.iter().find(|p| &p.0 == name).and_then(|p| p.1),
            };
            print!(" {:>12}", ms.map_or("-".into(), |v| format!("{v:.3}")));
        }
        let k = exponents[i].exponent;
        println!(" {:>9}", k.map_or("-".into(), |k| format!("{k:.2}")));
    }
    println!("exponent: the slope of ln(ms) against ln(pixels), least squares (1 = proportional)");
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

/// What `--without` removes from a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Feature {
    NormalMaps,
    EmissiveTextures,
    BaseColorTextures,
    /// Alpha MASK materials become opaque.
    AlphaMask,
    /// Double-sided materials become single-sided (back faces culled).
    DoubleSided,
    /// Point and spot lights (directional lights stay).
    LocalLights,
}

pub fn strip(scene: &mut Scene, feature: Feature) {
    for m in &mut scene.materials {
        match feature {
            Feature::NormalMaps => m.normal_texture = None,
            Feature::EmissiveTextures => m.emissive_texture = None,
            Feature::BaseColorTextures => m.base_color_texture = None,
            Feature::AlphaMask => m.alpha_cutoff = None,
            Feature::DoubleSided => m.double_sided = false,
            Feature::LocalLights => {}
        }
    }
    if feature == Feature::LocalLights {
        scene.lights.retain(|l| l.kind == LightKind::Directional);
    }
}

/// Frames rendered and discarded before a benchmark measures.
pub const WARMUP_FRAMES: usize = 5;

/// The stats of `frames` frames after [`WARMUP_FRAMES`], rendered with `config` and `params`,
/// and the wall-clock ms per measured frame (first submit to last completion, over
/// the frame count): with frames in flight it is the device's throughput, and it counts work
/// that timestamps miss (on lavapipe, compute dispatches run outside their timestamps).
pub fn measure_wall(
    context: &Context,
    scene: &Scene,
    config: Config,
    params: avance::frame::FrameParams,
    frames: usize,
) -> anyhow::Result<(Vec<FrameStats>, f64)> {
    measure_wall_along(context, scene, config, params, frames, None)
}

/// [`measure_wall`] with the camera on `path` (frame i at i/60 s).
pub fn measure_wall_along(
    context: &Context,
    scene: &Scene,
    config: Config,
    params: avance::frame::FrameParams,
    frames: usize,
    path: Option<&avance::scene::camera_path::CameraPath>,
) -> anyhow::Result<(Vec<FrameStats>, f64)> {
    let device = &context.device;
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params = params;
    let result = (|| -> anyhow::Result<(Vec<FrameStats>, f64)> {
        let mut stats = Vec::with_capacity(frames + WARMUP_FRAMES);
        // An animated scene plays at 60 frames per second of scene time, frame by frame.
        let mut frame = 0u32;
        let mut next = |renderer: &mut Renderer| {
            let time = frame as f32 / 60.0;
            renderer.animate(scene, time);
            if let Some(path) = path {
                super::render::follow(renderer, scene, path, time);
            }
            frame += 1;
            renderer.render(context)
        };
        for _ in 0..WARMUP_FRAMES {
            stats.extend(next(&mut renderer)?);
        }
        stats.extend(renderer.finish(device)?);
        let start = std::time::Instant::now();
        for _ in 0..frames {
            stats.extend(next(&mut renderer)?);
        }
        stats.extend(renderer.finish(device)?);
        let wall_ms = start.elapsed().as_secs_f64() * 1e3 / frames.max(1) as f64;
        Ok((stats.split_off(WARMUP_FRAMES), wall_ms))
    })();
    renderer.destroy(device)?;
    result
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
    if args.first_frame {
        return super::startup::first_frame(context, args, &scene);
    }
    let config = Config {
        baseline: args.baselines(),
        ..args.frame.config()
    };
    let params = args.frame.params();
    let path = args
        .camera_path
        .as_deref()
        .map(avance::scene::camera_path::CameraPath::load)
        .transpose()?;
    let (frames, wall_ms) =
        measure_wall_along(context, &scene, config, params, args.frames, path.as_ref())?;
    let cpu: Vec<f64> = frames.iter().map(|f| f.cpu_record_us).collect();
    let cpu_record_submit_us = report::summarize(&cpu);
    let mut passes = report::summarize_passes(&frames);
    report::add_copy_multiples(&mut passes);
    report::add_classic_multiples(&mut passes);
    let report = BenchReport {
        device: DeviceReport::new(context),
        settings: SettingsReport::new(&config, &params),
        scene: scene.path.display().to_string(),
        frames: frames.len(),
        warmup_frames: WARMUP_FRAMES,
        passes,
        cpu_record_fraction: cpu_record_submit_us.map(|s| s.median * 1e-3 / wall_ms),
        cpu_record_submit_us,
        frame_wall_ms: wall_ms,
        validation: context.validation_report(),
    };
    println!(
        "{} frames at {}×{} on {} ({})",
        report.frames, config.width, config.height, report.device.name, report.device.driver_info
    );
    print_passes(&report.passes);
    println!(
        "wall clock: {wall_ms:.3} ms per frame (frames in flight: {})",
        config.frames_in_flight
    );
    if let (Some(s), Some(f)) = (report.cpu_record_submit_us, report.cpu_record_fraction) {
        println!(
            "CPU record+submit: median {:.1} µs, p95 {:.1} µs ({:.2} % of the frame's wall time)",
            s.median,
            s.p95,
            f * 100.0
        );
    }
    if let Some(path) = &args.json {
        write_json(path, &report)?;
    }
    Ok(())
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
                    pass.name, s.median, s.p95, s.p99, ratio, classic, budget
                );
            }
            None => println!("{:<22} {:>11} {:>11} {:>11}", pass.name, "-", "-", "-"),
        }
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

/// The goal for a bandwidth-bound pass, in multiples of the copy baseline.
pub const COPY_GOAL: f64 = report::BANDWIDTH_BUDGET_COPIES;
