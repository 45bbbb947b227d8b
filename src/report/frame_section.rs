//! The page's section on the whole frame and the cost model, from the `frame-*.json` files:
//! each pass against the copy measured in the same frames, how the cost grows with the pixels,
//! the start-up, the frame against the classic one (`classic.rs`) and in a window.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;

use super::markdown::{finite, load, num, table, took};
use super::{
    ALL_EFFECTS_FLAGS, ALL_EFFECTS_GOAL_COPIES, BANDWIDTH_BUDGET_COPIES, COPY_GOAL,
    GATHER_BUDGET_COPIES,
};

/// The section under its heading, from the `frame-*.json` files in `data`.
pub(crate) fn section(md: &mut String, data: &Path) {
    let Some(bench) = load(&data.join("frame-bench.json")) else {
        let _ = writeln!(md, "Not measured (run `avance report --only frame`).\n");
        return;
    };
    passes(md, data, &bench);
    if let Some(scaling) = load(&data.join("frame-scaling.json")) {
        scaling_table(md, &scaling);
    }
    if let Some(st) = load(&data.join("frame-startup.json")) {
        startup(md, &st);
    }
    super::classic::section(md, data);
    window(md, data);
}

/// The default frame offscreen (`frame-bench.json`): each pass's times and multiple of the
/// copy, the wall clock, the CPU's share, the bandwidth-bound passes over the goal.
fn passes(md: &mut String, data: &Path, bench: &Value) {
    let s = &bench["settings"];
    let _ = writeln!(
        md,
        "`avance bench --baseline copy --frames 60`: the default frame at {}×{}, {} frames after \
         {} warm-up frames, two in flight. {}\n",
        num(&s["width"]),
        num(&s["height"]),
        num(&bench["frames"]),
        num(&bench["warmup_frames"]),
        took(data, "frame")
    );
    let (rows, over) = pass_rows(bench);
    table(
        md,
        &[
            "pass",
            "median ms",
            "p95 ms",
            "p99 ms",
            "× copy",
            "bandwidth-bound",
            "≤ 2× copy",
        ],
        &rows,
        1,
    );
    wall_and_goal(md, bench, &over);
}

/// One table row a pass, and the bandwidth-bound passes over [`COPY_GOAL`] (name and multiple).
fn pass_rows(bench: &Value) -> (Vec<Vec<String>>, Vec<String>) {
    let mut rows = Vec::new();
    let mut over = Vec::new();
    for p in bench["passes"].as_array().into_iter().flatten() {
        let g = &p["gpu_ms"];
        let multiple = finite(&p["copy_multiple"]);
        let bound = p["bandwidth_bound"].as_bool().unwrap_or(false);
        let goal = match (bound, multiple) {
            (true, Some(m)) if m <= COPY_GOAL => "yes".to_string(),
            (true, Some(_)) => {
                over.push(format!("{} ({:.2}×)", num(&p["name"]), multiple.unwrap()));
                "**no**".to_string()
            }
            _ => String::new(),
        };
        rows.push(vec![
            num(&p["name"]),
            num(&g["median"]),
            num(&g["p95"]),
            num(&g["p99"]),
            multiple.map_or("—".into(), |m| format!("{m:.2}")),
            if bound { "yes".into() } else { String::new() },
            goal,
        ]);
    }
    (rows, over)
}

/// The wall clock and the CPU's share of the frame, and which bandwidth-bound passes (`over`)
/// miss the goal.
fn wall_and_goal(md: &mut String, bench: &Value, over: &[String]) {
    let _ = writeln!(
        md,
        "Wall clock {} ms a frame (two in flight: the device's throughput). CPU record+submit: \
         median {} µs, **{:.2} % of the frame**.",
        num(&bench["frame_wall_ms"]),
        num(&bench["cpu_record_submit_us"]["median"]),
        finite(&bench["cpu_record_fraction"]).unwrap_or(f64::NAN) * 100.0
    );
    match over.is_empty() {
        true => {
            let _ = writeln!(
                md,
                "Every bandwidth-bound pass is within 2× the copy measured in the same frames.\n"
            );
        }
        false => {
            let _ = writeln!(
                md,
                "Bandwidth-bound passes over the goal of 2× the copy: {}.\n",
                over.join(", ")
            );
        }
    }
}

/// The section `frame-all`, from `frame-all.json`: every effect at once, each pass against its
/// budget, the post passes together against [`ALL_EFFECTS_GOAL_COPIES`], the wall clock beside
/// the default frame's (`frame-bench.json`).
pub(crate) fn all_effects(md: &mut String, data: &Path) {
    let Some(all) = load(&data.join("frame-all.json")) else {
        let _ = writeln!(md, "Not measured (run `avance report --only frame-all`).\n");
        return;
    };
    let default = load(&data.join("frame-bench.json")).unwrap_or(Value::Null);
    let s = &all["settings"];
    let _ = writeln!(
        md,
        "`avance bench --baseline copy --frames {} {}` at {}×{}: each pass in copies of the \
         copy timed in the same frames, against its budget (bandwidth-bound \
         {BANDWIDTH_BUDGET_COPIES}×, gathers {GATHER_BUDGET_COPIES}×); a compute pass's \
         timestamps do not bracket its dispatch on lavapipe. {}\n",
        num(&all["frames"]),
        ALL_EFFECTS_FLAGS.join(" "),
        num(&s["width"]),
        num(&s["height"]),
        took(data, "frame-all")
    );
    let mut rows = Vec::new();
    let mut post: Option<f64> = None;
    for p in all["passes"].as_array().into_iter().flatten() {
        let multiple = finite(&p["copy_multiple"]);
        let budget = &p["budget"];
        if let (Some(m), Some(_)) = (multiple, finite(&budget["copies"])) {
            post = Some(post.unwrap_or(0.0) + m);
        }
        let compute = if p["compute"] == true {
            " (compute)"
        } else {
            ""
        };
        rows.push(vec![
            format!("{}{compute}", num(&p["name"])),
            num(&p["gpu_ms"]["median"]),
            multiple.map_or("—".into(), |m| format!("{m:.2}")),
            finite(&budget["copies"]).map_or(String::new(), |b| format!("{b}×")),
            match budget["met"].as_bool() {
                Some(true) => "yes".into(),
                Some(false) => "**no**".into(),
                None => String::new(),
            },
        ]);
    }
    table(
        md,
        &["pass", "median ms", "× copy", "budget", "met"],
        &rows,
        1,
    );
    let _ = writeln!(
        md,
        "The post passes together (those with a budget): **{} copies** (goal: \
         {ALL_EFFECTS_GOAL_COPIES}). Wall clock {} ms a frame, against the default frame's {} ms \
         (the whole frame's section, `frame-bench.json`). The view is still, so TAA and motion \
         blur record their still pipelines (the history's texel; the pixel as it is): with \
         their full passes they cost about 14 and 4.5 copies here, and along the tunnel's \
         camera path (`bench --scene assets/tunnel.glb --camera-path \
         assets/tunnel-path.json`, the notebook's 2026-12-25 entry) 14 and 26.\n",
        post.map_or("—".into(), |p| format!("{p:.1}")),
        num(&all["frame_wall_ms"]),
        num(&default["frame_wall_ms"])
    );
}

/// `frame-scaling.json`: each pass's median at each size and its exponent against the pixels,
/// and the CPU's share of the frame at each size.
fn scaling_table(md: &mut String, scaling: &Value) {
    let sizes = scaling["sizes"].as_array().cloned().unwrap_or_default();
    let _ = writeln!(
        md,
        "### How the cost grows with the pixels\n\n`avance bench --scaling` ({} frames a \
         size): median GPU ms per pass at each size and the exponent k of ms ∝ pixels^k \
         (least squares over the sizes; 1 = proportional).\n",
        num(&scaling["frames"])
    );
    let mut headers: Vec<String> = vec!["pass".into()];
    headers.extend(
        sizes
            .iter()
            .map(|s| format!("{}×{} ms", num(&s["width"]), num(&s["height"]))),
    );
    headers.push("exponent".into());
    let rows: Vec<Vec<String>> = scaling["exponents"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|e| scaling_row(e, &sizes))
        .collect();
    let headers: Vec<&str> = headers.iter().map(String::as_str).collect();
    table(md, &headers, &rows, 1);
    let fractions: Vec<String> = sizes
        .iter()
        .map(|s| {
            format!(
                "{}×{}: {:.2} %",
                num(&s["width"]),
                num(&s["height"]),
                finite(&s["cpu_record_fraction"]).unwrap_or(f64::NAN) * 100.0
            )
        })
        .collect();
    let _ = writeln!(
        md,
        "CPU record+submit as a fraction of the frame's wall time: {}.\n",
        fractions.join("; ")
    );
}

/// The row of one exponent `e` (a pass, or `frame_wall`): its median at each size, then k.
fn scaling_row(e: &Value, sizes: &[Value]) -> Vec<String> {
    let name = e["name"].as_str().unwrap_or("");
    let mut row = vec![name.to_string()];
    for s in sizes {
        let ms = match name {
            "frame_wall" => s["frame_wall_ms"].clone(),
            _ => s["passes"]
                .as_array()
                .and_then(|ps| ps.iter().find(|p| p[0] == name))
                .map(|p| p[1].clone())
                .unwrap_or(Value::Null),
        };
        row.push(num(&ms));
    }
    row.push(finite(&e["exponent"]).map_or("—".into(), |k| format!("{k:.2}")));
    row
}

/// `frame-startup.json`: process start to the first frame, cold, warm and with the pipeline
/// cache alone.
fn startup(md: &mut String, st: &Value) {
    let _ = writeln!(
        md,
        "### Start-up\n\n`avance bench --startup --startup-runs 3`: process start to the first \
         finished frame, each run a child process timed from just before its spawn. **cold**: \
         empty pipeline cache and Mesa disk cache; **warm**: both filled by the run before; \
         **app**: the pipeline cache warm and Mesa's disk cache off.\n"
    );
    let mut rows = Vec::new();
    for (name, key) in [
        ("cold", "cold"),
        ("warm", "warm"),
        ("app", "pipeline_cache_only"),
    ] {
        let p = &st[key];
        rows.push(vec![
            name.to_string(),
            num(&p["total_ms"]["median"]),
            num(&p["total_ms"]["max"]),
            num(&p["before_renderer_ms"]["median"]),
            num(&p["renderer_ms"]["median"]),
            num(&p["frame_ms"]["median"]),
            num(&p["pipeline_cache_bytes"]),
            num(&p["driver_cache_bytes"]),
        ]);
    }
    table(
        md,
        &[
            "start",
            "total ms (median)",
            "total ms (max)",
            "before renderer",
            "Renderer::new",
            "first frame",
            "pipeline cache bytes",
            "driver cache bytes",
        ],
        &rows,
        1,
    );
}

/// `frame-window.json`: the frame presented in a window, or why it was not measured.
fn window(md: &mut String, data: &Path) {
    let _ = writeln!(md, "### In a window\n");
    let Some(w) = load(&data.join("frame-window.json")) else {
        let _ = writeln!(
            md,
            "Not measured: the report ran without a window system (set `DISPLAY` or \
             `WAYLAND_DISPLAY`, e.g. under Weston headless, and rerun `--only frame`).\n"
        );
        return;
    };
    let t = &w["frame_ms"];
    let _ = writeln!(
        md,
        "`avance bench --window --seconds 5 --baseline copy`: {} window, present mode {} \
         (asked {}), {} images, {}×{}: **{} fps**, frame time median {} ms, p95 {} ms, \
         p99 {} ms over {} frames; CPU record+submit {:.2} % of the median frame. The \
         same frames' passes:\n",
        num(&w["window_system"]),
        num(&w["present_mode"]),
        num(&w["present_mode_requested"]),
        num(&w["images"]),
        num(&w["settings"]["width"]),
        num(&w["settings"]["height"]),
        num(&w["fps"]),
        num(&t["median"]),
        num(&t["p95"]),
        num(&t["p99"]),
        num(&w["frames"]),
        finite(&w["cpu_record_fraction"]).unwrap_or(f64::NAN) * 100.0
    );
    let rows: Vec<Vec<String>> = w["passes"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|p| {
            vec![
                num(&p["name"]),
                num(&p["gpu_ms"]["median"]),
                num(&p["gpu_ms"]["p99"]),
                finite(&p["copy_multiple"]).map_or("—".into(), |m| format!("{m:.2}")),
            ]
        })
        .collect();
    table(md, &["pass", "median ms", "p99 ms", "× copy"], &rows, 1);
}
