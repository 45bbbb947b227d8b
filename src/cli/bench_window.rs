//! `avance bench --window`: the frame loop in a window, presentation included
//! ([`avance::viewer::bench`]): the flags checked, the measurement printed and written.

use avance::frame::Config;
use avance::scene::Scene;
use avance::viewer::bench::{BenchOptions, WindowBenchReport};

use super::bench::{BenchArgs, WARMUP_FRAMES};

pub fn bench_window(
    args: &BenchArgs,
    scene: &Scene,
    validation: bool,
    device: avance::vk::DeviceSelector,
) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.seconds > 0.0 && args.seconds.is_finite(),
        "--seconds {}: must be a positive number",
        args.seconds
    );
    anyhow::ensure!(
        args.scaling.is_none(),
        "--scaling measures offscreen frames; it does not combine with --window"
    );
    let options = BenchOptions {
        present_mode: args.present_mode,
        images: args.images,
        config: Config {
            baseline: args.baselines(),
            ..args.frame.config()
        },
        params: args.frame.params(),
        camera_path: args.camera_path.clone(),
        seconds: args.seconds,
        warmup_frames: WARMUP_FRAMES,
        validation,
        device,
    };
    let report = avance::viewer::bench::bench(&options, scene)?;
    print(&report);
    if let Some(path) = &args.json {
        super::write_json(path, &report)?;
    }
    anyhow::ensure!(
        report.validation.errors == 0,
        "the validation layer reported {} errors",
        report.validation.errors
    );
    Ok(())
}

fn print(report: &WindowBenchReport) {
    println!(
        "{} frames in {:.2} s at {}×{} in a {} window, present mode {} (asked {}), {} images, on {} ({})",
        report.frames,
        report.seconds,
        report.settings.width,
        report.settings.height,
        report.window_system,
        report.present_mode,
        report.present_mode_requested,
        report.images,
        report.device.name,
        report.device.driver_info
    );
    if let Some(f) = report.frame_ms {
        println!(
            "{:.2} fps; frame time median {:.3} ms, p95 {:.3} ms, p99 {:.3} ms",
            report.fps, f.median, f.p95, f.p99
        );
    }
    super::bench::print_passes(&report.passes);
    if let (Some(s), Some(fraction)) = (report.cpu_record_submit_us, report.cpu_record_fraction) {
        println!(
            "CPU record+submit: median {:.1} µs ({:.2} % of the median frame)",
            s.median,
            fraction * 100.0
        );
    }
}
