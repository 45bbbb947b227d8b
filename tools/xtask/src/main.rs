//! `cargo xtask deps|test|demo|assets`: the project's set-up and checks, one command each.
//!
//! `test` and `demo` install the Debian packages they need first (lavapipe, the Vulkan loader,
//! the Khronos validation layer, glslang/shaderc for the shader build), so both work on a fresh
//! Debian 12 machine as root. No dependencies: this must build before anything is installed.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// Debian 12 packages: what each is for.
const PACKAGES: &[(&str, &str)] = &[
    ("mesa-vulkan-drivers", "lavapipe, Mesa's CPU Vulkan driver"),
    ("libvulkan1", "the Vulkan loader"),
    ("libvulkan-dev", "Vulkan headers and loader link"),
    (
        "vulkan-validationlayers",
        "VK_LAYER_KHRONOS_validation (tests run with it)",
    ),
    ("libshaderc-dev", "shaderc for build.rs's GLSL → SPIR-V"),
    (
        "glslang-dev",
        "glslang archives that Debian's shaderc does not bundle",
    ),
    ("spirv-tools", "SPIRV-Tools archives shaderc links against"),
    (
        "fonts-dejavu-core",
        "the font of the plots (avance tonemap --plot)",
    ),
    (
        "xvfb",
        "a private X11 server for the window tests (avance view)",
    ),
    (
        "weston",
        "a headless Wayland compositor for the present-latency tests",
    ),
];

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("deps") => install_packages(),
        Some("test") => install_packages().and_then(|()| test(&args[1..])),
        Some("demo") => install_packages().and_then(|()| demo(&args[1..])),
        // Rewrites tests/golden/*.png from the current renders (docs/building.md, "Golden images").
        Some("bless") => install_packages().and_then(|()| {
            std::env::set_var("AVANCE_BLESS", "1");
            cargo(&["test", "--locked", "--test", "golden"])
        }),
        Some("assets") => cargo(&[
            "run",
            "--release",
            "--quiet",
            "--package",
            "gen-assets",
            "--",
            "assets/default.glb",
        ]),
        _ => Err(
            "usage: cargo xtask deps | test [cargo test args] | demo [avance render args] | assets | bless"
                .into(),
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: {message}");
            ExitCode::FAILURE
        }
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(command: &mut Command) -> Result<(), String> {
    let shown = format!("{command:?}");
    let status = command
        .status()
        .map_err(|e| format!("cannot run {shown}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{shown} failed ({status})"))
    }
}

fn cargo(args: &[&str]) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    run(Command::new(cargo).args(args).current_dir(root()))
}

fn is_installed(package: &str) -> bool {
    Command::new("dpkg-query")
        .args(["-W", "-f=${Status}", package])
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("install ok installed"))
}

/// Installs whatever of [`PACKAGES`] is missing, with apt-get (through sudo when not root).
fn install_packages() -> Result<(), String> {
    if Command::new("dpkg-query")
        .arg("--version")
        .output()
        .is_err()
    {
        eprintln!(
            "xtask: not a Debian system; make sure these are installed: {}",
            names(PACKAGES.iter().map(|p| p.0))
        );
        return Ok(());
    }
    let missing: Vec<&str> = PACKAGES
        .iter()
        .map(|p| p.0)
        .filter(|p| !is_installed(p))
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    eprintln!("xtask: installing {}", names(missing.iter().copied()));
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.starts_with(b"0"));
    let apt = |args: &[&str]| {
        let mut command = if is_root {
            Command::new("apt-get")
        } else {
            Command::new("sudo")
        };
        if !is_root {
            command.arg("apt-get");
        }
        command.args(args).env("DEBIAN_FRONTEND", "noninteractive");
        run(&mut command)
    };
    apt(&["update", "-qq"])?;
    let mut install = vec!["install", "-y", "-qq", "--no-install-recommends"];
    install.extend(&missing);
    apt(&install)
}

fn names<'a>(packages: impl Iterator<Item = &'a str>) -> String {
    packages.collect::<Vec<_>>().join(" ")
}

/// The loader and WSI want XDG_RUNTIME_DIR (a private, writable folder).
fn runtime_dir() -> Result<PathBuf, String> {
    if let Some(dir) = std::env::var_os("XDG_RUNTIME_DIR").filter(|d| Path::new(d).is_dir()) {
        return Ok(PathBuf::from(dir));
    }
    let dir = std::env::temp_dir().join("avance-xdg-runtime");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
    }
    Ok(dir)
}

/// Runs the workspace's tests, echoing cargo's output, and ends with one plain
/// `summary: N passed, M failed` line summed over every test binary.
fn test(extra: &[String]) -> Result<(), String> {
    use std::io::{BufRead, BufReader};
    let cargo_path = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut child = Command::new(cargo_path)
        .args(["test", "--workspace", "--locked"])
        .args(extra)
        .env("XDG_RUNTIME_DIR", runtime_dir()?)
        // A one-off build (CI's fresh clone) gains nothing from incremental caches, which would
        // roughly double the disk the debug test build takes; a developer's setting wins.
        .env(
            "CARGO_INCREMENTAL",
            std::env::var("CARGO_INCREMENTAL").unwrap_or_else(|_| "0".into()),
        )
        .current_dir(root())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run cargo test: {e}"))?;
    let (mut passed, mut failed) = (0u64, 0u64);
    for line in BufReader::new(child.stdout.take().expect("piped stdout")).lines() {
        let line = line.map_err(|e| format!("reading cargo test output: {e}"))?;
        println!("{line}");
        if let Some(rest) = line.strip_prefix("test result: ") {
            passed += count_before(rest, " passed");
            failed += count_before(rest, " failed");
        }
    }
    let status = child
        .wait()
        .map_err(|e| format!("waiting for cargo test: {e}"))?;
    println!("summary: {passed} passed, {failed} failed");
    if status.success() {
        Ok(())
    } else {
        Err(format!("cargo test failed ({status})"))
    }
}

/// The number just before `label` in a `test result:` line ("ok. 8 passed; 0 failed; …").
fn count_before(text: &str, label: &str) -> u64 {
    text.split(';')
        .find_map(|part| part.trim().strip_suffix(label.trim()).map(str::trim))
        .and_then(|n| n.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

fn demo(extra: &[String]) -> Result<(), String> {
    let cargo_path = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut command = Command::new(cargo_path);
    command
        .args([
            "run",
            "--release",
            "--locked",
            "--package",
            "avance",
            "--",
            "render",
        ])
        .args(extra)
        .env("XDG_RUNTIME_DIR", runtime_dir()?)
        .current_dir(root());
    run(&mut command)
}
