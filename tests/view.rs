//! `avance view` in a real X11 window (a private Xvfb), validation on: every present mode the
//! server offers, and a storm of resizes that must recreate the swapchain without a message.

mod common;
mod window;

use std::process::{Command, Output};

fn view(display: &str, args: &[&str]) -> Output {
    let runtime = std::env::temp_dir().join(format!("avance-view-xdg-{}", std::process::id()));
    std::fs::create_dir_all(&runtime).unwrap();
    Command::new(env!("CARGO_BIN_EXE_avance"))
        .arg("view")
        .args(args)
        .env("DISPLAY", display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", &runtime)
        .env("XDG_CACHE_HOME", runtime.join("cache"))
        .output()
        .expect("running avance view")
}

/// `avance ARGS` as a client of `weston` (Wayland only: no DISPLAY).
fn under_weston(weston: &window::Weston, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_avance"))
        .args(args)
        .env("WAYLAND_DISPLAY", &weston.socket)
        .env("XDG_RUNTIME_DIR", &weston.runtime_dir)
        .env_remove("DISPLAY")
        .output()
        .expect("running avance under weston")
}

fn report(output: &Output, json: &std::path::Path) -> serde_json::Value {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&std::fs::read(json).unwrap()).unwrap()
}

#[test]
fn a_resize_storm_recreates_the_swapchain_silently() {
    let x = window::Xvfb::start();
    let json = std::env::temp_dir().join(format!("avance-view-storm-{}.json", std::process::id()));
    let output = view(
        &x.display,
        &[
            "--validate",
            "--frames",
            "40",
            "--resize-storm",
            "24",
            "--present-mode",
            "immediate",
            "--width",
            "320",
            "--height",
            "200",
            "--json",
            json.to_str().unwrap(),
        ],
    );
    let r = report(&output, &json);
    assert_eq!(r["frames"], 40);
    assert!(
        r["recreations"].as_u64().unwrap() >= 10,
        "the resizes did not recreate the swapchain: {r}"
    );
    assert_eq!(
        r["validation"],
        serde_json::json!({"enabled": true, "errors": 0, "warnings": 0})
    );
}

/// The post chain live: auto exposure adapting on measured frame times, the course's bloom,
/// natural vignetting, a fisheye warp and SSAO (its prepass, half-resolution targets and the
/// forward pass's AO descriptor), with resizes reallocating their targets (the persistent
/// exposure buffers survive them).
#[test]
fn the_viewer_runs_the_post_chain_through_resizes_silently() {
    let x = window::Xvfb::start();
    let json = std::env::temp_dir().join(format!("avance-view-post-{}.json", std::process::id()));
    let output = view(
        &x.display,
        &[
            "--validate",
            "--frames",
            "16",
            "--resize-storm",
            "6",
            "--exposure",
            "auto",
            "--bloom",
            "course",
            "--vignette",
            "natural",
            "--fisheye",
            "equisolid,140",
            "--ssao",
            "horizon",
            "--width",
            "240",
            "--height",
            "160",
            "--json",
            json.to_str().unwrap(),
        ],
    );
    let r = report(&output, &json);
    assert_eq!(r["frames"], 16);
    assert_eq!(
        r["validation"],
        serde_json::json!({"enabled": true, "errors": 0, "warnings": 0})
    );
}

/// FXAA, TAA, the outlines, motion blur, depth of field, god rays and a camera path live,
/// through resizes (TAA's history pair and the effects' targets are reallocated; the history
/// starts over).
#[test]
fn the_viewer_runs_fxaa_taa_and_outlines_through_resizes_silently() {
    let x = window::Xvfb::start();
    let runs: [&[&str]; 6] = [
        &["--aa", "fxaa"],
        &["--aa", "taa"],
        &[
            "--outline",
            "both",
            "--outline-glow",
            "4",
            "--toon",
            "course",
        ],
        &["--motion-blur", "0.5", "--motion-blur-samples", "9"],
        &["--dof", "85,1.4,8", "--dof-samples", "16"],
        &["--god-rays"],
    ];
    let root = env!("CARGO_MANIFEST_DIR");
    let (tunnel, path) = (
        format!("{root}/assets/tunnel.glb"),
        format!("{root}/assets/tunnel-path.json"),
    );
    let walk = ["--scene", tunnel.as_str(), "--camera-path", path.as_str()];
    let runs: Vec<&[&str]> = runs.iter().copied().chain([&walk[..]]).collect();
    for (i, extra) in runs.iter().enumerate() {
        let json =
            std::env::temp_dir().join(format!("avance-view-aa{i}-{}.json", std::process::id()));
        let mut args = vec![
            "--validate",
            "--frames",
            "12",
            "--resize-storm",
            "4",
            "--width",
            "200",
            "--height",
            "120",
            "--json",
        ];
        args.push(json.to_str().unwrap());
        args.extend_from_slice(extra);
        let output = view(&x.display, &args);
        let r = report(&output, &json);
        assert_eq!(r["frames"], 12, "{extra:?}");
        assert_eq!(
            r["validation"],
            serde_json::json!({"enabled": true, "errors": 0, "warnings": 0}),
            "{extra:?}"
        );
    }
}

#[test]
fn every_present_mode_xvfb_offers_runs_silently() {
    let x = window::Xvfb::start();
    for mode in ["fifo", "fifo-relaxed", "mailbox", "immediate"] {
        let json =
            std::env::temp_dir().join(format!("avance-view-{mode}-{}.json", std::process::id()));
        let output = view(
            &x.display,
            &[
                "--validate",
                "--frames",
                "12",
                "--present-mode",
                mode,
                "--width",
                "256",
                "--height",
                "160",
                "--pattern",
                "tearing",
                "--json",
                json.to_str().unwrap(),
            ],
        );
        let r = report(&output, &json);
        // Lavapipe's X11 WSI offers all four (ENVIRONMENT.md): no fallback expected.
        assert_eq!(r["present_mode"], mode, "{r}");
        assert!(r["images"].as_u64().unwrap() >= 2);
        assert_eq!(r["validation"]["errors"], 0);
        assert_eq!(r["validation"]["warnings"], 0);
    }
}

#[test]
fn no_window_system_is_a_clear_error() {
    let output = Command::new(env!("CARGO_BIN_EXE_avance"))
        .args(["view", "--frames", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !output.status.success() && !stderr.contains("panicked") && stderr.contains("DISPLAY"),
        "{stderr}"
    );
}

#[test]
fn the_latency_lab_runs_every_mode_with_consistent_timestamps() {
    let x = window::Xvfb::start();
    let dir = std::env::temp_dir().join(format!("avance-latency-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (json, csv, plot) = (
        dir.join("latency.json"),
        dir.join("latency.csv"),
        dir.join("latency.png"),
    );
    let runtime = dir.join("xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_avance"))
        .args([
            "latency",
            "--validate",
            "--present-mode",
            "all",
            "--frames",
            "24",
            "--width",
            "160",
            "--height",
            "96",
            "--cpu-load",
            "1",
        ])
        .args([
            "--json",
            json.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
            "--plot",
            plot.to_str().unwrap(),
        ])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", &runtime)
        .output()
        .unwrap();
    let r = report(&output, &json);
    let runs = r["runs"].as_array().unwrap();
    let modes: Vec<&str> = runs
        .iter()
        .map(|run| run["present_mode"].as_str().unwrap())
        .collect();
    assert_eq!(modes, ["fifo", "fifo-relaxed", "mailbox", "immediate"]);
    for run in runs {
        assert_eq!(run["frames"], 24);
        assert_eq!(run["feedback"], "none");
        assert!(
            run["input_to_display_ms"].is_null(),
            "a display time was invented: {run}"
        );
        assert!(
            run["max_queue_depth"].as_u64().unwrap() <= run["images"].as_u64().unwrap(),
            "{run}"
        );
        assert!(run["fps"].as_f64().unwrap() > 0.0);
        // --cpu-load 1: at least a millisecond passes between input and present.
        assert!(
            run["input_to_present_ms"]["p50"].as_f64().unwrap() >= 1.0,
            "{run}"
        );
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut rows = 0;
    for line in text.lines().skip(1) {
        // present_mode,images,gpu_load_ms,frame,input…present_end,gpu_done,display,gpu_ms,seq,repaint
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), 15, "{line}");
        let t: Vec<u64> = fields[4..10].iter().map(|f| f.parse().unwrap()).collect();
        assert!(
            t.windows(2).all(|w| w[0] <= w[1]),
            "timestamps out of order: {line}"
        );
        assert!(
            fields[11].is_empty() && fields[14].is_empty(),
            "no display on Xvfb: {line}"
        );
        if let Ok(gpu) = fields[10].parse::<f64>() {
            // The GPU cannot finish a frame before its input was sampled (calibrated clocks,
            // within the driver's stated deviation, well under a millisecond here).
            assert!(gpu + 1e6 >= t[0] as f64, "GPU done before input: {line}");
        }
        rows += 1;
    }
    assert_eq!(rows, 4 * 24);
    assert!(image::open(&plot).is_ok());
}

#[test]
fn under_weston_fifo_is_throttled_and_queues_more_than_mailbox() {
    let weston = window::Weston::start();
    let json = weston.runtime_dir.join("latency.json");
    let csv = weston.runtime_dir.join("latency.csv");
    let output = under_weston(
        &weston,
        &[
            "latency",
            "--validate",
            "--present-mode",
            "all",
            "--frames",
            "60",
            "--width",
            "128",
            "--height",
            "72",
            "--json",
            json.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ],
    );
    // Every measured frame has its own GPU completion: the tail frames the lab draws while the
    // last feedback arrives reuse the measured frames' slots, and must not lend them their ticks
    // (the last frames of each run were given completions 30–95 ms after their own present
    // returned that way). On lavapipe's WSI a frame completes before its present returns (the
    // present copies the rendered image); 1 ms for the clocks' calibration.
    let context = common::context();
    let lavapipe = context.device.name().contains("llvmpipe");
    common::finish(context);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut completions = 0;
    for line in text.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let present_end: f64 = fields[9].parse().unwrap();
        if let Ok(gpu_done) = fields[10].parse::<f64>() {
            // (A GPU's WSI may return from the present before the frame completes.)
            assert!(
                !lavapipe || gpu_done <= present_end + 1e6,
                "completed after its present returned: {line}"
            );
            completions += 1;
        }
    }
    assert!(completions > 0, "no GPU completion in {text}");
    let stderr = String::from_utf8_lossy(&output.stderr);
    let r = report(&output, &json);
    let runs = r["runs"].as_array().unwrap();
    let run = |mode: &str| {
        runs.iter()
            .find(|run| run["present_mode_requested"] == mode)
            .unwrap()
    };
    // Weston offers FIFO and MAILBOX only: IMMEDIATE falls back, says so, and still runs.
    assert_eq!(
        run("immediate")["present_mode"],
        "mailbox",
        "{}",
        run("immediate")
    );
    assert!(
        stderr.contains("not offered"),
        "no fallback message: {stderr}"
    );
    for run in runs {
        assert_eq!(run["feedback"], "wp_presentation", "{run}");
        let display = run["input_to_display_ms"]["p50"]
            .as_f64()
            .expect("display times from wp_presentation");
        assert!(
            display >= run["input_to_present_ms"]["p50"].as_f64().unwrap(),
            "shown before it was presented: {run}"
        );
        assert!(run["max_queue_depth"].as_u64().unwrap() <= run["images"].as_u64().unwrap());
    }
    let fifo = run("fifo");
    let refresh = fifo["refresh_ms"].as_f64().unwrap();
    // A busy headless Weston repaints every 16 ms + T − 7 ms (docs/effects/present-modes-and-latency.md, "The latency model").
    let cycle = 16.0 + refresh - 7.0;
    let fps = fifo["fps"].as_f64().unwrap();
    assert!(
        fps <= 1.1 * 1000.0 / cycle,
        "FIFO outran the compositor: {fifo}"
    );
    let (fifo_display, mailbox_display) = (
        fifo["input_to_display_ms"]["p50"].as_f64().unwrap(),
        run("mailbox")["input_to_display_ms"]["p50"]
            .as_f64()
            .unwrap(),
    );
    // Held to the compositor's rate, FIFO queues a whole cycle more than MAILBOX. A frame slower
    // than the cycle (two cores shared with the other tests) finds the output idle and is
    // latched sooner, as the model predicts; then the order is not FIFO's.
    if fps >= 0.95 * 1000.0 / cycle {
        assert!(
            fifo_display >= mailbox_display,
            "FIFO {fifo_display} ms < MAILBOX {mailbox_display} ms"
        );
    } else {
        eprintln!(
            "FIFO ran at {fps:.1} fps, under the compositor's {:.1}: its frames were slower than \
             the cycle, so FIFO against MAILBOX was not compared",
            1000.0 / cycle
        );
    }
}

/// Resizes reallocate every frame-sized target of the graph, the multisampled ones included: the
/// window runs at the device's largest sample count with the weighted resolve.
#[test]
fn under_weston_the_window_survives_resizes() {
    let context = common::context();
    let samples = avance::frame::supported_msaa(&context.device)
        .last()
        .copied()
        .unwrap_or(1)
        .to_string();
    common::finish(context);
    let weston = window::Weston::start();
    let json = weston.runtime_dir.join("view.json");
    let output = under_weston(
        &weston,
        &[
            "view",
            "--validate",
            "--frames",
            "30",
            "--resize-storm",
            "20",
            "--present-mode",
            "mailbox",
            "--width",
            "200",
            "--height",
            "120",
            "--msaa",
            &samples,
            "--msaa-resolve",
            "weighted",
            "--json",
            json.to_str().unwrap(),
        ],
    );
    let r = report(&output, &json);
    assert_eq!(r["frames"], 30);
    assert!(r["recreations"].as_u64().unwrap() >= 1, "{r}");
    assert_eq!(r["validation"]["errors"], 0);
    assert_eq!(r["validation"]["warnings"], 0);
}

/// A scratch directory of this test process.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("avance-view-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn rgba(path: &std::path::Path) -> image::RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

/// Pixels of `a` and `b` in the rectangle (x, y, w, h) that differ by more than 8 codes.
fn differing(
    a: &image::RgbaImage,
    b: &image::RgbaImage,
    (x, y, w, h): (u32, u32, u32, u32),
) -> f64 {
    let mut n = 0;
    for j in y..y + h {
        for i in x..x + w {
            let (p, q) = (a.get_pixel(i, j), b.get_pixel(i, j));
            if (0..3).any(|c| (p[c] as i32 - q[c] as i32).abs() > 8) {
                n += 1;
            }
        }
    }
    f64::from(n) / f64::from(w * h)
}

#[test]
fn a_scripted_session_turns_every_effect_on_through_the_overlay_silently() {
    let x = window::Xvfb::start();
    let dir = scratch("script");
    let script = dir.join("session.txt");
    let shot = dir.join("all.png");
    std::fs::write(
        &script,
        format!(
            "# each effect on, one a frame, as the overlay's widgets would set them\n\
             1 set ssao\n2 set bloom course\n3 set vignette natural\n4 set fisheye equisolid,150\n\
             5 unset fisheye\n5 set aa fxaa\n6 set aa msaa-taa\n7 set outline both\n\
             8 set outline-glow 3\n9 set motion-blur 0.5\n10 set dof 50,2,5\n11 set god-rays\n\
             12 set toon course\n13 set exposure auto\n14 set tonemap reinhard\n\
             15 set shadow-size 1024\n16 orbit 20 5\n17 present-mode mailbox\n\
             18 screenshot {}\n19 screenshot\n21 quit\n",
            shot.display()
        ),
    )
    .unwrap();
    let json = dir.join("view.json");
    let output = view(
        &x.display,
        &[
            "--validate",
            "--width",
            "160",
            "--height",
            "90",
            "--script",
            script.to_str().unwrap(),
            "--screenshot-dir",
            dir.to_str().unwrap(),
            "--json",
            json.to_str().unwrap(),
        ],
    );
    let r = report(&output, &json);
    assert_eq!(
        r["validation"],
        serde_json::json!({"enabled": true, "errors": 0, "warnings": 0})
    );
    let passes: Vec<&str> = r["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    for pass in [
        "shadow",
        "prepass",
        "ssao",
        "forward",
        "outline_hull",
        "outline_glow_h",
        "dof_gather",
        "motion_blur",
        "god_rays_march",
        "taa",
        "exposure",
        "bloom_blur_h",
        "tonemap",
        "overlay",
    ] {
        assert!(
            passes.contains(&pass),
            "no {pass} after the script: {passes:?}"
        );
    }
    assert!(
        !passes.contains(&"fisheye"),
        "unset fisheye left it on: {passes:?}"
    );
    // With the fisheye unset the vignetting (and the bloom's composite) fold into the tonemap:
    // their own passes exist only before a fisheye.
    for folded in ["vignette", "bloom_composite"] {
        assert!(!passes.contains(&folded), "{folded} not folded: {passes:?}");
    }
    assert_eq!(passes.last(), Some(&"overlay"), "the overlay is drawn last");
    // The named screenshot and the nameless one (avance-0000 in --screenshot-dir), each a PNG
    // of the display and an EXR of the HDR image.
    let shots = r["screenshots"].as_array().unwrap();
    assert_eq!(shots.len(), 4, "{shots:?}");
    for path in [
        shot.clone(),
        shot.with_extension("exr"),
        dir.join("avance-0000.png"),
        dir.join("avance-0000.exr"),
    ] {
        assert!(
            image::open(&path).is_ok(),
            "{} is not an image",
            path.display()
        );
    }
}

#[test]
fn the_overlay_is_in_the_screenshot_when_on_and_absent_when_off() {
    let x = window::Xvfb::start();
    let dir = scratch("overlay");
    let run = |overlay: &str| {
        let (png, json) = (
            dir.join(format!("{overlay}.png")),
            dir.join(format!("{overlay}.json")),
        );
        let output = view(
            &x.display,
            &[
                "--validate",
                "--frames",
                "6",
                "--width",
                "480",
                "--height",
                "270",
                "--overlay",
                overlay,
                "--screenshot",
                png.to_str().unwrap(),
                "--json",
                json.to_str().unwrap(),
            ],
        );
        let r = report(&output, &json);
        assert_eq!(r["validation"]["errors"], 0, "{r}");
        (rgba(&png), r)
    };
    let (on, r_on) = run("on");
    let (off, r_off) = run("off");
    assert_eq!((on.width(), on.height()), (480, 270));
    let has_overlay = |r: &serde_json::Value| {
        r["passes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p == "overlay")
    };
    assert!(has_overlay(&r_on) && !has_overlay(&r_off));
    // The panel opens at the top left: its pixels are there with the overlay on…
    let panel = differing(&on, &off, (16, 16, 200, 60));
    assert!(
        panel > 0.5,
        "only {:.0} % of the panel's pixels differ",
        panel * 100.0
    );
    // …and the frame elsewhere is the same frame (the overlay draws over it, nothing else).
    let elsewhere = differing(&on, &off, (380, 200, 90, 60));
    assert!(
        elsewhere < 0.01,
        "{:.1} % of the frame outside the panel differs",
        elsewhere * 100.0
    );
}

#[test]
fn the_camera_orbits_pans_zooms_and_resets_to_the_same_frame() {
    let x = window::Xvfb::start();
    let dir = scratch("camera");
    let script = dir.join("camera.txt");
    let shot = |name: &str| dir.join(format!("{name}.png"));
    std::fs::write(
        &script,
        format!(
            "2 screenshot {}\n3 orbit 40 10\n3 pan 0.1 0\n3 zoom 0.7\n4 screenshot {}\n\
             5 camera reset\n6 screenshot {}\n7 quit\n",
            shot("before").display(),
            shot("moved").display(),
            shot("reset").display()
        ),
    )
    .unwrap();
    let json = dir.join("view.json");
    let output = view(
        &x.display,
        &[
            "--validate",
            "--overlay",
            "off",
            "--width",
            "200",
            "--height",
            "120",
            "--script",
            script.to_str().unwrap(),
            "--json",
            json.to_str().unwrap(),
        ],
    );
    let r = report(&output, &json);
    assert_eq!(r["validation"]["errors"], 0);
    let (before, moved, reset) = (
        rgba(&shot("before")),
        rgba(&shot("moved")),
        rgba(&shot("reset")),
    );
    let all = (0, 0, 200, 120);
    assert!(
        differing(&before, &moved, all) > 0.2,
        "the orbit did not move the view"
    );
    assert_eq!(
        differing(&before, &reset, all),
        0.0,
        "reset is not the file's camera"
    );
}

#[test]
fn bad_scripts_and_screenshot_flags_are_clear_errors() {
    let x = window::Xvfb::start();
    let dir = scratch("bad");
    let missing = dir.join("missing.txt");
    let bad_line = dir.join("bad-line.txt");
    std::fs::write(&bad_line, "# fine\n3 fly away\n").unwrap();
    let bad_flag = dir.join("bad-flag.txt");
    std::fs::write(&bad_flag, "1 set sparkles on\n").unwrap();
    let bad_value = dir.join("bad-value.txt");
    std::fs::write(&bad_value, "1 set bloom sideways\n").unwrap();
    for (args, expected) in [
        (
            vec!["--script", missing.to_str().unwrap()],
            "missing.txt".to_string(),
        ),
        (
            vec!["--script", bad_line.to_str().unwrap()],
            format!("{}:2: unknown action 'fly'", bad_line.display()),
        ),
        (
            vec!["--script", bad_flag.to_str().unwrap()],
            "--sparkles: the frame has no such flag".to_string(),
        ),
        (
            vec!["--script", bad_value.to_str().unwrap()],
            "sideways".to_string(),
        ),
        (vec!["--screenshot", "x.png"], "give --frames".to_string()),
    ] {
        let mut all = vec!["--width", "64", "--height", "36", "--overlay", "off"];
        all.extend(args.iter().copied());
        let output = view(&x.display, &all);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(&expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn under_weston_the_latency_sweep_predicts_each_stage_beside_the_measurement() {
    let weston = window::Weston::start();
    let dir = weston.runtime_dir.clone();
    let (json, csv, md) = (
        dir.join("sweep.json"),
        dir.join("sweep.csv"),
        dir.join("sweep.md"),
    );
    let output = under_weston(
        &weston,
        &[
            "latency",
            "--validate",
            "--sweep",
            "--sweep-images",
            "2,4",
            "--sweep-loads",
            "0,1.5",
            "--frames",
            "40",
            "--width",
            "96",
            "--height",
            "54",
            "--json",
            json.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
            "--markdown",
            md.to_str().unwrap(),
        ],
    );
    let r = report(&output, &json);
    let runs = r["runs"].as_array().unwrap();
    // Loads outermost, then images, then FIFO and MAILBOX.
    assert_eq!(runs.len(), 8);
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"));
    for (k, run) in runs.iter().enumerate() {
        assert_eq!(run["present_mode"], ["fifo", "mailbox"][k % 2], "{run}");
        assert_eq!(run["images_requested"], [2, 4][(k / 2) % 2], "{run}");
        assert!(run["images"].as_u64().unwrap() >= run["images_requested"].as_u64().unwrap());
        let t = f(&run["refresh_ms"]);
        match k / 4 {
            0 => assert!(run["gpu_load_ms"].is_null(), "{run}"),
            _ => assert!((f(&run["gpu_load_ms"]) - 1.5 * t).abs() < 0.01, "{run}"),
        }
        // The model's inputs are the run's own times; its latch waits are not negative.
        let p = &run["prediction"];
        assert_eq!(p["model"], "weston-headless", "{run}");
        assert_eq!(p["app"]["images"], run["images"]);
        assert!(f(&p["app"]["gpu_ms"]) > 0.0, "{run}");
        assert!(f(&p["latch_wait_ms"]["p50"]) >= 0.0, "{run}");
        assert!(f(&run["error_in_refreshes"]).is_finite(), "{run}");
        // Weston headless reports a presentation 16 ms (its timer) after the repaint that
        // latched the frame, which came at or after the commit inside the present: no frame is
        // shown sooner than that after its present returned.
        let shown = f(&run["measured_stages"]["present_to_display_ms"]["p50"]);
        assert!(shown >= 15.0, "shown {shown} ms after its present: {run}");
    }
    // A load of 1.5 T cannot keep up with the compositor: each frame is longer than its 25.7 ms
    // cycle. (Against the unloaded run it was flaky: two cores shared with the other tests slow
    // that one too.)
    let cycle = 16.0 + f(&runs[4]["refresh_ms"]) - 7.0;
    assert!(
        f(&runs[4]["fps"]) < 0.95 * 1000.0 / cycle,
        "{} fps with a 1.5 T load",
        runs[4]["fps"]
    );
    // The CSV says which repaint showed each frame. FIFO shows every frame once, in order: each
    // shown frame on the repaint after the previous one's (MAILBOX may drop or share none).
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut last: Option<(f64, u64)> = None;
    let mut shown = 0;
    for line in text.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        if fields[3] == "0" {
            last = None; // the next run's first frame
        }
        let (Ok(display), Ok(repaint)) = (fields[11].parse::<f64>(), fields[14].parse::<u64>())
        else {
            continue;
        };
        shown += 1;
        if let (Some((d, p)), "fifo") = (last, fields[0]) {
            assert!(display > d && repaint == p + 1, "{line}");
        }
        last = Some((display, repaint));
    }
    assert!(shown > 8 * 20, "only {shown} frames shown");
    let table = std::fs::read_to_string(&md).unwrap();
    assert_eq!(table.lines().count(), 2 + runs.len(), "{table}");
}
