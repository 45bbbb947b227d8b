//! `avance sweep god-rays`: the screen-space shafts at each sample count against ray-marched
//! single scattering, in the scene's own view where the sun is ahead of it, else facing the sun
//! ([`avance::sweep::god_rays`]).

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Args;

use avance::frame::{Config, FrameParams};
use avance::plot::{Series, Style};
use avance::scene::Scene;
use avance::sweep::god_rays::{
    default_configs, pictures, sweep_god_rays, GodRaysRow, GodRaysSweep,
};
use avance::vk::Context;

use super::{ms, plot_with_front, progress_bar, yes_no};

#[derive(Args)]
pub struct SweepGodRaysArgs {
    /// glTF scene (its key light must be directional); the default scene when omitted. The view
    /// faces the sun over the scene.
    #[arg(long)]
    scene: Option<PathBuf>,
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 180)]
    height: u32,
    /// Steps of the reference's march along each view ray.
    #[arg(long, default_value_t = 64)]
    steps: u32,
    #[arg(long)]
    json: Option<PathBuf>,
    /// Normalised RMSE against GPU ms, one point per row, and the Pareto front.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write the reference, the radial blur's and the march's shafts at their defaults (each
    /// divided by twice its mean, grey) as reference.png, radial.png and march.png.
    #[arg(long)]
    images: Option<PathBuf>,
}

impl SweepGodRaysArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }
}

pub fn god_rays(args: &SweepGodRaysArgs, scene: &Scene, context: &Context) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.width > 0 && args.height > 0,
        "--width and --height must be positive"
    );
    anyhow::ensure!(args.steps >= 1, "--steps must be at least 1");
    let base = Config {
        width: args.width,
        height: args.height,
        ..Config::default()
    };
    let configs = default_configs();
    let bar = progress_bar(configs.len() + 1);
    bar.set_message("ray-marched reference");
    let sweep: GodRaysSweep = sweep_god_rays(
        context,
        scene,
        &base,
        &FrameParams::default(),
        args.steps,
        &configs,
        &mut |done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
    print_table(&sweep);
    if let Some(dir) = &args.images {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let files = pictures(context, scene, &base, &FrameParams::default(), args.steps)?;
        for (file, picture) in files {
            let path = dir.join(file);
            picture
                .save(&path)
                .with_context(|| format!("writing {}", path.display()))?;
        }
    }
    if let Some(path) = &args.json {
        crate::cli::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_god_rays(path, &sweep)?;
    }
    Ok(())
}

fn print_table(sweep: &GodRaysSweep) {
    println!(
        "{} at {}×{}, the sun ahead; reference {} steps per ray",
        sweep.scene, sweep.width, sweep.height, sweep.steps
    );
    println!(
        "{:>7} {:>8} {:>5} {:>8} {:>9} {:>9} {:>11} {:>9}",
        "method", "samples", "res", "GPU ms", "norm RMSE", "norm FLIP", "correlation", "beats off"
    );
    println!(
        "{:>7} {:>8} {:>5} {:>8} {:>9.4} {:>9.4} {:>11} {:>9}",
        "off", "-", "-", "-", sweep.off.rmse, sweep.off.flip_mean, "-", "-"
    );
    for r in &sweep.rows {
        println!(
            "{:>7} {:>8} {:>5} {:>8} {:>9.4} {:>9.4} {:>11.4} {:>9}",
            method_name(r),
            r.samples,
            resolution_name(r),
            ms(r.gpu_ms),
            r.rmse,
            r.flip_mean,
            r.correlation,
            yes_no(r.beats_off)
        );
    }
}

fn plot_god_rays(path: &Path, sweep: &GodRaysSweep) -> anyhow::Result<()> {
    let series = sweep
        .rows
        .iter()
        .filter_map(|r| {
            Some(Series {
                name: format!(
                    "{} {} samples, {}",
                    method_name(r),
                    r.samples,
                    resolution_name(r)
                ),
                points: vec![(r.gpu_ms?, r.rmse)],
                style: Style::Points,
            })
        })
        .collect();
    plot_with_front(
        path,
        series,
        "God rays: normalised RMSE against ray-marched single scattering",
        ("god-ray GPU ms", "RMSE of the mean-normalised shafts"),
    )
}

fn method_name(row: &GodRaysRow) -> &'static str {
    match row.method {
        avance::passes::god_rays::Method::Radial => "radial",
        avance::passes::god_rays::Method::March => "march",
    }
}

fn resolution_name(row: &GodRaysRow) -> &'static str {
    match row.resolution {
        avance::passes::god_rays::Resolution::Full => "full",
        avance::passes::god_rays::Resolution::Half => "half",
    }
}
