//! `avance report` on two quick sections at 160×90, validation on: the page and its files, the
//! hard cases' numbers, what `--resume` keeps and what it reruns, and bad flags.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn report(dir: &Path, extra: &[&str]) -> Output {
    let out = dir.join("REPORT.md");
    let mut args = vec![
        "--validate",
        "report",
        "--size",
        "160x90",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    Command::new(env!("CARGO_BIN_EXE_avance"))
        .args(&args)
        .env("XDG_RUNTIME_DIR", dir)
        .env("XDG_CACHE_HOME", dir.join("cache"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("running avance report")
}

fn ok(output: &Output) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn modified(path: &Path) -> std::time::SystemTime {
    std::fs::metadata(path).unwrap().modified().unwrap()
}

#[test]
fn report_writes_the_page_from_its_files_and_resumes() {
    let dir = std::env::temp_dir().join(format!("avance-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let data = dir.join("report");
    ok(&report(&dir, &["--only", "god-rays,hard-cases"]));
    for file in [
        "device.json",
        "god-rays.json",
        "god-rays.png",
        "hard-cases.json",
        "god-rays.time.json",
    ] {
        assert!(data.join(file).is_file(), "no {file}");
    }
    let page = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    assert!(page.contains("- **Device:** "), "{page}");
    assert!(page.contains("## God rays"), "{page}");
    assert!(page.contains("![God rays — GPU ms against error](report/god-rays.png)"));
    assert!(page.contains("## Exposure hard cases"));
    // Sections that did not run are named as missing, never filled in.
    assert!(page.contains("## Shadow maps\n\nNot measured"), "{page}");
    // The god rays' rows are all in the table, and the default is marked among them.
    let rays = json(&data.join("god-rays.json"));
    let rows = rays["rows"].as_array().unwrap();
    let section = &page[page.find("## God rays").unwrap()..page.find("## Anti-aliasing").unwrap()];
    // (the header, the rule, a line a row)
    assert_eq!(section.matches("\n| ").count(), rows.len() + 2, "{section}");
    assert!(section.contains("| default"), "{section}");

    // The hard cases, as numbers: a black frame opens the exposure to the meter's top; one
    // firefly moves nothing; the non-finite texels are counted and excluded; no chain leaves a
    // non-finite or negative texel.
    let hard = json(&data.join("hard-cases.json"));
    let top = hard["ev_range"][1].as_f64().unwrap();
    let hard_rows = hard["rows"].as_array().unwrap();
    assert_eq!(hard_rows.len(), 15);
    for r in hard_rows {
        let (case, chain) = (r["case"].as_str().unwrap(), r["chain"].as_str().unwrap());
        let what = format!("{chain}/{case}: {r}");
        match case {
            "black" => assert_eq!(r["target_ev"].as_f64().unwrap(), top, "{what}"),
            "firefly" => assert!(r["shift_ev"].as_f64().unwrap().abs() < 1e-3, "{what}"),
            "non-finite" => assert_eq!(r["non_finite"], 4, "{what}"),
            "dark" => assert_eq!(r["shift_ev"].as_f64().unwrap(), 0.0, "{what}"),
            _ => assert!(r["non_finite"].as_u64().unwrap() > 0, "{what}"),
        }
        assert!(r["ev"].as_f64().unwrap().is_finite(), "{what}");
        match chain {
            "exposure" => assert!(r["post_bad"].is_null(), "{what}"),
            _ => assert_eq!(r["post_bad"], 0, "{what}"),
        }
    }

    // --resume keeps a complete section, reruns an incomplete one, and rewrites the page.
    let kept = modified(&data.join("hard-cases.json"));
    std::fs::remove_file(data.join("god-rays.png")).unwrap();
    std::fs::remove_file(dir.join("REPORT.md")).unwrap();
    let stdout = ok(&report(
        &dir,
        &["--resume", "--only", "god-rays,hard-cases"],
    ));
    assert!(stdout.contains("hard-cases kept"), "{stdout}");
    assert!(!stdout.contains("god-rays kept"), "{stdout}");
    assert!(stdout.contains("report [1/1]: god-rays"), "{stdout}");
    assert!(data.join("god-rays.png").is_file());
    assert_eq!(modified(&data.join("hard-cases.json")), kept);
    let again = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    assert!(again.contains("## Exposure hard cases") && again.contains("## God rays"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_refuses_bad_flags_clearly() {
    let dir = std::env::temp_dir().join(format!("avance-report-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (flags, expected) in [
        (vec!["--size", "10x10"], "--size 10x10"),
        (vec!["--size", "big"], "--size big"),
        (vec!["--only", "sparkles"], "sparkles"),
    ] {
        let out = dir.join("REPORT.md");
        let output = Command::new(env!("CARGO_BIN_EXE_avance"))
            .args(["report", "--out", out.to_str().unwrap()])
            .args(&flags)
            .env("XDG_RUNTIME_DIR", &dir)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{flags:?} was accepted");
        assert!(stderr.contains(expected), "{flags:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists(), "{flags:?} wrote a page");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
