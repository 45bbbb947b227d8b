//! `avance latency`: the latency lab ([`avance::latency`]) from the command line: the flags into
//! the configurations to measure, then the table, the Markdown, JSON, CSV and plot.
//!
//! Display time needs presentation feedback (VK_KHR_present_wait, or Wayland's wp_presentation);
//! without it (lavapipe offers no present_wait) `feedback` is "none" and no display time is
//! reported: one is never invented.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use avance::latency::{lab, Run, Setup};
use avance::scene::Scene;
use avance::vk::swapchain::PresentMode;

#[derive(Args, Clone)]
pub struct LatencyArgs {
    #[arg(long)]
    scene: Option<PathBuf>,
    /// all, or one mode.
    #[arg(long, default_value = "all")]
    present_mode: String,
    /// Measured frames per mode (after WARMUP_FRAMES).
    #[arg(long, default_value_t = 300)]
    frames: usize,
    #[arg(long, default_value_t = 3)]
    images: u32,
    #[arg(long, default_value_t = 2)]
    frames_in_flight: usize,
    /// Synthetic CPU work per frame (the "simulation"), ms.
    #[arg(long, default_value_t = 0.0, value_parser = super::args::finite_f64)]
    cpu_load: f64,
    /// Synthetic GPU work per frame, ms (a calibrated compute dispatch before the forward pass).
    #[arg(long, value_parser = super::args::finite_f32)]
    gpu_load: Option<f32>,
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 360)]
    height: u32,
    #[arg(long)]
    csv: Option<PathBuf>,
    #[arg(long)]
    plot: Option<PathBuf>,
    #[arg(long)]
    json: Option<PathBuf>,
    /// Every image count of --sweep-images × GPU load of --sweep-loads × FIFO and MAILBOX (or
    /// the one --present-mode), in one window.
    #[arg(long)]
    sweep: bool,
    #[arg(long, default_value = "2,3,4")]
    sweep_images: String,
    /// GPU loads in refresh periods T (0.5: half a refresh of synthetic GPU work a frame).
    #[arg(long, default_value = "0,0.5,1.5")]
    sweep_loads: String,
    /// The compositor the model predicts: Weston's headless backend (presentation times from a
    /// 16 ms timer after each repaint) or Weston on a display (the vblank after the repaint).
    #[arg(long, value_parser = ["weston-headless", "display"], default_value = "weston-headless")]
    compositor: String,
    /// The sweep's table (Markdown, measured against predicted) to this file.
    #[arg(long)]
    markdown: Option<PathBuf>,
}

impl LatencyArgs {
    pub fn scene_path(&self, default: PathBuf) -> PathBuf {
        self.scene.clone().unwrap_or(default)
    }

    /// The configurations to measure, in order (loads outermost, so that T is known from the
    /// first, unloaded, runs' feedback before a load in periods is needed).
    fn setups(&self) -> anyhow::Result<Vec<Setup>> {
        if !self.sweep {
            return Ok(self
                .modes()?
                .into_iter()
                .map(|mode| Setup {
                    mode,
                    images: self.images,
                    load_ms: self.gpu_load.filter(|&ms| ms > 0.0),
                    load_t: None,
                })
                .collect());
        }
        let list = |text: &str, what: &str| -> anyhow::Result<Vec<f64>> {
            text.split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite() && *x >= 0.0)
                        .with_context(|| format!("{what} '{v}' is not a number ≥ 0"))
                })
                .collect()
        };
        let images = list(&self.sweep_images, "--sweep-images")?;
        let loads = list(&self.sweep_loads, "--sweep-loads")?;
        anyhow::ensure!(
            images.iter().all(|&n| n >= 1.0 && n.fract() == 0.0),
            "--sweep-images takes whole numbers ≥ 1"
        );
        let modes = match self.present_mode.as_str() {
            "all" => vec![PresentMode::Fifo, PresentMode::Mailbox],
            _ => self.modes()?,
        };
        let mut setups = Vec::new();
        for &load in &loads {
            for &n in &images {
                for &mode in &modes {
                    setups.push(Setup {
                        mode,
                        images: n as u32,
                        load_ms: None,
                        load_t: Some(load),
                    });
                }
            }
        }
        Ok(setups)
    }

    fn modes(&self) -> anyhow::Result<Vec<PresentMode>> {
        if self.present_mode == "all" {
            return Ok(PresentMode::ALL.to_vec());
        }
        PresentMode::ALL
            .into_iter()
            .find(|m| m.name() == self.present_mode)
            .map(|m| vec![m])
            .with_context(|| {
                format!(
                    "--present-mode takes all, fifo, fifo-relaxed, mailbox or immediate, not '{}'",
                    self.present_mode
                )
            })
    }
}

pub fn latency(
    args: LatencyArgs,
    scene: Scene,
    validation: bool,
    device: avance::vk::DeviceSelector,
) -> anyhow::Result<()> {
    let setups = args.setups()?;
    anyhow::ensure!(args.frames >= 2, "--frames must be at least 2");
    let options = lab::Options {
        setups,
        frames: args.frames,
        frames_in_flight: args.frames_in_flight,
        cpu_load_ms: args.cpu_load,
        width: args.width,
        height: args.height,
        compositor: args.compositor.clone(),
        validation,
        device,
    };
    let report = lab::run(&options, scene, |index, count, run| {
        println!(
            "latency [{}/{}]: {} ({}), {} images, GPU load {} ms: {:.1} fps",
            index + 1,
            count,
            run.present_mode_requested,
            run.present_mode,
            run.images,
            run.gpu_load_ms.unwrap_or(0.0),
            run.fps
        );
    })?;
    let runs = report.runs;
    print_table(&runs);
    if let Some(path) = &args.markdown {
        super::create_parent(path)?;
        std::fs::write(path, lab::markdown(&runs))
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    write_outputs(&args, &runs)?;
    if let Some(v) = report.validation {
        anyhow::ensure!(
            v.errors == 0,
            "the validation layer reported {} errors",
            v.errors
        );
    }
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}"))
}

fn print_table(runs: &[Run]) {
    println!(
        "{:<13} {:<13} {:>3} {:>7} {:>15} {:>19} {:>15} {:>7} {:>9} {:>9}",
        "requested",
        "in effect",
        "img",
        "fps",
        "frame ms p50/99",
        "input→present p50/99",
        "acquire p50/99",
        "queue",
        "T ms",
        "predicted"
    );
    for r in runs {
        println!(
            "{:<13} {:<13} {:>3} {:>7.1} {:>7.2}/{:<7.2} {:>9.2}/{:<9.2} {:>7.2}/{:<7.2} {:>7} {:>9} {:>9}",
            r.present_mode_requested, r.present_mode, r.images, r.fps, r.frame_ms.p50, r.frame_ms.p99, r.input_to_present_ms.p50, r.input_to_present_ms.p99,
            r.acquire_block_ms.p50, r.acquire_block_ms.p99, r.max_queue_depth, opt(r.refresh_ms), opt(r.predicted_input_to_display_ms)
        );
    }
    for r in runs {
        match r.input_to_display_ms {
            Some(d) => println!(
                "{:<13} input→display p50 {:.2} ms, p99 {:.2} ms ({})",
                r.present_mode_requested, d.p50, d.p99, r.feedback
            ),
            None => println!(
                "{:<13} input→display: not measured (feedback {})",
                r.present_mode_requested, r.feedback
            ),
        }
    }
}

fn write_outputs(args: &LatencyArgs, runs: &[Run]) -> anyhow::Result<()> {
    if let Some(path) = &args.json {
        super::write_json(path, &serde_json::json!({ "runs": runs }))?;
    }
    if let Some(path) = &args.csv {
        lab::write_csv(path, runs)?;
    }
    if let Some(path) = &args.plot {
        lab::plot(path, runs)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
