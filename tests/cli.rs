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

/// Every row's `beats_off` is whether its RMSE and its FLIP are both below the effect off's,
/// `off` (issue 23): the off row itself never beats off.
fn assert_beats_off(rows: &[serde_json::Value], off: (f64, f64)) {
    for row in rows {
        let (rmse, flip) = (
            row["rmse"].as_f64().unwrap(),
            row["flip_mean"].as_f64().unwrap(),
        );
        assert_eq!(
            row["beats_off"],
            rmse < off.0 && flip < off.1,
            "{row} against {off:?}"
        );
    }
}

/// (RMSE, FLIP) of a JSON row.
fn errors_of(row: &serde_json::Value) -> (f64, f64) {
    (
        row["rmse"].as_f64().unwrap(),
        row["flip_mean"].as_f64().unwrap(),
    )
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
        "--bloom",
        "off",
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
    // The graph: the same passes, the allocated targets, the barriers of a frame.
    let graph = &report["graph"];
    let graph_passes: Vec<&str> = graph["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(graph_passes, passes);
    assert_eq!(graph["passes"][2]["reads"], serde_json::json!(["hdr"]));
    let targets: Vec<&str> = graph["targets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["name"].as_str().unwrap())
        .collect();
    assert_eq!(targets, ["hdr", "depth", "display", "shadow_map"]);
    assert_eq!(graph["targets"][0]["width"], 96);
    assert!(graph["targets"][0]["bytes"].as_u64().unwrap() >= 96 * 64 * 8);
    assert!(graph["barriers"].as_u64().unwrap() >= 3);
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

/// `--scene /dev/zero` read forever (issue 25); a camera path that is a directory likewise.
#[test]
fn a_device_or_a_directory_as_input_is_refused_before_reading() {
    let output = avance(&[
        "render",
        "--scene",
        "/dev/zero",
        "--out",
        scratch("zero.png").to_str().unwrap(),
    ]);
    assert_clean_failure(&output, "/dev/zero: is not a regular file (a device)");
    let output = avance(&[
        "bench",
        "--frames",
        "1",
        "--width",
        "32",
        "--height",
        "18",
        "--camera-path",
        "/tmp",
    ]);
    assert_clean_failure(&output, "/tmp: is not a regular file (a directory)");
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
    for flag in [
        "--exposure=nan",
        "--exposure=inf",
        "--exposure=-inf",
        "--shadow-normal-offset=NaN",
        "--shadow-bias=0,nan",
    ] {
        let name = flag.split('=').next().unwrap();
        assert_clean_failure(&avance(&["render", flag]), name);
    }
    // Sample counts are powers of two: 3 is supported nowhere, and the error lists what is.
    let three = avance(&["render", "--msaa", "3", "--out", out.to_str().unwrap()]);
    assert_clean_failure(&three, "--msaa 3");
    assert!(stderr(&three).contains("supports 1"), "{}", stderr(&three));
    assert_clean_failure(&avance(&["render", "--encoding", "linear"]), "--encoding");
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

#[test]
fn bench_baseline_copy_is_its_own_timed_pass() {
    let json = scratch("bench-copy.json");
    let output = avance(&[
        "bench",
        "--validate",
        "--width",
        "64",
        "--height",
        "48",
        "--frames",
        "3",
        "--baseline",
        "copy",
        "--bloom",
        "off",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let passes: Vec<&str> = report["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(passes, ["shadow", "forward", "copy", "tonemap"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("× copy") && stdout.contains("budget"),
        "{stdout}"
    );
    // The budget: the tonemap (bandwidth-bound) 2 copies, met exactly when its multiple is
    // within it; no budget for the passes that draw geometry, nor for the copy itself.
    let pass = |name: &str| {
        report["passes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == name)
            .unwrap()
            .clone()
    };
    let tonemap = pass("tonemap");
    assert_eq!(tonemap["budget"]["copies"], 2.0);
    let multiple = tonemap["copy_multiple"].as_f64().unwrap();
    assert_eq!(tonemap["budget"]["met"], multiple <= 2.0);
    for name in ["shadow", "forward", "copy"] {
        assert!(pass(name).get("budget").is_none(), "{name}");
    }
}

/// Both baselines at once: the classic passes run in the same frames, and the shadow and forward
/// passes (only they) are stated as multiples of their classic twins, which are the quotient of
/// the medians the same JSON reports.
#[test]
fn bench_baseline_classic_states_shadow_and_forward_against_it() {
    let json = scratch("bench-classic.json");
    let output = avance(&[
        "bench",
        "--validate",
        "--width",
        "64",
        "--height",
        "48",
        "--frames",
        "3",
        "--baseline",
        "copy,classic",
        "--bloom",
        "off",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(
        report["settings"]["baseline"],
        serde_json::json!(["copy", "classic"])
    );
    let passes = report["passes"].as_array().unwrap();
    let names: Vec<&str> = passes.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "shadow",
            "forward",
            "classic_shadow",
            "classic",
            "copy",
            "tonemap"
        ]
    );
    let median = |name: &str| {
        let pass = passes.iter().find(|p| p["name"] == name).unwrap();
        pass["gpu_ms"]["median"].as_f64().unwrap()
    };
    for (pass, twin) in [("shadow", "classic_shadow"), ("forward", "classic")] {
        let entry = passes.iter().find(|p| p["name"] == pass).unwrap();
        let multiple = entry["classic_multiple"].as_f64().unwrap();
        let expected = median(pass) / median(twin);
        assert!(
            (multiple - expected).abs() < 1e-9 * expected,
            "{pass}: {multiple} vs {expected}"
        );
    }
    for pass in passes
        .iter()
        .filter(|p| p["name"] != "shadow" && p["name"] != "forward")
    {
        assert!(pass.get("classic_multiple").is_none(), "{pass}");
    }
    assert!(String::from_utf8_lossy(&output.stdout).contains("× classic"));
}

#[test]
fn graph_prints_passes_targets_and_barriers() {
    let json = scratch("graph.json");
    let output = avance(&[
        "graph",
        "--validate",
        "--width",
        "64",
        "--height",
        "48",
        "--debug",
        "depth",
        "--shadows",
        "off",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    for expected in [
        "1. forward",
        "writes hdr, depth",
        "2. tonemap",
        "reads  hdr",
        "barrier: forward ColorAttachmentWrite → tonemap FragmentSampledRead on hdr (RAW)",
        "D32_SFLOAT",
        "barriers a frame",
    ] {
        assert!(stdout.contains(expected), "no {expected:?} in: {stdout}");
    }
    assert!(!stdout.contains("shadow_map"), "shadows are off: {stdout}");
    let graph: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(graph["passes"].as_array().unwrap().len(), 2);
}

#[test]
fn the_depth_normal_and_velocity_debug_views_write_images() {
    let (depth, normals, velocity) = (
        scratch("depth.png"),
        scratch("normals.png"),
        scratch("velocity.png"),
    );
    let run = |view: &str, out: &PathBuf, extra: &[&str]| {
        let mut args = vec![
            "render",
            "--validate",
            "--width",
            "64",
            "--height",
            "48",
            "--debug",
            view,
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let output = avance(&args);
        assert!(output.status.success(), "{view}: {}", stderr(&output));
        image::open(out).unwrap()
    };
    let depth = run("depth", &depth, &[]).into_luma8();
    assert_eq!(depth.dimensions(), (64, 48));
    assert_eq!(depth.get_pixel(0, 0).0[0], 255, "the background is white");
    assert!(
        depth.pixels().any(|p| p.0[0] < 128),
        "near geometry is dark"
    );
    let normals = run("normals", &normals, &[]).into_rgb8();
    let colours: std::collections::BTreeSet<[u8; 3]> = normals.pixels().map(|p| p.0).collect();
    assert!(
        colours.len() > 20,
        "normals vary over the sphere: {}",
        colours.len()
    );
    let velocity = run("velocity", &velocity, &["--move-camera", "0.2,0,0"]).into_rgb8();
    assert!(
        velocity.pixels().any(|p| p.0[0].abs_diff(128) > 32),
        "a moving camera gives a visible velocity"
    );
}

#[test]
fn the_shadow_debug_views_write_images() {
    let (map, mask) = (scratch("shadow-map.png"), scratch("shadow-mask.png"));
    let output = avance(&[
        "render",
        "--validate",
        "--width",
        "64",
        "--height",
        "48",
        "--shadow-size",
        "256",
        "--debug",
        "shadow-map",
        "--out",
        map.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let depth = image::open(&map).unwrap().into_luma8();
    assert_eq!(depth.dimensions(), (256, 256));
    let distinct: std::collections::BTreeSet<u8> = depth.pixels().map(|p| p.0[0]).collect();
    assert!(
        distinct.len() > 50,
        "the depth map has only {} grey levels",
        distinct.len()
    );
    let output = avance(&[
        "render",
        "--validate",
        "--width",
        "64",
        "--height",
        "48",
        "--debug",
        "shadow-mask",
        "--out",
        mask.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let mask = image::open(&mask).unwrap().into_luma8();
    assert!(
        mask.pixels().any(|p| p.0[0] < 20) && mask.pixels().any(|p| p.0[0] > 235),
        "the mask should hold shadowed and lit pixels"
    );
    let output = avance(&[
        "render",
        "--shadows",
        "off",
        "--debug",
        "shadow-map",
        "--width",
        "32",
        "--height",
        "32",
        "--out",
        map.to_str().unwrap(),
    ]);
    assert_clean_failure(&output, "no light casts");
}

#[test]
fn sweep_shadows_writes_rows_best_and_a_plot() {
    let (json, plot) = (scratch("sweep.json"), scratch("sweep.png"));
    let output = avance(&[
        "sweep",
        "shadows",
        "--validate",
        "--width",
        "96",
        "--height",
        "54",
        "--sizes",
        "256,512",
        "--biases",
        "0,0;0,1",
        "--normal-offsets",
        "0",
        "--pcf",
        "none,3x3",
        "--json",
        json.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 8);
    for key in [
        "size",
        "bias_constant",
        "bias_slope",
        "normal_offset",
        "filter",
        "gpu_ms",
        "acne_pct",
        "leak_pct",
        "misclassified_pct",
        "flip_mean",
    ] {
        assert!(!rows[0][key].is_null(), "row lacks {key}: {}", rows[0]);
    }
    let best = report["best"].as_array().unwrap();
    assert_eq!(best.len(), 2);
    for b in best {
        let size = b["size"].as_u64().unwrap();
        let lowest = rows
            .iter()
            .filter(|r| r["size"].as_u64() == Some(size))
            .map(|r| r["misclassified_pct"].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min);
        assert_eq!(b["misclassified_pct"].as_f64().unwrap(), lowest);
    }
    // Bias 0 must show its acne in the table.
    let unbiased = rows
        .iter()
        .find(|r| r["bias_slope"] == 0.0 && r["filter"] == "none")
        .unwrap();
    assert!(unbiased["acne_pct"].as_f64().unwrap() > 5.0, "{unbiased}");
    // PCF against no filter at the same map, bias and offset: fewer misclassified pixels and a
    // lower FLIP; the unfiltered rows never beat themselves.
    for row in rows {
        let twin = rows
            .iter()
            .find(|o| {
                o["filter"] == "none"
                    && ["size", "bias_constant", "bias_slope", "normal_offset"]
                        .iter()
                        .all(|k| o[*k] == row[*k])
            })
            .unwrap();
        let beats = row["misclassified_pct"].as_f64() < twin["misclassified_pct"].as_f64()
            && row["flip_mean"].as_f64() < twin["flip_mean"].as_f64();
        assert_eq!(row["beats_off"], beats, "{row} against {twin}");
    }
    assert!(image::open(&plot).is_ok());
    let bad = avance(&["sweep", "shadows", "--biases", "1;2"]);
    assert_clean_failure(&bad, "--biases");
}

/// The adapted exposure `render` prints ("exposure: +x.xx EV …").
fn printed_ev(output: &Output) -> f32 {
    let stdout = String::from_utf8_lossy(&output.stdout);
    let line = stdout
        .lines()
        .find(|l| l.starts_with("exposure: "))
        .unwrap_or_else(|| panic!("no exposure line: {stdout}"));
    line["exposure: ".len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

/// `render --exposure auto --json` gives the EV the meter chose and the tonemap applied, not
/// the fixed default (issue 25), with the meter's window and what it counted.
#[test]
fn the_json_report_carries_the_metered_exposure() {
    let json = scratch("metered.json");
    let output = avance(&[
        "render",
        "--width",
        "160",
        "--height",
        "90",
        "--exposure",
        "auto",
        "--exposure-compensation",
        "0.5",
        "--out",
        scratch("metered.png").to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let settings = &report["settings"];
    let ev = settings["exposure_ev"].as_f64().unwrap();
    assert!(
        (ev - f64::from(printed_ev(&output))).abs() < 0.006,
        "{ev} against the printed line"
    );
    let exposure = &settings["exposure"];
    assert_eq!(exposure["adapted_ev"].as_f64(), Some(ev));
    // One frame meters instantly: the target is the applied EV.
    assert_eq!(exposure["metered_ev"].as_f64(), Some(ev));
    assert_eq!(exposure["window"], serde_json::json!([0.5, 0.95]));
    assert_eq!(exposure["compensation"], 0.5);
    assert_eq!(exposure["texels"], 160 * 90);
    assert_eq!(exposure["non_finite_texels"], 0);
    // The metered EV maps the window's mean log2 luminance to middle grey, plus the compensation.
    let log2 = exposure["metered_log2_luminance"].as_f64().unwrap();
    let expected = avance::reference::exposure::MIDDLE_GREY.log2() - log2 + 0.5;
    assert!(
        (ev - expected).abs() < 1e-3,
        "{ev} against {expected}: {exposure}"
    );
    let fixed = scratch("fixed.json");
    let output = avance(&[
        "render",
        "--width",
        "160",
        "--height",
        "90",
        "--exposure",
        "0.75",
        "--out",
        scratch("fixed.png").to_str().unwrap(),
        "--json",
        fixed.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&fixed).unwrap()).unwrap();
    assert_eq!(report["settings"]["exposure_ev"], 0.75);
    assert!(report["settings"].get("exposure").is_none());
}

#[test]
fn the_tunnel_walk_adapts_the_exposure_and_every_post_flag_renders() {
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/tunnel.glb");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/tunnel-path.json");
    let (png, exr, json) = (
        scratch("tunnel.png"),
        scratch("tunnel.exr"),
        scratch("tunnel.json"),
    );
    let common = |frames: &str, dt: &str| {
        avance(&[
            "render",
            "--validate",
            "--scene",
            scene.to_str().unwrap(),
            "--width",
            "96",
            "--height",
            "54",
            "--exposure",
            "auto",
            "--camera-path",
            path.to_str().unwrap(),
            "--frames",
            frames,
            "--dt",
            dt,
            "--out",
            png.to_str().unwrap(),
        ])
    };
    // Inside the tunnel (a still at t = 0) the exposure opens up; walking out over 10 s it
    // closes by stops, the bright exit having taken over the metering.
    let inside = common("1", "0.1");
    assert!(inside.status.success(), "{}", stderr(&inside));
    let outside = common("21", "0.5");
    assert!(outside.status.success(), "{}", stderr(&outside));
    let (inside, outside) = (printed_ev(&inside), printed_ev(&outside));
    assert!(
        inside - outside > 3.0,
        "inside {inside} EV, outside {outside} EV"
    );
    // Every post flag at once, the EXR of what the tonemap reads, pass names in the report.
    let output = avance(&[
        "render",
        "--validate",
        "--width",
        "96",
        "--height",
        "54",
        "--exposure",
        "auto",
        "--exposure-compensation",
        "-0.5",
        "--exposure-range",
        "-4,4",
        "--adapt-speed",
        "0.2,1",
        "--bloom",
        "course",
        "--bloom-sigma",
        "4",
        "--vignette",
        "artistic",
        "--fisheye",
        "stereographic,150",
        "--exr",
        exr.to_str().unwrap(),
        "--exr-stage",
        "post",
        "--json",
        json.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let ev = printed_ev(&output);
    assert!(
        (-4.0..=4.0).contains(&ev),
        "the range clamps the exposure: {ev}"
    );
    let hdr = image::open(&exr).unwrap().into_rgba32f();
    assert!(hdr.pixels().all(|p| p.0.iter().all(|c| c.is_finite())));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let passes: Vec<&str> = report["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    for name in [
        "exposure_histogram",
        "exposure",
        "bloom_bright",
        "bloom_blur_h",
        "bloom_blur_v",
        "bloom_composite",
        "vignette",
        "fisheye",
    ] {
        assert!(passes.contains(&name), "{name} not in {passes:?}");
    }
}

#[test]
fn bad_post_flags_and_camera_paths_are_clear_errors() {
    let missing = scratch("no-such-path.json");
    let bad = scratch("bad-path.json");
    std::fs::write(
        &bad,
        r#"{"format": "avance camera path 1", "keys": [{"time": 1, "eye": [0,0,1], "target": [0,0,0]}, {"time": 0.5, "eye": [0,0,2], "target": [0,0,0]}]}"#,
    )
    .unwrap();
    let out = scratch("bad.png");
    let run = |extra: &[&str]| {
        let mut args = vec!["render", "--width", "32", "--height", "32", "--out"];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        avance(&args)
    };
    assert_clean_failure(&run(&["--fisheye", "orthographic,200"]), "orthographic");
    assert_clean_failure(&run(&["--fisheye", "fish,90"]), "equidistant");
    assert_clean_failure(&run(&["--exposure", "bright"]), "auto");
    assert_clean_failure(&run(&["--exposure-range", "5,1"]), "MIN is above MAX");
    assert_clean_failure(&run(&["--bloom-levels", "0"]), "--bloom-levels");
    assert_clean_failure(&run(&["--bloom-intensity", "2"]), "--bloom-intensity");
    assert_clean_failure(
        &run(&["--bloom", "course", "--bloom-sigma", "1e6"]),
        "--bloom-sigma",
    );
    assert_clean_failure(
        &run(&["--vignette", "artistic", "--vignette-smoothness", "0"]),
        "--vignette-smoothness",
    );
    let up = scratch("up-path.json");
    std::fs::write(
        &up,
        r#"{"format": "avance camera path 1", "keys": [{"time": 0, "eye": [0,0,0], "target": [0,5,0]}]}"#,
    )
    .unwrap();
    assert_clean_failure(
        &run(&["--camera-path", up.to_str().unwrap()]),
        "straight up",
    );
    let fov = scratch("fov-path.json");
    std::fs::write(
        &fov,
        r#"{"format": "avance camera path 1", "yfov_degrees": 0, "keys": [{"time": 0, "eye": [0,0,1], "target": [0,0,0]}]}"#,
    )
    .unwrap();
    assert_clean_failure(
        &run(&["--camera-path", fov.to_str().unwrap()]),
        "yfov_degrees",
    );
    assert_clean_failure(
        &run(&["--camera-path", missing.to_str().unwrap()]),
        "no-such-path.json",
    );
    assert_clean_failure(
        &run(&["--camera-path", bad.to_str().unwrap()]),
        "times must increase",
    );
}

#[test]
fn bench_times_every_post_pass_under_validation() {
    let json = scratch("bench-post.json");
    let output = avance(&[
        "bench",
        "--validate",
        "--width",
        "64",
        "--height",
        "48",
        "--frames",
        "3",
        "--exposure",
        "auto",
        "--vignette",
        "natural",
        "--fisheye",
        "equidistant,180",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(report["validation"]["errors"], 0);
    assert_eq!(report["validation"]["warnings"], 0);
    assert!(report["frame_wall_ms"].as_f64().unwrap() > 0.0);
    let passes: Vec<&str> = report["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    // 64×48: the half-resolution chain holds 6 levels (32×24 down to 1×1).
    for name in [
        "exposure_histogram",
        "bloom_down[5]",
        "bloom_up[0]",
        "bloom_composite",
        "vignette",
        "fisheye",
    ] {
        assert!(passes.contains(&name), "{name} not in {passes:?}");
    }
}

#[test]
fn sweep_ssao_writes_rows_the_front_the_goal_and_pictures() {
    let (json, plot, images) = (
        scratch("ssao.json"),
        scratch("ssao.png"),
        scratch("ssao-images"),
    );
    let output = avance(&[
        "sweep",
        "ssao",
        "--validate",
        "--width",
        "96",
        "--height",
        "54",
        "--methods",
        "hemisphere,horizon",
        "--samples",
        "16,64",
        "--noise",
        "on",
        "--blurs",
        "box",
        "--resolutions",
        "full",
        "--rays",
        "16",
        "--json",
        json.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--images",
        images.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    // Off is a visibility of 1 everywhere: beats_off is lower RMSE and lower MAE than it.
    let off = (
        report["off"]["rmse"].as_f64().unwrap(),
        report["off"]["mae"].as_f64().unwrap(),
    );
    assert!(off.0 > 0.0 && off.1 > 0.0, "{off:?}");
    for row in rows {
        let (rmse, mae) = (row["rmse"].as_f64().unwrap(), row["mae"].as_f64().unwrap());
        assert_eq!(row["beats_off"], rmse < off.0 && mae < off.1, "{row}");
    }
    for key in [
        "method",
        "samples",
        "noise",
        "blur",
        "resolution",
        "gpu_ms",
        "prepass_ms",
        "rmse",
        "mae",
        "bias",
        "banding",
    ] {
        assert!(!rows[0][key].is_null(), "row lacks {key}: {}", rows[0]);
    }
    // The front is sorted by cost with falling error, and the classic row is the goal's yardstick.
    let front = report["pareto"].as_array().unwrap();
    assert!(!front.is_empty());
    for pair in front.windows(2) {
        assert!(pair[0]["gpu_ms"].as_f64() <= pair[1]["gpu_ms"].as_f64());
        assert!(pair[0]["rmse"].as_f64() > pair[1]["rmse"].as_f64());
    }
    let classic = &report["goal"]["classic"];
    assert_eq!(
        (classic["method"].as_str(), classic["samples"].as_u64()),
        (Some("hemisphere"), Some(64))
    );
    assert!(image::open(&plot).is_ok());
    let truth = image::open(images.join("truth.png")).unwrap();
    assert_eq!((truth.width(), truth.height()), (96, 54));
    assert!(images.join("horizon-16-noise-box-full-error.png").exists());
    let bad = avance(&["sweep", "ssao", "--blurs", "gaussian"]);
    assert_clean_failure(&bad, "--blurs");
}

#[test]
fn the_ao_debug_view_writes_the_buffer_and_bad_ssao_flags_are_errors() {
    let png = scratch("ao.png");
    let output = avance(&[
        "render",
        "--validate",
        "--width",
        "160",
        "--height",
        "90",
        "--ssao",
        "--debug",
        "ao",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let ao = image::open(&png).unwrap().to_luma8();
    assert_eq!(ao.dimensions(), (80, 45), "half resolution by default");
    // Contact shadows under the objects, open ground elsewhere.
    let (lo, hi) = ao
        .pixels()
        .fold((255, 0), |(lo, hi), p| (lo.min(p[0]), hi.max(p[0])));
    assert!(hi == 255 && lo < 160, "AO from {lo} to {hi}");
    let table = String::from_utf8_lossy(&output.stdout).into_owned();
    for pass in ["prepass", "ssao", "ssao_blur", "forward"] {
        assert!(
            table
                .lines()
                .any(|l| l.split_whitespace().next() == Some(pass)),
            "{pass} missing from the timing table: {table}"
        );
    }
    assert_clean_failure(&avance(&["render", "--debug", "ao"]), "--ssao");
    assert_clean_failure(
        &avance(&["render", "--ssao", "--ssao-samples", "0"]),
        "--ssao-samples",
    );
    assert_clean_failure(
        &avance(&["render", "--ssao", "--ssao-radius", "-1"]),
        "--ssao-radius",
    );
    assert_clean_failure(
        &avance(&["render", "--ssao", "--ssao-radius", "nan"]),
        "nan",
    );
}

#[test]
fn bench_scaling_fits_an_exponent_per_pass() {
    let json = scratch("scaling.json");
    let output = avance(&[
        "bench",
        "--validate",
        "--frames",
        "2",
        "--bloom",
        "off",
        "--scaling",
        "64x36,128x72",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(report["sizes"].as_array().unwrap().len(), 2);
    let exponents = report["exponents"].as_array().unwrap();
    for name in ["forward", "tonemap", "frame_wall"] {
        let e = exponents.iter().find(|e| e["name"] == name).unwrap();
        let k = e["exponent"].as_f64().unwrap();
        assert!(k.is_finite() && k > -1.0 && k < 3.0, "{name}: {k}");
    }
    assert_eq!(
        report["validation"],
        serde_json::json!({"enabled": true, "errors": 0, "warnings": 0})
    );
    assert_clean_failure(&avance(&["bench", "--scaling", "64x36"]), "--scaling");
    assert_clean_failure(&avance(&["bench", "--scaling", "64by36,1x1"]), "--scaling");
}

#[test]
fn every_aa_flag_renders_and_sweep_aa_writes_rows_and_a_plot() {
    let out = scratch("aa.png");
    for aa in ["none", "fxaa", "taa", "msaa-taa"] {
        let output = avance(&[
            "render",
            "--validate",
            "--width",
            "64",
            "--height",
            "36",
            "--aa",
            aa,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(output.status.success(), "--aa {aa}: {}", stderr(&output));
        let printed = String::from_utf8_lossy(&output.stdout).to_string();
        match aa {
            "fxaa" => assert!(printed.contains("fxaa"), "{printed}"),
            "taa" | "msaa-taa" => assert!(printed.contains("taa"), "{printed}"),
            _ => assert!(
                !printed.contains("fxaa") && !printed.contains("taa"),
                "{printed}"
            ),
        }
    }
    let run = |extra: &[&str]| {
        let mut args = vec!["render", "--width", "32", "--height", "32", "--out"];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        avance(&args)
    };
    assert_clean_failure(&run(&["--aa", "smaa"]), "--aa");
    assert_clean_failure(
        &run(&["--outline", "sobel", "--outline-glow", "4"]),
        "--outline hull",
    );
    assert_clean_failure(
        &run(&["--outline", "hull", "--outline-width", "-1"]),
        "--outline-width",
    );
    let output = run(&["--outline", "both", "--outline-glow", "3", "--validate"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let printed = String::from_utf8_lossy(&output.stdout).to_string();
    for pass in [
        "outline_hull",
        "outline_glow_h",
        "outline_glow_v",
        "outline_composite",
    ] {
        assert!(printed.contains(pass), "{pass} not in {printed}");
    }
    assert_clean_failure(&run(&["--aa", "taa", "--taa-blend", "0"]), "--taa-blend");
    assert_clean_failure(
        &run(&["--aa", "taa", "--taa-still-samples", "0"]),
        "--taa-still-samples",
    );
    assert_clean_failure(
        &run(&["--aa", "fxaa", "--fxaa-subpix", "2"]),
        "--fxaa-subpix",
    );
    let (json, plot) = (scratch("aa-sweep.json"), scratch("aa-sweep.png"));
    let output = avance(&[
        "sweep",
        "aa",
        "--validate",
        "--width",
        "64",
        "--height",
        "36",
        "--json",
        json.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = report["rows"].as_array().unwrap();
    assert!(rows.len() >= 4, "{rows:?}");
    assert_eq!(rows[0]["method"], "none");
    for key in [
        "gpu_ms",
        "rmse",
        "flip_mean",
        "edge_rmse",
        "edge_flip",
        "stability",
        "ghosting_rmse",
        "pan_rmse",
    ] {
        assert!(rows.iter().all(|r| r[key].is_number()), "a row lacks {key}");
    }
    assert_beats_off(rows, errors_of(&rows[0]));
    assert!(image::open(&plot).is_ok());
    for (flag, value) in [
        ("--taa-blend", "0"),
        ("--taa-gamma", "0"),
        ("--taa-depth-tolerance", "0"),
        ("--taa-still-samples", "0.5"),
    ] {
        let output = avance(&[
            "sweep", "aa", "--width", "64", "--height", "36", flag, value,
        ]);
        assert_clean_failure(&output, &format!("{flag} {value}"));
    }
}

#[test]
fn motion_blur_flags_and_sweep_motion_blur() {
    let out = scratch("mb.png");
    let run = |extra: &[&str]| {
        let mut args = vec!["render", "--width", "48", "--height", "32", "--out"];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        avance(&args)
    };
    assert_clean_failure(&run(&["--motion-blur", "2"]), "--motion-blur");
    assert_clean_failure(
        &run(&["--motion-blur", "0.5", "--motion-blur-tile", "0"]),
        "--motion-blur-tile",
    );
    let output = run(&[
        "--motion-blur",
        "0.5",
        "--move-camera",
        "0.2,0,0",
        "--validate",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let printed = String::from_utf8_lossy(&output.stdout).to_string();
    assert!(
        printed.contains("motion_blur_tiles") && printed.contains("motion_blur "),
        "{printed}"
    );
    let json = scratch("mb-sweep.json");
    let output = avance(&[
        "sweep",
        "motion-blur",
        "--validate",
        "--width",
        "64",
        "--height",
        "36",
        "--subframes",
        "8",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 13, "the sharp frame and 4 × 3 settings");
    assert!(rows[0]["samples"].is_null());
    for key in ["rmse", "flip_mean"] {
        assert!(rows.iter().all(|r| r[key].is_number()), "a row lacks {key}");
    }
    assert_eq!(
        rows[0]["beats_off"], false,
        "the sharp frame is the effect off"
    );
    assert_beats_off(rows, errors_of(&rows[0]));
}

#[test]
fn dof_flags_and_sweep_dof() {
    let out = scratch("dof.png");
    let run = |extra: &[&str]| {
        let mut args = vec!["render", "--width", "48", "--height", "32", "--out"];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        avance(&args)
    };
    assert_clean_failure(&run(&["--dof", "50,2"]), "F_MM,F_NUMBER,FOCUS_M");
    assert_clean_failure(&run(&["--dof", "50,0,3"]), "--dof");
    let output = run(&["--dof", "85,1.4,3", "--validate"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(String::from_utf8_lossy(&output.stdout).contains("dof_gather"));
    let json = scratch("dof-sweep.json");
    let output = avance(&[
        "sweep",
        "dof",
        "--validate",
        "--width",
        "64",
        "--height",
        "36",
        "--subframes",
        "4",
        "--convergence",
        "16",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = report["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 9, "the pinhole and 4 × 2 settings");
    assert!(rows[0]["samples"].is_null() && rows[0]["beats_off"] == false);
    assert_beats_off(rows, errors_of(&rows[0]));
    // 4 lens positions against 16: a difference, and the one the noise of 4 makes.
    let c = &report["convergence"];
    assert_eq!(c["subframes"], 16);
    let (rmse, flip) = (
        c["rmse"].as_f64().unwrap(),
        c["flip_mean"].as_f64().unwrap(),
    );
    assert!(rmse > 0.0 && rmse.is_finite() && flip > 0.0, "{c}");
    let fewer = avance(&["sweep", "dof", "--subframes", "8", "--convergence", "8"]);
    assert_clean_failure(&fewer, "--convergence 8");
}

#[test]
fn bench_follows_a_camera_path_and_refuses_a_missing_one() {
    let root = env!("CARGO_MANIFEST_DIR");
    let (scene, path) = (
        format!("{root}/assets/tunnel.glb"),
        format!("{root}/assets/tunnel-path.json"),
    );
    let args = |path: &str| {
        avance(&[
            "bench",
            "--validate",
            "--frames",
            "4",
            "--width",
            "64",
            "--height",
            "36",
            "--scene",
            &scene,
            "--camera-path",
            path,
        ])
    };
    let output = args(&path);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_clean_failure(
        &args(&format!("{root}/no-such-path.json")),
        "no-such-path.json",
    );
}

#[test]
fn god_rays_flags_and_sweep_god_rays() {
    let out = scratch("rays.png");
    let run = |extra: &[&str]| {
        let mut args = vec!["render", "--width", "48", "--height", "32", "--out"];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        avance(&args)
    };
    assert_clean_failure(
        &run(&["--god-rays", "--god-rays-decay", "1.5"]),
        "--god-rays-decay",
    );
    for (flags, pass) in [
        (&["--god-rays", "--validate"][..], "god_rays_march"),
        (
            &["--god-rays", "radial", "--validate"][..],
            "god_rays_occlusion",
        ),
        (
            &[
                "--god-rays",
                "march",
                "--god-rays-resolution",
                "full",
                "--validate",
            ][..],
            "god_rays_march",
        ),
    ] {
        let output = run(flags);
        assert!(output.status.success(), "{flags:?}: {}", stderr(&output));
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(stdout.contains(pass), "{flags:?}: no {pass} in {stdout}");
    }
    assert_clean_failure(
        &run(&["--god-rays", "march", "--shadows", "off"]),
        "shadow map",
    );
    let json = scratch("rays-sweep.json");
    let output = avance(&[
        "sweep",
        "god-rays",
        "--validate",
        "--width",
        "64",
        "--height",
        "36",
        "--steps",
        "8",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = report["rows"].as_array().unwrap();
    let method = |m: &str| rows.iter().filter(|r| r["method"] == m).count();
    assert_eq!((method("radial"), method("march")), (4, 8));
    assert!(
        rows.iter()
            .all(|r| r["correlation"].as_f64().is_some_and(|c| c > 0.5)),
        "{rows:?}"
    );
    // Off is no shafts at all: its mean-normalised RMSE is the truth's RMS over its mean (≥ 1).
    let off = errors_of(&report["off"]);
    assert!(off.0 >= 1.0, "{off:?}");
    assert_beats_off(rows, off);
}
