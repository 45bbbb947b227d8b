//! `avance bench --scaling`'s cost model: the same frame measured at several sizes, and for
//! each pass (and the frame's wall time) the exponent k of cost ∝ pixels^k, fitted by least
//! squares in log-log (1 = proportional to the pixels, 0 = a fixed cost).

use serde::Serialize;

use crate::frame::FrameStats;
use crate::vk::ValidationReport;

use super::{
    add_classic_multiples, add_copy_multiples, summarize, summarize_passes, DeviceReport,
    SettingsReport,
};

/// One size of a `--scaling` run.
#[derive(Serialize)]
pub struct ScalingSize {
    pub width: u32,
    pub height: u32,
    pub pixels: u64,
    /// Median GPU ms per pass (None: the device has no timestamps for it).
    pub passes: Vec<(String, Option<f64>)>,
    /// Each pass's median over the copy's at this size (with `--baseline copy`).
    pub copy_multiples: Vec<(String, f64)>,
    pub frame_wall_ms: f64,
    /// Median CPU record+submit over the wall-clock frame time.
    pub cpu_record_fraction: Option<f64>,
}

impl ScalingSize {
    /// The size's summary from the `frames` measured at `width`×`height` and their wall-clock
    /// ms a frame.
    pub fn new(width: u32, height: u32, frames: &[FrameStats], wall_ms: f64) -> ScalingSize {
        let mut summaries = summarize_passes(frames);
        add_copy_multiples(&mut summaries);
        add_classic_multiples(&mut summaries);
        let cpu: Vec<f64> = frames.iter().map(|f| f.cpu_record_us).collect();
        ScalingSize {
            width,
            height,
            pixels: u64::from(width) * u64::from(height),
            passes: summaries
                .iter()
                .map(|p| (p.name.clone(), p.gpu_ms.map(|s| s.median)))
                .collect(),
            copy_multiples: summaries
                .iter()
                .filter_map(|p| Some((p.name.clone(), p.copy_multiple?)))
                .collect(),
            frame_wall_ms: wall_ms,
            cpu_record_fraction: summarize(&cpu).map(|s| s.median * 1e-3 / wall_ms),
        }
    }

    /// The median ms of the pass `name` at this size, or the frame's wall time for
    /// [`FRAME_WALL`].
    pub fn ms(&self, name: &str) -> Option<f64> {
        match name {
            FRAME_WALL => Some(self.frame_wall_ms),
            _ => self.passes.iter().find(|p| p.0 == name).and_then(|p| p.1),
        }
    }
}

/// The exponent k of cost ∝ pixels^k for one pass (or the frame's wall time).
#[derive(Serialize)]
pub struct ScalingExponent {
    pub name: String,
    pub exponent: Option<f64>,
}

/// What `bench --scaling --json` writes.
#[derive(Serialize)]
pub struct ScalingReport {
    pub device: DeviceReport,
    pub settings: SettingsReport,
    pub scene: String,
    pub frames: usize,
    pub sizes: Vec<ScalingSize>,
    pub exponents: Vec<ScalingExponent>,
    pub validation: ValidationReport,
}

/// The name the frame's wall time goes by among the passes' exponents.
pub const FRAME_WALL: &str = "frame_wall";

/// The least-squares slope of ln(y) against ln(x) (None with fewer than two positive points).
fn log_log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if logs.len() < 2 {
        return None;
    }
    let n = logs.len() as f64;
    let (mx, my) = (
        logs.iter().map(|p| p.0).sum::<f64>() / n,
        logs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Each pass's exponent in the order of the first size, then the frame's wall time's
/// ([`FRAME_WALL`]); a pass missing at some size is fitted over the sizes that have it.
pub fn exponents(measured: &[ScalingSize]) -> Vec<ScalingExponent> {
    let names: Vec<String> = measured
        .first()
        .map(|first| first.passes.iter().map(|p| p.0.clone()).collect())
        .unwrap_or_default();
    let mut exponents: Vec<ScalingExponent> = names
        .iter()
        .map(|name| {
            let points: Vec<(f64, f64)> = measured
                .iter()
                .filter_map(|s| {
                    let ms = s.passes.iter().find(|p| &p.0 == name)?.1?;
                    Some((s.pixels as f64, ms))
                })
                .collect();
            ScalingExponent {
                name: name.clone(),
                exponent: log_log_slope(&points),
            }
        })
        .collect();
    let wall: Vec<(f64, f64)> = measured
        .iter()
        .map(|s| (s.pixels as f64, s.frame_wall_ms))
        .collect();
    exponents.push(ScalingExponent {
        name: FRAME_WALL.into(),
        exponent: log_log_slope(&wall),
    });
    exponents
}
