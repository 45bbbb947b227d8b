//! `avance sweep dof`: the depth-of-field gather at each (samples, resolution) against the
//! lens it models, rendered as the average of pinhole frames over the aperture
//! ([`avance::sweep::dof`]).

use std::path::{Path, PathBuf};

use clap::Args;

use avance::frame::{Config, FrameParams};
use avance::plot::{Series, Style};
use avance::scene::Scene;
use avance::sweep::dof::{default_grid, default_lens, sweep_dof, DofSweep};
use avance::vk::Context;

use super::{ms, plot_with_front, progress_bar, yes_no, FrameImages};

#[derive(Args)]
pub struct SweepDofArgs {
    /// glTF scene; the default scene when omitted.
    #[arg(long)]
    scene: Option<PathBuf>,
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 180)]
    height: u32,
    /// The lens, F_MM,F_NUMBER,FOCUS_M; default 85 mm at f/1.4 focused on the scene's centre.
    #[arg(long, value_parser = crate::cli::args::parse_lens)]
    dof: Option<avance::passes::dof::Params>,
    /// Pinhole renders the reference averages over the aperture.
    #[arg(long, default_value_t = 256)]
    subframes: u32,
    /// Also render a reference of this many lens positions (more than --subframes) and give the
    /// reference's RMSE and FLIP against it: how far the reference has converged.
    #[arg(long)]
    convergence: Option<u32>,
    #[arg(long)]
    json: Option<PathBuf>,
    /// RMSE against GPU ms, one point per row, and the Pareto front.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write the reference, the pinhole frame and each row as PNGs (the frame's tone curve).
    #[arg(long)]
    images: Option<PathBuf>,
}

impl SweepDofArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }
}

pub fn dof(args: &SweepDofArgs, scene: &Scene, context: &Context) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.width > 0 && args.height > 0,
        "--width and --height must be positive"
    );
    anyhow::ensure!(args.subframes >= 1, "--subframes must be at least 1");
    if let Some(more) = args.convergence {
        // Both round up to a k × k grid with the same seed: compare what is rendered.
        let (fewer, more_rendered) = (
            avance::sweep::dof::lens_samples(args.subframes).len(),
            avance::sweep::dof::lens_samples(more).len(),
        );
        anyhow::ensure!(
            more_rendered > fewer,
            "--convergence {more}: must be more lens positions than --subframes {} (each \
             rounds up to a square: {more_rendered} against {fewer})",
            args.subframes
        );
    }
    let base = Config {
        width: args.width,
        height: args.height,
        ..Config::default()
    };
    let lens = default_lens(scene, args.width, args.height)?;
    let params = FrameParams {
        dof: args.dof.unwrap_or(lens),
        ..FrameParams::default()
    };
    params.dof.check()?;
    let grid = default_grid();
    let bar = progress_bar(grid.len() + 2);
    bar.set_message("lens-sampled reference");
    let mut images = FrameImages::new(
        args.images.as_deref(),
        params.tonemap,
        (args.width, args.height),
    )?;
    let sweep = sweep_dof(
        context,
        scene,
        &base,
        &params,
        (args.subframes, args.convergence),
        &grid,
        &mut |done, _| bar.set_position(done as u64),
        &mut |name, hdr| images.save(name, hdr),
    )?;
    images.finish()?;
    bar.finish_and_clear();
    print_table(&sweep);
    if let Some(path) = &args.json {
        crate::cli::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_dof(path, &sweep)?;
    }
    Ok(())
}

fn print_table(sweep: &DofSweep) {
    println!(
        "{} at {}×{}: {} mm f/{} focused at {:.2} m (aperture radius {:.4} units), reference {} \
         lens positions",
        sweep.scene,
        sweep.width,
        sweep.height,
        sweep.lens.focal_mm,
        sweep.lens.f_number,
        sweep.lens.focus_m,
        sweep.aperture,
        sweep.subframes
    );
    if let Some(c) = sweep.convergence {
        println!(
            "the reference against one of {} lens positions: RMSE {:.5}, FLIP {:.5}",
            c.subframes, c.rmse, c.flip_mean
        );
    }
    println!(
        "{:>8} {:>5} {:>8} {:>7} {:>7} {:>9}",
        "samples", "res", "GPU ms", "RMSE", "FLIP", "beats off"
    );
    for r in &sweep.rows {
        println!(
            "{:>8} {:>5} {:>8} {:>7.4} {:>7.4} {:>9}",
            r.samples.map_or("off".into(), |s| s.to_string()),
            r.resolution
                .map_or("-".into(), |r| format!("{r:?}").to_lowercase()),
            ms(r.gpu_ms),
            r.rmse,
            r.flip_mean,
            yes_no(r.beats_off)
        );
    }
}

fn plot_dof(path: &Path, sweep: &DofSweep) -> anyhow::Result<()> {
    let series = sweep
        .rows
        .iter()
        .filter_map(|r| {
            Some(Series {
                name: format!("{} samples, {:?}", r.samples?, r.resolution?).to_lowercase(),
                points: vec![(r.gpu_ms?, r.rmse)],
                style: Style::Points,
            })
        })
        .collect();
    plot_with_front(
        path,
        series,
        "Depth of field: RMSE against the lens-sampled average, against GPU time",
        ("DOF GPU ms", "RMSE"),
    )
}
