//! What `render`, `bench` and `info` report, as JSON-serialisable structs, and the statistics
//! (median, p95) that benchmarks summarise with.

use serde::Serialize;

use crate::frame::{FrameStats, Settings};
use crate::vk::{Context, ValidationReport};

#[derive(Serialize)]
pub struct DeviceReport {
    pub name: String,
    pub driver: String,
    pub driver_info: String,
    pub api_version: String,
    pub device_type: String,
}

impl DeviceReport {
    pub fn new(context: &Context) -> DeviceReport {
        let p = &context.device.properties;
        let v = p.api_version;
        DeviceReport {
            name: context.device.name(),
            driver: context.device.driver_name.clone(),
            driver_info: context.device.driver_info.clone(),
            api_version: format!(
                "{}.{}.{}",
                ash::vk::api_version_major(v),
                ash::vk::api_version_minor(v),
                ash::vk::api_version_patch(v)
            ),
            device_type: format!("{:?}", p.device_type),
        }
    }
}

#[derive(Serialize)]
pub struct RenderReport {
    pub device: DeviceReport,
    pub settings: Settings,
    pub scene: String,
    pub passes: Vec<crate::vk::timing::PassTime>,
    pub cpu_record_us: f64,
    pub validation: ValidationReport,
}

#[derive(Serialize, Clone, Copy)]
pub struct Summary {
    pub median: f64,
    pub p95: f64,
    pub min: f64,
    pub max: f64,
}

/// Nearest-rank percentiles of `values` (None when empty).
pub fn summarize(values: &[f64]) -> Option<Summary> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank =
        |q: f64| sorted[((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1];
    Some(Summary {
        median: rank(0.5),
        p95: rank(0.95),
        min: sorted[0],
        max: sorted[sorted.len() - 1],
    })
}

#[derive(Serialize)]
pub struct PassSummary {
    pub name: String,
    pub gpu_ms: Option<Summary>,
}

#[derive(Serialize)]
pub struct BenchReport {
    pub device: DeviceReport,
    pub settings: Settings,
    pub scene: String,
    pub frames: usize,
    /// Frames rendered before measuring (pipeline warm-up, first-use allocations).
    pub warmup_frames: usize,
    pub passes: Vec<PassSummary>,
    pub cpu_record_submit_us: Option<Summary>,
    pub validation: ValidationReport,
}

/// Per-pass summaries over frames, in the order the passes ran.
pub fn summarize_passes(frames: &[FrameStats]) -> Vec<PassSummary> {
    let Some(first) = frames.first() else {
        return Vec::new();
    };
    first
        .passes
        .iter()
        .map(|pass| {
            let times: Vec<f64> = frames
                .iter()
                .filter_map(|f| {
                    f.passes
                        .iter()
                        .find(|p| p.name == pass.name)
                        .and_then(|p| p.gpu_ms)
                })
                .collect();
            PassSummary {
                name: pass.name.clone(),
                gpu_ms: summarize(&times),
            }
        })
        .collect()
}
