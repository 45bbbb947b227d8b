//! The report's frame against the classic baseline: `bench --baseline copy,classic --pcf 3x3`
//! on the default scene and on the dense scene (the classic shadow-mapping example's), the
//! shadow and forward passes as multiples of their textbook twins beside issue 22's targets.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;

use super::classic_counterpart;
use super::markdown::{load, num, table};

/// The dense scene the classic comparison runs on beside the report's own.
pub const DENSE_SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/dense.glb");

/// The runs: (file under the report's data, the scene flag, the scene's name on the page).
pub fn runs(report_scene: &str) -> [(&'static str, String, &'static str); 2] {
    [
        (
            "frame-classic.json",
            report_scene.to_string(),
            "the report's scene",
        ),
        (
            "frame-classic-dense.json",
            DENSE_SCENE.to_string(),
            "the dense scene",
        ),
    ]
}

/// The flags of one run (the report adds `--scene`, `--json` and its size).
pub const FLAGS: &[&str] = &[
    "--baseline",
    "copy,classic",
    "--pcf",
    "3x3",
    "--bloom",
    "off",
    "--tonemap",
    "none",
    "--encoding",
    "hardware",
    "--frames",
    "30",
];

/// The goals, as multiples of the classic twin (issue 22): the forward pass within 1.3× the
/// classic pass, the shadow pass within 1.2× the classic shadow pass.
const GOALS: &[(&str, f64)] = &[("forward", 1.3), ("shadow", 1.2)];

/// One row per run and pass of [`GOALS`]: scene, pass, its median, its twin's, the multiple and
/// whether it meets the goal.
fn rows(data: &Path) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for (file, _, scene) in runs("") {
        let Some(bench) = load(&data.join(file)) else {
            continue;
        };
        let passes: Vec<Value> = bench["passes"].as_array().cloned().unwrap_or_default();
        let median = |name: &str| {
            passes
                .iter()
                .find(|p| p["name"] == name)
                .map(|p| num(&p["gpu_ms"]["median"]))
                .unwrap_or_else(|| "—".into())
        };
        for &(pass, goal) in GOALS {
            let Some(entry) = passes.iter().find(|p| p["name"] == pass) else {
                continue;
            };
            let twin = classic_counterpart(pass).unwrap_or("—");
            let multiple = entry["classic_multiple"].as_f64();
            rows.push(vec![
                scene.to_string(),
                pass.to_string(),
                median(pass),
                median(twin),
                multiple.map_or("—".into(), |m| format!("{m:.2}")),
                match multiple {
                    Some(m) if m <= goal => format!("yes (≤ {goal})"),
                    Some(_) => format!("**no** (≤ {goal})"),
                    None => "—".into(),
                },
            ]);
        }
    }
    rows
}

/// The section of the page, from the runs' JSON alone.
pub fn section(md: &mut String, data: &Path) {
    let _ = writeln!(md, "### Against the classic frame\n");
    let rows = rows(data);
    if rows.is_empty() {
        let _ = writeln!(md, "Not measured (run `avance report --only frame`).\n");
        return;
    }
    let _ = writeln!(
        md,
        "`avance bench {}`: the textbook shadow-mapping frame (`classic_shadow`, `classic`) \
         timed in the same frames as avance's, on the report's scene and on `assets/dense.glb`. \
         Lavapipe's times are CPU times; the multiples, taken within one run, are the steadier \
         numbers.\n",
        FLAGS.join(" ")
    );
    table(
        md,
        &[
            "scene",
            "pass",
            "median ms",
            "classic twin ms",
            "× classic",
            "goal",
        ],
        &rows,
        2,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The page states each run's multiples and whether they meet the goals, from the JSON.
    #[test]
    fn the_section_gives_multiples_and_goals_from_the_runs() {
        let dir = std::env::temp_dir().join(format!("avance-classic-page-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let pass = |name: &str, median: f64, multiple: Option<f64>| {
            let mut p = serde_json::json!({"name": name, "gpu_ms": {"median": median}});
            if let Some(m) = multiple {
                p["classic_multiple"] = m.into();
            }
            p
        };
        let bench = serde_json::json!({"passes": [
            pass("shadow", 12.0, Some(0.5)),
            pass("forward", 30.0, Some(1.5)),
            pass("classic_shadow", 24.0, None),
            pass("classic", 20.0, None),
        ]});
        std::fs::write(dir.join("frame-classic-dense.json"), bench.to_string()).unwrap();
        let mut md = String::new();
        section(&mut md, &dir);
        std::fs::remove_dir_all(&dir).unwrap();
        // Rows for the run that is there only.
        assert!(md.contains("| the dense scene | forward |"), "{md}");
        assert!(!md.contains("| the report's scene |"), "{md}");
        let forward = md.lines().find(|l| l.contains("| forward |")).unwrap();
        assert!(
            forward.contains("1.50") && forward.contains("**no** (≤ 1.3)"),
            "{forward}"
        );
        let shadow = md.lines().find(|l| l.contains("| shadow |")).unwrap();
        assert!(
            shadow.contains("0.50") && shadow.contains("yes (≤ 1.2)"),
            "{shadow}"
        );
    }
}
