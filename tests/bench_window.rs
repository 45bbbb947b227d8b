//! Whole-frame benchmarks: `bench --window` in a real window (a private Xvfb, and Weston
//! headless for a throttled FIFO), and `bench --startup`'s cold and warm children. Validation on;
//! what is checked is the shape and the consistency of what they report, never a speed.

mod window;

use std::process::{Command, Output};

use serde_json::Value;

fn avance(args: &[&str], env: &[(&str, &str)], runtime: &std::path::Path) -> Output {
    std::fs::create_dir_all(runtime).unwrap();
    let mut command = Command::new(env!("CARGO_BIN_EXE_avance"));
    command
        .args(args)
        .env("XDG_RUNTIME_DIR", runtime)
        .env("XDG_CACHE_HOME", runtime.join("cache"));
    for (k, v) in env {
        command.env(k, v);
    }
    command.output().expect("running avance")
}

fn json(output: &Output, path: &std::path::Path) -> Value {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn runtime(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("avance-{name}-{}", std::process::id()))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn bench_window_reports_frame_times_passes_and_the_settings_it_ran() {
    let x = window::Xvfb::start();
    let dir = runtime("bench-window");
    let path = dir.join("bench.json");
    std::fs::create_dir_all(&dir).unwrap();
    let output = avance(
        &[
            "--validate",
            "bench",
            "--window",
            "--seconds",
            "1",
            "--width",
            "160",
            "--height",
            "90",
            "--baseline",
            "copy",
            // The flags a like-for-like comparison with an LDR example needs.
            "--tonemap",
            "none",
            "--encoding",
            "hardware",
            "--shadow-size",
            "512",
            "--pcf",
            "none",
            "--msaa",
            "4",
            "--json",
            path.to_str().unwrap(),
        ],
        &[("DISPLAY", &x.display)],
        &dir,
    );
    let r = json(&output, &path);
    assert_eq!(r["window_system"], "x11");
    assert_eq!(r["present_mode_requested"], "immediate");
    assert_eq!(
        r["validation"],
        serde_json::json!({"enabled": true, "errors": 0, "warnings": 0})
    );
    let s = &r["settings"];
    assert_eq!(s["tonemap"], "none", "{s}");
    assert_eq!(s["encoding"], "hardware", "{s}");
    assert_eq!(s["shadows"]["size"], 512, "{s}");
    assert_eq!(s["shadows"]["filter"], "none", "{s}");
    assert_eq!(s["msaa"]["samples"], 4, "{s}");
    assert_eq!(
        (s["width"].as_u64(), s["height"].as_u64()),
        (Some(160), Some(90))
    );
    // The run lasted what was asked; the percentiles are ordered.
    let (frames, seconds, fps) = (f(&r["frames"]), f(&r["seconds"]), f(&r["fps"]));
    assert!(frames >= 2.0 && (1.0..3.0).contains(&seconds), "{r}");
    let t = &r["frame_ms"];
    assert!(
        f(&t["min"]) <= f(&t["median"]) && f(&t["median"]) <= f(&t["p95"]),
        "{t}"
    );
    assert!(
        f(&t["p95"]) <= f(&t["p99"]) && f(&t["p99"]) <= f(&t["max"]),
        "{t}"
    );
    // Frame times are present-to-present: their mean is the reciprocal of the fps.
    assert!(
        f(&t["min"]) <= 1000.0 / fps && 1000.0 / fps <= f(&t["max"]),
        "{r}"
    );
    // Per-pass times of the same frames, with the copy as the yardstick.
    let passes = r["passes"].as_array().unwrap();
    let pass = |name: &str| {
        passes
            .iter()
            .find(|p| p["name"] == name)
            .unwrap_or_else(|| panic!("no {name} pass: {r}"))
    };
    for name in ["shadow", "forward", "tonemap"] {
        assert!(f(&pass(name)["gpu_ms"]["median"]) > 0.0);
        assert!(f(&pass(name)["copy_multiple"]) > 0.0);
    }
    assert_eq!(f(&pass("copy")["copy_multiple"]), 1.0);
    assert_eq!(pass("tonemap")["bandwidth_bound"], true);
    assert_eq!(pass("forward")["bandwidth_bound"], false);
    let fraction = f(&r["cpu_record_fraction"]);
    assert!(fraction > 0.0 && fraction < 1.0, "{r}");
}

#[test]
fn bench_window_under_weston_fifo_is_held_to_the_refresh() {
    let weston = window::Weston::start();
    let path = weston.runtime_dir.join("bench-fifo.json");
    let output = avance(
        &[
            "--validate",
            "bench",
            "--window",
            "--present-mode",
            "fifo",
            "--seconds",
            "1",
            "--width",
            "128",
            "--height",
            "72",
            "--shadows",
            "off",
            "--bloom",
            "off",
            "--json",
            path.to_str().unwrap(),
        ],
        &[("WAYLAND_DISPLAY", &weston.socket)],
        &weston.runtime_dir,
    );
    let r = json(&output, &path);
    assert_eq!(r["window_system"], "wayland");
    assert_eq!(r["present_mode"], "fifo");
    assert_eq!(r["validation"]["errors"], 0);
    // Weston headless repaints every 16 ms (its presentation timer) + T − 7 ms (its repaint
    // window) = 25.7 ms at 60 Hz (docs/effects/present-modes-and-latency.md, "The latency model"): a FIFO loop cannot present
    // faster, whatever the frame costs (the presentation is inside what is measured).
    let fps = f(&r["fps"]);
    let cycle = 16.0 + 1000.0 / 60.0 - 7.0;
    assert!(
        fps > 0.0 && fps <= 1.1 * 1000.0 / cycle,
        "FIFO outran the compositor: {r}"
    );
}

#[test]
fn bench_window_refuses_what_it_cannot_do() {
    let dir = runtime("bench-window-refuse");
    let output = avance(
        &["bench", "--window", "--seconds", "0"],
        &[("DISPLAY", ":1")],
        &dir,
    );
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("--seconds 0"), "{stderr}");
    let output = Command::new(env!("CARGO_BIN_EXE_avance"))
        .args(["bench", "--window", "--seconds", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", &dir)
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("no window system"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn bench_startup_times_cold_warm_and_pipeline_cache_only_children() {
    let dir = runtime("bench-startup");
    let path = dir.join("startup.json");
    std::fs::create_dir_all(&dir).unwrap();
    let output = avance(
        &[
            "bench",
            "--startup",
            "--startup-runs",
            "1",
            "--width",
            "160",
            "--height",
            "90",
            "--shadows",
            "off",
            "--json",
            path.to_str().unwrap(),
        ],
        &[],
        &dir,
    );
    let r = json(&output, &path);
    let command: Vec<&str> = r["command"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(command.contains(&"--first-frame") && !command.contains(&"--startup"));
    assert!(
        !command.contains(&path.to_str().unwrap()),
        "the child wrote the JSON too"
    );
    for phase in ["cold", "warm", "pipeline_cache_only"] {
        let p = &r[phase];
        let runs = p["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 1, "{p}");
        let run = &runs[0];
        let (total, renderer, frame) = (
            f(&run["total_ms"]),
            f(&run["renderer_ms"]),
            f(&run["frame_ms"]),
        );
        assert!(renderer > 0.0 && frame > 0.0, "{run}");
        // The parent's clock (spawn → the child's line) spans the child's own phases, with the
        // exec, the loader and the device before them.
        assert!(total > renderer + frame, "{run}");
    }
    // The warm runs found the pipeline cache the filling run saved in the runs' cache directory
    // (at least the 32-byte header every driver writes): the child used that directory.
    assert!(f(&r["warm"]["pipeline_cache_bytes"]) >= 32.0, "{r}");
}
