//! The binary's subcommands, one file each, and what they share: the effects' flags ([`args`]),
//! the context's lifetime, scene loading, JSON output.

pub mod args;
pub mod bench;
pub mod bench_window;
pub mod color;
pub mod info;
pub mod latency;
pub mod render;
pub mod report;
pub mod report_all;
pub mod speed;
pub mod startup;
pub mod sweep;
pub mod view;
mod view_settings;

use std::io::BufRead;
use std::path::{Path, PathBuf};

use anyhow::Context as _;

use avance::scene::Scene;
use avance::vk::{Context, ContextDesc};

/// Runs `body` with a context and always tears the context down, even on error; an error when
/// the validation layer reported any.
pub fn with_context(
    desc: &ContextDesc,
    body: impl FnOnce(&Context) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let context = Context::new(desc)?;
    let result = body(&context);
    let validation = context.destroy();
    result?;
    if validation.errors > 0 {
        anyhow::bail!(
            "the validation layer reported {} errors and {} warnings (see the log above)",
            validation.errors,
            validation.warnings
        );
    }
    Ok(())
}

pub fn default_scene_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/default.glb")
}

pub fn load_scene(args: &args::SceneArgs) -> anyhow::Result<Scene> {
    let path = args.scene.clone().unwrap_or_else(default_scene_path);
    Ok(avance::scene::gltf::load(&path)?)
}

pub fn create_parent(path: &Path) -> anyhow::Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    Ok(())
}

/// Reads whitespace-separated numbers, one row a line, each row with one of `counts` numbers.
/// A malformed or empty line is an error naming its number: nothing is silently skipped.
pub fn read_rows(input: impl BufRead, counts: &[usize]) -> anyhow::Result<Vec<Vec<f64>>> {
    let mut rows = Vec::new();
    for (index, line) in input.lines().enumerate() {
        let number = index + 1;
        let line = line.map_err(|e| anyhow::anyhow!("stdin line {number}: {e}"))?;
        let values = line
            .split_whitespace()
            .map(|word| {
                word.parse::<f64>()
                    .map_err(|_| anyhow::anyhow!("stdin line {number}: '{word}' is not a number"))
            })
            .collect::<anyhow::Result<Vec<f64>>>()?;
        if !counts.contains(&values.len()) {
            let wanted: Vec<String> = counts.iter().map(|c| c.to_string()).collect();
            anyhow::bail!(
                "stdin line {number}: expected {} numbers, found {}",
                wanted.join(" or "),
                values.len()
            );
        }
        rows.push(values);
    }
    Ok(rows)
}

/// f64 at full precision: 17 significant digits round-trip any double.
pub fn format_f64(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.16e}")
    } else {
        format!("{v}")
    }
}

/// f32 at full precision: 9 significant digits round-trip any float.
pub fn format_f32(v: f32) -> String {
    if v.is_finite() {
        format!("{v:.8e}")
    } else {
        format!("{v}")
    }
}

pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    create_parent(path)?;
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))
}
