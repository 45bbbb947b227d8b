//! `avance sweep aa`: each anti-aliasing method the device supports against a supersampled
//! reference ([`avance::sweep::aa`]).

use std::path::PathBuf;

use clap::Args;

use avance::frame::{Config, FrameParams};
use avance::plot::{Series, Style};
use avance::scene::Scene;
use avance::sweep::aa::{self as aa_sweep, sweep_aa, AaSweep};
use avance::vk::Context;

use super::{ms, plot_with_front, progress_bar, yes_no};

#[derive(Args)]
pub struct SweepAaArgs {
    /// glTF scene; the default scene when omitted.
    #[arg(long)]
    scene: Option<PathBuf>,
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 180)]
    height: u32,
    #[arg(long)]
    json: Option<PathBuf>,
    /// Edge RMSE against GPU ms, one point per method, and the Pareto front.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// TAA's blend (the current frame's weight) for every TAA row.
    #[arg(long, default_value_t = avance::passes::taa::Params::default().blend,
          value_parser = crate::cli::args::finite_f32)]
    taa_blend: f32,
    /// TAA's variance-clip width in standard deviations for every TAA row.
    #[arg(long, default_value_t = avance::passes::taa::Params::default().clip_gamma,
          value_parser = crate::cli::args::finite_f32)]
    taa_gamma: f32,
    /// TAA's disocclusion test: the relative change of depth past which the history is dropped.
    #[arg(long, default_value_t = avance::passes::taa::Params::default().depth_tolerance,
          value_parser = crate::cli::args::finite_f32)]
    taa_depth_tolerance: f32,
    /// TAA's still accumulation (frames averaged with equal weights while nothing moves) for
    /// every TAA row.
    #[arg(long, default_value_t = avance::passes::taa::Params::default().still_samples,
          value_parser = crate::cli::args::finite_f32)]
    taa_still_samples: f32,
}

impl SweepAaArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }
}

fn aa_row_label(r: &aa_sweep::AaRow) -> String {
    r.label.clone()
}

pub fn aa(args: &SweepAaArgs, scene: &Scene, context: &Context) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.width > 0 && args.height > 0,
        "--width and --height must be positive"
    );
    let methods = aa_sweep::device_methods(&context.device);
    let bar = progress_bar(methods.len() + aa_sweep::REFERENCE_STEPS);
    let base = Config {
        width: args.width,
        height: args.height,
        ..Config::default()
    };
    anyhow::ensure!(
        args.taa_blend > 0.0 && args.taa_blend <= 1.0,
        "--taa-blend {}: must be in (0, 1]",
        args.taa_blend
    );
    anyhow::ensure!(
        args.taa_depth_tolerance > 0.0,
        "--taa-depth-tolerance {}: must be positive",
        args.taa_depth_tolerance
    );
    anyhow::ensure!(
        args.taa_gamma > 0.0,
        "--taa-gamma {}: must be positive",
        args.taa_gamma
    );
    anyhow::ensure!(
        args.taa_still_samples >= 1.0,
        "--taa-still-samples {}: at least 1 frame",
        args.taa_still_samples
    );
    let mut params = FrameParams::default();
    params.taa.blend = args.taa_blend;
    params.taa.clip_gamma = args.taa_gamma;
    params.taa.depth_tolerance = args.taa_depth_tolerance;
    params.taa.still_samples = args.taa_still_samples;
    bar.set_message("supersampled references");
    let sweep = sweep_aa(context, scene, &base, &params, &methods, &mut |done, _| {
        bar.set_position(done as u64)
    })?;
    bar.finish_and_clear();
    print_table(&sweep);
    if let Some(path) = &args.json {
        crate::cli::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_aa(path, &sweep)?;
    }
    Ok(())
}

fn print_table(sweep: &AaSweep) {
    println!(
        "{} at {}×{}: reference {}×{} samples per pixel, {} edge pixels; {} moves ({} pixels \
         left or entered)",
        sweep.scene,
        sweep.width,
        sweep.height,
        sweep.supersample,
        sweep.supersample,
        sweep.edge_pixels,
        sweep.moving,
        sweep.ghost_pixels
    );
    println!(
        "{:>22} {:>8} {:>8} {:>7} {:>7} {:>9} {:>9} {:>9} {:>8} {:>7} {:>9}",
        "method",
        "GPU ms",
        "+ms",
        "RMSE",
        "FLIP",
        "edge RMSE",
        "edge FLIP",
        "stability",
        "ghosting",
        "pan",
        "beats off"
    );
    for r in &sweep.rows {
        println!(
            "{:>22} {:>8} {:>8} {:>7.4} {:>7.4} {:>9.4} {:>9.4} {:>9.3} {:>8.4} {:>7.4} {:>9}",
            aa_row_label(r),
            ms(r.gpu_ms),
            ms(r.extra_ms),
            r.rmse,
            r.flip_mean,
            r.edge_rmse,
            r.edge_flip,
            r.stability,
            r.ghosting_rmse,
            r.pan_rmse,
            r.beats_off.map_or("-", yes_no)
        );
    }
}

fn plot_aa(path: &std::path::Path, sweep: &AaSweep) -> anyhow::Result<()> {
    let series = sweep
        .rows
        .iter()
        .filter_map(|r| {
            Some(Series {
                name: aa_row_label(r),
                points: vec![(r.gpu_ms?, r.edge_rmse)],
                style: Style::Points,
            })
        })
        .collect();
    plot_with_front(
        path,
        series,
        "Anti-aliasing: edge RMSE against a 16-sample supersampled reference",
        ("frame GPU ms", "edge RMSE"),
    )
}
