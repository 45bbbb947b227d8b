//! `avance report`: every sweep and the whole-frame cost model, run one section after another
//! (each with its progress bar), each section's JSON and plots kept under the data directory so
//! that an interrupted report resumes (`--resume`), and one Markdown page written from those
//! files: the machine and driver at the top, then per effect GPU ms against error, the default
//! and where it stands among the rows, the hard cases, the colour science.
//!
//! The page is always written from the files, never from memory ([`avance::report::page`]): a
//! resumed report and a fresh one read the same JSON, and `--only dof` reruns one section and
//! rewrites the whole page.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use clap::{Args, Parser, ValueEnum};
use serde_json::Value;

use avance::report::markdown::load;
use avance::report::{classic, page, DeviceReport};
use avance::scene::Scene;
use avance::vk::{Context, ContextDesc};

#[derive(Args)]
pub struct ReportAllArgs {
    /// The Markdown page.
    #[arg(long, default_value = "docs/REPORT.md")]
    out: PathBuf,
    /// Run only these sections (comma-separated); the page still includes every other section
    /// whose files are in the data directory.
    #[arg(long, value_enum, value_delimiter = ',')]
    only: Vec<Section>,
    /// Keep every section whose files are already in the data directory; run the rest.
    #[arg(long)]
    resume: bool,
    /// Where each section's JSON, plots and images go (default: `report/` beside `--out`).
    #[arg(long)]
    data: Option<PathBuf>,
    /// Run every section at this size (WxH) instead of its own (a quick look, or a test: the
    /// sweeps' defaults are 1280×720 for shadows and bloom and 320×180 for the others).
    #[arg(long)]
    size: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Section {
    /// The whole frame: per-pass cost against the copy, CPU record fraction, the scaling
    /// exponents, cold and warm start, a windowed run when a window system is there.
    Frame,
    /// Every effect of the course at once (issue 24's frame): each pass against its budget.
    FrameAll,
    /// Each post pass with a compute twin, fragment and compute alternated, by the wall clock.
    Kernels,
    /// What each term of the frame costs on and off (`report speed`).
    Terms,
    Shadows,
    Ssao,
    Bloom,
    Dof,
    /// The DOF sweep on assets/lesson-dof.glb.
    DofLesson,
    MotionBlur,
    /// The motion-blur sweep on assets/lesson-motion.glb.
    MotionBlurLesson,
    GodRays,
    /// The god-ray sweep on assets/lesson-god-rays.glb, in its own view.
    GodRaysLesson,
    Aa,
    /// The anti-aliasing sweep on assets/lesson-aa.glb.
    AaLesson,
    /// Every effect's default against off and the classic setting on its scene (from the
    /// sweeps' files), and what the default costs in copies (a bench on that scene).
    Defaults,
    /// The exposure's hard cases (black, firefly, non-finite, the corpus) through the post chain.
    HardCases,
    /// The colour science's GPU-vs-f64 errors and throughput (`report color`).
    #[value(alias = "color")]
    Colour,
}

/// The sections in the page's order (their names are [`page::SECTIONS`]).
const SECTIONS: [Section; 18] = [
    Section::Frame,
    Section::FrameAll,
    Section::Kernels,
    Section::Terms,
    Section::Shadows,
    Section::Ssao,
    Section::Bloom,
    Section::Dof,
    Section::DofLesson,
    Section::MotionBlur,
    Section::MotionBlurLesson,
    Section::GodRays,
    Section::GodRaysLesson,
    Section::Aa,
    Section::AaLesson,
    Section::Defaults,
    Section::HardCases,
    Section::Colour,
];

impl Section {
    fn name(self) -> &'static str {
        match self {
            Section::Frame => "frame",
            Section::FrameAll => "frame-all",
            Section::Kernels => "kernels",
            Section::Terms => "terms",
            Section::Shadows => "shadows",
            Section::Ssao => "ssao",
            Section::Bloom => "bloom",
            Section::Dof => "dof",
            Section::MotionBlur => "motion-blur",
            Section::GodRays => "god-rays",
            Section::GodRaysLesson => "god-rays-lesson",
            Section::DofLesson => "dof-lesson",
            Section::MotionBlurLesson => "motion-blur-lesson",
            Section::AaLesson => "aa-lesson",
            Section::Aa => "aa",
            Section::Defaults => "defaults",
            Section::HardCases => "hard-cases",
            Section::Colour => "colour",
        }
    }

    /// The files that make the section complete (a section writes them last, so a section cut
    /// short lacks one and runs again on `--resume`).
    fn files(self) -> Vec<String> {
        let n = self.name();
        match self {
            Section::Frame => vec![
                "frame-bench.json".into(),
                "frame-scaling.json".into(),
                "frame-startup.json".into(),
            ],
            Section::Terms => vec!["terms.md".into()],
            Section::Colour => vec!["colour.md".into()],
            Section::Shadows => vec!["shadows.json".into(), "shadows-defaults.json".into()],
            Section::HardCases | Section::FrameAll | Section::Kernels => {
                vec![format!("{n}.json")]
            }
            Section::Defaults => avance::report::defaults::EFFECTS
                .iter()
                .map(|e| format!("defaults-{}.json", e.key))
                .collect(),
            _ => vec![format!("{n}.json"), format!("{n}.png")],
        }
    }
}

/// A lesson scene of assets/ (tools/gen-assets/src/lessons.rs).
fn lesson_scene(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(file)
}

/// Parses `args` as one of the subcommands' flag groups would be from the command line.
#[derive(Parser)]
struct Flags<T: Args> {
    #[command(flatten)]
    inner: T,
}

fn flags<T: Args>(args: &[String]) -> anyhow::Result<T> {
    let argv = std::iter::once("avance".to_string()).chain(args.iter().cloned());
    Ok(Flags::<T>::try_parse_from(argv)
        .with_context(|| format!("the report's own flags {args:?}"))?
        .inner)
}

fn strings(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

fn path_arg(path: &Path) -> String {
    path.display().to_string()
}

struct Run<'a> {
    context: &'a Context,
    desc: &'a ContextDesc,
    scene: &'a Scene,
    data: PathBuf,
    size: Option<(u32, u32)>,
}

impl Run<'_> {
    fn file(&self, name: &str) -> PathBuf {
        self.data.join(name)
    }

    /// `--width W --height H` when the report runs at one size.
    fn size_flags(&self) -> Vec<String> {
        match self.size {
            Some((w, h)) => vec![
                "--width".into(),
                w.to_string(),
                "--height".into(),
                h.to_string(),
            ],
            None => Vec::new(),
        }
    }

    /// The sweep's own outputs: `--json NAME.json --plot NAME.png` and the size.
    /// A sweep's flags on a lesson scene of assets/, and the scene.
    fn lesson_flags(&self, name: &str, file: &str) -> anyhow::Result<(Vec<String>, Scene)> {
        let path = lesson_scene(file);
        let scene = avance::scene::gltf::load(&path)?;
        let mut f = self.sweep_flags(name);
        f.extend(["--scene".into(), path_arg(&path)]);
        Ok((f, scene))
    }

    fn sweep_flags(&self, name: &str) -> Vec<String> {
        let mut f = vec![
            "--json".into(),
            path_arg(&self.file(&format!("{name}.json"))),
            "--plot".into(),
            path_arg(&self.file(&format!("{name}.png"))),
        ];
        f.extend(self.size_flags());
        f
    }

    fn section(&self, section: Section) -> anyhow::Result<()> {
        use super::sweep;
        let (context, scene) = (self.context, self.scene);
        match section {
            Section::Frame => self.frame()?,
            Section::FrameAll => self.frame_all()?,
            Section::Kernels => self.kernels()?,
            Section::Terms => {
                let mut f = vec!["--out".into(), path_arg(&self.file("terms.md"))];
                f.extend(self.size_flags());
                super::speed::speed_report(&flags(&f)?, context)?;
            }
            Section::Shadows => {
                sweep::shadows(&flags(&self.sweep_flags("shadows"))?, scene, context)?;
                let mut f = vec![
                    "--at-defaults".into(),
                    "--json".into(),
                    path_arg(&self.file("shadows-defaults.json")),
                    "--map".into(),
                    path_arg(&self.file("shadows-defaults-map.png")),
                ];
                f.extend(self.size_flags());
                sweep::shadows(&flags(&f)?, scene, context)?;
            }
            Section::Ssao => sweep::ssao(&flags(&self.sweep_flags("ssao"))?, scene, context)?,
            Section::Bloom => sweep::bloom(&flags(&self.sweep_flags("bloom"))?, scene, context)?,
            Section::Dof => self.dof(false)?,
            Section::MotionBlur => {
                sweep::motion_blur(&flags(&self.sweep_flags("motion-blur"))?, scene, context)?
            }
            Section::GodRays => {
                sweep::god_rays(&flags(&self.sweep_flags("god-rays"))?, scene, context)?
            }
            Section::GodRaysLesson => {
                let (f, lesson) = self.lesson_flags("god-rays-lesson", "lesson-god-rays.glb")?;
                sweep::god_rays(&flags(&f)?, &lesson, context)?
            }
            Section::DofLesson => self.dof(true)?,
            Section::MotionBlurLesson => {
                let (f, lesson) = self.lesson_flags("motion-blur-lesson", "lesson-motion.glb")?;
                sweep::motion_blur(&flags(&f)?, &lesson, context)?
            }
            Section::AaLesson => {
                let (f, lesson) = self.lesson_flags("aa-lesson", "lesson-aa.glb")?;
                sweep::aa(&flags(&f)?, &lesson, context)?
            }
            Section::Aa => sweep::aa(&flags(&self.sweep_flags("aa"))?, scene, context)?,
            Section::Defaults => self.defaults()?,
            Section::HardCases => {
                let (w, h) = self.size.unwrap_or((160, 90));
                let cases = avance::sweep::hard_cases::CASES.len();
                let chains = avance::sweep::hard_cases::CHAINS.len();
                let bar = indicatif::ProgressBar::new((cases * chains) as u64);
                let sweep =
                    avance::sweep::hard_cases::sweep_hard_cases(context, scene, w, h, || {
                        bar.inc(1)
                    })?;
                bar.finish_and_clear();
                super::write_json(&self.file("hard-cases.json"), &sweep)?;
            }
            Section::Colour => {
                let f = vec!["--out".into(), path_arg(&self.file("colour.md"))];
                super::report::color_report(&flags(&f)?, context)?;
            }
        }
        Ok(())
    }

    /// Runs `section` after removing its old files (one cut short leaves none of a mixed set
    /// behind), and writes how long it took (`NAME.time.json`, with the size it ran at).
    fn timed(&self, section: Section) -> anyhow::Result<()> {
        let _ = std::fs::remove_file(self.file(&format!("{}.time.json", section.name())));
        for f in section.files() {
            let _ = std::fs::remove_file(self.file(&f));
        }
        let start = Instant::now();
        self.section(section)
            .with_context(|| format!("the report's {} section", section.name()))?;
        let seconds = start.elapsed().as_secs_f64();
        super::write_json(
            &self.file(&format!("{}.time.json", section.name())),
            &serde_json::json!({ "seconds": seconds, "size": self.size }),
        )?;
        println!("report: {} took {:.0} s", section.name(), seconds);
        Ok(())
    }

    /// The DOF sweep with its reference's convergence, on the default scene (256 lens positions
    /// against 1024) or on its lesson scene. The lesson's out-of-focus discs are larger: 256
    /// positions were 0.18× the default's error from 1024 (measured 2026-12-25), 1024 are 0.07×
    /// from 4096, so it runs 1024 against 4096.
    fn dof(&self, lesson: bool) -> anyhow::Result<()> {
        use super::sweep;
        if !lesson {
            let mut f = self.sweep_flags("dof");
            f.extend(strings(&["--convergence", "1024"]));
            return sweep::dof(&flags(&f)?, self.scene, self.context);
        }
        let (mut f, lesson) = self.lesson_flags("dof-lesson", "lesson-dof.glb")?;
        f.extend(strings(&["--subframes", "1024", "--convergence", "4096"]));
        sweep::dof(&flags(&f)?, &lesson, self.context)
    }

    /// Every effect of the course at once, at the report's size (issue 24's frame).
    fn frame_all(&self) -> anyhow::Result<()> {
        use super::bench::{self, BenchArgs};
        let mut f = strings(&["--baseline", "copy", "--frames", "20", "--json"]);
        f.push(path_arg(&self.file("frame-all.json")));
        f.extend(strings(avance::report::ALL_EFFECTS_FLAGS));
        f.extend(self.size_flags());
        bench::bench(self.context, &flags::<BenchArgs>(&f)?)?;
        Ok(())
    }

    /// Each pass with a compute twin in its frame, `--compute none` and `--compute PASS`
    /// alternated round after round (`kernels.json`: every run's wall clock, copy and pass).
    fn kernels(&self) -> anyhow::Result<()> {
        use super::bench::{self, BenchArgs};
        use avance::report::kernels::{run_summary, CASES, FRAMES, ROUNDS};
        let run_file = self.file("kernels-run.json");
        let mut cases = Vec::new();
        for case in &CASES {
            let mut runs = [Vec::new(), Vec::new()];
            for round in 0..ROUNDS {
                for (i, compute) in ["none", case.pass].into_iter().enumerate() {
                    let frames = FRAMES.to_string();
                    let mut f = strings(&["--baseline", "copy", "--frames", &frames]);
                    f.extend(strings(&["--compute", compute, "--json"]));
                    f.push(path_arg(&run_file));
                    f.extend(strings(case.flags));
                    if let Some(scene) = case.scene {
                        f.push("--scene".into());
                        f.push(path_arg(&lesson_scene(scene)));
                    }
                    f.extend(self.size_flags());
                    println!(
                        "report: {} round {}/{ROUNDS}, --compute {compute}",
                        case.pass,
                        round + 1
                    );
                    bench::bench(self.context, &flags::<BenchArgs>(&f)?)?;
                    let run = load(&run_file).context("the kernels' bench wrote no JSON")?;
                    runs[i].push(run_summary(&run, case.timed));
                }
            }
            let [fragment, compute] = runs;
            cases.push(serde_json::json!({
                "pass": case.pass,
                "timed": case.timed,
                "flags": case.flags,
                "scene": case.scene,
                "fragment": fragment,
                "compute": compute,
            }));
        }
        let _ = std::fs::remove_file(&run_file);
        let (width, height) = self.size.unwrap_or((1280, 720));
        super::write_json(
            &self.file("kernels.json"),
            &serde_json::json!({
                "rounds": ROUNDS,
                "frames": FRAMES,
                "width": width,
                "height": height,
                "cases": cases,
            }),
        )
    }

    /// What each effect's default costs on its scene: a bench with the copy, the effect at its
    /// default and the lens or shutter of its sweep's file (read from the data directory).
    fn defaults(&self) -> anyhow::Result<()> {
        use super::bench::{self, BenchArgs};
        for effect in &avance::report::defaults::EFFECTS {
            let sweep = load(&self.file(&format!("{}.json", effect.sweep)));
            let scene = lesson_scene(effect.scene);
            let mut f = avance::report::defaults::bench_flags(effect, &scene, sweep.as_ref());
            f.extend(strings(&["--baseline", "copy", "--frames", "20", "--json"]));
            f.push(path_arg(
                &self.file(&format!("defaults-{}.json", effect.key)),
            ));
            f.extend(self.size_flags());
            println!("report: the cost of {} ({})", effect.name, f.join(" "));
            bench::bench(self.context, &flags::<BenchArgs>(&f)?)?;
        }
        Ok(())
    }

    /// The shadow and forward passes against the classic frame, on the report's scene and on
    /// the dense scene (skipped, with a line, where the dense scene's file is not there).
    fn against_classic(&self) -> anyhow::Result<()> {
        use super::bench::{self, BenchArgs};
        let scene = self.scene.path.display().to_string();
        for (file, scene, _) in classic::runs(&scene) {
            let path = self.file(file);
            let _ = std::fs::remove_file(&path);
            if !Path::new(&scene).is_file() {
                eprintln!("report: {scene} is not there; the classic comparison skips it");
                continue;
            }
            let mut f = strings(classic::FLAGS);
            f.extend(["--scene".into(), scene, "--json".into(), path_arg(&path)]);
            f.extend(self.size_flags());
            bench::bench(self.context, &flags::<BenchArgs>(&f)?)?;
        }
        Ok(())
    }

    /// The whole frame at the default settings: offscreen with the copy, against the classic
    /// frame, the scaling, the start-up, and a window when one can be opened.
    fn frame(&self) -> anyhow::Result<()> {
        use super::bench::{self, BenchArgs};
        let mut f = strings(&["--baseline", "copy", "--frames", "60", "--json"]);
        f.push(path_arg(&self.file("frame-bench.json")));
        f.extend(self.size_flags());
        bench::bench(self.context, &flags::<BenchArgs>(&f)?)?;
        self.against_classic()?;
        let sizes = match self.size {
            Some((w, h)) => format!("{}x{},{w}x{h}", (w / 2).max(8), (h / 2).max(8)),
            None => "640x360,1280x720,1920x1080".into(),
        };
        let mut f = strings(&["--baseline", "copy", "--frames", "20", "--scaling", &sizes]);
        f.push("--json".into());
        f.push(path_arg(&self.file("frame-scaling.json")));
        bench::bench(self.context, &flags::<BenchArgs>(&f)?)?;
        let mut f = strings(&["--startup-runs", "3", "--json"]);
        f.push(path_arg(&self.file("frame-startup.json")));
        f.extend(self.size_flags());
        // The children run on the report's device, with its validation and cache flags.
        let mut child = global_flags();
        child.push("bench".into());
        child.extend(self.size_flags());
        child.push("--first-frame".into());
        super::startup::startup_of(&flags::<BenchArgs>(&f)?, child)?;
        let window = self.file("frame-window.json");
        let _ = std::fs::remove_file(&window);
        let has_window_system =
            std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some();
        if has_window_system {
            let mut f = strings(&["--window", "--seconds", "5", "--baseline", "copy", "--json"]);
            f.push(path_arg(&window));
            f.extend(self.size_flags());
            let args = flags::<BenchArgs>(&f)?;
            let scene = self.scene;
            if let Err(e) = super::bench_window::bench_window(
                &args,
                scene,
                self.desc.validation,
                self.desc.device.clone(),
            ) {
                // The rest of the report stands without it; the page says why it is missing.
                eprintln!("report: the windowed frame was not measured: {e:#}");
            }
        }
        Ok(())
    }
}

/// The flags before the subcommand that the report was given (--validate, --device D,
/// --no-pipeline-cache), for its child processes.
fn global_flags() -> Vec<String> {
    let mut out = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--validate" | "--no-pipeline-cache" => out.push(a),
            "--device" => {
                out.push(a);
                out.extend(args.next());
            }
            _ if a.starts_with("--device=") => out.push(a),
            _ => {}
        }
    }
    out
}

fn parse_size(text: &str) -> anyhow::Result<(u32, u32)> {
    let (w, h) = text
        .split_once('x')
        .with_context(|| format!("--size {text}: expected WxH, e.g. 160x90"))?;
    let parse = |v: &str| -> anyhow::Result<u32> {
        let n: u32 = v
            .trim()
            .parse()
            .with_context(|| format!("--size {text}: '{v}' is not a whole number"))?;
        anyhow::ensure!(n >= 16, "--size {text}: each side must be at least 16");
        Ok(n)
    };
    Ok((parse(w)?, parse(h)?))
}

/// The sections `--only` names (all without it), less those `--resume` keeps: complete, every
/// file there, from a run at the same `--size` (its .time.json says). Says which it keeps.
fn sections_to_run(args: &ReportAllArgs, data: &Path, size: Option<(u32, u32)>) -> Vec<Section> {
    let complete = |s: Section| {
        let same_size = load(&data.join(format!("{}.time.json", s.name())))
            .is_some_and(|t| t["size"] == serde_json::to_value(size).unwrap_or_default());
        same_size && s.files().iter().all(|f| data.join(f).is_file())
    };
    let to_run: Vec<Section> = SECTIONS
        .into_iter()
        .filter(|&s| args.only.is_empty() || args.only.contains(&s))
        .filter(|&s| !(args.resume && complete(s)))
        .collect();
    for s in SECTIONS {
        if args.resume && complete(s) && (args.only.is_empty() || args.only.contains(&s)) {
            println!(
                "report: {} kept (its files are in {})",
                s.name(),
                data.display()
            );
        }
    }
    to_run
}

pub fn report_all(args: &ReportAllArgs, desc: &ContextDesc) -> anyhow::Result<()> {
    let size = args.size.as_deref().map(parse_size).transpose()?;
    let data = args.data.clone().unwrap_or_else(|| {
        args.out
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .join("report")
    });
    std::fs::create_dir_all(&data).with_context(|| format!("creating {}", data.display()))?;
    let to_run = sections_to_run(args, &data, size);
    let scene = avance::scene::gltf::load(&super::default_scene_path())?;
    let mut context_desc = desc.clone();
    context_desc.swapchain = false;
    super::with_context(&context_desc, |context| {
        let run = Run {
            context,
            desc,
            scene: &scene,
            data: data.clone(),
            size,
        };
        let mut device = serde_json::to_value(DeviceReport::new(context))?;
        device["machine"] = machine();
        super::write_json(&data.join("device.json"), &device)?;
        for (k, &section) in to_run.iter().enumerate() {
            println!("report [{}/{}]: {}", k + 1, to_run.len(), section.name());
            run.timed(section)?;
        }
        Ok(())
    })?;
    let page = page::page(&data, &args.out)?;
    super::create_parent(&args.out)?;
    std::fs::write(&args.out, page).with_context(|| format!("writing {}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    // The manual's measured tables, from the same files: the pages beside docs/REPORT.md and
    // in docs/effects/.
    let docs = match args.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    // And the README above docs/ (its table of every default against off), where docs/ is the
    // manual's (it has effects/).
    let mut dirs = vec![docs.clone(), docs.join("effects")];
    if docs.join("effects").is_dir() {
        dirs.push(match docs.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        });
    }
    for dir in dirs {
        if dir.is_dir() {
            for changed in avance::report::pages::fill_pages(&dir, &data)? {
                println!("wrote {}", changed.display());
            }
        }
    }
    Ok(())
}

/// What the machine is, as far as Linux says (each field absent where it cannot be read).
fn machine() -> Value {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let cpu = read("/proc/cpuinfo").and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("model name"))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
    });
    let memory_gib = read("/proc/meminfo").and_then(|t| {
        let kib: f64 = t
            .lines()
            .find(|l| l.starts_with("MemTotal:"))?
            .split_whitespace()
            .nth(1)?
            .parse()
            .ok()?;
        Some((kib / (1024.0 * 1024.0) * 10.0).round() / 10.0)
    });
    let os = read("/etc/os-release").and_then(|t| {
        t.lines()
            .find_map(|l| l.strip_prefix("PRETTY_NAME="))
            .map(|v| v.trim_matches('"').to_string())
    });
    let kernel = read("/proc/sys/kernel/osrelease").map(|t| t.trim().to_string());
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let date = std::process::Command::new("date")
        .args(["-u", "+%Y-%m-%d %H:%M UTC"])
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    serde_json::json!({
        "cpu": cpu,
        "logical_cpus": std::thread::available_parallelism().map(|n| n.get()).ok(),
        "memory_gib": memory_gib,
        "os": os,
        "kernel": kernel,
        "commit": commit,
        "date": date,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--only` takes the keys the page names its sections by, in the page's order.
    #[test]
    fn the_sections_are_the_pages() {
        let names: Vec<&str> = SECTIONS.iter().map(|s| s.name()).collect();
        assert_eq!(names, page::SECTIONS);
        for s in SECTIONS {
            assert_eq!(s.to_possible_value().unwrap().get_name(), s.name());
        }
    }
}
