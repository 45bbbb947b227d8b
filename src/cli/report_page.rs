//! The page `avance report` writes, from the files in its data directory alone: what a section
//! lacks is said, never invented.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;

use avance::passes::{bloom, dof, god_rays, motion_blur, ssao};

use super::report_all::{load, num, table};

/// A sweep on the page: which columns, which is its cost and which its error, what its default
/// is (matched on the keys a row has), and why the default is what it is.
struct Sweep {
    file: &'static str,
    title: &'static str,
    command: &'static str,
    /// Top-level keys worth a line (the sweep's size, its reference).
    facts: &'static [(&'static str, &'static str)],
    columns: &'static [(&'static str, &'static str)],
    cost: &'static str,
    error: (&'static str, &'static str),
    defaults: Value,
    /// More rows than this: the table shows the Pareto front and the default only.
    max_rows: usize,
    why: &'static str,
}

fn f(v: &Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

/// Indices of the rows no other row beats on both cost and error (rows without both skipped).
fn pareto(rows: &[Value], cost: &str, error: &str) -> Vec<usize> {
    let points: Vec<Option<(f64, f64)>> = rows
        .iter()
        .map(|r| Some((f(&r[cost])?, f(&r[error])?)))
        .collect();
    (0..rows.len())
        .filter(|&i| {
            let Some((c, e)) = points[i] else {
                return false;
            };
            !points.iter().enumerate().any(|(j, p)| {
                j != i && p.is_some_and(|(cj, ej)| cj <= c && ej <= e && (cj < c || ej < e))
            })
        })
        .collect()
}

/// Whether `row` has every value of `defaults` that it has a key for (and at least one).
fn matches(row: &Value, defaults: &Value) -> bool {
    let Some(d) = defaults.as_object() else {
        return false;
    };
    let mut any = false;
    for (k, v) in d {
        if let Some(r) = row.get(k) {
            any = true;
            let same = match (f(r), f(v)) {
                (Some(a), Some(b)) => (a - b).abs() <= 1e-6 * b.abs().max(1.0),
                _ => r == v,
            };
            if !same {
                return false;
            }
        }
    }
    any
}

fn settings_of(row: &Value, columns: &[(&str, &str)], cost: &str) -> String {
    let parts: Vec<String> = columns
        .iter()
        .take_while(|(k, _)| *k != cost)
        .map(|(k, h)| format!("{h} {}", num(&row[*k])))
        .collect();
    parts.join(", ")
}

/// The data directory as the page links it: relative to the page where it lies beside or
/// below it, else as given.
fn link(data: &Path, out: &Path) -> String {
    let base = out.parent().unwrap_or(Path::new(""));
    match data.strip_prefix(base) {
        Ok(p) if p.as_os_str().is_empty() => ".".into(),
        Ok(p) => p.display().to_string(),
        Err(_) => data.display().to_string(),
    }
}

fn sweep_section(
    md: &mut String,
    data: &Path,
    out: &Path,
    s: &Sweep,
    extra_default: Option<&Value>,
) {
    let _ = writeln!(md, "## {}\n", s.title);
    let Some(json) = load(&data.join(format!("{}.json", s.file))) else {
        let _ = writeln!(
            md,
            "Not measured: `{}` is not in the data directory (run `avance report --only {}`).\n",
            format_args!("{}.json", s.file),
            s.file
        );
        return;
    };
    let _ = write!(md, "`{}`", s.command);
    let facts: Vec<String> = s
        .facts
        .iter()
        .filter(|(k, _)| !json[*k].is_null())
        .map(|(k, label)| format!("{label} {}", num(&json[*k])))
        .collect();
    if !facts.is_empty() {
        let _ = write!(md, ": {}", facts.join(", "));
    }
    let _ = writeln!(md, ". {}\n", took(data, s.file));
    let rows: Vec<Value> = json["rows"].as_array().cloned().unwrap_or_default();
    let mut rows_all = rows.clone();
    let default_index = match extra_default {
        Some(d) => {
            rows_all.push(d.clone());
            Some(rows_all.len() - 1)
        }
        None => rows_all.iter().position(|r| matches(r, &s.defaults)),
    };
    let (error, error_name) = s.error;
    let front = pareto(&rows_all, s.cost, error);
    let shown: Vec<usize> = if rows_all.len() > s.max_rows {
        let mut v = front.clone();
        if let Some(d) = default_index.filter(|d| !v.contains(d)) {
            v.push(d);
        }
        v.sort_by(|&a, &b| {
            f(&rows_all[a][s.cost])
                .partial_cmp(&f(&rows_all[b][s.cost]))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let _ = writeln!(
            md,
            "{} rows; shown: the Pareto front of GPU ms against {error_name} ({} rows) and the \
             default. Every row is in `{}.json`.\n",
            rows_all.len(),
            front.len(),
            s.file
        );
        v
    } else {
        (0..rows_all.len()).collect()
    };
    let mut headers: Vec<&str> = s.columns.iter().map(|(_, h)| *h).collect();
    headers.push("");
    let table_rows: Vec<Vec<String>> = shown
        .iter()
        .map(|&i| {
            let r = &rows_all[i];
            let mut cells: Vec<String> = s.columns.iter().map(|(k, _)| num(&r[*k])).collect();
            let mut marks = Vec::new();
            if Some(i) == default_index {
                marks.push("default");
            }
            if front.contains(&i) {
                marks.push("front");
            }
            cells.push(marks.join(", "));
            cells
        })
        .collect();
    let right = s
        .columns
        .iter()
        .position(|(k, _)| *k == s.cost)
        .unwrap_or(0);
    table(md, &headers, &table_rows, right);
    let plot = data.join(format!("{}.png", s.file));
    if plot.is_file() {
        let _ = writeln!(
            md,
            "![{} — GPU ms against error]({}/{}.png)\n",
            s.title,
            link(data, out),
            s.file
        );
    }
    // Where the default stands, computed from the rows.
    let _ = write!(md, "**Default and why.** {}", s.why);
    match default_index.map(|d| &rows_all[d]) {
        None => {
            let _ = writeln!(
                md,
                "The default ({}) is not among the rows of this sweep.\n",
                s.defaults
            );
        }
        Some(d) => {
            let (cost, err) = (f(&d[s.cost]), f(&d[error]));
            let _ = write!(
                md,
                " Measured: {} — {} ms, {error_name} {}",
                settings_of(d, s.columns, s.cost),
                num(&d[s.cost]),
                num(&d[error])
            );
            let on_front = default_index.is_some_and(|i| front.contains(&i));
            let _ = write!(
                md,
                "; {} the Pareto front",
                if on_front { "on" } else { "not on" }
            );
            if let (Some(c), Some(e)) = (cost, err) {
                let better: Vec<&Value> = rows_all
                    .iter()
                    .filter(|r| {
                        f(&r[s.cost]).is_some_and(|rc| rc <= c)
                            && f(&r[error]).is_some_and(|re| re < e)
                    })
                    .collect();
                if let Some(best) = better.iter().min_by(|a, b| {
                    f(&a[error])
                        .partial_cmp(&f(&b[error]))
                        .unwrap_or(std::cmp::Ordering::Equal)
                }) {
                    let _ = write!(
                        md,
                        ". {} row(s) cost no more and err less; the best of them: {} — {} ms, {error_name} {}",
                        better.len(),
                        settings_of(best, s.columns, s.cost),
                        num(&best[s.cost]),
                        num(&best[error])
                    );
                }
                if let Some(lowest) = rows_all
                    .iter()
                    .filter(|r| f(&r[s.cost]).is_some() && f(&r[error]).is_some())
                    .min_by(|a, b| {
                        f(&a[error])
                            .partial_cmp(&f(&b[error]))
                            .unwrap_or(std::cmp::Ordering::Equal)
                    })
                {
                    if let (Some(lc), Some(le)) = (f(&lowest[s.cost]), f(&lowest[error])) {
                        if le < e {
                            let _ = write!(
                                md,
                                ". The lowest {error_name} of the sweep, {}, costs {:.2}× the default's GPU ms ({})",
                                num(&lowest[error]),
                                lc / c,
                                settings_of(lowest, s.columns, s.cost)
                            );
                        }
                    }
                }
            }
            let _ = writeln!(md, ".\n");
        }
    }
}

fn took(data: &Path, name: &str) -> String {
    let Some(t) = load(&data.join(format!("{name}.time.json"))) else {
        return String::new();
    };
    let seconds = f(&t["seconds"]).unwrap_or(0.0);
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

fn header(md: &mut String, data: &Path, out: &Path) {
    let dir = link(data, out);
    let _ = writeln!(
        md,
        "# avance: what every effect costs, and how far it is from the truth\n"
    );
    let _ = writeln!(
        md,
        "Written by `avance report` from the files in [`{dir}/`]({dir}/) (each section's JSON \
         and plots; `avance report --resume` keeps what is there, `--only SECTION` reruns one). \
         Every number was measured by the run named in its section.\n"
    );
    let Some(d) = load(&data.join("device.json")) else {
        let _ = writeln!(md, "No `device.json`: the machine is unknown.\n");
        return;
    };
    let m = &d["machine"];
    let _ = writeln!(
        md,
        "- **Device:** {} — {} {}, Vulkan {}, {}",
        num(&d["name"]),
        num(&d["driver"]),
        num(&d["driver_info"]),
        num(&d["api_version"]),
        num(&d["device_type"])
    );
    let _ = writeln!(
        md,
        "- **Machine:** {}, {} logical CPUs, {} GiB; {}, Linux {}",
        num(&m["cpu"]),
        num(&m["logical_cpus"]),
        num(&m["memory_gib"]),
        num(&m["os"]),
        num(&m["kernel"])
    );
    let _ = writeln!(
        md,
        "- **Commit:** {}; written {}\n",
        num(&m["commit"]),
        num(&m["date"])
    );
    if d["device_type"] == "Cpu" || d["device_type"] == "CPU" {
        let _ = writeln!(
            md,
            "**This device is a CPU rasteriser (lavapipe): its \"GPU\" times are CPU times**, on \
             the same cores as everything else the machine runs; they swing 20–30 % from run to \
             run. Ratios measured in one run (the multiples of the copy) are the steadier \
             numbers.\n"
        );
    }
}

fn frame_section(md: &mut String, data: &Path) {
    let _ = writeln!(md, "## The whole frame and the cost model\n");
    let Some(bench) = load(&data.join("frame-bench.json")) else {
        let _ = writeln!(md, "Not measured (run `avance report --only frame`).\n");
        return;
    };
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
    let mut rows = Vec::new();
    let mut over = Vec::new();
    for p in bench["passes"].as_array().into_iter().flatten() {
        let g = &p["gpu_ms"];
        let multiple = f(&p["copy_multiple"]);
        let bound = p["bandwidth_bound"].as_bool().unwrap_or(false);
        let goal = match (bound, multiple) {
            (true, Some(m)) if m <= super::bench::COPY_GOAL => "yes".to_string(),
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
    let _ = writeln!(
        md,
        "Wall clock {} ms a frame (two in flight: the device's throughput). CPU record+submit: \
         median {} µs, **{:.2} % of the frame**.",
        num(&bench["frame_wall_ms"]),
        num(&bench["cpu_record_submit_us"]["median"]),
        f(&bench["cpu_record_fraction"]).unwrap_or(f64::NAN) * 100.0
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
    if let Some(scaling) = load(&data.join("frame-scaling.json")) {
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
        let mut rows = Vec::new();
        for e in scaling["exponents"].as_array().into_iter().flatten() {
            let name = e["name"].as_str().unwrap_or("");
            let mut row = vec![name.to_string()];
            for s in &sizes {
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
            row.push(f(&e["exponent"]).map_or("—".into(), |k| format!("{k:.2}")));
            rows.push(row);
        }
        let headers: Vec<&str> = headers.iter().map(String::as_str).collect();
        table(md, &headers, &rows, 1);
        let fractions: Vec<String> = sizes
            .iter()
            .map(|s| {
                format!(
                    "{}×{}: {:.2} %",
                    num(&s["width"]),
                    num(&s["height"]),
                    f(&s["cpu_record_fraction"]).unwrap_or(f64::NAN) * 100.0
                )
            })
            .collect();
        let _ = writeln!(
            md,
            "CPU record+submit as a fraction of the frame's wall time: {}.\n",
            fractions.join("; ")
        );
    }
    if let Some(st) = load(&data.join("frame-startup.json")) {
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
    super::report_classic::section(md, data);
    let _ = writeln!(md, "### In a window\n");
    match load(&data.join("frame-window.json")) {
        None => {
            let _ = writeln!(
                md,
                "Not measured: the report ran without a window system (set `DISPLAY` or \
                 `WAYLAND_DISPLAY`, e.g. under Weston headless, and rerun `--only frame`).\n"
            );
        }
        Some(w) => {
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
                f(&w["cpu_record_fraction"]).unwrap_or(f64::NAN) * 100.0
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
                        f(&p["copy_multiple"]).map_or("—".into(), |m| format!("{m:.2}")),
                    ]
                })
                .collect();
            table(md, &["pass", "median ms", "p99 ms", "× copy"], &rows, 1);
        }
    }
}

/// A Markdown file of another command, its first heading dropped and the rest one level down.
fn embed(md: &mut String, data: &Path, out: &Path, file: &str, title: &str, command: &str) {
    let dir = link(data, out);
    let _ = writeln!(md, "## {title}\n");
    let Ok(text) = std::fs::read_to_string(data.join(file)) else {
        let _ = writeln!(md, "Not measured: `{file}` is not in the data directory.\n");
        return;
    };
    let name = file.trim_end_matches(".md");
    let _ = writeln!(
        md,
        "`{command}`, kept as [`{dir}/{file}`]({dir}/{file}). {}\n",
        took(data, name)
    );
    let mut first = true;
    for line in text.lines() {
        if first && line.starts_with("# ") {
            first = false;
            continue;
        }
        if line.starts_with('#') {
            let _ = writeln!(md, "##{line}");
        } else {
            let _ = writeln!(md, "{line}");
        }
    }
    let _ = writeln!(md);
}

fn hard_cases_section(md: &mut String, data: &Path) {
    let _ = writeln!(md, "## Exposure hard cases\n");
    let Some(h) = load(&data.join("hard-cases.json")) else {
        let _ = writeln!(
            md,
            "Not measured (run `avance report --only hard-cases`).\n"
        );
        return;
    };
    let _ = writeln!(
        md,
        "Frames uploaded into the HDR target at {}×{} (two frames, dt 0.1 s) and run through the \
         auto exposure alone (`exposure`), the whole post chain (`post`: exposure, mip bloom, \
         natural vignetting, a 150° equisolid fisheye) and the course's bloom (`course`). \
         `shift` is the metered EV minus the dark frame's; `excluded` the texels the meter left \
         out (NaN, ±Inf, and what became +Inf as a half float); `bad` non-finite or negative \
         texels in the chain's output; `black` black display pixels (the fisheye's corners \
         outside its circle are black by design). The meter clamps to [{}, {}] EV. {}\n",
        num(&h["width"]),
        num(&h["height"]),
        num(&h["ev_range"][0]),
        num(&h["ev_range"][1]),
        took(data, "hard-cases")
    );
    let rows: Vec<Vec<String>> = h["rows"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|r| {
            vec![
                num(&r["chain"]),
                num(&r["case"]),
                num(&r["target_ev"]),
                num(&r["ev"]),
                num(&r["shift_ev"]),
                num(&r["finite"]),
                num(&r["non_finite"]),
                num(&r["post_bad"]),
                num(&r["display_black"]),
            ]
        })
        .collect();
    table(
        md,
        &[
            "chain",
            "case",
            "target EV",
            "EV",
            "shift",
            "binned",
            "excluded",
            "bad",
            "black",
        ],
        &rows,
        2,
    );
    let bad: u64 = h["rows"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|r| r["post_bad"].as_u64())
        .sum();
    let _ = writeln!(
        md,
        "{}\n",
        if bad == 0 {
            "No chain left a non-finite or negative texel in any case."
        } else {
            "**Some chain left non-finite or negative texels: see `bad`.**"
        }
    );
}

pub fn page(data: &Path, out: &Path) -> anyhow::Result<String> {
    let mut md = String::new();
    header(&mut md, data, out);
    let _ = writeln!(
        md,
        "Sections: {}.\n",
        super::report_all::section_names().join(", ")
    );
    frame_section(&mut md, data);
    embed(
        &mut md,
        data,
        out,
        "terms.md",
        "What each term of the frame costs",
        "avance report speed",
    );
    let shadows_default = load(&data.join("shadows-defaults.json"))
        .and_then(|d| d["rows"].as_array().and_then(|r| r.first().cloned()));
    let sweeps = sweeps();
    for s in &sweeps {
        let extra = if s.file == "shadows" {
            shadows_default.as_ref()
        } else {
            None
        };
        sweep_section(&mut md, data, out, s, extra);
        if s.file == "ssao" {
            ssao_goal(&mut md, data);
        }
    }
    hard_cases_section(&mut md, data);
    embed(
        &mut md,
        data,
        out,
        "colour.md",
        "Colour science",
        "avance report color",
    );
    Ok(md)
}

fn ssao_goal(md: &mut String, data: &Path) {
    let Some(j) = load(&data.join("ssao.json")) else {
        return;
    };
    let g = &j["goal"];
    if g.is_null() {
        return;
    }
    let row = |r: &Value| {
        format!(
            "{} {} taps, noise {}, blur {}, {} resolution: {} ms, RMSE {}",
            num(&r["method"]),
            num(&r["samples"]),
            num(&r["noise"]),
            num(&r["blur"]),
            num(&r["resolution"]),
            num(&r["gpu_ms"]),
            num(&r["rmse"])
        )
    };
    let _ = writeln!(
        md,
        "The sweep's goal (a row with less error than the classic 64-tap hemisphere at a \
         fraction of its time): classic — {}; winner — {}; met: {}.\n",
        row(&g["classic"]),
        row(&g["winner"]),
        num(&g["met"])
    );
}

fn sweeps() -> Vec<Sweep> {
    vec![
        Sweep {
            file: "shadows",
            title: "Shadow maps",
            command: "avance sweep shadows",
            facts: &[
                ("width", "width"),
                ("height", "height"),
                ("receivers", "receiver pixels"),
                ("truly_shadowed", "truly shadowed"),
            ],
            columns: &[
                ("size", "size"),
                ("bias_constant", "bias const"),
                ("bias_slope", "bias slope"),
                ("normal_offset", "normal offset"),
                ("filter", "filter"),
                ("receiver_plane", "receiver plane"),
                ("gpu_ms", "frame GPU ms"),
                ("shadow_ms", "shadow ms"),
                ("acne_pct", "acne %"),
                ("leak_pct", "leak %"),
                ("misclassified_pct", "misclassified %"),
                ("flip_mean", "FLIP"),
            ],
            cost: "gpu_ms",
            error: ("misclassified_pct", "misclassified %"),
            defaults: Value::Null,
            max_rows: 24,
            why: "Against a ray-traced truth of which receiver pixels the key light reaches. The \
                  default is the render's (`--shadow-size`, `--shadow-bias`, \
                  `--shadow-normal-offset`, `--pcf`), measured by `sweep shadows --at-defaults` \
                  (its own row, added below the grid's).",
        },
        Sweep {
            file: "ssao",
            title: "Screen-space ambient occlusion",
            command: "avance sweep ssao",
            facts: &[
                ("width", "width"),
                ("height", "height"),
                ("radius", "radius"),
                ("rays", "reference rays a pixel"),
            ],
            columns: &[
                ("method", "method"),
                ("samples", "taps"),
                ("noise", "noise"),
                ("blur", "blur"),
                ("resolution", "resolution"),
                ("gpu_ms", "GPU ms"),
                ("rmse", "RMSE"),
                ("mae", "MAE"),
                ("bias", "bias"),
                ("banding", "banding"),
            ],
            cost: "gpu_ms",
            error: ("rmse", "RMSE"),
            defaults: json(&ssao::Config::default()),
            max_rows: 24,
            why: "Against ray-traced AO over the same radius. The default is the sweep's choice \
                  on the default scene: the horizon estimator, rotation noise and the bilateral \
                  blur at half resolution.",
        },
        Sweep {
            file: "bloom",
            title: "Bloom",
            command: "avance sweep bloom",
            facts: &[],
            columns: &[
                ("method", "method"),
                ("width", "width"),
                ("height", "height"),
                ("levels", "levels"),
                ("sigma", "σ"),
                ("gpu_ms", "GPU ms"),
                ("rmse", "RMSE"),
                ("flip_mean", "FLIP"),
                ("energy_ratio", "energy ratio"),
            ],
            cost: "gpu_ms",
            error: ("flip_mean", "FLIP"),
            defaults: serde_json::json!({
                "method": "mip",
                "levels": bloom::DEFAULT_LEVELS,
                "width": 1280,
            }),
            max_rows: 30,
            why: "Each method against the exact convolution it approximates (the mip chain's \
                  kernel, the course's Gaussian), so the error is the implementation's, not the \
                  look's. The default is the energy-conserving mip chain.",
        },
        Sweep {
            file: "dof",
            title: "Depth of field",
            command: "avance sweep dof",
            facts: &[
                ("width", "width"),
                ("height", "height"),
                ("subframes", "lens samples in the reference"),
                ("aperture", "aperture (m)"),
            ],
            columns: &[
                ("samples", "taps"),
                ("resolution", "resolution"),
                ("gpu_ms", "GPU ms"),
                ("rmse", "RMSE"),
                ("flip_mean", "FLIP"),
            ],
            cost: "gpu_ms",
            error: ("rmse", "RMSE"),
            defaults: json(&dof::Config::default()),
            max_rows: 30,
            why: "Against the average of pinhole renders over the thin lens's aperture. The row \
                  without taps is the sharp frame (no DOF). Half resolution was measured worse \
                  at every tap count, so the default gathers at full resolution.",
        },
        Sweep {
            file: "motion-blur",
            title: "Motion blur",
            command: "avance sweep motion-blur",
            facts: &[
                ("width", "width"),
                ("height", "height"),
                ("shutter", "shutter"),
                ("subframes", "sub-frames in the reference"),
            ],
            columns: &[
                ("samples", "samples"),
                ("tile", "tile"),
                ("gpu_ms", "GPU ms"),
                ("rmse", "RMSE"),
                ("flip_mean", "FLIP"),
            ],
            cost: "gpu_ms",
            error: ("rmse", "RMSE"),
            defaults: json(&motion_blur::Config::default()),
            max_rows: 30,
            why: "Against the average of sub-frame renders over the shutter. The row without \
                  samples is the unblurred frame.",
        },
        Sweep {
            file: "god-rays",
            title: "God rays",
            command: "avance sweep god-rays",
            facts: &[
                ("width", "width"),
                ("height", "height"),
                ("steps", "reference steps"),
            ],
            columns: &[
                ("samples", "samples"),
                ("gpu_ms", "GPU ms"),
                ("rmse", "normalised RMSE"),
                ("flip_mean", "FLIP"),
                ("correlation", "correlation"),
            ],
            cost: "gpu_ms",
            error: ("rmse", "normalised RMSE"),
            defaults: json(&god_rays::Config::default()),
            max_rows: 30,
            why: "Against ray-marched single scattering in the scene's shadow-casting geometry, \
                  compared in shape (both normalised: the course's radial blur has no physical \
                  scale).",
        },
        Sweep {
            file: "aa",
            title: "Anti-aliasing",
            command: "avance sweep aa",
            facts: &[
                ("width", "width"),
                ("height", "height"),
                ("supersample", "reference supersampling (per axis)"),
                ("edge_pixels", "edge pixels"),
            ],
            columns: &[
                ("label", "method"),
                ("gpu_ms", "frame GPU ms"),
                ("extra_ms", "AA ms"),
                ("rmse", "RMSE"),
                ("flip_mean", "FLIP"),
                ("edge_rmse", "edge RMSE"),
                ("edge_flip", "edge FLIP"),
                ("stability", "flicker (codes)"),
                ("ghosting_rmse", "ghosting"),
                ("pan_rmse", "pan"),
            ],
            cost: "gpu_ms",
            error: ("edge_rmse", "edge RMSE"),
            defaults: serde_json::json!({ "label": "none" }),
            max_rows: 30,
            why: "Against a supersampled reference, on edges above all. The shipped default is \
                  no AA (`--aa none`): each method costs and trades something (TAA ghosts and \
                  flickers, FXAA blurs texture), so it is the user's choice; the table is what \
                  to choose by.",
        },
    ]
}

/// A default config as JSON, for row matching.
fn json<T: serde::Serialize>(v: &T) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_front_keeps_only_rows_nothing_beats_on_both() {
        let rows = vec![
            json!({"ms": 1.0, "e": 0.5}),
            json!({"ms": 2.0, "e": 0.4}),
            json!({"ms": 2.0, "e": 0.6}),  // beaten by the first
            json!({"ms": null, "e": 0.1}), // no cost: off the front
            json!({"ms": 3.0, "e": 0.4}),  // ties the second on error, costs more
            json!({"ms": 4.0, "e": 0.1}),
        ];
        assert_eq!(pareto(&rows, "ms", "e"), vec![0, 1, 5]);
    }

    #[test]
    fn a_default_matches_on_the_keys_a_row_has() {
        let defaults = json!({"samples": 32, "max_radius": 16.0, "resolution": "full"});
        assert!(matches(
            &json!({"samples": 32, "resolution": "full", "rmse": 1}),
            &defaults
        ));
        assert!(!matches(
            &json!({"samples": 32, "resolution": "half"}),
            &defaults
        ));
        assert!(!matches(
            &json!({"samples": null, "resolution": null}),
            &defaults
        ));
        assert!(
            !matches(&json!({"rmse": 1}), &defaults),
            "no shared key is no match"
        );
        assert!(matches(
            &json!({"sigma": 2.0000001}),
            &json!({"sigma": 2.0})
        ));
    }

    #[test]
    fn numbers_keep_four_significant_figures() {
        assert_eq!(num(&json!(0.0123456)), "0.01235");
        assert_eq!(num(&json!(1234.5678)), "1235");
        assert_eq!(num(&json!(12)), "12");
        assert_eq!(num(&json!(null)), "—");
        assert_eq!(num(&json!(true)), "yes");
    }
}
