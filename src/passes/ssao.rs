//! Screen-space ambient occlusion (`ssao.frag.glsl`, `ssao_blur.frag.glsl`): the occlusion of
//! the ambient term from the depth and view-space normals that the depth prepass
//! ([`crate::passes::prepass`]) lays down before the forward pass shades.
//!
//! - **ssao** — one of three estimators ([`Method`]: the course's Crysis sphere, the tutorial's
//!   normal-oriented hemisphere, a GTAO-style horizon search) with `samples` depth taps per
//!   pixel, rotated by a 4×4 noise pattern (or not), at full or half resolution, into the `ssao`
//!   target: (visibility, view depth) per texel, RG16F.
//! - **ssao_blur** — a 4×4 box or depth- and normal-aware (bilateral) blur into `ssao_blur`.
//!
//! The forward pass multiplies its **ambient term only** by the result (direct light has its
//! own visibility, the shadow maps; emission is not occluded): `ambient × base colour × AO`.
//! The course's toon mode has no ambient term, so SSAO changes nothing there; the banded toon
//! modes' ambient is occluded. At half resolution the forward pass upsamples with depth-aware
//! weights. Every choice that changes the code is a specialization constant (llvmpipe pays for
//! both sides of a runtime branch); the radius and bias are push constants, per frame.
//!
//! The truth these are measured against is [`crate::reference::ao`]: ray-traced, cosine-weighted,
//! the same radius.

use ash::vk;

use crate::error::{Error, Result};
use crate::gpu_types::{
    spec, SsaoConstants, SSAO_BLUR_BILATERAL, SSAO_BLUR_BOX, SSAO_CRYSIS, SSAO_HEMISPHERE,
    SSAO_HORIZON,
};
use crate::graph::{TargetDesc, TargetId, TargetSize, TargetTable};
use crate::passes::post::{self, Input, PostDesc, PostPass, Push};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

/// (visibility, view depth): half floats keep 1/2048 steps of visibility near 1 and the depth
/// to 1/1024 of itself, enough for the blur's and the upsample's 1–5 % depth tolerances.
pub const AO_FORMAT: vk::Format = vk::Format::R16G16_SFLOAT;
/// The occlusion radius R by default, world units: about half the size of the default scene's
/// objects (0.7–2 m), so contact regions darken and open ground stays open.
pub const DEFAULT_RADIUS: f32 = 0.5;
/// The crysis and hemisphere estimators' depth bias by default, world units: 5 % of R, over
/// the half-float and reconstruction error of a flat surface's own depth (~1e-3 at 10 m).
pub const DEFAULT_BIAS: f32 = 0.025;
/// The smallest occlusion radius the passes use, world units (a zero radius is 0/0 in the
/// range check).
const MIN_RADIUS: f32 = 1e-6;
/// Depth taps per pixel by default (see [`Config::default`]).
pub const DEFAULT_SAMPLES: u32 = 16;
/// The most taps per pixel a pipeline unrolls.
pub const MAX_SAMPLES: u32 = 256;

/// The estimator (`--ssao`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Crysis (2007): a sphere kernel around the point, depth only; flat walls come out grey.
    Crysis,
    /// A normal-oriented hemisphere kernel with a range check (the classic tutorial method).
    Hemisphere,
    /// Horizon-based (GTAO-like): horizons along screen-space slices, the cosine-weighted arc.
    Horizon,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Crysis => "crysis",
            Method::Hemisphere => "hemisphere",
            Method::Horizon => "horizon",
        }
    }

    fn code(self) -> u32 {
        match self {
            Method::Crysis => SSAO_CRYSIS,
            Method::Hemisphere => SSAO_HEMISPHERE,
            Method::Horizon => SSAO_HORIZON,
        }
    }
}

/// The blur after the estimator (`--ssao-blur`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Blur {
    None,
    /// The 4×4 mean (the noise tile's footprint).
    Box,
    /// The 4×4 window weighed by depth and normal similarity.
    Bilateral,
}

impl Blur {
    pub fn name(self) -> &'static str {
        match self {
            Blur::None => "none",
            Blur::Box => "box",
            Blur::Bilateral => "bilateral",
        }
    }
}

/// The estimator's resolution (`--ssao-resolution`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Resolution {
    Full,
    /// Half width and height: a quarter of the pixels, upsampled by depth in the forward pass.
    Half,
}

/// What the SSAO passes are created for (all of it changes their code).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub struct Config {
    pub method: Method,
    /// Depth taps per pixel (horizon: slices × 2 sides × up to 4 steps).
    pub samples: u32,
    /// The 4×4 rotation noise.
    pub noise: bool,
    pub blur: Blur,
    pub resolution: Resolution,
}

impl Default for Config {
    /// The sweep's choice on the default scene (docs/effects/ssao.md): the horizon estimator at 16
    /// taps with the rotation noise and the bilateral blur, at half resolution. At 320×180 on
    /// lavapipe it has 0.63× the RMSE of the classic 64-tap hemisphere at 0.13× its GPU time;
    /// full resolution lowers the RMSE by 7 % for 3.5× the time, and a half-resolution row
    /// without the blur, cheaper still, keeps the 4×4 noise visible as 8×8-pixel blotches.
    fn default() -> Config {
        Config {
            method: Method::Horizon,
            samples: DEFAULT_SAMPLES,
            noise: true,
            blur: Blur::Bilateral,
            resolution: Resolution::Half,
        }
    }
}

impl Config {
    pub fn half(&self) -> bool {
        self.resolution == Resolution::Half
    }

    pub fn check(&self) -> Result<()> {
        if self.samples == 0 || self.samples > MAX_SAMPLES {
            return Err(Error::InvalidArgument(format!(
                "--ssao-samples {}: from 1 to {MAX_SAMPLES} depth taps per pixel",
                self.samples
            )));
        }
        Ok(())
    }
}

/// Per frame: the occlusion radius and the depth bias.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    /// R, world units: occluders farther than this do not count (the truth's radius).
    pub radius: f32,
    /// Depth a crysis or hemisphere sample must be behind the stored surface, world units.
    pub bias: f32,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            radius: DEFAULT_RADIUS,
            bias: DEFAULT_BIAS,
        }
    }
}

/// The SSAO targets: the estimator's output and the blur's.
#[derive(Clone, Copy, Debug)]
pub struct Targets {
    pub raw: TargetId,
    pub blurred: TargetId,
}

impl Targets {
    /// What the forward pass reads: the blur's output, or the estimator's without a blur.
    pub fn output(&self, config: &Config) -> TargetId {
        match config.blur {
            Blur::None => self.raw,
            _ => self.blurred,
        }
    }
}

/// Declares the targets (allocated only when the passes use them).
pub fn declare(table: &mut TargetTable, config: Option<Config>) -> Targets {
    let size = match config.map(|c| c.resolution) {
        Some(Resolution::Half) => TargetSize::Divided(2),
        _ => TargetSize::Full,
    };
    Targets {
        raw: table.add(TargetDesc::new("ssao", AO_FORMAT).size(size)),
        blurred: table.add(TargetDesc::new("ssao_blur", AO_FORMAT).size(size)),
    }
}

/// The passes in GPU order: `ssao` (depth and normals → `raw`), then `ssao_blur` unless the
/// blur is none.
#[allow(clippy::too_many_arguments)]
pub fn passes(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    config: Config,
    targets: Targets,
    depth: TargetId,
    normals: TargetId,
) -> Result<Vec<PostPass>> {
    config.check()?;
    let half = u32::from(config.half());
    let estimator = PostDesc {
        name: "ssao".into(),
        fragment: &shaders::SSAO_FRAG,
        specialization: Specialization::new()
            .with(spec::SSAO_SPEC_METHOD, config.method.code())
            .with(spec::SSAO_SPEC_SAMPLES, config.samples)
            .with(spec::SSAO_SPEC_NOISE, u32::from(config.noise))
            .with(spec::SSAO_SPEC_HALF, half),
        inputs: vec![Input::texels(depth), Input::texels(normals)],
        output: targets.raw,
        output_mip: None,
        push_bytes: std::mem::size_of::<SsaoConstants>() as u32,
        constants: Box::new(|inputs| {
            let p = inputs.params.ssao;
            Push::of(&SsaoConstants {
                // A radius of 0 would divide 0 by 0 in the range check: a micrometre at least.
                radius: p.radius.max(MIN_RADIUS),
                bias: p.bias.max(0.0),
                ..SsaoConstants::default()
            })
        }),
    };
    let mut descs = vec![estimator];
    let mode = match config.blur {
        Blur::None => return post::make_all(device, cache, frame_layout, table, descs),
        Blur::Box => SSAO_BLUR_BOX,
        Blur::Bilateral => SSAO_BLUR_BILATERAL,
    };
    let blur = PostDesc {
        name: "ssao_blur".into(),
        fragment: &shaders::SSAO_BLUR_FRAG,
        specialization: Specialization::new()
            .with(spec::SSAO_BLUR_SPEC_MODE, mode)
            .with(spec::SSAO_BLUR_SPEC_HALF, half),
        inputs: vec![Input::texels(targets.raw), Input::texels(normals)],
        output: targets.blurred,
        output_mip: None,
        push_bytes: 0,
        constants: Box::new(|_| Push::none()),
    };
    descs.push(blur);
    post::make_all(device, cache, frame_layout, table, descs)
}

/// The half-resolution upsample's depth tolerance (`AO_UPSAMPLE_EPSILON` of
/// `forward_shading.glsl`).
const UPSAMPLE_EPSILON: f32 = 0.01;

/// The SSAO passes' output read back: visibility and view depth per texel, row-major from the
/// top, at the passes' resolution.
#[derive(Clone, Debug)]
pub struct AoImage {
    pub width: u32,
    pub height: u32,
    pub visibility: Vec<f32>,
    pub depth: Vec<f32>,
}

impl AoImage {
    /// The visibility the forward pass applies at each pixel of a `width`×`height` frame: the
    /// texel itself at full resolution, else the depth-aware upsample of `forward_shading.glsl`
    /// (its CPU twin) given each pixel's view depth (None: nothing drawn, visibility 1).
    pub fn at_frame(&self, width: u32, height: u32, view_depth: &[Option<f32>]) -> Vec<f32> {
        // Clamped to [0, 1] as the forward pass does (an unblurred horizon estimate exceeds 1).
        if (self.width, self.height) == (width, height) {
            return self.visibility.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        }
        let texel = |x: i64, y: i64| {
            let x = x.clamp(0, i64::from(self.width) - 1) as usize;
            let y = y.clamp(0, i64::from(self.height) - 1) as usize;
            let i = y * self.width as usize + x;
            (self.visibility[i], self.depth[i])
        };
        let mut out = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                let Some(depth) = view_depth[(y * width + x) as usize] else {
                    out.push(1.0);
                    continue;
                };
                let (ax, ay) = (x as f32 * 0.5, y as f32 * 0.5);
                let (bx, by) = (ax.floor(), ay.floor());
                let (fx, fy) = (ax - bx, ay - by);
                let (mut sum, mut weights) = (0.0, 0.0);
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (v, z) = texel(bx as i64 + dx, by as i64 + dy);
                    let wx = if dx == 0 { 1.0 - fx } else { fx };
                    let wy = if dy == 0 { 1.0 - fy } else { fy };
                    let similarity = 1.0 / (UPSAMPLE_EPSILON + (z - depth).abs() / depth.max(1e-6));
                    let w = wx * wy * similarity;
                    sum += w * v;
                    weights += w;
                }
                out.push((sum / weights).clamp(0.0, 1.0));
            }
        }
        out
    }
}
