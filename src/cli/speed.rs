//! `avance report speed`: what each term of the frame costs, on and off, in one run: every row
//! renders with the copy baseline, so each pass is also stated as a multiple of a copy of the
//! HDR target measured in the same row, and the wall-clock time per frame (which counts what
//! lavapipe's timestamps miss: its compute dispatches). Rows run without the post chain unless
//! they turn part of it on. Writes a markdown table (docs/speed-report.md); the rows and the
//! table are [`avance::report::speed`]'s.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Args;

use avance::report::measure::{measure_wall, strip};
use avance::report::speed::{self, Row};
use avance::report::{summarize_passes, DeviceReport};
use avance::vk::Context;

#[derive(Args)]
pub struct SpeedArgs {
    #[arg(long, default_value = "docs/speed-report.md")]
    out: PathBuf,
    #[arg(long, default_value_t = 1280)]
    width: u32,
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Frames measured per row (after the warm-up).
    #[arg(long, default_value_t = 30)]
    frames: usize,
}

pub fn speed_report(args: &SpeedArgs, context: &Context) -> anyhow::Result<()> {
    anyhow::ensure!(args.frames > 0, "--frames must be at least 1");
    let samples = *avance::frame::supported_msaa(&context.device)
        .last()
        .unwrap_or(&1);
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let device = DeviceReport::new(context);
    let mut md = speed::head(args.width, args.height, args.frames, &device, samples);
    let rows = speed::rows(samples);
    let bar = indicatif::ProgressBar::new(rows.len() as u64);
    for row in &rows {
        md.push_str(&measure_row(args, context, &assets, row, samples)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    print!("{md}");
    super::create_parent(&args.out)?;
    std::fs::write(&args.out, &md).with_context(|| format!("writing {}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}

/// One row measured on its scene (under `assets`, its features stripped) with its settings,
/// as its line of the table.
fn measure_row(
    args: &SpeedArgs,
    context: &Context,
    assets: &Path,
    row: &Row,
    samples: u32,
) -> anyhow::Result<String> {
    let mut scene = avance::scene::gltf::load(&assets.join(row.scene))?;
    for &feature in &row.without {
        strip(&mut scene, feature);
    }
    let (config, params) = row.settings(args.width, args.height, samples);
    let (frames, wall_ms) = measure_wall(context, &scene, config, params, args.frames)
        .with_context(|| format!("row {:?}", row.term))?;
    Ok(speed::line(row, &summarize_passes(&frames), wall_ms))
}
