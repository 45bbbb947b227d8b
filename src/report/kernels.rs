//! The report's `kernels` section: each post pass that has a compute twin
//! ([`crate::passes::tile`]), timed as a fragment pass and as a compute pass in the same frame,
//! the two alternated round after round. A dispatch is not bracketed by its own timestamps on
//! lavapipe, so the verdict is the frame's wall clock (the median over the rounds of compute's
//! wall time over fragment's in the same round; within [`TIE`] of 1, a tie); the pass's own
//! timestamps, in copies of the copy timed in the same frames, are shown beside it.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;

use super::markdown::{finite, load, num, table, took};
use crate::passes::tile::{Kernel, Kernels};

/// A pass with two kernels (its `--compute` name), the passes of the bench that are its
/// timestamps, the frame flags that turn it on, and the lesson scene it runs on (None: the
/// default scene).
pub struct Case {
    pub pass: &'static str,
    pub timed: &'static [&'static str],
    pub flags: &'static [&'static str],
    pub scene: Option<&'static str>,
}

/// The cases, each with its effect at its defaults: on the default scene, and the DOF's
/// composite and the god rays' upsample also on their lessons (the kernels split there).
pub const CASES: [Case; 7] = [
    Case {
        pass: "outline_composite",
        timed: &["outline_composite"],
        flags: &["--outline", "both", "--outline-glow", "4"],
        scene: None,
    },
    Case {
        pass: "outline_glow",
        timed: &["outline_glow_h", "outline_glow_v"],
        flags: &["--outline", "both", "--outline-glow", "4"],
        scene: None,
    },
    Case {
        pass: "taa",
        timed: &["taa"],
        flags: &["--aa", "taa"],
        scene: None,
    },
    Case {
        pass: "dof_composite",
        timed: &["dof_composite"],
        flags: &["--dof", "50,2.8,6"],
        scene: None,
    },
    Case {
        pass: "dof_composite",
        timed: &["dof_composite"],
        // The lens of the report's DOF lesson sweep (85 mm f/1.4 on the row's middle).
        flags: &["--dof", "85,1.4,15.93"],
        scene: Some("lesson-dof.glb"),
    },
    Case {
        pass: "god_rays_upsample",
        timed: &["god_rays_upsample"],
        flags: &["--god-rays"],
        scene: None,
    },
    Case {
        pass: "god_rays_upsample",
        timed: &["god_rays_upsample"],
        flags: &["--god-rays"],
        scene: Some("lesson-god-rays.glb"),
    },
];

/// A wall-clock ratio within this of 1 is a tie: these machines' frames swing more than that
/// from one run to the next.
pub const TIE: f64 = 0.03;

/// Rounds of the pair (fragment, then compute) per case, and frames per run.
pub const ROUNDS: usize = 5;
pub const FRAMES: u32 = 20;

/// The kernel [`Kernels::default`] gives `pass`.
pub fn default_kernel(pass: &str) -> Option<Kernel> {
    Kernels::default().get(pass)
}

/// What one bench run says of the passes `timed`: {wall_ms, copy_ms, pass_ms (their sum)}.
pub fn run_summary(bench: &Value, timed: &[&str]) -> Value {
    let median = |name: &str| {
        bench["passes"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|p| p["name"] == name)
            .and_then(|p| finite(&p["gpu_ms"]["median"]))
    };
    let pass: Option<f64> = timed.iter().map(|name| median(name)).sum();
    serde_json::json!({
        "wall_ms": bench["frame_wall_ms"],
        "copy_ms": median("copy"),
        "pass_ms": pass,
    })
}

fn median(mut values: Vec<f64>) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Some(match n % 2 {
        1 => values[n / 2],
        _ => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    })
}

/// The runs of one kernel: (median wall ms, median pass ms in copies).
fn summary(runs: &Value) -> (Option<f64>, Option<f64>) {
    let runs = runs.as_array().cloned().unwrap_or_default();
    let wall = median(runs.iter().filter_map(|r| finite(&r["wall_ms"])).collect());
    let copies = median(
        runs.iter()
            .filter_map(|r| Some(finite(&r["pass_ms"])? / finite(&r["copy_ms"])?))
            .collect(),
    );
    (wall, copies)
}

/// The median over rounds of compute's wall time over fragment's in the same round.
fn wall_ratio(case: &Value) -> Option<f64> {
    let fragment = case["fragment"].as_array()?;
    let compute = case["compute"].as_array()?;
    median(
        fragment
            .iter()
            .zip(compute)
            .filter_map(|(f, c)| Some(finite(&c["wall_ms"])? / finite(&f["wall_ms"])?))
            .collect(),
    )
}

/// The section, from `kernels.json`.
pub fn section(md: &mut String, data: &Path) {
    let Some(k) = load(&data.join("kernels.json")) else {
        let _ = writeln!(md, "Not measured (run `avance report --only kernels`).\n");
        return;
    };
    let _ = writeln!(
        md,
        "Each post pass with a compute twin (a shared-memory tile, read by a sliding 3×3 \
         window where the pass's stencil is one; for the DOF's composite and the god rays' \
         upsample a window slid down a column in registers; `src/passes/tile.rs`), timed both ways in the same \
         frame: `avance bench --baseline copy \
         --frames {} --compute none|PASS` alternated {} rounds at {}×{}. The verdict is the \
         frame's wall clock (lavapipe's timestamps do not bracket a dispatch), the median of \
         each round's ratio, and within {:.0} % of 1 a tie; the pass's own timestamps are shown \
         in copies beside it. {}\n",
        num(&k["frames"]),
        num(&k["rounds"]),
        num(&k["width"]),
        num(&k["height"]),
        TIE * 100.0,
        took(data, "kernels")
    );
    let rows: Vec<Vec<String>> = k["cases"]
        .as_array()
        .into_iter()
        .flatten()
        .map(row)
        .collect();
    table(
        md,
        &[
            "pass",
            "frame",
            "fragment wall ms",
            "fragment × copy",
            "compute wall ms",
            "compute × copy",
            "compute / fragment wall",
            "default",
        ],
        &rows,
        2,
    );
}

/// One case's row: its passes, its frame, both kernels' wall time and copies, the ratio, the
/// default and whether it is the faster.
fn row(case: &Value) -> Vec<String> {
    let pass = case["pass"].as_str().unwrap_or("");
    let (fragment_wall, fragment_copies) = summary(&case["fragment"]);
    let (compute_wall, compute_copies) = summary(&case["compute"]);
    let ratio = wall_ratio(case);
    let faster = ratio.map(|r| match r {
        r if r < 1.0 - TIE => "compute",
        r if r > 1.0 + TIE => "fragment",
        _ => "tie",
    });
    let default = default_kernel(pass).map(Kernel::name);
    let ms = |v: Option<f64>| v.map_or("—".into(), |v| format!("{v:.1}"));
    let copies = |v: Option<f64>| v.map_or("—".into(), |v| format!("{v:.2}"));
    let timed: Vec<String> = case["timed"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|t| format!("`{}`", num(t)))
        .collect();
    vec![
        timed.join(" + "),
        case["scene"]
            .as_str()
            .map(|scene| format!("`{scene}` "))
            .unwrap_or_default()
            + &case["flags"]
                .as_array()
                .into_iter()
                .flatten()
                .map(num)
                .collect::<Vec<_>>()
                .join(" "),
        ms(fragment_wall),
        copies(fragment_copies),
        ms(compute_wall),
        copies(compute_copies),
        ratio.map_or("—".into(), |r| format!("{r:.3}")),
        match (default, faster) {
            (Some(d), Some(f)) if d == f => format!("{d} (the faster)"),
            (Some(d), Some("tie")) => format!("{d} (a tie: within {:.0} %)", TIE * 100.0),
            (Some(d), Some(_)) => format!("{d} (**not the faster here**)"),
            (Some(d), None) => d.to_string(),
            (None, _) => "—".into(),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wall_ratio_is_the_median_of_each_rounds_ratio() {
        let run = |wall: f64| serde_json::json!({"wall_ms": wall, "copy_ms": 1.0, "pass_ms": 2.0});
        let case = serde_json::json!({
            "fragment": [run(100.0), run(50.0), run(80.0)],
            "compute": [run(90.0), run(60.0), run(60.0)],
        });
        // rounds: 0.9, 1.2, 0.75: the median is 0.9 (not 210 / 230 of the sums)
        assert!((wall_ratio(&case).unwrap() - 0.9).abs() < 1e-12);
        assert_eq!(summary(&case["fragment"]), (Some(80.0), Some(2.0)));
    }

    #[test]
    fn a_run_sums_the_timed_passes_and_misses_none_silently() {
        let pass =
            |name: &str, ms: f64| serde_json::json!({"name": name, "gpu_ms": {"median": ms}});
        let bench = serde_json::json!({
            "frame_wall_ms": 40.0,
            "passes": [pass("copy", 2.0), pass("a", 3.0), pass("b", 4.0)],
        });
        let run = run_summary(&bench, &["a", "b"]);
        assert_eq!(run["pass_ms"], 7.0);
        assert_eq!(run["copy_ms"], 2.0);
        assert!(run_summary(&bench, &["a", "c"])["pass_ms"].is_null());
    }

    #[test]
    fn every_case_names_a_pass_with_a_compute_twin() {
        for case in &CASES {
            assert!(default_kernel(case.pass).is_some(), "{}", case.pass);
        }
    }
}
