//! FXAA (`fxaa.frag.glsl`): Lottes's fast approximate anti-aliasing, the 3.11 "quality"
//! algorithm, on the tonemapped image. With FXAA on, the tonemap writes an sRGB-encoded UNORM
//! target (`ldr`) instead of the display image, and this pass reads it (bilinear taps: the edge
//! search reads between texels) and writes the display image in the display's encoding. FXAA
//! sees only the final colours: it needs no depth, normals or extra samples, and it smooths any
//! high-contrast step, texture detail included (the sweep measures the edges and a flat interior
//! apart).

use ash::vk;

use crate::error::Result;
use crate::gpu_types::{spec, FxaaConstants, FXAA_OUTPUT_ENCODED, FXAA_OUTPUT_LINEAR};
use crate::graph::{TargetDesc, TargetId, TargetTable};
use crate::passes::post::{Input, PostDesc, PostPass, Push};
use crate::passes::tonemap::DisplayEncoding;
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

/// What FXAA's input (the tonemap's output) is: 8-bit, sRGB-encoded by the tonemap's shader.
pub const LDR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// The tonemap's output when FXAA is on.
pub fn ldr_target() -> TargetDesc {
    TargetDesc::new("ldr", LDR_FORMAT)
}

/// FXAA 3.11's quality settings (per frame).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    /// A pixel whose 5-tap luma range is below this × its brightest luma is left alone
    /// (FXAA 3.11: 0.333 too little, 0.25 low quality, 0.166 default, 0.125 high quality).
    pub edge_threshold: f32,
    /// Nor below this absolute luma range: dark detail (0.0833 default, 0.0312 visible limit).
    pub edge_min: f32,
    /// The sub-pixel term's strength (1.0 softer, 0.75 default, 0 off).
    pub subpix: f32,
}

impl Default for Params {
    /// FXAA 3.11's "high quality" thresholds with its default sub-pixel strength.
    fn default() -> Params {
        Params {
            edge_threshold: 0.125,
            edge_min: 0.0312,
            subpix: 0.75,
        }
    }
}

pub fn pass(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    encoding: DisplayEncoding,
    ldr: TargetId,
    display: TargetId,
) -> Result<PostPass> {
    let output = match encoding {
        DisplayEncoding::Shader => FXAA_OUTPUT_ENCODED,
        DisplayEncoding::Hardware | DisplayEncoding::Linear => FXAA_OUTPUT_LINEAR,
    };
    let desc = PostDesc {
        name: "fxaa".into(),
        fragment: &shaders::FXAA_FRAG,
        specialization: Specialization::new().with(spec::FXAA_SPEC_OUTPUT, output),
        inputs: vec![Input::filtered(ldr)],
        output: display,
        output_mip: None,
        push_bytes: std::mem::size_of::<FxaaConstants>() as u32,
        constants: Box::new(|inputs| {
            let p = &inputs.params.fxaa;
            Push::of(&FxaaConstants {
                edge_threshold: p.edge_threshold,
                edge_min: p.edge_min,
                subpix: p.subpix,
                pad0: 0.0,
            })
        }),
    };
    PostPass::new(device, cache, frame_layout, table, desc)
}
