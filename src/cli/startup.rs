//! `avance bench --startup`: process start to the first finished frame, cold and warm.
//!
//! Each run is a child process (this binary, with the same flags and `--first-frame`), timed
//! from just before its spawn to the line it prints once its first frame's fence signalled:
//! exec, loader and driver start-up, instance and device, pipelines, the scene upload and one
//! frame. Its caches live in a directory of its own: `XDG_CACHE_HOME` (the renderer's pipeline
//! cache) and `MESA_SHADER_CACHE_DIR` (Mesa's disk cache, where the driver is Mesa's).
//! Cold: the directory emptied before every run. Warm: filled by one untimed run, then kept.
//! App: the pipeline cache warm and Mesa's disk cache off (`MESA_SHADER_CACHE_DISABLE`), to
//! tell what the Vulkan pipeline cache alone is worth on this driver.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::Context as _;

use avance::report::startup::{Phase, Sample, StartupReport, MARK};
use avance::report::Summary;

use super::bench::BenchArgs;

/// This process's arguments without the parent's own (--startup, --startup-runs, --json).
fn forwarded() -> Vec<String> {
    let mut out = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--startup" => {}
            "--startup-runs" | "--json" => {
                args.next();
            }
            _ if a.starts_with("--startup-runs=") || a.starts_with("--json=") => {}
            _ => out.push(a),
        }
    }
    out.push("--first-frame".into());
    out
}

fn bytes_under(path: &Path) -> u64 {
    let Ok(entries) = std::fs::read_dir(path) else {
        return 0;
    };
    entries
        .flatten()
        .map(|e| match e.file_type() {
            Ok(t) if t.is_dir() => bytes_under(&e.path()),
            _ => e.metadata().map_or(0, |m| m.len()),
        })
        .sum()
}

/// One timed child; `driver_cache` false turns Mesa's disk cache off for it.
fn run_once(exe: &Path, args: &[String], dir: &Path, driver_cache: bool) -> anyhow::Result<Sample> {
    let mut command = Command::new(exe);
    command
        .args(args)
        .env("XDG_CACHE_HOME", dir.join("xdg"))
        .env("MESA_SHADER_CACHE_DIR", dir.join("mesa"));
    match driver_cache {
        true => command.env_remove("MESA_SHADER_CACHE_DISABLE"),
        false => command.env("MESA_SHADER_CACHE_DISABLE", "true"),
    };
    let start = Instant::now();
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .with_context(|| format!("starting {}", exe.display()))?;
    let stdout = child.stdout.take().context("the child's stdout")?;
    let mut mark = None;
    for line in BufReader::new(stdout).lines() {
        let line = line.context("reading the child's output")?;
        if let Some(rest) = line.strip_prefix(MARK) {
            mark = Some((start.elapsed(), rest.to_string()));
        }
    }
    let status = child.wait().context("waiting for the child")?;
    anyhow::ensure!(status.success(), "the timed run failed ({status})");
    let (elapsed, rest) = mark.context("the timed run exited without its first frame")?;
    let field = |name: &str| -> anyhow::Result<f64> {
        rest.split_whitespace()
            .find_map(|kv| kv.strip_prefix(name)?.strip_prefix('=')?.parse().ok())
            .with_context(|| format!("the child's '{MARK}' line lacks {name}"))
    };
    let total_ms = elapsed.as_secs_f64() * 1e3;
    let (renderer_ms, frame_ms) = (field("renderer_ms")?, field("frame_ms")?);
    Ok(Sample {
        total_ms,
        renderer_ms,
        frame_ms,
        before_renderer_ms: total_ms - renderer_ms - frame_ms,
    })
}

/// `runs` timed children on the caches in `dir` as they are (`fresh`: emptied before each).
fn phase(
    exe: &Path,
    args: &[String],
    dir: &Path,
    runs: usize,
    fresh: bool,
    driver_cache: bool,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<Phase> {
    let (pipeline_cache_bytes, driver_cache_bytes) = match fresh {
        true => (0, 0),
        false => (
            bytes_under(&dir.join("xdg")),
            bytes_under(&dir.join("mesa")),
        ),
    };
    let mut samples = Vec::new();
    for _ in 0..runs {
        if fresh {
            reset(dir)?;
        }
        samples.push(run_once(exe, args, dir, driver_cache)?);
        bar.inc(1);
    }
    Ok(Phase::new(
        samples,
        pipeline_cache_bytes,
        if driver_cache { driver_cache_bytes } else { 0 },
    ))
}

fn reset(dir: &Path) -> anyhow::Result<()> {
    if dir.exists() {
        std::fs::remove_dir_all(dir).with_context(|| format!("emptying {}", dir.display()))?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))
}

pub fn startup(args: &BenchArgs) -> anyhow::Result<()> {
    startup_of(args, forwarded())
}

/// [`startup`] with the children's arguments given (`avance report` passes its own).
pub fn startup_of(args: &BenchArgs, forwarded: Vec<String>) -> anyhow::Result<()> {
    anyhow::ensure!(args.startup_runs >= 1, "--startup-runs must be at least 1");
    anyhow::ensure!(
        !args.window && args.scaling.is_none(),
        "--startup times one offscreen frame; it does not combine with --window or --scaling"
    );
    let exe = std::env::current_exe().context("this program's path")?;
    let dir: PathBuf = std::env::temp_dir().join(format!("avance-startup-{}", std::process::id()));
    let result = (|| -> anyhow::Result<StartupReport> {
        let runs = args.startup_runs;
        let bar = indicatif::ProgressBar::new(3 * runs as u64 + 1);
        let cold = phase(&exe, &forwarded, &dir, runs, true, true, &bar)?;
        reset(&dir)?;
        run_once(&exe, &forwarded, &dir, true)?; // fills both caches
        bar.inc(1);
        let warm = phase(&exe, &forwarded, &dir, runs, false, true, &bar)?;
        let pipeline_cache_only = phase(&exe, &forwarded, &dir, runs, false, false, &bar)?;
        bar.finish_and_clear();
        Ok(StartupReport {
            command: forwarded.clone(),
            cold,
            warm,
            pipeline_cache_only,
        })
    })();
    let _ = std::fs::remove_dir_all(&dir);
    let report = result?;
    println!(
        "{:<6} {:>10} {:>10} {:>12} {:>10} {:>10} {:>12}",
        "start", "total ms", "p95 ms", "before ms", "renderer", "frame", "caches KiB"
    );
    for (name, p) in [
        ("cold", &report.cold),
        ("warm", &report.warm),
        ("app", &report.pipeline_cache_only),
    ] {
        let median = |s: Option<Summary>| s.map_or("-".into(), |s| format!("{:.1}", s.median));
        println!(
            "{name:<6} {:>10} {:>10} {:>12} {:>10} {:>10} {:>12.1}",
            median(p.total_ms),
            p.total_ms.map_or("-".into(), |s| format!("{:.1}", s.p95)),
            median(p.before_renderer_ms),
            median(p.renderer_ms),
            median(p.frame_ms),
            (p.pipeline_cache_bytes + p.driver_cache_bytes) as f64 / 1024.0
        );
    }
    println!(
        "total: spawn to the first frame's fence; before: exec, loader, instance, device, \
         scene; renderer: Renderer::new (pipelines); frame: the first frame; app: the \
         pipeline cache warm, the driver's disk cache off"
    );
    if let Some(path) = &args.json {
        super::write_json(path, &report)?;
    }
    Ok(())
}
