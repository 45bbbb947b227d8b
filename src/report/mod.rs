//! The report and the cost model. Here: what `render`, `bench` and `info` report, as
//! JSON-serialisable structs, the statistics (median, p95) that benchmarks summarise with, and
//! each pass's budget in copies. Beside it:
//!
//! - [`measure`]: how a benchmark measures the frame (warm-up, wall clock), the features a run
//!   strips; [`scaling`]: the cost's exponent against the pixels; [`startup`]: process start to
//!   the first frame; [`speed`]: the table of what each term of the frame costs.
//! - [`page`]: the Markdown page `avance report` writes from its data directory (docs/REPORT.md),
//!   one section at a time; its parts: the whole frame (`frame_section`, with [`classic`]), the
//!   sweeps (`sweep_section`, described by `sweeps`), and the helpers they share ([`markdown`]).

use serde::Serialize;

use crate::color::tonemap::Operator;
use crate::frame::{Baselines, Config, DebugView, FrameParams, FrameStats, Toon};
use crate::graph::GraphReport;
use crate::passes::resolve::MsaaResolve;
use crate::passes::shadow::{DepthBias, ShadowFilter};
use crate::passes::tonemap::DisplayEncoding;
use crate::vk::{Context, ValidationReport};

pub mod classic;
pub mod defaults;
mod frame_section;
pub mod kernels;
pub mod markdown;
pub mod measure;
pub mod page;
pub mod pages;
pub mod scaling;
pub mod speed;
pub mod startup;
mod sweep_section;
mod sweeps;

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

/// The settings of a render or benchmark as the JSON reports give them: the creation-time
/// configuration and the frame's parameters together, in the shape earlier scripts read.
#[derive(Serialize)]
pub struct SettingsReport {
    pub width: u32,
    pub height: u32,
    pub toon: Toon,
    pub tonemap: Operator,
    /// The exposure the tonemap applied, stops: the fixed `--exposure`, or with auto exposure
    /// the adapted EV the meter left after the last frame (where the caller read it back,
    /// [`SettingsReport::metered`]).
    pub exposure_ev: f32,
    /// Auto exposure's meter after the last frame (absent with a fixed exposure).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exposure: Option<ExposureReport>,
    pub encoding: DisplayEncoding,
    pub frames_in_flight: usize,
    pub shadows: ShadowReport,
    pub msaa: MsaaReport,
    pub debug: Option<DebugView>,
    pub analysis: bool,
    pub baseline: Baselines,
    /// None with SSAO off.
    pub ssao: Option<SsaoReport>,
    /// Which kernel each post pass with two runs (`--compute`), whether or not the pass is on.
    pub kernels: crate::passes::tile::Kernels,
}

/// What auto exposure metered and applied ([`crate::passes::exposure`]).
#[derive(Serialize)]
pub struct ExposureReport {
    /// The exposure applied to the last frame after adaptation, stops (= `exposure_ev`).
    pub adapted_ev: f32,
    /// What the meter asked for on the last frame, stops, before adaptation.
    pub metered_ev: f32,
    /// Mean log2 luminance of the texels inside the metering window.
    pub metered_log2_luminance: f32,
    /// The metering window: the rank fractions of the histogram that are averaged (low, high).
    pub window: (f32, f32),
    /// The histogram's log2-luminance range (its first and last bins' edges).
    pub histogram_log2: (f32, f32),
    /// Stops added to the metered exposure, and the range it is clamped to.
    pub compensation: f32,
    pub range: (f32, f32),
    /// Texels binned, and texels left out as NaN or ±Inf, on the last frame.
    pub texels: u32,
    pub non_finite_texels: u32,
}

#[derive(Serialize)]
pub struct SsaoReport {
    #[serde(flatten)]
    pub config: crate::passes::ssao::Config,
    #[serde(flatten)]
    pub params: crate::passes::ssao::Params,
}

#[derive(Serialize)]
pub struct ShadowReport {
    pub enabled: bool,
    pub size: u32,
    pub bias: DepthBias,
    pub normal_offset: f32,
    pub filter: ShadowFilter,
    pub receiver_plane: bool,
}

#[derive(Serialize)]
pub struct MsaaReport {
    pub samples: u32,
    /// None with one sample.
    pub resolve: Option<MsaaResolve>,
}

impl SettingsReport {
    pub fn new(config: &Config, params: &FrameParams) -> SettingsReport {
        let shadows = &params.shadows;
        SettingsReport {
            width: config.width,
            height: config.height,
            toon: params.toon,
            tonemap: params.tonemap.operator,
            exposure_ev: params.tonemap.exposure_ev,
            exposure: None,
            encoding: config.encoding,
            frames_in_flight: config.frames_in_flight,
            shadows: ShadowReport {
                enabled: config.shadows.is_some(),
                size: config.shadows.map_or(0, |s| s.size),
                bias: shadows.bias,
                normal_offset: shadows.normal_offset,
                filter: shadows.filter,
                receiver_plane: shadows.receiver_plane,
            },
            msaa: MsaaReport {
                samples: config.msaa.map_or(1, |m| m.samples),
                resolve: config.msaa.map(|m| m.resolve),
            },
            debug: config.debug,
            analysis: config.analysis,
            baseline: config.baseline,
            ssao: config.ssao.map(|config| SsaoReport {
                config,
                params: params.ssao,
            }),
            kernels: config.kernels,
        }
    }

    /// With auto exposure, the meter's state read back after the last frame: `exposure_ev`
    /// becomes the adapted EV the tonemap applied, and `exposure` says how it was metered.
    pub fn metered(
        mut self,
        config: &Config,
        params: &FrameParams,
        state: &crate::passes::exposure::Metered,
    ) -> SettingsReport {
        let histogram = config.exposure.unwrap_or_default();
        self.exposure_ev = state.ev;
        self.exposure = Some(ExposureReport {
            adapted_ev: state.ev,
            metered_ev: state.target_ev,
            metered_log2_luminance: state.scene_ev,
            window: params.exposure.window,
            histogram_log2: (histogram.min_log2, histogram.max_log2),
            compensation: params.exposure.compensation,
            range: params.exposure.range,
            texels: state.finite,
            non_finite_texels: state.non_finite,
        });
        self
    }
}

#[derive(Serialize)]
pub struct RenderReport {
    pub device: DeviceReport,
    pub settings: SettingsReport,
    pub scene: String,
    pub passes: Vec<crate::vk::timing::PassTime>,
    pub cpu_record_us: f64,
    pub graph: GraphReport,
    pub validation: ValidationReport,
}

#[derive(Serialize, Clone, Copy)]
pub struct Summary {
    pub median: f64,
    pub p95: f64,
    pub p99: f64,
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
        p99: rank(0.99),
        min: sorted[0],
        max: sorted[sorted.len() - 1],
    })
}

#[derive(Serialize)]
pub struct PassSummary {
    pub name: String,
    pub gpu_ms: Option<Summary>,
    /// The median over the `copy` baseline's median in the same frames (with `--baseline copy`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub copy_multiple: Option<f64>,
    /// With `--baseline classic`: the shadow pass's median over `classic_shadow`'s, the forward
    /// pass's over `classic`'s, in the same frames.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub classic_multiple: Option<f64>,
    /// Whether the pass is bandwidth-bound (a few texel reads and writes a pixel, little
    /// arithmetic): the passes the copy baseline is the yardstick for (goal: ≤ 2× copy).
    pub bandwidth_bound: bool,
    /// The pass's budget in copies, and with `--baseline copy` whether it met it (absent for
    /// passes without one: those that rasterise geometry, and the baselines).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub budget: Option<Budget>,
    /// A compute pass ([`mark_compute`]): lavapipe's timestamps do not bracket its dispatch, so
    /// its time is the frame's wall clock's to say.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub compute: bool,
}

/// The passes that run as compute shaders in a frame of `config`: the exposure's, and the post
/// passes `config.kernels` runs as compute.
pub fn mark_compute(passes: &mut [PassSummary], config: &Config) {
    let names = config.kernels.compute_pass_names();
    for pass in passes {
        pass.compute = matches!(pass.name.as_str(), "exposure_histogram" | "exposure")
            || names.contains(&pass.name.as_str());
    }
}

/// A post pass's budget, in multiples of the copy timed in the same frames (issue 24).
#[derive(Serialize, Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    pub copies: f64,
    /// Whether the median met it; absent without the copy baseline.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub met: Option<bool>,
}

/// What a bandwidth-bound pass may cost: a read and a write of a target a pixel is one copy,
/// and a pass that reads two targets or a few taps stays within two.
pub const BANDWIDTH_BUDGET_COPIES: f64 = 2.0;
/// The goal for a bandwidth-bound pass, in multiples of the copy baseline: its budget.
pub const COPY_GOAL: f64 = BANDWIDTH_BUDGET_COPIES;
/// What a gather pass may cost (a neighbourhood or a disc of taps a pixel): six copies, the
/// budget under which every effect of the course runs at once at an interactive rate.
pub const GATHER_BUDGET_COPIES: f64 = 6.0;
/// With every effect on at once, the post passes (those with a budget) together: thirty
/// copies (issue 24).
pub const ALL_EFFECTS_GOAL_COPIES: f64 = 30.0;
/// The flags that turn every effect of the course on at once (issue 24's frame), for
/// `avance bench` and the report's frame section.
pub const ALL_EFFECTS_FLAGS: &[&str] = &[
    "--ssao",
    "--outline",
    "both",
    "--aa",
    "taa",
    "--dof",
    "50,2.8,6",
    "--motion-blur",
    "0.5",
    "--god-rays",
    "--exposure",
    "auto",
    "--vignette",
    "natural",
    "--pcf",
    "3x3",
];

/// The gather passes held to [`GATHER_BUDGET_COPIES`].
pub const GATHER_PASSES: &[&str] = &[
    "dof_gather",
    "dof_composite",
    "taa",
    "fxaa",
    "god_rays",
    "god_rays_march",
    "god_rays_upsample",
    "outline_composite",
    "outline_glow_h",
    "outline_glow_v",
    "ssao",
    "ssao_blur",
    "motion_blur",
    "bloom_blur_h",
    "bloom_blur_v",
];

/// The budget of a pass by its timing label (a numbered level like `bloom_down[3]` included):
/// the bandwidth budget for [`BANDWIDTH_BOUND`] passes but the copy itself, the gather budget
/// for [`GATHER_PASSES`], None for the rest.
pub fn budget_of(name: &str) -> Option<f64> {
    let base = name.split('[').next().unwrap_or(name);
    if base == "copy" || base == "upload" {
        None
    } else if BANDWIDTH_BOUND.contains(&base) {
        Some(BANDWIDTH_BUDGET_COPIES)
    } else if GATHER_PASSES.contains(&base) {
        Some(GATHER_BUDGET_COPIES)
    } else {
        None
    }
}

/// The passes whose cost is their memory traffic: one read and one write of a target a pixel
/// (or a few taps), with arithmetic that hides behind the loads. Not in it: passes that rasterise
/// geometry, gather many taps (blurs, DOF's gather and its composite, which gathers the small
/// discs at full resolution, motion blur, god rays' march, SSAO, TAA, FXAA, the
/// outline's Sobel composite) or reduce a tile (the neighbourhood maxima read 9 tiles a tile).
pub const BANDWIDTH_BOUND: &[&str] = &[
    "copy",
    "upload",
    "resolve",
    "exposure_histogram",
    "bloom_bright",
    "bloom_down",
    "bloom_up",
    "bloom_composite",
    "vignette",
    "fisheye",
    "dof_coc",
    "dof_downsample",
    "dof_tiles",
    "motion_blur_tiles",
    "god_rays_occlusion",
    "god_rays_composite",
    "tonemap",
];

/// Whether a pass (by its timing label, a numbered level like `bloom_down[3]` included) is in
/// [`BANDWIDTH_BOUND`].
pub fn is_bandwidth_bound(name: &str) -> bool {
    let base = name.split('[').next().unwrap_or(name);
    BANDWIDTH_BOUND.contains(&base)
}

/// Sets every pass's `copy_multiple` from the `copy` pass measured in the same frames.
pub fn add_copy_multiples(passes: &mut [PassSummary]) {
    let copy = passes
        .iter()
        .find(|p| p.name == "copy")
        .and_then(|p| p.gpu_ms)
        .map(|s| s.median)
        .filter(|&c| c > 0.0);
    for pass in passes {
        pass.copy_multiple = copy.zip(pass.gpu_ms).map(|(c, s)| s.median / c);
        if let Some(budget) = &mut pass.budget {
            budget.met = pass.copy_multiple.map(|m| m <= budget.copies);
        }
    }
}

/// The classic baseline pass each pass is held to: `classic_shadow` for the first caster's
/// shadow pass, `classic` for the forward pass.
pub fn classic_counterpart(name: &str) -> Option<&'static str> {
    match name {
        "shadow" => Some("classic_shadow"),
        "forward" => Some("classic"),
        _ => None,
    }
}

/// Sets `classic_multiple` of the shadow and forward passes from their classic counterparts
/// measured in the same frames.
pub fn add_classic_multiples(passes: &mut [PassSummary]) {
    let median = |passes: &[PassSummary], name: &str| {
        passes
            .iter()
            .find(|p| p.name == name)
            .and_then(|p| p.gpu_ms)
            .map(|s| s.median)
            .filter(|&m| m > 0.0)
    };
    let baselines: Vec<Option<f64>> = passes
        .iter()
        .map(|p| classic_counterpart(&p.name).and_then(|c| median(passes, c)))
        .collect();
    for (pass, baseline) in passes.iter_mut().zip(baselines) {
        pass.classic_multiple = baseline.zip(pass.gpu_ms).map(|(c, s)| s.median / c);
    }
}

/// `part`'s median (µs) over `whole`'s median (ms), as a fraction.
pub fn fraction_of(part_us: Option<Summary>, whole_ms: Option<Summary>) -> Option<f64> {
    let (part, whole) = (part_us?, whole_ms?);
    (whole.median > 0.0).then(|| part.median * 1e-3 / whole.median)
}

#[derive(Serialize)]
pub struct BenchReport {
    pub device: DeviceReport,
    pub settings: SettingsReport,
    pub scene: String,
    pub frames: usize,
    /// Frames rendered before measuring (pipeline warm-up, first-use allocations).
    pub warmup_frames: usize,
    pub passes: Vec<PassSummary>,
    pub cpu_record_submit_us: Option<Summary>,
    /// Wall-clock ms per measured frame (throughput, including work timestamps miss).
    pub frame_wall_ms: f64,
    /// Median CPU record+submit over the wall-clock frame time.
    pub cpu_record_fraction: Option<f64>,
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
                copy_multiple: None,
                classic_multiple: None,
                bandwidth_bound: is_bandwidth_bound(&pass.name),
                budget: budget_of(&pass.name).map(|copies| Budget { copies, met: None }),
                compute: false,
            }
        })
        .collect()
}

#[cfg(test)]
mod budget_tests {
    use super::*;

    #[test]
    fn budgets_by_kind_of_pass() {
        assert_eq!(budget_of("tonemap"), Some(BANDWIDTH_BUDGET_COPIES));
        assert_eq!(budget_of("bloom_down[0]"), Some(BANDWIDTH_BUDGET_COPIES));
        assert_eq!(budget_of("taa"), Some(GATHER_BUDGET_COPIES));
        assert_eq!(budget_of("dof_gather"), Some(GATHER_BUDGET_COPIES));
        assert_eq!(budget_of("forward"), None);
        assert_eq!(budget_of("copy"), None);
        // The separable blurs' timing labels (outline.rs, bloom.rs) are the passes' own names.
        for blur in [
            "outline_glow_h",
            "outline_glow_v",
            "bloom_blur_h",
            "bloom_blur_v",
        ] {
            assert_eq!(budget_of(blur), Some(GATHER_BUDGET_COPIES), "{blur}");
        }
        // Every gather pass is a gather, not also bandwidth-bound.
        assert!(GATHER_PASSES.iter().all(|p| !is_bandwidth_bound(p)));
    }
}
