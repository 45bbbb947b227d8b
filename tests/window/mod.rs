//! Private window servers for the window tests: an Xvfb (X11) on a free display number, killed
//! when dropped. Tests never use the session's own display.

#![allow(dead_code)]

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub struct Xvfb {
    child: Child,
    pub display: String,
}

impl Xvfb {
    pub fn start() -> Xvfb {
        let _guard = START.lock().unwrap_or_else(|p| p.into_inner());
        // Free: no lock and no socket, or a lock left by a server that is gone (a killed server
        // leaves both behind; a new one replaces them).
        let number = (60..200)
            .find(|&n| match std::fs::read_to_string(lock(n)) {
                Err(_) => !Path::new(&socket(n)).exists(),
                Ok(text) => text
                    .trim()
                    .parse::<u32>()
                    .map_or(true, |pid| !Path::new(&format!("/proc/{pid}")).exists()),
            })
            .expect("a free X display number");
        let child = Command::new("Xvfb")
            .args([
                format!(":{number}"),
                "-screen".into(),
                "0".into(),
                "1280x720x24".into(),
                "-nolisten".into(),
                "tcp".into(),
                // An X server resets when its last client leaves, and a client that connects
                // during the reset is refused: tests that open one window after another (the
                // viewer's six effect runs) then fail at random. No reset.
                "-noreset".into(),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| {
                panic!("cannot start Xvfb ({e}): `apt-get install xvfb` (or `cargo xtask deps`)")
            });
        // Up when its own lock names it and its socket is there (a stale socket may be already).
        let deadline = Instant::now() + Duration::from_secs(10);
        let ours = |child: &Child| {
            std::fs::read_to_string(lock(number))
                .is_ok_and(|t| t.trim().parse::<u32>().ok() == Some(child.id()))
                && Path::new(&socket(number)).exists()
        };
        while !ours(&child) {
            assert!(Instant::now() < deadline, "Xvfb :{number} did not come up");
            std::thread::sleep(Duration::from_millis(20));
        }
        Xvfb {
            child,
            display: format!(":{number}"),
        }
    }
}

/// Two tests must not pick the same free display number at once.
static START: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn lock(n: u32) -> String {
    format!("/tmp/.X{n}-lock")
}

fn socket(n: u32) -> String {
    format!("/tmp/.X11-unix/X{n}")
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        // SIGTERM, so that Xvfb removes its lock and socket (SIGKILL left them behind, and
        // after a few hundred runs no display number looked free).
        let _ = Command::new("kill")
            .arg(self.child.id().to_string())
            .status();
        let _ = self.child.wait();
    }
}

/// A private Weston with the headless backend: a Wayland compositor whose repaint clock (60 Hz)
/// really throttles FIFO, and which supports wp_presentation.
pub struct Weston {
    child: Child,
    pub runtime_dir: std::path::PathBuf,
    pub socket: String,
}

impl Weston {
    pub fn start() -> Weston {
        static COUNT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let n = COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let runtime_dir =
            std::env::temp_dir().join(format!("avance-weston-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&runtime_dir);
        std::fs::create_dir_all(&runtime_dir).unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime_dir, std::fs::Permissions::from_mode(0o700)).unwrap();
        let socket = format!("avance-{n}");
        let child = Command::new("weston")
            .args([
                "--backend=headless-backend.so",
                &format!("--socket={socket}"),
                "--width=1280",
                "--height=720",
                "--idle-time=0",
            ])
            .env("XDG_RUNTIME_DIR", &runtime_dir)
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("DISPLAY")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| {
                panic!(
                    "cannot start weston ({e}): `apt-get install weston` (or `cargo xtask deps`)"
                )
            });
        let path = runtime_dir.join(&socket);
        let deadline = Instant::now() + Duration::from_secs(15);
        while !path.exists() {
            assert!(Instant::now() < deadline, "weston did not come up");
            std::thread::sleep(Duration::from_millis(20));
        }
        // The socket exists before the shell is up; give it a moment.
        std::thread::sleep(Duration::from_millis(300));
        Weston {
            child,
            runtime_dir,
            socket,
        }
    }
}

impl Drop for Weston {
    fn drop(&mut self) {
        // SIGTERM, so that weston ends its helper clients (shell, keyboard) too.
        let _ = Command::new("kill")
            .arg(self.child.id().to_string())
            .status();
        let _ = self.child.wait();
    }
}
