//! `avance bench`: N frames with two in flight, per-pass GPU ms (median, p95) and CPU
//! record+submit µs per frame. A benchmark, never a test.

use std::path::PathBuf;

use clap::Args;

use avance::frame::{Baseline, Config, FrameStats, Renderer};
use avance::report::{self, BenchReport, DeviceReport, SettingsReport};
use avance::scene::{LightKind, Scene};
use avance::vk::Context;

use super::args::FrameArgs;
use super::{load_scene, write_json};

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    #[arg(long, default_value_t = 100)]
    pub frames: usize,
    /// Also time a pass that measures the device: `copy` copies the HDR target into a same-size
    /// image (the `copy` pass), the yardstick bandwidth-bound passes are stated against.
    #[arg(long, value_enum)]
    pub baseline: Option<Baseline>,
    /// Remove a feature from the loaded scene before rendering (repeatable), to time what it
    /// costs against the same scene with it.
    #[arg(long, value_enum)]
    pub without: Vec<Feature>,
    #[arg(long)]
    pub json: Option<PathBuf>,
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
    let device = &context.device;
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params = params;
    let result = (|| -> anyhow::Result<(Vec<FrameStats>, f64)> {
        let mut stats = Vec::with_capacity(frames + WARMUP_FRAMES);
        for _ in 0..WARMUP_FRAMES {
            stats.extend(renderer.render(context)?);
        }
        stats.extend(renderer.finish(device)?);
        let start = std::time::Instant::now();
        for _ in 0..frames {
            stats.extend(renderer.render(context)?);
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
    let config = Config {
        baseline: args.baseline,
        ..args.frame.config()
    };
    let params = args.frame.params();
    let (frames, wall_ms) = measure_wall(context, &scene, config, params, args.frames)?;
    let cpu: Vec<f64> = frames.iter().map(|f| f.cpu_record_us).collect();
    let report = BenchReport {
        device: DeviceReport::new(context),
        settings: SettingsReport::new(&config, &params),
        scene: scene.path.display().to_string(),
        frames: frames.len(),
        warmup_frames: WARMUP_FRAMES,
        passes: report::summarize_passes(&frames),
        cpu_record_submit_us: report::summarize(&cpu),
        frame_wall_ms: wall_ms,
        validation: context.validation_report(),
    };
    println!(
        "{} frames at {}×{} on {} ({})",
        report.frames, config.width, config.height, report.device.name, report.device.driver_info
    );
    let copy = report
        .passes
        .iter()
        .find(|p| p.name == "copy")
        .and_then(|p| p.gpu_ms)
        .map(|s| s.median);
    println!(
        "{:<18} {:>12} {:>12} {:>10}",
        "pass", "median ms", "p95 ms", "× copy"
    );
    for pass in &report.passes {
        match pass.gpu_ms {
            Some(s) => {
                let ratio = copy.map_or(String::new(), |c| format!("{:.2}", s.median / c));
                println!(
                    "{:<18} {:>12.3} {:>12.3} {:>10}",
                    pass.name, s.median, s.p95, ratio
                );
            }
            None => println!("{:<18} {:>12} {:>12}", pass.name, "-", "-"),
        }
    }
    println!(
        "wall clock: {wall_ms:.3} ms per frame (frames in flight: {})",
        config.frames_in_flight
    );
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
