//! `avance color convert`, `avance tonemap`, `avance colorize`.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use avance::color::cam02::{Surround, ViewingConditions};
use avance::color::colorize::{self, Method};
use avance::color::tonemap::{self, Operator, DEFAULT_REINHARD_WHITE};
use avance::color::{convert, Conditions, Space, D50_XY, D65_XY};
use avance::passes::color_convert::convert_on_gpu;
use avance::passes::colorize::ColorizePass;
use avance::passes::tonemap::{self as tonemap_pass, tonemap_values};
use avance::plot::{self, Axis, Panel, Series, Style};
use avance::vk::Context;

use super::{format_f32, format_f64, read_rows};

#[derive(Args)]
pub struct ConvertArgs {
    #[arg(long, value_enum)]
    from: Space,
    #[arg(long, value_enum)]
    to: Space,
    /// Run the GLSL twin in a compute shader (f32) instead of the f64 reference.
    #[arg(long)]
    gpu: bool,
    /// Reference white: d65, d50 (relative, Y = 1) or X,Y,Z (sets the XYZ scale, e.g. Y = 100).
    #[arg(long, default_value = "d65")]
    white: String,
    /// CIECAM02 adapting luminance L_A, cd/m².
    #[arg(long, default_value_t = 63.66, value_parser = super::args::finite_f64)]
    la: f64,
    /// CIECAM02 background luminance factor Y_b, on the Y = 100 scale (the explicit white's own
    /// scale when --white X,Y,Z is given).
    #[arg(long, default_value_t = 20.0, value_parser = super::args::finite_f64)]
    yb: f64,
    #[arg(long, value_enum, default_value_t = Surround::Average)]
    surround: Surround,
}

impl ConvertArgs {
    pub fn wants_gpu(&self) -> bool {
        self.gpu
    }
}

fn conditions_of(args: &ConvertArgs) -> anyhow::Result<Conditions> {
    let viewing = ViewingConditions {
        adapting_luminance: args.la,
        background: args.yb,
        surround: args.surround,
    };
    let mut conditions = match args.white.as_str() {
        "d65" => Conditions::relative(D65_XY),
        "d50" => Conditions::relative(D50_XY),
        text => {
            let parts: Vec<f64> = text
                .split(',')
                .map(|p| p.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| anyhow::anyhow!("--white takes d65, d50 or X,Y,Z, not '{text}'"))?;
            anyhow::ensure!(
                parts.len() == 3 && parts.iter().all(|v| v.is_finite() && *v > 0.0),
                "--white X,Y,Z needs three positive numbers, not '{text}'"
            );
            Conditions::absolute([parts[0], parts[1], parts[2]], viewing)
        }
    };
    conditions.cam02 = viewing;
    anyhow::ensure!(
        args.la >= 0.0 && args.yb >= 0.0,
        "--la and --yb must be non-negative"
    );
    Ok(conditions)
}

pub fn convert_command(args: &ConvertArgs, context: Option<&Context>) -> anyhow::Result<()> {
    let conditions = conditions_of(args)?;
    let rows = read_rows(std::io::stdin().lock(), &[3])?;
    let values: Vec<[f64; 3]> = rows.iter().map(|r| [r[0], r[1], r[2]]).collect();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    if let Some(context) = context {
        let result = convert_on_gpu(context, args.from, args.to, &conditions, &values)?;
        for v in result.values {
            writeln!(
                out,
                "{} {} {}",
                format_f32(v[0]),
                format_f32(v[1]),
                format_f32(v[2])
            )?;
        }
    } else {
        for v in values {
            let c = convert(args.from, args.to, v, &conditions);
            writeln!(
                out,
                "{} {} {}",
                format_f64(c[0]),
                format_f64(c[1]),
                format_f64(c[2])
            )?;
        }
    }
    Ok(())
}

#[derive(Args)]
pub struct TonemapArgs {
    /// The tone curve (required unless --plot).
    #[arg(long, value_enum)]
    op: Option<Operator>,
    /// Run the GLSL curve on the device (f32).
    #[arg(long)]
    gpu: bool,
    /// Exposure in stops: inputs are multiplied by 2^EV first.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = super::args::finite_f64)]
    exposure: f64,
    /// White point of reinhard-extended (linear).
    #[arg(long, default_value_t = DEFAULT_REINHARD_WHITE, value_parser = super::args::finite_f64)]
    white: f64,
    /// Draw every curve, linear and log-x, into this PNG instead of reading stdin.
    #[arg(long)]
    plot: Option<PathBuf>,
}

impl TonemapArgs {
    pub fn wants_gpu(&self) -> bool {
        self.gpu && self.plot.is_none()
    }
}

pub fn tonemap_command(args: &TonemapArgs, context: Option<&Context>) -> anyhow::Result<()> {
    if let Some(path) = &args.plot {
        return plot_curves(path, args.exposure, args.white);
    }
    let op = args.op.context("--op is required (or --plot FILE.png)")?;
    let rows = read_rows(std::io::stdin().lock(), &[1, 3])?;
    let triples: Vec<[f64; 3]> = rows
        .iter()
        .map(|r| {
            if r.len() == 1 {
                [r[0]; 3]
            } else {
                [r[0], r[1], r[2]]
            }
        })
        .collect();
    let results: Vec<Vec<String>> = match context {
        Some(context) => {
            let settings = tonemap_pass::Params {
                operator: op,
                exposure_ev: args.exposure as f32,
                white: args.white as f32,
                tearing_pattern: None,
            };
            let values: Vec<[f32; 3]> = triples.iter().map(|t| t.map(|v| v as f32)).collect();
            tonemap_values(context, &settings, false, &values)?
                .into_iter()
                .map(|v| v.iter().map(|&x| format_f32(x)).collect())
                .collect()
        }
        None => triples
            .iter()
            .map(|t| {
                tonemap::display_rgb(op, args.exposure, *t, args.white, false)
                    .iter()
                    .map(|&x| format_f64(x))
                    .collect()
            })
            .collect(),
    };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (row, result) in rows.iter().zip(results) {
        // Scalars in, scalars out (the first channel; curves act per channel on greys).
        let shown = if row.len() == 1 {
            &result[..1]
        } else {
            &result[..]
        };
        writeln!(out, "{}", shown.join(" "))?;
    }
    Ok(())
}

fn plot_curves(path: &std::path::Path, exposure: f64, white: f64) -> anyhow::Result<()> {
    let curve = |op: Operator, xs: &[f64]| Series {
        name: clap::ValueEnum::to_possible_value(&op)
            .map_or_else(String::new, |v| v.get_name().to_string()),
        points: xs
            .iter()
            .map(|&x| {
                (
                    x,
                    tonemap::display_rgb(op, exposure, [x; 3], white, false)[0],
                )
            })
            .collect(),
        style: Style::Line,
    };
    let linear: Vec<f64> = (0..=400).map(|i| i as f64 * 16.0 / 400.0).collect();
    let log: Vec<f64> = (0..=400)
        .map(|i| 10f64.powf(-3.0 + 7.0 * i as f64 / 400.0))
        .collect();
    let linear_series: Vec<Series> = Operator::ALL.iter().map(|&op| curve(op, &linear)).collect();
    let log_series: Vec<Series> = Operator::ALL.iter().map(|&op| curve(op, &log)).collect();
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)?;
    }
    plot::panels(
        path,
        &[
            Panel {
                title: "tone curves (linear x)",
                x_label: "scene-linear input",
                y_label: "display-linear output",
                x: Axis::Linear(0.0, 16.0),
                y: (0.0, 1.05),
                series: &linear_series,
            },
            Panel {
                title: "tone curves (log x)",
                x_label: "scene-linear input",
                y_label: "display-linear output",
                x: Axis::Log(1e-3, 1e4),
                y: (0.0, 1.05),
                series: &log_series,
            },
        ],
    )?;
    println!("wrote {}", path.display());
    Ok(())
}

#[derive(Args)]
pub struct ColorizeArgs {
    /// A grey image (PNG or JPEG; colour inputs are read as luma).
    input: PathBuf,
    #[arg(long, default_value = "out/colorize.png")]
    out: PathBuf,
    /// Grey bands of the face.
    #[arg(long, default_value_t = 6)]
    bands: u32,
    /// Seed of the background hue.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How the luminance target Y = 0.5 is reached (the table prints all four).
    #[arg(long, value_enum, default_value_t = Method::VS)]
    method: Method,
}

pub fn colorize_command(args: &ColorizeArgs, context: &Context) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=64).contains(&args.bands),
        "--bands takes 1 to 64, not {}",
        args.bands
    );
    let bytes =
        avance::input::read_file(&args.input, "image", avance::input::MAX_IMAGE_FILE_BYTES)?;
    let grey = image::load_from_memory(&bytes)
        .with_context(|| format!("reading {}", args.input.display()))?
        .into_luma8();
    let base_hue = colorize::hue_from_seed(args.seed);
    let pass = ColorizePass::new(context)?;
    let result = (|| -> anyhow::Result<()> {
        println!(
            "{:<7} {:>9} {:>9} {:>10} {:>9}",
            "method", "Y min", "Y max", "Y std", "GPU ms"
        );
        // One untimed run first: drivers compile pipelines lazily (lavapipe JIT-compiles on first
        // dispatch), which is not the pass's cost.
        pass.run(context, &grey, base_hue, args.bands, Method::V)?;
        for method in Method::ALL {
            let output = pass.run(context, &grey, base_hue, args.bands, method)?;
            let spread = colorize::spread(&output.luminance, grey.as_raw());
            let ms = output
                .gpu_ms
                .map_or("-".to_string(), |ms| format!("{ms:.3}"));
            println!(
                "{:<7} {:>9.5} {:>9.5} {:>10.3e} {:>9}",
                method.name(),
                spread.min,
                spread.max,
                spread.std,
                ms
            );
            if method == args.method {
                if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
                    std::fs::create_dir_all(parent)?;
                }
                output
                    .image
                    .save(&args.out)
                    .with_context(|| format!("writing {}", args.out.display()))?;
            }
        }
        println!(
            "background hue {base_hue:.1}° (seed {}), {} bands; wrote {} ({})",
            args.seed,
            args.bands,
            args.out.display(),
            args.method.name()
        );
        Ok(())
    })();
    pass.destroy(context);
    result
}
