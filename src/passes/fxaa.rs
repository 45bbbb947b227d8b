//! FXAA (`fxaa.frag.glsl`): Lottes's fast approximate anti-aliasing, the 3.11 "quality"
//! algorithm, on the tonemapped image. With FXAA on, the tonemap writes an sRGB-encoded UNORM
//! target (`ldr`) instead of the display image, and this pass reads it (bilinear taps: the edge
//! search reads between texels) and writes the display image in the display's encoding. FXAA
//! sees only the final colours: it needs no depth, normals or extra samples, and it smooths any
//! high-contrast step, texture detail included (the sweep measures the edges and a flat interior
//! apart).

use ash::vk;

use crate::error::Result;
use crate::gpu_types::{
    spec, FxaaConstants, FXAA_OUTPUT_ENCODED, FXAA_OUTPUT_LINEAR, FXAA_PRESET_10, FXAA_PRESET_12,
    FXAA_PRESET_39,
};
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

/// FXAA 3.11's quality presets: how far the edge search reaches in how many steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum Preset {
    /// 3 steps (1.5, 3, 12 px): the cheapest.
    #[value(name = "10")]
    #[serde(rename = "10")]
    P10,
    /// 5 steps (1, 1.5, 2, 4, 12 px): FXAA's default.
    #[value(name = "12")]
    #[serde(rename = "12")]
    P12,
    /// 12 steps (1 px ×5, then 1.5, 2 ×4, 4, 8): long edges, one pixel at a time near the centre.
    #[value(name = "39")]
    #[serde(rename = "39")]
    P39,
}

/// Creation-time settings (specialization constants).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    pub preset: Preset,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            preset: Preset::P12,
        }
    }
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

#[allow(clippy::too_many_arguments)]
pub fn pass(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    config: Config,
    encoding: DisplayEncoding,
    ldr: TargetId,
    display: TargetId,
) -> Result<PostPass> {
    let output = match encoding {
        DisplayEncoding::Shader => FXAA_OUTPUT_ENCODED,
        DisplayEncoding::Hardware | DisplayEncoding::Linear => FXAA_OUTPUT_LINEAR,
    };
    let preset = match config.preset {
        Preset::P10 => FXAA_PRESET_10,
        Preset::P12 => FXAA_PRESET_12,
        Preset::P39 => FXAA_PRESET_39,
    };
    let desc = PostDesc {
        name: "fxaa".into(),
        fragment: &shaders::FXAA_FRAG,
        specialization: Specialization::new()
            .with(spec::FXAA_SPEC_OUTPUT, output)
            .with(spec::FXAA_SPEC_PRESET, preset),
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
