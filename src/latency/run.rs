//! One configuration's measurement as the lab records it and the model's prediction of it:
//! what `avance latency --json` writes a row of, and what the prediction reads.

use crate::viewer::FrameRecord;

use super::model::{self, P50P99};

/// One configuration's measurement (a row of `avance latency --json`'s `runs`).
#[derive(serde::Serialize)]
pub struct Run {
    pub present_mode_requested: &'static str,
    pub present_mode: &'static str,
    pub images: usize,
    pub frames_in_flight: usize,
    pub feedback: &'static str,
    pub frames: usize,
    pub fps: f64,
    pub frame_ms: P50P99,
    pub input_to_present_ms: P50P99,
    pub input_to_display_ms: Option<P50P99>,
    pub refresh_ms: Option<f64>,
    pub predicted_input_to_display_ms: Option<f64>,
    pub acquire_block_ms: P50P99,
    /// Largest number of earlier frames still unfinished on the GPU when a frame's input was sampled.
    pub max_queue_depth: usize,
    /// Median input → GPU completion, ms (calibrated timestamps), when available.
    pub render_ms: Option<f64>,
    /// Images asked for (`images` is what the WSI made).
    pub images_requested: u32,
    /// The synthetic GPU work a frame, ms (None: none).
    pub gpu_load_ms: Option<f32>,
    /// The model's stages (with a compositor's feedback): its inputs and each stage's share.
    pub prediction: Option<Modelled>,
    /// The measured side of the same stages: input → present (the WSI's commit), present →
    /// display.
    pub measured_stages: Option<MeasuredStages>,
    /// (predicted − measured) p50 input → display, in refresh periods.
    pub error_in_refreshes: Option<f64>,
    /// (predicted − measured) p99 input → display, in refresh periods.
    pub p99_error_in_refreshes: Option<f64>,
    #[serde(skip)]
    pub records: Vec<FrameRecord>,
    /// Per record: the output's refresh counter at its display, and which repaint of the run
    /// showed it (0 = the first repaint that showed a measured frame).
    #[serde(skip)]
    pub latched: Vec<(Option<u64>, Option<usize>)>,
}

#[derive(serde::Serialize)]
pub struct Modelled {
    pub model: &'static str,
    pub compositor: model::Compositor,
    pub app: model::App,
    #[serde(flatten)]
    pub stages: model::Prediction,
}

#[derive(serde::Serialize)]
pub struct MeasuredStages {
    pub app_ms: P50P99,
    pub present_to_display_ms: P50P99,
    /// Refreshes (of the busy output's repaint period) between present and display, p50.
    pub repaints_waited_p50: f64,
}

/// Milliseconds from `a` to `b`, both CLOCK_MONOTONIC ns.
pub(super) fn ms(a: u64, b: u64) -> f64 {
    (b as f64 - a as f64) * 1e-6
}
