//! `avance sweep bloom`: each bloom setting against the exact convolution it approximates
//! ([`avance::sweep::bloom`]), at each resolution.

use std::path::PathBuf;

use clap::Args;

use avance::frame::{Config, FrameParams};
use avance::plot::{Series, Style};
use avance::scene::Scene;
use avance::sweep::bloom::{default_sizes, sweep_bloom, BloomGrid, BloomSweep};
use avance::vk::Context;

use super::{list, ms, plot_with_front, progress_bar};

#[derive(Args)]
pub struct SweepBloomArgs {
    /// glTF scene; the default scene when omitted.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// The largest resolution; the sweep also runs at half of it (`--resolutions` overrides).
    #[arg(long, default_value_t = 1280)]
    width: u32,
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Resolutions WxH, comma-separated (default: the size and its half).
    #[arg(long)]
    resolutions: Option<String>,
    /// Mip-chain depths of the mip rows, comma-separated.
    #[arg(long, default_value = "2,3,4,5,6,7")]
    levels: String,
    /// Gaussian σ (full-resolution pixels) of the course rows, comma-separated.
    #[arg(long, default_value = "2,4,8,16,32")]
    sigmas: String,
    #[arg(long)]
    json: Option<PathBuf>,
    /// FLIP against GPU ms, one series per method and resolution (a Pareto view).
    #[arg(long)]
    plot: Option<PathBuf>,
}

impl SweepBloomArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }
}

fn bloom_grid(args: &SweepBloomArgs) -> anyhow::Result<BloomGrid> {
    let size = |t: &str| {
        let (w, h) = t.split_once('x')?;
        let (w, h) = (w.parse::<u32>().ok()?, h.parse::<u32>().ok()?);
        (w > 0 && h > 0).then_some((w, h))
    };
    let sizes = match &args.resolutions {
        Some(text) => list(text, ',', "--resolutions", size)?,
        None => {
            anyhow::ensure!(
                args.width > 0 && args.height > 0,
                "--width and --height must be positive"
            );
            default_sizes(args.width, args.height)
        }
    };
    Ok(BloomGrid {
        sizes,
        levels: list(&args.levels, ',', "--levels", |t| {
            t.parse::<u32>().ok().filter(|&l| l > 0)
        })?,
        sigmas: list(&args.sigmas, ',', "--sigmas", |t| {
            t.parse::<f32>().ok().filter(|s| s.is_finite() && *s >= 0.0)
        })?,
    })
}

pub fn bloom(args: &SweepBloomArgs, scene: &Scene, context: &Context) -> anyhow::Result<()> {
    let grid = bloom_grid(args)?;
    let total = grid.sizes.len() * (grid.levels.len() + grid.sigmas.len());
    let bar = progress_bar(total);
    let sweep = sweep_bloom(
        context,
        scene,
        &Config::default(),
        &FrameParams::default(),
        &grid,
        &mut |done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
    print_table(&sweep);
    if let Some(path) = &args.json {
        crate::cli::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_bloom(path, &sweep, &grid.sizes)?;
    }
    Ok(())
}

fn print_table(sweep: &BloomSweep) {
    println!(
        "{}: bloom against the convolution it approximates",
        sweep.scene
    );
    println!(
        "{:>7} {:>10} {:>6} {:>6} {:>8} {:>10} {:>10} {:>7} {:>7}",
        "method", "size", "levels", "sigma", "GPU ms", "RMSE", "RMSE disp", "FLIP", "energy"
    );
    for r in &sweep.rows {
        println!(
            "{:>7} {:>10} {:>6} {:>6} {:>8} {:>10.5} {:>10.5} {:>7.4} {:>7.4}",
            r.method,
            format!("{}x{}", r.width, r.height),
            r.levels.map_or("-".into(), |l| l.to_string()),
            r.sigma.map_or("-".into(), |s| s.to_string()),
            ms(r.gpu_ms),
            r.rmse,
            r.rmse_display,
            r.flip_mean,
            r.energy_ratio
        );
    }
}

fn plot_bloom(
    path: &std::path::Path,
    sweep: &BloomSweep,
    sizes: &[(u32, u32)],
) -> anyhow::Result<()> {
    let mut series = Vec::new();
    for method in ["mip", "course"] {
        for &(w, h) in sizes {
            series.push(Series {
                name: format!("{method} {w}×{h}"),
                points: sweep
                    .rows
                    .iter()
                    .filter(|r| r.method == method && (r.width, r.height) == (w, h))
                    .filter_map(|r| Some((r.gpu_ms?, r.flip_mean)))
                    .collect(),
                style: Style::Points,
            });
        }
    }
    plot_with_front(
        path,
        series,
        "bloom: FLIP against the exact convolution, against GPU time",
        ("bloom passes GPU ms", "mean FLIP"),
    )
}
