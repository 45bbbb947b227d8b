//! The effects' lesson scenes (`assets/lesson-*.glb`, from `cargo xtask assets`): each renders
//! clean under validation at 160×90 with its effect on, and shows what it is for — the effect
//! changes the picture (the sun of the god-rays lesson is in view, its shafts are not faded out),
//! the motion lesson moves, the AA lesson is made of lines finer than a pixel.

use std::path::PathBuf;
use std::process::{Command, Output};

fn scene(name: &str) -> String {
    format!("{}/assets/lesson-{name}.glb", env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("avance-lessons-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Renders `lesson` at 160×90 under validation with `flags`; the display image, and the JSON.
fn render(lesson: &str, flags: &[&str], tag: &str) -> (image::RgbaImage, serde_json::Value) {
    let (png, json) = (
        scratch(&format!("{tag}.png")),
        scratch(&format!("{tag}.json")),
    );
    let runtime = scratch("xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    let output: Output = Command::new(env!("CARGO_BIN_EXE_avance"))
        .args([
            "render",
            "--validate",
            "--width",
            "160",
            "--height",
            "90",
            "--scene",
        ])
        .arg(scene(lesson))
        .args(flags)
        .arg("--out")
        .arg(&png)
        .arg("--json")
        .arg(&json)
        .env("XDG_RUNTIME_DIR", &runtime)
        .env("XDG_CACHE_HOME", scratch("cache"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{lesson} {flags:?}: {stderr}");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(
        report["validation"]["errors"], 0,
        "{lesson} {flags:?}: {stderr}"
    );
    assert_eq!(
        report["validation"]["warnings"], 0,
        "{lesson} {flags:?}: {stderr}"
    );
    (image::open(&png).unwrap().to_rgba8(), report)
}

/// Mean absolute difference of two images, in 8-bit codes.
fn difference(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let sum: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(&x, &y)| u64::from(x.abs_diff(y)))
        .sum();
    sum as f64 / a.as_raw().len() as f64
}

fn passes(report: &serde_json::Value) -> Vec<String> {
    report["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn the_dof_lesson_blurs_what_is_out_of_focus() {
    let (sharp, _) = render("dof", &[], "dof-off");
    let (blurred, report) = render("dof", &["--dof", "50,1.4,4.3"], "dof-on");
    assert!(passes(&report).contains(&"dof_gather".to_string()));
    // Boxes from 1 m to 30 m focused at 4.3 m: most of the row is out of focus.
    let d = difference(&sharp, &blurred);
    assert!(
        d > 0.5,
        "depth of field changed the lesson by only {d:.3} codes"
    );
}

#[test]
fn the_god_rays_lesson_faces_the_sun_through_the_colonnade() {
    let (off, _) = render("god-rays", &[], "rays-off");
    let (on, report) = render("god-rays", &["--god-rays"], "rays-on");
    assert!(passes(&report).contains(&"god_rays_march".to_string()));
    // The sun is ahead of the camera: its shafts are not faded out (the default scene's are).
    let d = difference(&off, &on);
    assert!(d > 1.0, "god rays added only {d:.3} codes");
}

#[test]
fn the_motion_lesson_moves_and_blurs() {
    let (at_1, _) = render("motion", &["--time", "1.0"], "motion-1");
    let (at_2, _) = render("motion", &["--time", "2.0"], "motion-2");
    let d = difference(&at_1, &at_2);
    assert!(d > 1.0, "the scene moved by only {d:.3} codes in a second");
    // At 30 frames a second (the motion blur sweep's rate) the torus's rim moves pixels a frame.
    let (sharp, _) = render(
        "motion",
        &["--time", "1.0", "--dt", "0.0333"],
        "motion-sharp",
    );
    let (blurred, report) = render(
        "motion",
        &["--time", "1.0", "--dt", "0.0333", "--motion-blur", "0.5"],
        "motion-blur",
    );
    assert!(passes(&report).contains(&"motion_blur".to_string()));
    let smeared = sharp
        .pixels()
        .zip(blurred.pixels())
        .filter(|(a, b)| (0..3).any(|c| a[c].abs_diff(b[c]) > 2))
        .count();
    assert!(
        smeared > 30,
        "motion blur smeared only {smeared} pixels of the moving lesson"
    );
}

#[test]
fn the_aa_lesson_renders_its_thin_lines_under_every_method() {
    let (none, _) = render("aa", &["--time", "2.0"], "aa-none");
    for (method, tag) in [
        ("fxaa", "aa-fxaa"),
        ("taa", "aa-taa"),
        ("msaa-taa", "aa-msaa-taa"),
    ] {
        let (smoothed, _) = render("aa", &["--time", "2.0", "--aa", method], tag);
        let d = difference(&none, &smoothed);
        assert!(
            d > 0.05,
            "--aa {method} changed the thin lines by only {d:.3} codes"
        );
    }
    // High contrast: white lines on a dark ground.
    let bright = none.pixels().filter(|p| p[0] > 150).count();
    let dark = none.pixels().filter(|p| p[0] < 40).count();
    assert!(bright > 20 && dark > 2000, "bright {bright}, dark {dark}");
}
