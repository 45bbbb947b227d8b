//! `avance sweep motion-blur`: the reconstruction filter at each (samples, tile) against the
//! average of sub-frame renders over the exposure ([`avance::sweep::motion_blur`]).

use std::path::{Path, PathBuf};

use clap::Args;

use avance::frame::{Config, FrameParams};
use avance::plot::{Series, Style};
use avance::scene::Scene;
use avance::sweep::motion_blur::{
    default_grid, sweep_exposure, sweep_motion_blur, sweep_pose, MotionBlurSweep, SWEEP_FPS,
};
use avance::vk::Context;

use super::{ms, plot_with_front, progress_bar, yes_no, FrameImages};

#[derive(Args)]
pub struct SweepMotionBlurArgs {
    /// glTF scene; the default scene when omitted. An animated scene plays its animation;
    /// another has its second draw slide and its camera turn.
    #[arg(long)]
    scene: Option<PathBuf>,
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 180)]
    height: u32,
    /// The exposure as a fraction of the frame interval.
    #[arg(long, default_value_t = 0.5)]
    shutter: f32,
    /// Sharp renders the reference averages over the exposure.
    #[arg(long, default_value_t = 128)]
    subframes: u32,
    #[arg(long)]
    json: Option<PathBuf>,
    /// RMSE against GPU ms, one point per row, and the Pareto front.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write the reference, the sharp frame and each row as PNGs (the frame's tone curve).
    #[arg(long)]
    images: Option<PathBuf>,
}

impl SweepMotionBlurArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }
}

pub fn motion_blur(
    args: &SweepMotionBlurArgs,
    scene: &Scene,
    context: &Context,
) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.width > 0 && args.height > 0,
        "--width and --height must be positive"
    );
    anyhow::ensure!(
        args.shutter > 0.0 && args.shutter <= 1.0,
        "--shutter {}: a fraction of the frame interval, in (0, 1]",
        args.shutter
    );
    anyhow::ensure!(args.subframes >= 1, "--subframes must be at least 1");
    let base = Config {
        width: args.width,
        height: args.height,
        ..Config::default()
    };
    let pose = sweep_pose(scene, args.width, args.height);
    let grid = default_grid();
    let bar = progress_bar(grid.len() + 2);
    bar.set_message("sub-frame reference");
    let mut images = FrameImages::new(
        args.images.as_deref(),
        FrameParams::default().tonemap,
        (args.width, args.height),
    )?;
    let sweep = sweep_motion_blur(
        context,
        scene,
        &base,
        &FrameParams::default(),
        &sweep_exposure(args.shutter),
        args.subframes,
        &grid,
        &pose,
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
        plot_motion_blur(path, &sweep)?;
    }
    Ok(())
}

fn print_table(sweep: &MotionBlurSweep) {
    println!(
        "{} at {}×{}: shutter {} of 1/{} s, reference {} sub-frames",
        sweep.scene, sweep.width, sweep.height, sweep.shutter, SWEEP_FPS, sweep.subframes
    );
    println!(
        "{:>8} {:>5} {:>8} {:>7} {:>7} {:>9}",
        "samples", "tile", "GPU ms", "RMSE", "FLIP", "beats off"
    );
    for r in &sweep.rows {
        let or_off = |v: Option<u32>| v.map_or("off".into(), |v| v.to_string());
        println!(
            "{:>8} {:>5} {:>8} {:>7.4} {:>7.4} {:>9}",
            or_off(r.samples),
            or_off(r.tile),
            ms(r.gpu_ms),
            r.rmse,
            r.flip_mean,
            yes_no(r.beats_off)
        );
    }
}

fn plot_motion_blur(path: &Path, sweep: &MotionBlurSweep) -> anyhow::Result<()> {
    let series = sweep
        .rows
        .iter()
        .filter_map(|r| {
            Some(Series {
                name: format!("{} samples, tile {}", r.samples?, r.tile?),
                points: vec![(r.gpu_ms?, r.rmse)],
                style: Style::Points,
            })
        })
        .collect();
    plot_with_front(
        path,
        series,
        "Motion blur: RMSE against the sub-frame average, against GPU time",
        ("motion blur GPU ms", "RMSE"),
    )
}
