//! Vignetting (`vignette.frag.glsl`), a multiplicative falloff towards the edges:
//! - **natural**: the cos⁴ law of a pinhole camera, from the rendered frame's real field of view
//!   (the off-axis angle θ of each pixel: tan θ = |(x tan(fov_x/2), y tan(fov_y/2))| in NDC);
//! - **artistic**: (1 − intensity · r²)^smoothness, r from the centre, circular with roundness 1.
//!
//! It runs before the fisheye warp: the warp then carries each direction's cos⁴θ with it. An
//! orthographic view has no off-axis angle (every ray is parallel): natural vignetting leaves it
//! unchanged.

use ash::vk;

use crate::error::Result;
use crate::gpu_types::{spec, VignetteConstants, VIGNETTE_ARTISTIC, VIGNETTE_NATURAL};
use crate::graph::{TargetId, TargetTable};
use crate::passes::post::{Input, PostDesc, PostPass, Push};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// cos⁴ of the off-axis angle (a pinhole camera's irradiance falloff).
    Natural,
    /// Radial falloff with intensity, smoothness and roundness.
    Artistic,
}

/// Per frame: the artistic falloff's shape.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    pub intensity: f32,
    pub smoothness: f32,
    pub roundness: f32,
}

impl Default for Params {
    /// Circular: a 16:9 frame keeps half its light in the corners, 62 % at the left and right
    /// edges' midpoints, 88 % at the top and bottom ones.
    fn default() -> Params {
        Params {
            intensity: 0.12,
            smoothness: 1.0,
            roundness: 1.0,
        }
    }
}

/// The factor the shader multiplies by at NDC (x, y) of a `width`×`height` frame (f64 twin).
pub fn factor(
    mode: Mode,
    params: &Params,
    tan_half: (f64, f64),
    ndc: (f64, f64),
    aspect: f64,
) -> f64 {
    match mode {
        Mode::Natural => {
            let (sx, sy) = (ndc.0 * tan_half.0, ndc.1 * tan_half.1);
            let sec2 = 1.0 + sx * sx + sy * sy;
            1.0 / (sec2 * sec2)
        }
        Mode::Artistic => {
            let roundness = f64::from(params.roundness);
            let dx = ndc.0 * (1.0 + (aspect - 1.0) * roundness);
            let falloff =
                (1.0 - f64::from(params.intensity) * (dx * dx + ndc.1 * ndc.1)).clamp(0.0, 1.0);
            match falloff > 0.0 {
                true => falloff.powf(f64::from(params.smoothness)),
                false => 0.0,
            }
        }
    }
}

/// The half-field tangents (horizontal, vertical) of a view with vertical field `yfov`.
pub fn tan_half(yfov: f32, aspect: f32) -> (f32, f32) {
    let y = (yfov * 0.5).tan();
    (y * aspect, y)
}

/// The falloff's push constants for this frame (the vignette pass's, and the tonemap's when it
/// folds the vignetting in).
pub fn constants(inputs: &crate::passes::FrameInputs) -> VignetteConstants {
    let p = &inputs.params.vignette;
    let (tan_half_x, tan_half_y) = tan_half(inputs.view.yfov, inputs.aspect);
    VignetteConstants {
        intensity: p.intensity,
        smoothness: p.smoothness,
        roundness: p.roundness,
        tan_half_x,
        tan_half_y,
        pad0: 0.0,
        pad1: 0.0,
        pad2: 0.0,
    }
}

/// The code of `mode` in the shaders (`VIGNETTE_SPEC_MODE`).
pub fn code(mode: Mode) -> u32 {
    match mode {
        Mode::Natural => VIGNETTE_NATURAL,
        Mode::Artistic => VIGNETTE_ARTISTIC,
    }
}

pub fn pass(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    mode: Mode,
    source: TargetId,
    output: TargetId,
) -> Result<PostPass> {
    let desc = PostDesc {
        name: "vignette".into(),
        fragment: &shaders::VIGNETTE_FRAG,
        specialization: Specialization::new().with(spec::VIGNETTE_SPEC_MODE, code(mode)),
        inputs: vec![Input::texels(source)],
        output,
        output_mip: None,
        push_bytes: std::mem::size_of::<VignetteConstants>() as u32,
        constants: Box::new(move |inputs| Push::of(&constants(inputs))),
    };
    PostPass::new(device, cache, frame_layout, table, desc)
}
