//! `avance color convert`, `avance tonemap`, `avance colorize`, `avance report color` end to end.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("avance-color-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn avance(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_avance"))
        .args(args)
        .env(
            "XDG_RUNTIME_DIR",
            std::env::var_os("XDG_RUNTIME_DIR").unwrap_or(std::env::temp_dir().into_os_string()),
        )
        .env("XDG_CACHE_HOME", scratch("cache"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A run refused for its flags exits before reading stdin: a broken pipe is its answer, not
    // a failure of the test (the race made this test fail now and then).
    match child.stdin.take().unwrap().write_all(stdin.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        result => result.unwrap(),
    }
    child.wait_with_output().unwrap()
}

fn numbers(output: &Output) -> Vec<Vec<f64>> {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect()
}

#[test]
fn convert_prints_full_precision_on_cpu_and_gpu() {
    let input = "1 0 0\n0.5 0.25 0.125\n";
    let cpu = avance(
        &["color", "convert", "--from", "srgb", "--to", "lab"],
        input,
    );
    let text = String::from_utf8_lossy(&cpu.stdout).into_owned();
    // 17 significant digits: d.dddddddddddddddde±x.
    let first = text.split_whitespace().next().unwrap();
    assert_eq!(
        first
            .split('e')
            .next()
            .unwrap()
            .replace(['.', '-'], "")
            .len(),
        17,
        "{text}"
    );
    let gpu = avance(
        &[
            "color",
            "convert",
            "--from",
            "srgb",
            "--to",
            "lab",
            "--gpu",
            "--validate",
        ],
        input,
    );
    let (cpu, gpu) = (numbers(&cpu), numbers(&gpu));
    assert_eq!(cpu.len(), 2);
    for (c, g) in cpu.iter().zip(&gpu) {
        for k in 0..3 {
            assert!((c[k] - g[k]).abs() < 1e-3, "CPU {c:?} GPU {g:?}");
        }
    }
    assert!(
        (cpu[0][0] - 53.2371).abs() < 1e-3,
        "L* of sRGB red: {:?}",
        cpu[0]
    );
}

#[test]
fn convert_takes_an_explicit_white_and_viewing_conditions() {
    let out = avance(
        &[
            "color",
            "convert",
            "--from",
            "xyz",
            "--to",
            "cam02-jch",
            "--white",
            "98.88,90,32.03",
            "--la",
            "20",
            "--yb",
            "18",
        ],
        "19.31 23.93 10.14\n",
    );
    let jch = &numbers(&out)[0];
    for (got, expected) in jch.iter().zip([47.6856, 36.0527, 185.3445]) {
        assert!((got - expected).abs() < 1e-4, "{jch:?}");
    }
}

#[test]
fn a_malformed_line_is_an_error_naming_it() {
    for (input, expected) in [
        ("1 2 3\n1 2\n", "line 2"),
        ("1 2 3\n\n", "line 2"),
        ("1 x 3\n", "line 1: 'x'"),
    ] {
        let out = avance(
            &["color", "convert", "--from", "srgb", "--to", "hsv"],
            input,
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && stderr.contains(expected) && !stderr.contains("panicked"),
            "{input:?}: {stderr}"
        );
    }
    let out = avance(
        &[
            "color", "convert", "--from", "srgb", "--to", "lab", "--white", "1,2",
        ],
        "1 1 1\n",
    );
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--white"));
}

#[test]
fn tonemap_maps_scalars_and_triples_and_plots() {
    let input = "0\n1\ninf\n1e30 0.5 11.2\n";
    for gpu in [false, true] {
        let mut args = vec!["tonemap", "--op", "hable"];
        if gpu {
            args.extend(["--gpu", "--validate"]);
        }
        let rows = numbers(&avance(&args, input));
        assert_eq!(rows.iter().map(Vec::len).collect::<Vec<_>>(), [1, 1, 1, 3]);
        assert_eq!(rows[0][0], 0.0);
        assert!((rows[1][0] - 0.462_526_1).abs() < 1e-6, "{rows:?}");
        assert_eq!(rows[2][0], 1.0);
        assert!((rows[3][2] - 1.0).abs() < 1e-6, "hable(W) = 1: {rows:?}");
    }
    let plot = scratch("curves.png");
    let out = avance(&["tonemap", "--plot", plot.to_str().unwrap()], "");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = image::open(&plot).unwrap();
    assert!(image.width() >= 1000 && image.height() >= 400);
    let out = avance(&["tonemap"], "1\n");
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--op"));
}

#[test]
fn colorize_writes_the_image_and_the_spread_table() {
    let png = scratch("face.png");
    let face = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/face-grey.png");
    let out = avance(
        &[
            "colorize",
            face,
            "--out",
            png.to_str().unwrap(),
            "--bands",
            "4",
            "--seed",
            "3",
            "--method",
            "lab",
            "--validate",
        ],
        "",
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for method in ["v ", "v-s20", "v-s ", "lab"] {
        assert!(
            stdout.lines().any(|l| l.starts_with(method)),
            "no row for {method}: {stdout}"
        );
    }
    let image = image::open(&png).unwrap().into_rgb8();
    assert_eq!(image.dimensions(), (128, 128));
    let missing = avance(&["colorize", "/nonexistent/face.png"], "");
    assert!(
        !missing.status.success()
            && String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/face.png")
    );
}

#[test]
fn the_color_report_has_every_section() {
    let report = scratch("report.md");
    let out = avance(
        &[
            "report",
            "color",
            "--out",
            report.to_str().unwrap(),
            "--throughput-count",
            "4096",
            "--validate",
        ],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&report).unwrap();
    for section in [
        "every conversion",
        "Throughput",
        "Tone curves",
        "pow(x, 1/2.2)",
        "Colorize",
    ] {
        assert!(text.contains(section), "no {section} section");
    }
    assert!(!text.contains("**no**"), "a tone curve left [0, 1]");
}
