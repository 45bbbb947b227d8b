//! `avance report color`: a markdown page of numbers measured on this machine's device.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use clap::Args;

use avance::color::colorize::{self, Method};
use avance::color::tonemap::{self, Operator, DEFAULT_REINHARD_WHITE};
use avance::color::{
    convert, gamma22_decode, gamma22_encode, srgb_decode, srgb_encode, Conditions, Space, Vec3,
};
use avance::passes::color_convert::ColorConvertPass;
use avance::passes::colorize::ColorizePass;
use avance::passes::tonemap::{self as tonemap_pass, tonemap_values};
use avance::report::DeviceReport;
use avance::vk::Context;

#[derive(Args)]
pub struct ReportArgs {
    #[arg(long, default_value = "docs/color-report.md")]
    out: PathBuf,
    /// Triples per throughput measurement.
    #[arg(long, default_value_t = 1 << 20)]
    throughput_count: usize,
}

/// Edge of the linear-sRGB grid the error tables use (17³ = 4913 colours, in gamut).
const GRID_STEPS: usize = 17;

fn grid() -> Vec<Vec3> {
    let t = |i: usize| i as f64 / (GRID_STEPS - 1) as f64;
    (0..GRID_STEPS.pow(3))
        .map(|i| {
            [
                t(i / (GRID_STEPS * GRID_STEPS)),
                t(i / GRID_STEPS % GRID_STEPS),
                t(i % GRID_STEPS),
            ]
        })
        .collect()
}

/// Max and mean |ΔXYZ| (white Y = 1) of the GPU's `from` → `to` against the f64 reference.
fn conversion_error(
    context: &Context,
    pass: &ColorConvertPass,
    from: Space,
    to: Space,
    xyz: &[Vec3],
    conditions: &Conditions,
) -> anyhow::Result<(f64, f64)> {
    let inputs: Vec<Vec3> = xyz
        .iter()
        .map(|v| convert(Space::Xyz, from, *v, conditions))
        .collect();
    let gpu = pass.run(context, from, to, conditions, &inputs)?;
    let (mut max, mut sum) = (0.0f64, 0.0f64);
    for (input, out) in inputs.iter().zip(&gpu.values) {
        let seen = convert(
            from,
            Space::Xyz,
            input.map(|v| f64::from(v as f32)),
            conditions,
        );
        let back = convert(to, Space::Xyz, out.map(f64::from), conditions);
        let error = (0..3)
            .map(|k| (back[k] - seen[k]).abs())
            .fold(0.0, f64::max);
        max = max.max(error);
        sum += error;
    }
    Ok((max, sum / inputs.len() as f64))
}

fn error_tables(context: &Context, md: &mut String) -> anyhow::Result<()> {
    let conditions = Conditions::default();
    let pass = ColorConvertPass::new(context)?;
    let xyz: Vec<Vec3> = grid()
        .iter()
        .map(|c| convert(Space::LinearSrgb, Space::Xyz, *c, &conditions))
        .collect();
    let mut max_rows = String::new();
    let mut mean_rows = String::new();
    let result = (|| -> anyhow::Result<()> {
        for from in Space::ALL {
            let mut max_row = format!("| **{from}** |");
            let mut mean_row = format!("| **{from}** |");
            for to in Space::ALL {
                let (max, mean) = conversion_error(context, &pass, from, to, &xyz, &conditions)?;
                write!(max_row, " {max:.1e} |")?;
                write!(mean_row, " {mean:.1e} |")?;
            }
            writeln!(max_rows, "{max_row}")?;
            writeln!(mean_rows, "{mean_row}")?;
        }
        Ok(())
    })();
    pass.destroy(context);
    result?;
    let header: String = Space::ALL.iter().map(|s| format!(" {s} |")).collect();
    let rule: String = Space::ALL.iter().map(|_| " ---: |").collect();
    writeln!(md, "## GPU (f32) against CPU (f64), every conversion\n")?;
    writeln!(md, "{} linear-sRGB colours on a {GRID_STEPS}³ grid, D65, default CIECAM02 conditions. The error is", GRID_STEPS.pow(3))?;
    writeln!(md, "measured in XYZ (white Y = 1): the GPU's output is mapped back to XYZ in f64 and compared with the")?;
    writeln!(md, "input as the GPU saw it (rounded to f32), so hue angles of greys, which are ill-conditioned, do not")?;
    writeln!(
        md,
        "count and every space is compared on one scale. Rows: from; columns: to.\n"
    )?;
    writeln!(
        md,
        "**max abs(ΔXYZ)**\n\n| from \\ to |{header}\n| --- |{rule}\n{max_rows}"
    )?;
    writeln!(
        md,
        "**mean abs(ΔXYZ)**\n\n| from \\ to |{header}\n| --- |{rule}\n{mean_rows}"
    )?;
    Ok(())
}

fn throughput_table(context: &Context, md: &mut String, count: usize) -> anyhow::Result<()> {
    let conditions = Conditions::default();
    let pass = ColorConvertPass::new(context)?;
    let colors: Vec<Vec3> = (0..count)
        .map(|i| {
            let t = i as f64 / count as f64;
            [t, (t * 7.0).fract(), (t * 31.0).fract()]
        })
        .collect();
    writeln!(md, "## Throughput\n\n{count} triples per run. GPU: the dispatch's timestamp interval (after one warm-up run).")?;
    writeln!(
        md,
        "CPU: the f64 reference, one thread, wall time of the loop (release build).\n"
    )?;
    writeln!(md, "| conversion | GPU conversions/s | CPU conversions/s | GPU / CPU |\n| --- | ---: | ---: | ---: |")?;
    let pairs = [
        (Space::LinearSrgb, Space::Srgb),
        (Space::LinearSrgb, Space::Xyz),
        (Space::LinearSrgb, Space::Lab),
        (Space::LinearSrgb, Space::Luv),
        (Space::LinearSrgb, Space::Lchab),
        (Space::Srgb, Space::Hsv),
        (Space::LinearSrgb, Space::Cam02Jch),
        (Space::Cam02Jch, Space::LinearSrgb),
    ];
    let result = (|| -> anyhow::Result<()> {
        for (from, to) in pairs {
            let inputs: Vec<Vec3> = colors
                .iter()
                .map(|c| convert(Space::LinearSrgb, from, *c, &conditions))
                .collect();
            pass.run(context, from, to, &conditions, &inputs)?;
            let gpu_ms = pass.run(context, from, to, &conditions, &inputs)?.gpu_ms;
            let start = Instant::now();
            let mut checksum = 0.0;
            for v in &inputs {
                checksum += convert(from, to, *v, &conditions)[0];
            }
            let cpu_s = start.elapsed().as_secs_f64();
            std::hint::black_box(checksum);
            let cpu_rate = count as f64 / cpu_s;
            match gpu_ms {
                Some(ms) => {
                    let gpu_rate = count as f64 / (ms * 1e-3);
                    writeln!(
                        md,
                        "| {from} → {to} | {gpu_rate:.3e} | {cpu_rate:.3e} | {:.1}× |",
                        gpu_rate / cpu_rate
                    )?
                }
                None => writeln!(md, "| {from} → {to} | (no timestamps) | {cpu_rate:.3e} | |")?,
            }
        }
        Ok(())
    })();
    pass.destroy(context);
    result?;
    writeln!(md)?;
    Ok(())
}

fn gamma_section(md: &mut String) -> anyhow::Result<()> {
    const SAMPLES: usize = 1 << 20;
    let code = |v: f64| (v * 255.0).round() as i32;
    let (mut encoded, mut encoded_at) = (0.0f64, 0.0f64);
    let (mut codes, mut codes_at) = (0i32, 0.0f64);
    let (mut relative, mut relative_at) = (0.0f64, 0.0f64);
    for i in 0..=SAMPLES {
        let c = i as f64 / SAMPLES as f64;
        let d = (gamma22_encode(c) - srgb_encode(c)).abs();
        if d > encoded {
            (encoded, encoded_at) = (d, c);
        }
        let code_difference = (code(gamma22_encode(c)) - code(srgb_encode(c))).abs();
        if code_difference > codes {
            (codes, codes_at) = (code_difference, c);
        }
        // Decoding the same display value both ways, from the first 8-bit code up.
        if c >= 1.0 / 255.0 {
            let r = (gamma22_decode(c) - srgb_decode(c)).abs() / srgb_decode(c);
            if r > relative {
                (relative, relative_at) = (r, c);
            }
        }
    }
    writeln!(
        md,
        "## The course's pow(x, 1/2.2) against the exact sRGB curve\n"
    )?;
    writeln!(
        md,
        "Over {} evenly spaced values in [0, 1] (f64):\n",
        SAMPLES + 1
    )?;
    writeln!(md, "| measure | value | where |\n| --- | ---: | ---: |")?;
    writeln!(
        md,
        "| max abs. encoding difference | {encoded:.5} | linear {encoded_at:.5} |"
    )?;
    writeln!(
        md,
        "| max 8-bit code difference | {codes} | linear {codes_at:.5} |"
    )?;
    writeln!(md, "| max relative decoding difference, codes 1 to 255 | {:.1} % | display {relative_at:.5} (code {}) |\n", relative * 100.0, code(relative_at))?;
    writeln!(md, "The power curve has infinite slope at 0 where sRGB has its linear toe, so the two part most in the")?;
    writeln!(md, "shadows: decoding the darkest codes with a pure 2.2 power makes them far darker than the standard.\n")?;
    Ok(())
}

fn tonemap_section(context: &Context, md: &mut String) -> anyhow::Result<()> {
    let values: Vec<f32> = (0..4096)
        .map(|i| 10f32.powf(-6.0 + 12.0 * i as f32 / 4095.0))
        .chain([0.0, 65504.0, 1e30, f32::INFINITY])
        .collect();
    let triples: Vec<[f32; 3]> = values.iter().map(|&v| [v; 3]).collect();
    writeln!(md, "## Tone curves, GPU against CPU\n\n{} inputs from 1e-6 to 1e6 plus 0, 65504, 1e30 and +Inf; exposure 0; display-linear output.\n", values.len())?;
    writeln!(
        md,
        "| curve | max abs(GPU − CPU) | all outputs in [0, 1] |\n| --- | ---: | --- |"
    )?;
    for op in Operator::ALL {
        let settings = tonemap_pass::Params {
            operator: op,
            exposure_ev: 0.0,
            white: DEFAULT_REINHARD_WHITE as f32,
            tearing_pattern: None,
        };
        let gpu = tonemap_values(context, &settings, false, &triples)?;
        let mut worst = 0.0f64;
        let mut bounded = true;
        for (v, out) in values.iter().zip(&gpu) {
            let cpu =
                tonemap::display_rgb(op, 0.0, [f64::from(*v); 3], DEFAULT_REINHARD_WHITE, false);
            for c in 0..3 {
                bounded &= (0.0..=1.0).contains(&out[c]);
                worst = worst.max((f64::from(out[c]) - cpu[c]).abs());
            }
        }
        let name = clap::ValueEnum::to_possible_value(&op)
            .map(|v| v.get_name().to_string())
            .unwrap_or_default();
        writeln!(
            md,
            "| {name} | {worst:.1e} | {} |",
            if bounded { "yes" } else { "**no**" }
        )?;
    }
    writeln!(md)?;
    Ok(())
}

fn colorize_section(context: &Context, md: &mut String) -> anyhow::Result<()> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/face-grey.png");
    let grey = image::open(&path)
        .with_context(|| format!("reading {}", path.display()))?
        .into_luma8();
    let (bands, seed) = (6, 1);
    let hue = colorize::hue_from_seed(seed);
    let pass = ColorizePass::new(context)?;
    writeln!(md, "## Colorize: speed against error\n")?;
    writeln!(md, "`assets/face-grey.png` ({}×{}), {bands} bands, seed {seed} (background hue {hue:.1}°); Y over the face pixels,", grey.width(), grey.height())?;
    writeln!(md, "target 0.5. GPU time after one warm-up run.\n")?;
    writeln!(
        md,
        "| method | Y min | Y max | Y std | GPU ms |\n| --- | ---: | ---: | ---: | ---: |"
    )?;
    let result = (|| -> anyhow::Result<()> {
        pass.run(context, &grey, hue, bands, Method::V)?;
        for method in Method::ALL {
            let out = pass.run(context, &grey, hue, bands, method)?;
            let s = colorize::spread(&out.luminance, grey.as_raw());
            let ms = out.gpu_ms.map_or("-".into(), |ms| format!("{ms:.3}"));
            writeln!(
                md,
                "| {} | {:.5} | {:.5} | {:.2e} | {ms} |",
                method.name(),
                s.min,
                s.max,
                s.std
            )?;
        }
        Ok(())
    })();
    pass.destroy(context);
    result?;
    writeln!(md, "\n`v` cannot lift saturated blues and purples to Y = 0.5 (pure blue is Y = 0.072 at V = 1); `v-s20`")?;
    writeln!(md, "gets closer by desaturating up to 0.2; `v-s` and `lab` reach the target everywhere, `lab` by construction.\n")?;
    Ok(())
}

pub fn color_report(args: &ReportArgs, context: &Context) -> anyhow::Result<()> {
    let device = DeviceReport::new(context);
    let mut md = String::new();
    writeln!(md, "# avance colour report\n")?;
    writeln!(
        md,
        "Written by `avance report color` on {} ({}, {}, Vulkan {}).",
        device.name, device.driver, device.driver_info, device.api_version
    )?;
    if device.device_type == "CPU" {
        writeln!(md, "This device is a CPU rasteriser: its \"GPU\" times are CPU times on the same cores as the CPU column.")?;
    }
    writeln!(md)?;
    error_tables(context, &mut md)?;
    throughput_table(context, &mut md, args.throughput_count)?;
    tonemap_section(context, &mut md)?;
    gamma_section(&mut md)?;
    colorize_section(context, &mut md)?;
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)?;
    }
    std::fs::write(&args.out, &md).with_context(|| format!("writing {}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}
