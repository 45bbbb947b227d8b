//! `avance sweep shadows`, `avance sweep bloom` and `avance sweep ssao`: error against GPU time over settings, with a
//! progress bar, a table, JSON rows and a Pareto plot.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use avance::frame::{Config, DepthBias, FrameParams, ShadowFilter};
use avance::passes::shadow;
use avance::passes::ssao::{self, Blur, Method, Resolution};
use avance::plot::{self, Axis, Panel, Series, Style};
use avance::reference::ao::DEFAULT_RAYS;
use avance::scene::Scene;
use avance::sweep::aa::{self as aa_sweep, sweep_aa, AaSweep};
use avance::sweep::bloom::{sweep_bloom, BloomGrid, BloomSweep};
use avance::sweep::ssao::{sweep_ssao, SsaoGrid, SsaoRow, SsaoSweep};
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
    if args.at_defaults {
        let p = shadow::Params::default();
        return Ok(ShadowGrid {
            sizes: vec![shadow::Config::default().size],
            biases: vec![p.bias],
            normal_offsets: vec![p.normal_offset],
            filters: vec![p.filter],
            receiver_plane: p.receiver_plane,
        });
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
    let total =
        grid.sizes.len() * grid.biases.len() * grid.normal_offsets.len() * grid.filters.len();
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
        let params = shadow::Params {
            bias: grid.biases[0],
            normal_offset: grid.normal_offsets[0],
            filter: grid.filters[0],
            receiver_plane: grid.receiver_plane,
        };
        let config = Config {
            shadows: Some(shadow::Config {
                size: grid.sizes[0],
                ..config.shadows.unwrap_or_default()
            }),
            ..config
        };
        write_map(context, scene, &config, &params, path)?;
    }
    if let Some(path) = &args.json {
        super::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_sweep(path, &sweep, &grid.sizes)?;
    }
    Ok(())
}

/// A sweep's progress bar over `total` rows.
fn progress_bar(total: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} rows, {elapsed} (eta {eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

fn ms(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}"))
}

/// The defaults' classification map of `scene` under `base` (see `--map`).
fn write_map(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &shadow::Params,
    path: &std::path::Path,
) -> anyhow::Result<()> {
    let config = Config {
        analysis: true,
        frames_in_flight: 1,
        ..*base
    };
    let mut renderer = avance::frame::Renderer::new(context, scene, config)?;
    renderer.params.shadows = *params;
    let analysis = renderer
        .render(context)
        .and_then(|_| renderer.finish(&context.device))
        .and_then(|_| renderer.read_analysis(&context.device));
    renderer.destroy(&context.device)?;
    let analysis = analysis?.expect("created with analysis");
    let truth = avance::sweep::Truth::new(scene, &analysis)?;
    let width = base.width as usize;
    let pixels =
        avance::reference::shadows::classification_map(&truth.visibility, &analysis, width);
    image::RgbImage::from_raw(base.width, base.height, pixels)
        .expect("one pixel per receiver")
        .save(path)
        .with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {}", path.display());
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
            vec![
                (args.width, args.height),
                (args.width.div_ceil(2), args.height.div_ceil(2)),
            ]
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
    if let Some(path) = &args.json {
        super::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_bloom(path, &sweep, &grid.sizes)?;
    }
    Ok(())
}

/// The points no other point beats on both cost (x) and error (y), by increasing cost.
fn pareto_front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in sorted {
        if front.last().is_none_or(|last| p.1 < last.1) {
            front.push(p);
        }
    }
    front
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

/// Plots `series` (error against GPU ms) with their Pareto front, both axes from 0.
fn plot_with_front(
    path: &std::path::Path,
    mut series: Vec<Series>,
    title: &str,
    (x_label, y_label): (&str, &str),
) -> anyhow::Result<()> {
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .collect();
    anyhow::ensure!(
        !all.is_empty(),
        "--plot: no row has a GPU time (device without timestamps)"
    );
    series.push(Series {
        name: "Pareto front".into(),
        points: pareto_front(&all),
        style: Style::Line,
    });
    let x1 = all.iter().fold(0.0f64, |hi, p| hi.max(p.0));
    let y1 = all.iter().fold(0.0f64, |hi, p| hi.max(p.1));
    plot::panels(
        path,
        &[Panel {
            title,
            x_label,
            y_label,
            x: Axis::Linear(0.0, x1 * 1.05),
            y: (0.0, y1 * 1.05),
            series: &series,
        }],
    )?;
    println!("wrote {}", path.display());
    Ok(())
}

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
    if let Some(dir) = &args.images {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let (w, h) = (args.width, args.height);
    let mut truth: Option<Vec<Option<f32>>> = None;
    let mut failed: Option<anyhow::Error> = None;
    let mut images = |name: &str, values: &[Option<f32>]| {
        let Some(dir) = &args.images else { return };
        let grey = |v: Option<f32>| v.map_or(0, |v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
        let mut write = |file: String, pixels: Vec<u8>| {
            let path = dir.join(file);
            let saved = image::GrayImage::from_raw(w, h, pixels)
                .expect("one value per pixel")
                .save(&path)
                .with_context(|| format!("writing {}", path.display()));
            if let Err(e) = saved {
                failed.get_or_insert(e);
            }
        };
        write(
            format!("{name}.png"),
            values.iter().map(|&v| grey(v)).collect(),
        );
        match &truth {
            None => truth = Some(values.to_vec()),
            Some(t) => {
                // Twice the difference around mid-grey: darker where SSAO occludes too much.
                let diff = t
                    .iter()
                    .zip(values)
                    .map(|(t, v)| match (t, v) {
                        (Some(t), Some(v)) => {
                            ((v - t) * 2.0 * 127.5 + 127.5).clamp(0.0, 255.0) as u8
                        }
                        _ => 128,
                    })
                    .collect();
                write(format!("{name}-error.png"), diff);
            }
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
    if let Some(e) = failed {
        return Err(e);
    }
    bar.finish_and_clear();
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
    if let Some(path) = &args.json {
        super::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_ssao(path, &sweep)?;
    }
    Ok(())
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
    let methods = aa_sweep::default_methods(&avance::frame::supported_msaa(&context.device));
    let bar = progress_bar(methods.len() + 3);
    let base = Config {
        width: args.width,
        height: args.height,
        ..Config::default()
    };
    bar.set_message("supersampled references");
    let sweep = sweep_aa(
        context,
        scene,
        &base,
        &FrameParams::default(),
        &methods,
        &mut |done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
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
    if let Some(path) = &args.json {
        super::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        plot_aa(path, &sweep)?;
    }
    Ok(())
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

/// Frames per second of the sweep's scene time (the velocity is the motion over 1/30 s).
const SWEEP_FPS: f32 = 30.0;

pub fn motion_blur(
    args: &SweepMotionBlurArgs,
    scene: &Scene,
    context: &Context,
) -> anyhow::Result<()> {
    use avance::sweep::motion_blur::{sweep_motion_blur, Exposure};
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
    let aspect = args.width as f32 / args.height as f32;
    let start = avance::scene::camera::fit(scene.camera.as_ref(), &scene.bounds, aspect);
    let moving = aa_sweep::moving_draw(scene);
    // 90 % of the scene's extent per second for the draw, 240 px per second for the camera's
    // turn at 180 px of height (8 px a frame), as height scales.
    let speed = 0.9 * (scene.bounds.max - scene.bounds.min).length();
    let turn = 240.0 * args.height as f32 / 180.0;
    let height = args.height;
    let pose = move |r: &mut avance::frame::Renderer, scene: &Scene, t: f32| {
        if scene.animation.is_some() {
            r.animate(scene, t);
            return;
        }
        if let Some(i) = moving {
            let rest = scene.draws[i].world_from_object;
            let slide = glam::Mat4::from_translation(glam::Vec3::new(speed * t, 0.0, 0.0));
            r.set_draw_transform(i, slide * rest);
        }
        r.set_view(scene, aa_sweep::panned(&start, turn * t, height));
    };
    let grid: Vec<(u32, u32)> = [5, 9, 15, 31]
        .iter()
        .flat_map(|&s| [10, 20, 40].map(move |t| (s, t)))
        .collect();
    let bar = progress_bar(grid.len() + 2);
    bar.set_message("sub-frame reference");
    let exposure = Exposure {
        time: 1.0,
        dt: 1.0 / SWEEP_FPS,
        shutter: args.shutter,
    };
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
        &exposure,
        args.subframes,
        &grid,
        &pose,
        &mut |done, _| bar.set_position(done as u64),
        &mut |name, hdr| images.save(name, hdr),
    )?;
    images.finish()?;
    bar.finish_and_clear();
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
    if let Some(path) = &args.json {
        super::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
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
        )?;
    }
    Ok(())
}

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
    #[arg(long, value_parser = super::args::parse_lens)]
    dof: Option<avance::passes::dof::Params>,
    /// Pinhole renders the reference averages over the aperture.
    #[arg(long, default_value_t = 256)]
    subframes: u32,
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
    use avance::sweep::dof::sweep_dof;
    anyhow::ensure!(
        args.width > 0 && args.height > 0,
        "--width and --height must be positive"
    );
    anyhow::ensure!(args.subframes >= 1, "--subframes must be at least 1");
    let base = Config {
        width: args.width,
        height: args.height,
        ..Config::default()
    };
    let view = avance::scene::camera::fit(
        scene.camera.as_ref(),
        &scene.bounds,
        args.width as f32 / args.height as f32,
    );
    anyhow::ensure!(
        view.ymag.is_none(),
        "{}: the depth of field models a lens in front of a pinhole; the camera is orthographic",
        scene.path.display()
    );
    let centre = (scene.bounds.min + scene.bounds.max) * 0.5;
    let focus = -view.view_from_world.transform_point3(centre).z;
    let params = FrameParams {
        dof: args.dof.unwrap_or(avance::passes::dof::Params {
            focal_mm: 85.0,
            f_number: 1.4,
            focus_m: focus.max(0.2),
        }),
        ..FrameParams::default()
    };
    params.dof.check()?;
    use avance::passes::dof::Resolution;
    let grid: Vec<(u32, Resolution)> = [Resolution::Full, Resolution::Half]
        .iter()
        .flat_map(|&r| [8, 16, 32, 64].map(move |s| (s, r)))
        .collect();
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
        args.subframes,
        &grid,
        &mut |done, _| bar.set_position(done as u64),
        &mut |name, hdr| images.save(name, hdr),
    )?;
    images.finish()?;
    bar.finish_and_clear();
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
    if let Some(path) = &args.json {
        super::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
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
        )?;
    }
    Ok(())
}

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
    /// Write the reference and each row's shafts (each divided by twice its mean, grey) as PNGs.
    #[arg(long)]
    images: Option<PathBuf>,
}

impl SweepGodRaysArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }
}

pub fn god_rays(args: &SweepGodRaysArgs, scene: &Scene, context: &Context) -> anyhow::Result<()> {
    use avance::sweep::god_rays::{sweep_god_rays, GodRaysSweep};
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
    let samples = [16, 32, 64, 128];
    let bar = progress_bar(samples.len() + 1);
    bar.set_message("ray-marched reference");
    let sweep: GodRaysSweep = sweep_god_rays(
        context,
        scene,
        &base,
        &FrameParams::default(),
        args.steps,
        &samples,
        &mut |done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
    println!(
        "{} at {}×{}, facing the sun; reference {} steps per ray",
        sweep.scene, sweep.width, sweep.height, sweep.steps
    );
    println!(
        "{:>8} {:>8} {:>9} {:>9} {:>11} {:>9}",
        "samples", "GPU ms", "norm RMSE", "norm FLIP", "correlation", "beats off"
    );
    println!(
        "{:>8} {:>8} {:>9.4} {:>9.4} {:>11} {:>9}",
        "off", "-", sweep.off.rmse, sweep.off.flip_mean, "-", "-"
    );
    for r in &sweep.rows {
        println!(
            "{:>8} {:>8} {:>9.4} {:>9.4} {:>11.4} {:>9}",
            r.samples,
            ms(r.gpu_ms),
            r.rmse,
            r.flip_mean,
            r.correlation,
            yes_no(r.beats_off)
        );
    }
    if let Some(dir) = &args.images {
        use avance::sweep::god_rays::{facing_the_sun, reference, shafts};
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let (to_sun, _) = avance::passes::god_rays::sun(scene)?;
        let view = facing_the_sun(scene, to_sun, args.width as f32 / args.height as f32);
        let grey = |values: &[f32], path: PathBuf| -> anyhow::Result<()> {
            let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / values.len() as f64;
            let pixels = values
                .iter()
                .map(|&v| ((f64::from(v) / (2.0 * mean.max(1e-12))).clamp(0.0, 1.0) * 255.0) as u8)
                .collect();
            image::GrayImage::from_raw(args.width, args.height, pixels)
                .expect("one value per pixel")
                .save(&path)
                .with_context(|| format!("writing {}", path.display()))
        };
        grey(
            &reference(scene, &view, args.width, args.height, args.steps, to_sun),
            dir.join("reference.png"),
        )?;
        let (gpu, _) = shafts(
            context,
            scene,
            &base,
            &FrameParams::default(),
            &view,
            avance::passes::god_rays::Config::default(),
            0,
        )?;
        grey(&gpu, dir.join("god-rays.png"))?;
    }
    if let Some(path) = &args.json {
        super::write_json(path, &sweep)?;
    }
    if let Some(path) = &args.plot {
        let series = sweep
            .rows
            .iter()
            .filter_map(|r| {
                Some(Series {
                    name: format!("{} samples", r.samples),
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
        )?;
    }
    Ok(())
}

/// A table cell for a yes/no column.
fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// A sweep's `--images DIR`: HDR frames written as PNGs through the frame's tone curve, the
/// first failure kept for after the sweep (its callback cannot return one).
struct FrameImages<'a> {
    dir: Option<&'a std::path::Path>,
    tonemap: avance::passes::tonemap::Params,
    size: (u32, u32),
    failed: Option<anyhow::Error>,
}

impl<'a> FrameImages<'a> {
    fn new(
        dir: Option<&'a std::path::Path>,
        tonemap: avance::passes::tonemap::Params,
        size: (u32, u32),
    ) -> anyhow::Result<FrameImages<'a>> {
        if let Some(dir) = dir {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        Ok(FrameImages {
            dir,
            tonemap,
            size,
            failed: None,
        })
    }

    fn save(&mut self, name: &str, hdr: &[[f32; 4]]) {
        let Some(dir) = self.dir else { return };
        let t = self.tonemap;
        let rgb = avance::reference::shadows::display_rgb8(hdr, t.operator, t.exposure_ev);
        let path = dir.join(format!("{name}.png"));
        let saved = image::RgbImage::from_raw(self.size.0, self.size.1, rgb)
            .expect("one pixel per texel")
            .save(&path)
            .with_context(|| format!("writing {}", path.display()));
        if let Err(e) = saved {
            self.failed.get_or_insert(e);
        }
    }

    fn finish(self) -> anyhow::Result<()> {
        self.failed.map_or(Ok(()), Err)
    }
}
