//! Sub-commands of the binary beyond render/bench/info: colour tools and reports.

pub mod color;
pub mod latency;
pub mod presentation;
pub mod report;
pub mod sweep;
pub mod view;

use std::io::BufRead;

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

pub fn write_json<T: serde::Serialize>(path: &std::path::Path, value: &T) -> anyhow::Result<()> {
    use anyhow::Context as _;
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))
}
