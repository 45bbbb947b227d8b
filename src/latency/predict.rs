//! Each run's prediction beside its measurement: the stage model ([`super::model`]) fed with the
//! run's own CPU and GPU times, or, without a compositor's feedback, the old queueing
//! approximation.

use crate::report::summarize;

use super::model::{self, percentiles};
use super::run::{ms, MeasuredStages, Modelled, Run};

/// The application's own times, for the model (medians): CPU input → submit less the acquire's
/// wait, and the frame's GPU work: submit → GPU done on the calibrated clock where there is one
/// (the WSI waits for each frame's rendering before the next is submitted, so the queue is empty
/// at a submit; on lavapipe a compute dispatch escapes its own timestamps, so the passes' sum
/// misses the synthetic load), else the sum of the passes' timestamps.
fn app_times(run: &Run) -> Option<(f64, f64)> {
    let (cpu, gpu) = app_samples(run);
    Some((summarize(&cpu)?.median, summarize(&gpu)?.median))
}

/// Each measured frame's CPU and GPU times (as [`app_times`] takes their medians), in order.
fn app_samples(run: &Run) -> (Vec<f64>, Vec<f64>) {
    let cpu: Vec<f64> = run
        .records
        .iter()
        .map(|r| ms(r.input, r.submit) - ms(r.acquire_start, r.acquire_end))
        .collect();
    let calibrated: Vec<f64> = run
        .records
        .iter()
        .filter_map(|r| Some((r.gpu_done? - r.submit as f64) * 1e-6))
        .filter(|g| *g > 0.0)
        .collect();
    let gpu = match calibrated.is_empty() {
        false => calibrated,
        true => run.records.iter().filter_map(|r| r.gpu_ms).collect(),
    };
    (cpu, gpu)
}

/// The refresh period (from the feedback, else the FIFO run's frame rate) and each run's
/// prediction. With a compositor's feedback, the stage model (`latency::model`) gives each
/// stage's share; without one (Xvfb: no display, no repaint clock) only the old queueing
/// approximation: FIFO ≈ (N − 1)·T for N images, MAILBOX ≈ render + T/2, IMMEDIATE ≈ render.
pub fn predict(runs: &mut [Run], compositor: &str, frames: usize) {
    let fifo_rate = runs
        .iter()
        .find(|r| r.present_mode == "fifo")
        .map(|r| r.frame_ms.p50);
    for run in runs.iter_mut() {
        // The compositor's refresh period when feedback gave one, else the FIFO frame rate.
        let refresh = run.refresh_ms.or(fifo_rate);
        run.refresh_ms = refresh;
        run.predicted_input_to_display_ms = queueing(run, refresh);
        // wp_presentation: the compositor's model (as --compositor says); VK_KHR_present_wait
        // (a driver's own feedback, no compositor protocol): a display, T from the FIFO rate.
        let (Some(t), Some((cpu, gpu))) = (refresh, app_times(run)) else {
            continue;
        };
        let compositor = match run.feedback {
            "wp_presentation" => compositor,
            "present_wait" => "display",
            _ => continue,
        };
        modelled(run, t, compositor, frames, cpu, gpu);
    }
}

/// The old queueing approximation of input → display at refresh period `refresh`.
fn queueing(run: &Run, refresh: Option<f64>) -> Option<f64> {
    match (run.present_mode, refresh, run.render_ms) {
        ("fifo" | "fifo-relaxed", Some(t), _) => Some((run.images as f64 - 1.0) * t),
        ("mailbox", Some(t), Some(r)) => Some(r + t / 2.0),
        ("immediate", _, Some(r)) => Some(r),
        _ => None,
    }
}

/// The stage model's prediction of `run` (refresh period `t`, the app's median `cpu` and `gpu`
/// ms) against `compositor` ("display", else Weston's headless backend), with the measured
/// stages and the errors beside it; nothing for a configuration the model finds stuck.
fn modelled(run: &mut Run, t: f64, compositor: &str, frames: usize, cpu: f64, gpu: f64) {
    let comp = match compositor {
        "display" => model::Compositor::display(t),
        _ => model::Compositor::weston_headless(t),
    };
    let app = model::App {
        mode: match run.present_mode {
            "fifo" | "fifo-relaxed" => model::Mode::Fifo,
            _ => model::Mode::Mailbox,
        },
        images: run.images,
        frames_in_flight: run.frames_in_flight,
        cpu_ms: cpu,
        gpu_ms: gpu,
    };
    let (cpu_samples, gpu_samples) = app_samples(run);
    let Some(stages) = model::simulate_with(
        app,
        comp,
        frames.max(50).max(gpu_samples.len()),
        &cpu_samples,
        &gpu_samples,
    ) else {
        return; // a configuration the model finds stuck (one image): no prediction
    };
    run.predicted_input_to_display_ms = Some(stages.input_to_display_ms.p50);
    run.measured_stages = Some(measured_stages(run, comp.cycle_ms()));
    run.error_in_refreshes = run
        .input_to_display_ms
        .map(|m| (stages.input_to_display_ms.p50 - m.p50) / t);
    run.p99_error_in_refreshes = run
        .input_to_display_ms
        .map(|m| (stages.input_to_display_ms.p99 - m.p99) / t);
    run.prediction = Some(Modelled {
        model: if compositor == "display" {
            "weston-display"
        } else {
            "weston-headless"
        },
        compositor: comp,
        app,
        stages,
    });
}

/// The measured side of the model's stages: input → present, present → display, and the
/// repaints (of `cycle` ms) waited between them.
fn measured_stages(run: &Run, cycle: f64) -> MeasuredStages {
    let present_to_display: Vec<f64> = run
        .records
        .iter()
        .filter_map(|r| Some((r.display? - r.present_end as f64) * 1e-6))
        .collect();
    let waited: Vec<f64> = present_to_display
        .iter()
        .map(|d| (d / cycle).ceil())
        .collect();
    MeasuredStages {
        app_ms: run.input_to_present_ms,
        present_to_display_ms: percentiles(&present_to_display),
        repaints_waited_p50: percentiles(&waited).p50,
    }
}
