//! `avance sweep shadows`: error against GPU time over shadow-map settings, with a progress bar.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use avance::frame::{Config, DepthBias, FrameParams, ShadowFilter};
use avance::plot::{self, Axis, Panel, Series, Style};
use avance::scene::Scene;
use avance::sweep::{sweep_shadows, ShadowGrid, ShadowSweep};
use avance::vk::Context;

#[derive(Args)]
pub struct SweepShadowArgs {
    /// glTF scene; the default scene when omitted.
    #[arg(long)]
    scene: Option<PathBuf>,
    #[arg(long, default_value_t = 1280)]
    width: u32,
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Shadow map sizes, comma-separated.
    #[arg(long, default_value = "512,1024,2048")]
    sizes: String,
    /// Depth biases CONSTANT,SLOPE separated by semicolons.
    #[arg(long, default_value = "0,0;0,1;0,1.5;0,3;500,1.5;0,16")]
    biases: String,
    /// Normal offsets in texels, comma-separated.
    #[arg(long, default_value = "0,1,2")]
    normal_offsets: String,
    /// Filters, comma-separated: none, 3x3, 5x5, poisson16.
    #[arg(long, default_value = "none,3x3,5x5,poisson16")]
    pcf: String,
    /// Receiver-plane depth bias for every row.
    #[arg(long)]
    receiver_plane: bool,
    #[arg(long)]
    json: Option<PathBuf>,
    /// Error against GPU ms, one colour per size (a Pareto view).
    #[arg(long)]
    plot: Option<PathBuf>,
}

impl SweepShadowArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }
}

fn list<T>(
    text: &str,
    separator: char,
    what: &str,
    parse: impl Fn(&str) -> Option<T>,
) -> anyhow::Result<Vec<T>> {
    let values: Vec<T> = text
        .split(separator)
        .map(|item| parse(item.trim()).with_context(|| format!("{what}: '{item}' is not valid")))
        .collect::<anyhow::Result<_>>()?;
    anyhow::ensure!(!values.is_empty(), "{what}: the list is empty");
    Ok(values)
}

fn grid_of(args: &SweepShadowArgs) -> anyhow::Result<ShadowGrid> {
    let finite = |t: &str| t.parse::<f32>().ok().filter(|v| v.is_finite());
    Ok(ShadowGrid {
        sizes: list(&args.sizes, ',', "--sizes", |t| {
            t.parse::<u32>().ok().filter(|&s| s > 0)
        })?,
        biases: list(&args.biases, ';', "--biases", |t| {
            let (c, s) = t.split_once(',')?;
            Some(DepthBias {
                constant: finite(c)?,
                slope: finite(s)?,
            })
        })?,
        normal_offsets: list(&args.normal_offsets, ',', "--normal-offsets", finite)?,
        filters: list(&args.pcf, ',', "--pcf", |t| {
            ShadowFilter::ALL.into_iter().find(|f| f.name() == t)
        })?,
        receiver_plane: args.receiver_plane,
    })
}

pub fn shadows(args: &SweepShadowArgs, scene: &Scene, context: &Context) -> anyhow::Result<()> {
    let grid = grid_of(args)?;
    let config = Config {
        width: args.width,
        height: args.height,
        ..Config::default()
    };
    let total =
        grid.sizes.len() * grid.biases.len() * grid.normal_offsets.len() * grid.filters.len();
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} rows, {elapsed} (eta {eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let sweep = sweep_shadows(
        context,
        scene,
        &config,
        &FrameParams::default(),
        &grid,
        &mut |done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
    print_table(&sweep);
    if let Some(path) = &args.json {
        super::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_sweep(path, &sweep, &grid.sizes)?;
    }
    Ok(())
}

fn ms(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}"))
}

fn print_table(sweep: &ShadowSweep) {
    println!(
        "{} at {}×{}: {} receivers, {} truly shadowed",
        sweep.scene, sweep.width, sweep.height, sweep.receivers, sweep.truly_shadowed
    );
    println!(
        "{:>5} {:>8} {:>6} {:>6} {:>9} {:>8} {:>7} {:>7} {:>7} {:>7}",
        "size",
        "constant",
        "slope",
        "offset",
        "filter",
        "GPU ms",
        "acne%",
        "leak%",
        "wrong%",
        "FLIP"
    );
    for r in &sweep.rows {
        println!(
            "{:>5} {:>8} {:>6} {:>6} {:>9} {:>8} {:>7.3} {:>7.3} {:>7.3} {:>7.4}",
            r.size,
            r.bias_constant,
            r.bias_slope,
            r.normal_offset,
            r.filter,
            ms(r.gpu_ms),
            r.acne_pct,
            r.leak_pct,
            r.misclassified_pct,
            r.flip_mean
        );
    }
    println!("best per size (lowest misclassified %):");
    for r in &sweep.best {
        println!(
            "  {}: bias {},{} offset {} {} → {:.3} % wrong, FLIP {:.4}, {} ms",
            r.size,
            r.bias_constant,
            r.bias_slope,
            r.normal_offset,
            r.filter,
            r.misclassified_pct,
            r.flip_mean,
            ms(r.gpu_ms)
        );
    }
}

fn plot_sweep(path: &std::path::Path, sweep: &ShadowSweep, sizes: &[u32]) -> anyhow::Result<()> {
    let series: Vec<Series> = sizes
        .iter()
        .map(|&size| Series {
            name: format!("{size}²"),
            points: sweep
                .rows
                .iter()
                .filter(|r| r.size == size)
                .filter_map(|r| Some((r.gpu_ms?, r.misclassified_pct.max(1e-3))))
                .collect(),
            style: Style::Points,
        })
        .collect();
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .collect();
    anyhow::ensure!(
        !all.is_empty(),
        "--plot: no row has a GPU time (device without timestamps)"
    );
    let (x0, x1) = all.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.0), hi.max(p.0))
    });
    let y1 = all.iter().fold(0.0f64, |hi, p| hi.max(p.1));
    plot::panels(
        path,
        &[Panel {
            title: "shadow maps: misclassified receivers against GPU time",
            x_label: "shadow + forward GPU ms",
            y_label: "misclassified %",
            x: Axis::Linear(x0 * 0.95, x1 * 1.05),
            y: (0.0, y1 * 1.05),
            series: &series,
        }],
    )?;
    println!("wrote {}", path.display());
    Ok(())
}
