//! `avance view` in a real X11 window (a private Xvfb), validation on: every present mode the
//! server offers, and a storm of resizes that must recreate the swapchain without a message.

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
