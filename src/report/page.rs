//! The page `avance report` writes, from the files in its data directory alone: what a section
//! lacks is said, never invented. [`page`] is the whole page; [`section`] renders one section's
//! Markdown alone (the text the page puts under that section's heading), by its key in
//! [`SECTIONS`], for other pages that show the same measurements.
//!
//! The sections' parts: the whole frame in `frame_section.rs` (and the classic frame in
//! `classic.rs`), the sweeps in `sweep_section.rs` as `sweeps.rs` describes them, the Markdown
//! helpers in `markdown.rs`.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;

use crate::error::Result;

use super::markdown::{finite, link, load, num, table, took};
use super::{defaults, frame_section, kernels, sweep_section, sweeps};

/// The page's sections in its order, by the keys `avance report --only` and the
/// `<!-- report:KEY -->` blocks name them.
pub const SECTIONS: [&str; 18] = [
    "frame",
    "frame-all",
    "kernels",
    "terms",
    "shadows",
    "ssao",
    "bloom",
    "dof",
    "dof-lesson",
    "motion-blur",
    "motion-blur-lesson",
    "god-rays",
    "god-rays-lesson",
    "aa",
    "aa-lesson",
    "defaults",
    "hard-cases",
    "colour",
];

/// The page, from the files in `data`; links relative to `out`'s folder.
pub fn page(data: &Path, out: &Path) -> Result<String> {
    let mut md = String::new();
    header(&mut md, data, out);
    let _ = writeln!(md, "Sections: {}.\n", SECTIONS.join(", "));
    for key in SECTIONS {
        if let Some((title, body)) = render(data, out, key) {
            let _ = writeln!(md, "## {title}\n");
            md.push_str(&body);
        }
    }
    Ok(md)
}

/// The Markdown the page puts under the heading of the section `key` (one of [`SECTIONS`]),
/// from the files in `data`, its links relative to `out`'s folder; None for another key.
pub fn section(data: &Path, out: &Path, key: &str) -> Option<String> {
    render(data, out, key).map(|(_, body)| body)
}

/// The heading of the section `key` (one of [`SECTIONS`]); None for another key.
pub fn title(key: &str) -> Option<&'static str> {
    match key {
        "frame" => Some("The whole frame and the cost model"),
        "frame-all" => Some("Every effect at once"),
        "kernels" => Some("Fragment or compute: the post passes with two kernels"),
        "terms" => Some("What each term of the frame costs"),
        "hard-cases" => Some("Exposure hard cases"),
        "defaults" => Some("Every default against off, on its scene"),
        "colour" => Some("Colour science"),
        _ => sweeps::sweep(key).map(|s| s.title),
    }
}

/// The section `key`'s heading and the Markdown under it.
fn render(data: &Path, out: &Path, key: &str) -> Option<(&'static str, String)> {
    let title = title(key)?;
    let mut md = String::new();
    match key {
        "frame" => frame_section::section(&mut md, data),
        "frame-all" => frame_section::all_effects(&mut md, data),
        "kernels" => kernels::section(&mut md, data),
        "terms" => embed(&mut md, data, out, "terms.md", "avance report speed"),
        "hard-cases" => hard_cases(&mut md, data),
        "defaults" => defaults::section(&mut md, data, out),
        "colour" => embed(&mut md, data, out, "colour.md", "avance report color"),
        _ => sweep(&mut md, data, out, key)?,
    }
    Some((title, md))
}

/// A sweep's section (None for a key that is not a sweep's): the shadows' default is its own
/// run (`shadows-defaults.json`), the SSAO sweep adds its goal.
fn sweep(md: &mut String, data: &Path, out: &Path, key: &str) -> Option<()> {
    let s = sweeps::sweep(key)?;
    let shadows_default = match key {
        "shadows" => load(&data.join("shadows-defaults.json"))
            .and_then(|d| d["rows"].as_array().and_then(|r| r.first().cloned())),
        _ => None,
    };
    sweep_section::section(md, data, out, &s, shadows_default.as_ref());
    if key == "ssao" {
        ssao_goal(md, data);
    }
    if key == "dof" || key == "dof-lesson" {
        dof_convergence(md, data, key);
    }
    Some(())
}

/// The page's title, what wrote it, and the device and machine (`device.json`).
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

/// A Markdown file of another command (`file` in `data`, written by `command`), its first heading
/// dropped and the rest one level down.
fn embed(md: &mut String, data: &Path, out: &Path, file: &str, command: &str) {
    let dir = link(data, out);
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

/// `hard-cases.json`: each chain's meter and output on each hard case.
fn hard_cases(md: &mut String, data: &Path) {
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
    let rows = hard_case_rows(&h);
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

/// One row a chain and case: the meter's target and EV, the shift, the texels binned and
/// excluded, the bad texels and black pixels.
fn hard_case_rows(h: &Value) -> Vec<Vec<String>> {
    h["rows"]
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
        .collect()
}

/// Under the SSAO sweep: its goal (`goal` in `ssao.json`), the classic row, the winner, and
/// whether it was met.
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

/// `KEY.json`'s convergence: the reference against one of more lens positions, as a fraction of
/// the default row's error (issue 23: at most a tenth, else the rows measure the reference's
/// noise).
fn dof_convergence(md: &mut String, data: &Path, key: &str) {
    let Some(j) = load(&data.join(format!("{key}.json"))) else {
        return;
    };
    let c = &j["convergence"];
    let (Some(rmse), Some(flip)) = (finite(&c["rmse"]), finite(&c["flip_mean"])) else {
        return;
    };
    let default = sweeps::default_row(&j, key);
    let ratio = |k: &str, e: f64| default.and_then(|d| finite(&d[k])).map(|d| e / d);
    let (r, f) = (ratio("rmse", rmse), ratio("flip_mean", flip));
    let share = |x: Option<f64>| x.map_or("—".into(), |x| format!("{x:.2}×"));
    let verdict = match (r, f) {
        (Some(r), Some(f)) if r <= 0.1 && f <= 0.1 => "The reference has converged",
        (Some(_), Some(_)) => "The reference has not converged",
        _ => "The reference's convergence",
    };
    let _ = writeln!(
        md,
        "**{verdict}**: against one of {} lens positions, the {}-position reference's RMSE is \
         {} and FLIP {}, {} and {} the default's (the goal: a tenth at most).\n",
        num(&c["subframes"]),
        num(&j["subframes"]),
        num(&c["rmse"]),
        num(&c["flip_mean"]),
        share(r),
        share(f)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every key has a heading, another key has no section, and a section alone is what the
    /// page puts under its heading.
    #[test]
    fn each_section_alone_is_the_page_under_its_heading() {
        assert!(SECTIONS.iter().all(|k| title(k).is_some()));
        assert!(section(Path::new("."), Path::new("REPORT.md"), "sparkles").is_none());
        let dir = std::env::temp_dir().join(format!("avance-page-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("REPORT.md");
        let page = page(&dir, &out).unwrap();
        for key in SECTIONS {
            let under = format!(
                "## {}\n\n{}",
                title(key).unwrap(),
                section(&dir, &out, key).unwrap()
            );
            assert!(page.contains(&under), "{key}: {page}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
