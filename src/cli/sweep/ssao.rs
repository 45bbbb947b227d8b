//! `avance sweep ssao`: every estimator × samples × noise × blur × resolution against the
//! ray-traced ambient occlusion ([`avance::sweep::ssao`]), the Pareto front and the goal.

use std::path::PathBuf;

use clap::Args;

use avance::frame::{Config, FrameParams};
use avance::passes::ssao::{self, Blur, Method, Resolution};
use avance::plot::{Series, Style};
use avance::reference::ao::DEFAULT_RAYS;
use avance::scene::Scene;
use avance::sweep::ssao::{sweep_ssao, AoPictures, SsaoGrid, SsaoRow, SsaoSweep};
use avance::vk::Context;

use super::{list, ms, plot_with_front, progress_bar, yes_no, ImageFiles};

#[derive(Args)]
pub struct SweepSsaoArgs {
    /// glTF scene; the default scene when omitted.
    #[arg(long)]
    scene: Option<PathBuf>,
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 180)]
    height: u32,
    /// Estimators, comma-separated: crysis, hemisphere, horizon.
    #[arg(long, default_value = "crysis,hemisphere,horizon")]
    methods: String,
    /// Depth taps per pixel, comma-separated.
    #[arg(long, default_value = "4,8,16,32,64")]
    samples: String,
    /// Rotation noise, comma-separated: on, off.
    #[arg(long, default_value = "on,off")]
    noise: String,
    /// Blurs, comma-separated: none, box, bilateral.
    #[arg(long, default_value = "none,box,bilateral")]
    blurs: String,
    /// Resolutions, comma-separated: full, half.
    #[arg(long, default_value = "full,half")]
    resolutions: String,
    /// Occlusion radius, world units (the truth's too).
    #[arg(long, default_value_t = ssao::DEFAULT_RADIUS)]
    radius: f32,
    /// Rays per pixel of the ray-traced truth.
    #[arg(long, default_value_t = DEFAULT_RAYS)]
    rays: u32,
    #[arg(long)]
    json: Option<PathBuf>,
    /// RMSE against GPU ms, one series per estimator, and the Pareto front.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write the truth and every row's AO as grey PNGs into this folder (255 open; background
    /// black), and the truth's difference to each row as ROW-error.png (grey 128 = exact).
    #[arg(long)]
    images: Option<PathBuf>,
}

impl SweepSsaoArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }
}

fn ssao_grid(args: &SweepSsaoArgs) -> anyhow::Result<SsaoGrid> {
    use clap::ValueEnum;
    fn value<T: ValueEnum>(t: &str) -> Option<T> {
        T::from_str(t, true).ok()
    }
    Ok(SsaoGrid {
        methods: list(&args.methods, ',', "--methods", value::<Method>)?,
        samples: list(&args.samples, ',', "--samples", |t| {
            t.parse::<u32>()
                .ok()
                .filter(|&n| (1..=ssao::MAX_SAMPLES).contains(&n))
        })?,
        noise: list(&args.noise, ',', "--noise", |t| match t {
            "on" => Some(true),
            "off" => Some(false),
            _ => None,
        })?,
        blurs: list(&args.blurs, ',', "--blurs", value::<Blur>)?,
        resolutions: list(&args.resolutions, ',', "--resolutions", value::<Resolution>)?,
        rays: args.rays.max(1),
    })
}

fn ssao_row_label(r: &SsaoRow) -> String {
    format!(
        "{} {} noise {} blur {} {}",
        r.method,
        r.samples,
        if r.noise { "on" } else { "off" },
        r.blur,
        r.resolution
    )
}

pub fn ssao(args: &SweepSsaoArgs, scene: &Scene, context: &Context) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.width > 0 && args.height > 0,
        "--width and --height must be positive"
    );
    anyhow::ensure!(
        args.radius.is_finite() && args.radius > 0.0,
        "--radius {}: the occlusion radius must be positive",
        args.radius
    );
    let grid = ssao_grid(args)?;
    let bar = progress_bar(grid.len());
    let base = Config {
        width: args.width,
        height: args.height,
        ..Config::default()
    };
    let mut params = FrameParams::default();
    params.ssao.radius = args.radius;
    bar.set_message("ray tracing the truth");
    let mut files = ImageFiles::new(args.images.as_deref())?;
    let mut pictures = AoPictures::new(args.width, args.height);
    let mut images = |name: &str, values: &[Option<f32>]| {
        if !files.wanted() {
            return;
        }
        for (file, picture) in pictures.of(name, values) {
            files.save(&file, |path| picture.save(path));
        }
    };
    let sweep = sweep_ssao(
        context,
        scene,
        &base,
        &params,
        &grid,
        &mut |done, _| bar.set_position(done as u64),
        &mut images,
    )?;
    files.finish()?;
    bar.finish_and_clear();
    print_table(&sweep);
    print_front_and_goal(&sweep);
    if let Some(path) = &args.json {
        crate::cli::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_ssao(path, &sweep)?;
    }
    Ok(())
}

/// The sweep's heading, the off row and every row.
fn print_table(sweep: &SsaoSweep) {
    println!(
        "{} at {}×{}: {} pixels, R = {}, truth {} rays/pixel",
        sweep.scene, sweep.width, sweep.height, sweep.pixels, sweep.radius, sweep.rays
    );
    println!(
        "{:>10} {:>7} {:>5} {:>9} {:>5} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>9}",
        "method",
        "samples",
        "noise",
        "blur",
        "res",
        "GPU ms",
        "prepass",
        "RMSE",
        "MAE",
        "bias",
        "banding",
        "beats off"
    );
    println!(
        "{:>10} {:>7} {:>5} {:>9} {:>5} {:>8} {:>8} {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>9}",
        "off",
        "-",
        "-",
        "-",
        "-",
        "-",
        "-",
        sweep.off.rmse,
        sweep.off.mae,
        sweep.off.bias,
        sweep.off.banding,
        "-"
    );
    for r in &sweep.rows {
        println!(
            "{:>10} {:>7} {:>5} {:>9} {:>5} {:>8} {:>8} {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>9}",
            r.method,
            r.samples,
            if r.noise { "on" } else { "off" },
            r.blur,
            r.resolution,
            ms(r.gpu_ms),
            ms(r.prepass_ms),
            r.rmse,
            r.mae,
            r.bias,
            r.banding,
            yes_no(r.beats_off)
        );
    }
}

/// The Pareto front's rows and whether the goal is met.
fn print_front_and_goal(sweep: &SsaoSweep) {
    println!("Pareto front (GPU ms, RMSE):");
    for r in &sweep.pareto {
        println!("  {:>8} {:.4}  {}", ms(r.gpu_ms), r.rmse, ssao_row_label(r));
    }
    let goal = &sweep.goal;
    match (&goal.classic, &goal.winner) {
        (Some(c), Some(w)) => println!(
            "goal (≤ 16 samples, RMSE ≤ the classic 64-sample hemisphere's {:.4} at {} ms): {} \
             — {} at {} ms, RMSE {:.4}",
            c.rmse,
            ms(c.gpu_ms),
            if goal.met { "met" } else { "not met" },
            ssao_row_label(w),
            ms(w.gpu_ms),
            w.rmse
        ),
        (Some(c), None) => println!(
            "goal not met: no ≤ 16-sample row reaches the classic's RMSE {:.4}",
            c.rmse
        ),
        _ => println!("goal: the grid lacks the classic row (hemisphere 64, noise on, box, full)"),
    }
}

fn plot_ssao(path: &std::path::Path, sweep: &SsaoSweep) -> anyhow::Result<()> {
    let mut series = Vec::new();
    for method in ["crysis", "hemisphere", "horizon"] {
        let points: Vec<(f64, f64)> = sweep
            .rows
            .iter()
            .filter(|r| r.method == method)
            .filter_map(|r| Some((r.gpu_ms?, r.rmse)))
            .collect();
        if !points.is_empty() {
            series.push(Series {
                name: method.into(),
                points,
                style: Style::Points,
            });
        }
    }
    plot_with_front(
        path,
        series,
        "SSAO: RMSE against ray-traced AO, against GPU time",
        ("ssao + ssao_blur GPU ms", "RMSE"),
    )
}
