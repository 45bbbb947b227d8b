//! What the report's Markdown is written with: the data directory's JSON read back, numbers
//! at a fixed number of significant figures, tables, the links and the "took" line every
//! section shares. The page (`page.rs`) and its sections (`classic.rs`, the frame's and the
//! sweeps') import these; nothing here imports them back.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;

/// Writes `value` with a fixed number of significant figures (tables stay narrow).
pub fn num(v: &Value) -> String {
    match v {
        Value::Null => "—".into(),
        Value::Bool(b) => if *b { "yes" } else { "no" }.into(),
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            if n.is_i64() || n.is_u64() {
                format!("{x}")
            } else if x == 0.0 {
                "0".into()
            } else {
                let digits = (4 - 1 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
                format!("{x:.digits$}")
            }
        }
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A Markdown table; `right` aligns columns right from this index on.
pub fn table(md: &mut String, headers: &[&str], rows: &[Vec<String>], right: usize) {
    let _ = writeln!(md, "| {} |", headers.join(" | "));
    let rule: Vec<&str> = (0..headers.len())
        .map(|i| if i >= right { "---:" } else { "---" })
        .collect();
    let _ = writeln!(md, "| {} |", rule.join(" | "));
    for row in rows {
        let _ = writeln!(md, "| {} |", row.join(" | "));
    }
    let _ = writeln!(md);
}

/// The JSON at `path`, if it is there and parses.
pub fn load(path: &Path) -> Option<Value> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

/// A JSON number that is finite (None for null, a string, NaN or ±Inf).
pub fn finite(v: &Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

/// The data directory as the page links it: relative to the page where it lies beside or
/// below it, else as given.
pub fn link(data: &Path, out: &Path) -> String {
    use std::path::Component;
    let base = out.parent().unwrap_or(Path::new(""));
    // Both relative or both absolute: the path from the page's folder up to what they share,
    // then down to the data.
    if base.is_absolute() != data.is_absolute() {
        return data.display().to_string();
    }
    let base: Vec<Component> = base
        .components()
        .filter(|c| *c != Component::CurDir)
        .collect();
    let target: Vec<Component> = data
        .components()
        .filter(|c| *c != Component::CurDir)
        .collect();
    let shared = base.iter().zip(&target).take_while(|(a, b)| a == b).count();
    let mut path = std::path::PathBuf::new();
    for _ in shared..base.len() {
        path.push("..");
    }
    for part in &target[shared..] {
        path.push(part);
    }
    match path.as_os_str().is_empty() {
        true => ".".into(),
        false => path.display().to_string(),
    }
}

/// How long the section `name` took and at which size, from its `NAME.time.json` (empty where
/// that file is missing).
pub fn took(data: &Path, name: &str) -> String {
    let Some(t) = load(&data.join(format!("{name}.time.json"))) else {
        return String::new();
    };
    let seconds = finite(&t["seconds"]).unwrap_or(0.0);
    let size = match t["size"].as_array() {
        Some(s) if s.len() == 2 => format!(", every size overridden to {}×{}", s[0], s[1]),
        _ => String::new(),
    };
    if seconds >= 90.0 {
        format!("The section took {:.1} min{size}.", seconds / 60.0)
    } else {
        format!("The section took {seconds:.0} s{size}.")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_are_relative_to_the_page() {
        let data = Path::new("docs/report");
        assert_eq!(link(data, Path::new("docs/REPORT.md")), "report");
        assert_eq!(link(data, Path::new("docs/effects/dof.md")), "../report");
        assert_eq!(link(data, Path::new("REPORT.md")), "docs/report");
        assert_eq!(link(data, Path::new("docs/report/x.md")), ".");
        assert_eq!(link(Path::new("/a/b"), Path::new("/a/c/d.md")), "../b");
    }
    use serde_json::json;

    #[test]
    fn numbers_keep_four_significant_figures() {
        assert_eq!(num(&json!(0.0123456)), "0.01235");
        assert_eq!(num(&json!(1234.5678)), "1235");
        assert_eq!(num(&json!(12)), "12");
        assert_eq!(num(&json!(null)), "—");
        assert_eq!(num(&json!(true)), "yes");
    }
}
