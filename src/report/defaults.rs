//! Every effect's default against the effect off and against the course's classic setting, on
//! the scene where the effect shows (issue 23 §5): the errors come from each effect's sweep file
//! (the same rows, the same truth), the cost from a benchmark of the default frame at the
//! effect's default, on that scene, with the copy timed in the same run
//! (`defaults-KEY.json`, written by `avance report --only defaults`).
//!
//! An effect whose default is further from the truth than leaving it off teaches the wrong
//! lesson: the table says so in its own column, and the effect's page says why.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::{json, Value};

use crate::passes;

use super::markdown::{finite, link, load, num, table, took};
use super::{sweep_section, sweeps};

/// How a row of an effect's sweep file is found.
#[derive(Clone, Copy)]
enum Pick {
    /// The first row that matches the sweep's own default (`sweeps.rs`).
    SweepDefault,
    /// The first row that matches these values (on the keys a row has).
    Row(fn() -> Value),
    /// The first row of another file (`shadows-defaults.json`: the default measured apart).
    FileRow(&'static str),
    /// An object at this path of keys in the sweep file (its `off`, its `goal.classic`).
    Key(&'static [&'static str]),
    /// An object at this key of the default row (bloom's `off`: each row's own truth).
    DefaultKey(&'static str),
    /// Shadows off: every truly shadowed receiver lit (misclassified = shadowed / receivers).
    ShadowsOff,
}

/// One effect on its scene.
pub struct Effect {
    /// The section's file name: `defaults-KEY.json`.
    pub key: &'static str,
    pub name: &'static str,
    /// The sweep file its errors come from (without `.json`), a section of the report.
    pub sweep: &'static str,
    /// Its scene in `assets/`.
    pub scene: &'static str,
    /// The flags that turn it on at its defaults (beside the lesson's own, [`bench_flags`]).
    pub flags: &'static [&'static str],
    /// The names of its passes (prefixes) in the bench's table.
    pub passes: &'static [&'static str],
    /// The two errors the table gives (key in a row, heading).
    errors: [(&'static str, &'static str); 2],
    default: Pick,
    off: Pick,
    /// The course's (or the literature's) classic setting, in words, and its row; None where
    /// the course gives no setting.
    classic: Option<(&'static str, Pick)>,
    /// What the default is measured against.
    truth: &'static str,
}

/// The effects that have a truth, in the page's order.
pub const EFFECTS: [Effect; 7] = [
    Effect {
        key: "shadows",
        name: "Shadow maps",
        sweep: "shadows",
        scene: "default.glb",
        flags: &[],
        passes: &["shadow"],
        errors: [
            ("misclassified_pct", "misclassified %"),
            ("flip_mean", "FLIP"),
        ],
        default: Pick::FileRow("shadows-defaults"),
        off: Pick::ShadowsOff,
        classic: Some((
            "2048² map, constant + slope bias (500, 1.5), no normal offset, PCF 3×3",
            Pick::Row(|| {
                json!({"size": 2048, "bias_constant": 500.0, "bias_slope": 1.5,
                       "normal_offset": 0.0, "filter": "3x3", "receiver_plane": false})
            }),
        )),
        truth: "ray-traced visibility of the key light",
    },
    Effect {
        key: "ssao",
        name: "SSAO",
        sweep: "ssao",
        scene: "default.glb",
        flags: &["--ssao"],
        // The prepass writes the normals SSAO reads; the default frame has none without it.
        passes: &["prepass", "ssao"],
        errors: [("rmse", "RMSE"), ("mae", "MAE")],
        default: Pick::SweepDefault,
        off: Pick::Key(&["off"]),
        classic: Some((
            "hemisphere, 64 taps, 4×4 noise, box blur, full resolution",
            Pick::Key(&["goal", "classic"]),
        )),
        truth: "ray-traced AO over the same radius",
    },
    Effect {
        key: "bloom",
        name: "Bloom",
        sweep: "bloom",
        scene: "default.glb",
        flags: &[],
        passes: &["bloom_"],
        errors: [("rmse", "RMSE"), ("flip_mean", "FLIP")],
        default: Pick::SweepDefault,
        off: Pick::DefaultKey("off"),
        classic: Some((
            "the course's Gaussian at its default σ, half resolution",
            Pick::Row(
                || json!({"method": "course", "sigma": passes::bloom::DEFAULT_SIGMA, "width": 1280}),
            ),
        )),
        truth: "the exact convolution each setting approximates",
    },
    Effect {
        key: "dof",
        name: "Depth of field",
        sweep: "dof-lesson",
        scene: "lesson-dof.glb",
        flags: &[],
        passes: &["dof_"],
        errors: [("rmse", "RMSE"), ("flip_mean", "FLIP")],
        default: Pick::SweepDefault,
        off: Pick::Row(|| json!({"samples": null})),
        classic: None,
        truth: "the thin lens's average over its aperture",
    },
    Effect {
        key: "motion-blur",
        name: "Motion blur",
        sweep: "motion-blur-lesson",
        scene: "lesson-motion.glb",
        flags: &[],
        passes: &["motion_blur"],
        errors: [("rmse", "RMSE"), ("flip_mean", "FLIP")],
        default: Pick::SweepDefault,
        off: Pick::Row(|| json!({"samples": null})),
        classic: None,
        truth: "sub-frames averaged over the shutter",
    },
    Effect {
        key: "god-rays",
        name: "God rays",
        sweep: "god-rays-lesson",
        scene: "lesson-god-rays.glb",
        flags: &["--god-rays"],
        passes: &["god_rays"],
        errors: [("rmse", "normalised RMSE"), ("flip_mean", "FLIP")],
        default: Pick::SweepDefault,
        off: Pick::Key(&["off"]),
        classic: Some((
            "GPU Gems 3 ch. 13's radial blur, 64 samples, half resolution",
            Pick::Row(|| json!({"method": "radial", "samples": 64, "resolution": "half"})),
        )),
        truth: "ray-marched single scattering, compared in shape",
    },
    Effect {
        key: "aa",
        name: "Anti-aliasing (`--aa taa`)",
        sweep: "aa-lesson",
        scene: "lesson-aa.glb",
        flags: &["--aa", "taa"],
        passes: &["taa"],
        // The sweep's own beats_off pair (src/sweep/aa.rs): the whole frame's RMSE and FLIP.
        errors: [("rmse", "RMSE"), ("flip_mean", "FLIP")],
        default: Pick::Row(|| json!({"label": "taa"})),
        off: Pick::Row(|| json!({"label": "none"})),
        classic: Some(("MSAA 4×", Pick::Row(|| json!({"label": "msaa4"})))),
        truth: "a 4×4 supersampled frame",
    },
];

/// The flags of the benchmark that costs `effect`'s default on its scene (`scene` its path):
/// the lens and the shutter are the sweep's own (from its file, `sweep`), so the cost is of
/// the frame the errors are of.
pub fn bench_flags(effect: &Effect, scene: &Path, sweep: Option<&Value>) -> Vec<String> {
    let mut f: Vec<String> = vec!["--scene".into(), scene.display().to_string()];
    f.extend(effect.flags.iter().map(|s| s.to_string()));
    let value = |k: &str| sweep.and_then(|s| finite(&s[k]));
    match effect.key {
        "dof" => {
            let lens = sweep.map(|s| &s["lens"]);
            let d = passes::dof::Params::default();
            let get = |k: &str, or: f32| lens.and_then(|l| finite(&l[k])).unwrap_or(f64::from(or));
            f.extend([
                "--dof".into(),
                format!(
                    "{},{},{}",
                    get("focal_mm", d.focal_mm),
                    get("f_number", d.f_number),
                    get("focus_m", d.focus_m)
                ),
            ]);
        }
        "motion-blur" => {
            let default = passes::motion_blur::Params::default().shutter;
            let shutter = value("shutter").unwrap_or(f64::from(default));
            f.extend(["--motion-blur".into(), shutter.to_string()]);
        }
        _ => {}
    }
    f
}

/// The row `pick` names in the sweep file `json` (with the default row `default`, for
/// [`Pick::DefaultKey`]).
fn pick(
    data: &Path,
    effect: &Effect,
    json: &Value,
    default: Option<&Value>,
    p: Pick,
) -> Option<Value> {
    let rows = json["rows"].as_array()?;
    let first = |want: &Value| {
        rows.iter()
            .find(|r| sweep_section::matches(r, want))
            .cloned()
    };
    match p {
        Pick::SweepDefault => sweeps::default_row(json, effect.sweep).cloned(),
        Pick::Row(want) => first(&want()),
        Pick::FileRow(file) => load(&data.join(format!("{file}.json")))?["rows"]
            .as_array()?
            .first()
            .cloned(),
        Pick::Key(path) => {
            let v = path.iter().fold(json, |v, k| &v[*k]);
            v.is_object().then(|| v.clone())
        }
        Pick::DefaultKey(k) => default.map(|d| d[k].clone()).filter(Value::is_object),
        Pick::ShadowsOff => {
            let receivers = finite(&json["receivers"])?;
            let shadowed = finite(&json["truly_shadowed"])?;
            Some(json!({"misclassified_pct": 100.0 * shadowed / receivers.max(1.0)}))
        }
    }
}

/// "RMSE 0.0434, FLIP 0.0319" (a dash for an error the row lacks).
fn errors(effect: &Effect, row: Option<&Value>) -> String {
    let Some(row) = row else {
        return "—".into();
    };
    let parts: Vec<String> = effect
        .errors
        .iter()
        .map(|(k, h)| format!("{h} {}", num(&row[*k])))
        .collect();
    parts.join(", ")
}

/// Lower than `off` on every error both rows have (None where they share none: shadows off has
/// no FLIP, so the shadow row compares on misclassified pixels alone).
fn beats(effect: &Effect, row: Option<&Value>, off: Option<&Value>) -> Option<bool> {
    let (row, off) = (row?, off?);
    let pairs: Vec<(f64, f64)> = effect
        .errors
        .iter()
        .filter_map(|(k, _)| Some((finite(&row[*k])?, finite(&off[*k])?)))
        .collect();
    (!pairs.is_empty()).then(|| pairs.iter().all(|(a, b)| a < b))
}

/// The effect's passes in copies, summed, from its benchmark (`defaults-KEY.json`), and the
/// frame's wall clock.
fn cost(data: &Path, effect: &Effect) -> (String, String) {
    let Some(bench) = load(&data.join(format!("defaults-{}.json", effect.key))) else {
        return ("—".into(), "—".into());
    };
    let mut copies = 0.0;
    let mut names = Vec::new();
    for p in bench["passes"].as_array().into_iter().flatten() {
        let name = p["name"].as_str().unwrap_or("");
        if effect.passes.iter().any(|prefix| name.starts_with(prefix)) {
            if let Some(c) = finite(&p["copy_multiple"]) {
                copies += c;
                names.push(name.to_string());
            }
        }
    }
    let copies = if names.is_empty() {
        "—".into()
    } else {
        format!("{} ({})", num(&json!(copies)), names.len())
    };
    (copies, num(&bench["frame_wall_ms"]))
}

/// One effect's row of the table, and whether its default beats off (None: not known).
fn effect_row(data: &Path, effect: &Effect) -> (Vec<String>, Option<bool>) {
    let json = load(&data.join(format!("{}.json", effect.sweep)));
    let get = |p: Pick, default: Option<&Value>| {
        json.as_ref()
            .and_then(|j| pick(data, effect, j, default, p))
    };
    let default = get(effect.default, None);
    let off = get(effect.off, default.as_ref());
    let classic = effect
        .classic
        .map(|(words, p)| (words, get(p, default.as_ref())));
    let beats_off = beats(effect, default.as_ref(), off.as_ref());
    let (copies, wall) = cost(data, effect);
    let row = vec![
        effect.name.to_string(),
        format!("`{}`", effect.scene),
        effect.truth.to_string(),
        errors(effect, default.as_ref()),
        errors(effect, off.as_ref()),
        match &classic {
            Some((words, row)) => format!("{words}: {}", errors(effect, row.as_ref())),
            None => "— (the course gives no setting)".into(),
        },
        match beats_off {
            Some(true) => "yes".into(),
            Some(false) => "**no**".into(),
            None => "—".into(),
        },
        copies,
        wall,
    ];
    (row, beats_off)
}

/// The section: one row an effect.
pub(crate) fn section(md: &mut String, data: &Path, out: &Path) {
    let dir = link(data, out);
    let _ = writeln!(
        md,
        "Each effect's default against the effect off and against the classic setting, on the \
         scene where the effect shows, each against its sweep's truth (the errors are the rows \
         of each effect's sweep in the report). *Beats off*: lower on both errors than off. The \
         cost: the effect's passes in copies of the frame, `avance bench --baseline copy \
         --frames 20` at 1280×720 on the same scene with the effect at its default (files \
         [`{dir}/defaults-*.json`]({dir}/)); the number of passes in brackets (bloom's: its \
         chain, not the composite the tonemap does).",
    );
    let took = took(data, "defaults");
    let _ = writeln!(
        md,
        "{}",
        if took.is_empty() {
            String::new()
        } else {
            format!("{took}\n")
        }
    );
    let mut rows = Vec::new();
    let mut losers = Vec::new();
    for effect in &EFFECTS {
        let (row, beats_off) = effect_row(data, effect);
        if beats_off == Some(false) {
            losers.push(effect.name);
        }
        rows.push(row);
    }
    table(
        md,
        &[
            "effect",
            "scene",
            "truth",
            "default",
            "off",
            "classic",
            "beats off",
            "× copy",
            "frame wall ms",
        ],
        &rows,
        6,
    );
    if !losers.is_empty() {
        let _ = writeln!(
            md,
            "Defaults that do not beat off on their scene: {}. Each effect's page says why, and \
             what would change it.\n",
            losers.join(", ")
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data_dir(name: &str) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("avance-defaults-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn write(dir: &Path, file: &str, value: Value) {
        std::fs::write(dir.join(file), value.to_string()).unwrap();
    }

    /// The row of the effect called `name` in the section's table.
    fn row<'a>(md: &'a str, name: &str) -> &'a str {
        md.lines()
            .find(|l| l.starts_with(&format!("| {name} |")))
            .unwrap_or_else(|| panic!("no row for {name} in:\n{md}"))
    }

    /// The default is found by the sweep's own defaults, off by its row, and a default that is
    /// lower in RMSE but higher in FLIP than off is said not to beat it.
    #[test]
    fn a_default_worse_than_off_on_one_error_does_not_beat_it() {
        let dir = data_dir("beats");
        let mb = passes::motion_blur::Config::default();
        write(
            &dir,
            "motion-blur-lesson.json",
            json!({"shutter": 0.25, "rows": [
                {"samples": null, "tile": null, "rmse": 0.010, "flip_mean": 0.006},
                {"samples": 5, "tile": 10, "rmse": 0.002, "flip_mean": 0.001},
                {"samples": mb.samples, "tile": mb.tile, "rmse": 0.008, "flip_mean": 0.007},
            ]}),
        );
        let dof = passes::dof::Config::default();
        write(
            &dir,
            "dof-lesson.json",
            json!({"rows": [
                {"samples": null, "resolution": null, "rmse": 0.08, "flip_mean": 0.06},
                {"samples": dof.samples, "resolution": "full", "rmse": 0.07, "flip_mean": 0.07},
                {"samples": dof.samples, "resolution": "half", "rmse": 0.04, "flip_mean": 0.03},
            ]}),
        );
        let mut md = String::new();
        section(&mut md, &dir, &dir.join("REPORT.md"));
        let motion = row(&md, "Motion blur");
        assert!(motion.contains("RMSE 0.008000, FLIP 0.007000"), "{motion}");
        assert!(motion.contains("RMSE 0.01000, FLIP 0.006000"), "{motion}");
        assert!(motion.contains("| **no** |"), "{motion}");
        assert!(row(&md, "Depth of field").contains("| yes |"), "{md}");
        assert!(
            md.contains("do not beat off on their scene: Motion blur."),
            "{md}"
        );
        // No sweep file: nothing is invented.
        assert!(row(&md, "SSAO").contains("| — | — |"), "{md}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The cost is of the frame the errors are of: the sweep's lens and shutter.
    #[test]
    fn the_bench_takes_the_sweeps_lens_and_shutter() {
        let scene = Path::new("assets/lesson-dof.glb");
        let dof = EFFECTS.iter().find(|e| e.key == "dof").unwrap();
        let lens = json!({"lens": {"focal_mm": 85.0, "f_number": 1.4, "focus_m": 15.5}});
        let f = bench_flags(dof, scene, Some(&lens));
        let at = f.iter().position(|a| a == "--dof").unwrap();
        assert_eq!(f[at + 1], "85,1.4,15.5");
        let motion = EFFECTS.iter().find(|e| e.key == "motion-blur").unwrap();
        let f = bench_flags(motion, scene, Some(&json!({"shutter": 0.25})));
        assert_eq!(f[f.len() - 2..], ["--motion-blur", "0.25"]);
    }
}
