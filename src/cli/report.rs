//! `avance report color`: a markdown page of measured numbers.

use std::path::PathBuf;

use clap::Args;

use avance::vk::Context;

#[derive(Args)]
pub struct ReportArgs {
    #[arg(long, default_value = "docs/color-report.md")]
    out: PathBuf,
}

pub fn color_report(_args: &ReportArgs, _context: &Context) -> anyhow::Result<()> {
    anyhow::bail!("not yet")
}
