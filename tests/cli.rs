//! The `avance` binary end to end: outputs, the JSON report, and bad input that must give a
//! one-line error and a non-zero exit, never a panic.

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};

fn avance(args: &[&str]) -> Output {
    let runtime = std::env::temp_dir().join("avance-cli-xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    Command::new(env!("CARGO_BIN_EXE_avance"))
        .args(args)
        .env(
            "XDG_RUNTIME_DIR",
            std::env::var_os("XDG_RUNTIME_DIR").unwrap_or(runtime.into_os_string()),
        )
        .env("XDG_CACHE_HOME", scratch("cache"))
        .output()
        .expect("running the avance binary")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("avance-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A failed run: non-zero exit, an `error:` line naming `expected`, and no panic.
fn assert_clean_failure(output: &Output, expected: &str) {
    let text = stderr(output);
    assert!(!output.status.success(), "should have failed: {text}");
    assert!(!text.contains("panicked"), "panicked: {text}");
    assert!(
        text.lines()
            .any(|l| l.starts_with("error: ") && l.contains(expected)),
        "no error line naming {expected:?}: {text}"
    );
}

#[test]
fn render_writes_png_exr_and_the_json_report() {
    let (png, exr, json) = (
        scratch("render.png"),
        scratch("render.exr"),
        scratch("render.json"),
    );
    let output = avance(&[
        "render",
        "--validate",
        "--width",
        "96",
        "--height",
        "64",
        "--toon",
        "4",
        "--out",
        png.to_str().unwrap(),
        "--exr",
        exr.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("forward") && stdout.contains("tonemap"),
        "no timing table: {stdout}"
    );

    let image = image::open(&png).unwrap();
    assert_eq!((image.width(), image.height()), (96, 64));
    let hdr = image::open(&exr).unwrap().into_rgba32f();
    assert!(
        hdr.pixels().any(|p| p.0[0] > 1.0),
        "the EXR holds no HDR value above 1"
    );

    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    for key in ["name", "driver", "api_version"] {
        assert!(
            report["device"][key].is_string(),
            "device.{key} missing: {report}"
        );
    }
    assert_eq!(report["settings"]["width"], 96);
    assert_eq!(report["settings"]["toon"]["bands"], 4);
    let passes: Vec<&str> = report["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(passes, ["shadow", "forward", "tonemap"]);
    assert!(report["passes"][0]["gpu_ms"].as_f64().unwrap() > 0.0);
    assert!(report["cpu_record_us"].as_f64().unwrap() > 0.0);
    assert_eq!(
        report["validation"],
        serde_json::json!({"enabled": true, "errors": 0, "warnings": 0})
    );
}

#[test]
fn the_json_report_says_when_validation_was_off() {
    let json = scratch("novalidation.json");
    let output = Command::new(env!("CARGO_BIN_EXE_avance"))
        .args([
            "render",
            "--width",
            "32",
            "--height",
            "32",
            "--out",
            scratch("nv.png").to_str().unwrap(),
            "--json",
            json.to_str().unwrap(),
        ])
        .env_remove("AVANCE_VALIDATION")
        .env("XDG_CACHE_HOME", scratch("cache"))
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(report["validation"]["enabled"], false);
    assert!(report["validation"]["errors"].is_u64());
}

#[test]
fn a_missing_scene_is_an_error_naming_the_path() {
    let output = avance(&[
        "render",
        "--scene",
        "/nonexistent/scene.glb",
        "--out",
        scratch("x.png").to_str().unwrap(),
    ]);
    assert_clean_failure(&output, "/nonexistent/scene.glb");
}

#[test]
fn a_broken_glb_is_an_error_naming_the_file() {
    let broken = scratch("broken.glb");
    let bytes = std::fs::read(common::default_scene()).unwrap();
    std::fs::write(&broken, &bytes[..bytes.len() / 3]).unwrap();
    let output = avance(&[
        "render",
        "--scene",
        broken.to_str().unwrap(),
        "--out",
        scratch("y.png").to_str().unwrap(),
    ]);
    assert_clean_failure(&output, "broken.glb");
}

#[test]
fn bad_sizes_and_flags_are_errors() {
    let out = scratch("z.png");
    assert_clean_failure(
        &avance(&["render", "--width", "0", "--out", out.to_str().unwrap()]),
        "image size",
    );
    assert_clean_failure(
        &avance(&["render", "--width", "99999", "--out", out.to_str().unwrap()]),
        "maxImageDimension2D",
    );
    assert_clean_failure(&avance(&["render", "--toon", "1"]), "--toon");
    assert_clean_failure(
        &avance(&["render", "--device", "no such gpu"]),
        "no usable Vulkan device",
    );
}

#[test]
fn no_vulkan_driver_is_a_clear_error() {
    let output = Command::new(env!("CARGO_BIN_EXE_avance"))
        .args(["info"])
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert_clean_failure(&output, "mesa-vulkan-drivers");
}

#[test]
fn info_reports_limits_and_features() {
    let output = avance(&["info", "--validate"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    for expected in [
        "chosen:",
        "sample counts",
        "timestamps",
        "storage image",
        "optional features",
    ] {
        assert!(
            stdout.contains(expected),
            "`avance info` lacks {expected:?}: {stdout}"
        );
    }
}

#[test]
fn bench_runs_and_reports_medians() {
    let json = scratch("bench.json");
    let output = avance(&[
        "bench",
        "--validate",
        "--width",
        "64",
        "--height",
        "64",
        "--frames",
        "4",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(report["frames"], 4);
    assert!(report["passes"][0]["gpu_ms"]["median"].as_f64().unwrap() > 0.0);
    assert!(report["cpu_record_submit_us"]["p95"].as_f64().unwrap() > 0.0);
    assert_eq!(report["validation"]["errors"], 0);
}
