//! `avance sweep shadows`: every map size × depth bias × normal offset × filter against the
//! ray-traced truth ([`avance::sweep::sweep_shadows`]), or the render defaults alone; the
//! defaults' classification map.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use avance::frame::{Config, DepthBias, FrameParams, ShadowFilter};
use avance::plot::{self, Axis, Panel, Series, Style};
use avance::scene::Scene;
use avance::sweep::{classification_image, sweep_shadows, ShadowGrid, ShadowSweep};
use avance::vk::Context;

use super::{list, ms, progress_bar, yes_no};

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
    /// Evaluate the render defaults alone (map size, bias, normal offset, filter): one row;
    /// the grid flags are ignored.
    #[arg(long)]
    at_defaults: bool,
    /// For a one-row sweep (--at-defaults, or one value per list): write its classification as
    /// a PNG (lit white, shadowed grey, acne inside lit regions red, at boundaries yellow, leaks
    /// blue, no receiver black).
    #[arg(long)]
    map: Option<PathBuf>,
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

fn grid_of(args: &SweepShadowArgs) -> anyhow::Result<ShadowGrid> {
    if args.at_defaults {
        return Ok(ShadowGrid::at_defaults());
    }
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
    let total = grid.len();
    let bar = progress_bar(total);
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
    if let Some(path) = &args.map {
        anyhow::ensure!(
            total == 1,
            "--map draws one row: use --at-defaults or one value per list"
        );
        let (config, params) = grid
            .first_row(&config)
            .context("--map: the grid has no row")?;
        let map = classification_image(context, scene, &config, &params)?;
        map.save(path)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &args.json {
        crate::cli::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_sweep(path, &sweep, &grid.sizes)?;
    }
    Ok(())
}

fn print_table(sweep: &ShadowSweep) {
    println!(
        "{} at {}×{}: {} receivers, {} truly shadowed",
        sweep.scene, sweep.width, sweep.height, sweep.receivers, sweep.truly_shadowed
    );
    println!(
        "{:>5} {:>8} {:>6} {:>6} {:>9} {:>8} {:>7} {:>7} {:>7} {:>7} {:>6} {:>8} {:>6} {:>6} {:>6} {:>9}",
        "size",
        "constant",
        "slope",
        "offset",
        "filter",
        "GPU ms",
        "acne%",
        "leak%",
        "wrong%",
        "FLIP",
        "specks",
        "clusters",
        "raw",
        "leaks",
        "edges",
        "beats off"
    );
    for r in &sweep.rows {
        println!(
            "{:>5} {:>8} {:>6} {:>6} {:>9} {:>8} {:>7.3} {:>7.3} {:>7.3} {:>7.4} {:>6} {:>8} {:>6} {:>6} {:>6} {:>9}",
            r.size,
            r.bias_constant,
            r.bias_slope,
            r.normal_offset,
            r.filter,
            ms(r.gpu_ms),
            r.acne_pct,
            r.leak_pct,
            r.misclassified_pct,
            r.flip_mean,
            r.acne_pixels,
            r.acne_clusters,
            r.acne_pixels_raw,
            r.leak_pixels,
            r.edge_pixels,
            r.beats_off.map_or("-", yes_no)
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
