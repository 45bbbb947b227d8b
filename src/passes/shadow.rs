//! Shadow pass (`shadow.vert.glsl`, no fragment shader): the scene's depth from one casting light
//! (the key directional light, or a spot light) into a D32 shadow map, with constant +
//! slope-scaled depth bias. One pass per caster, each with its own map target.
//!
//! Standard depth (0 at the light's side, LESS), not reversed-Z: the key light's projection is
//! orthographic, so depth is linear in distance and reversing it buys no precision. Both faces are drawn (no
//! culling), so open meshes and thin planes cast; alpha-MASK materials cast as solid.

use ash::vk;

use crate::error::Result;
use crate::gpu_types::{ShadowDrawConstants, Vertex, MAX_SHADOW_CASTERS};
use crate::graph::{Clear, TargetDesc, TargetId, TargetSize, Use};
use crate::passes::{Pass, Recording};
use crate::shaders;
use crate::vk::buffer::as_bytes;
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

pub const SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Standard depth clears to the far plane, 1.
const SHADOW_CLEAR: f32 = 1.0;

/// Shadow maps as a frame has them (`--shadows on`): present means the casting lights cast.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    /// Shadow map edge, texels.
    pub size: u32,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            size: DEFAULT_SHADOW_SIZE,
        }
    }
}

/// What may change from one frame to the next.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    pub bias: DepthBias,
    /// Normal offset in shadow-map texels (world size of one texel × this, along the normal).
    pub normal_offset: f32,
    pub filter: ShadowFilter,
    /// Per-tap depth from the receiver plane's slope (Isidoro 2006).
    pub receiver_plane: bool,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            bias: DEFAULT_SHADOW_BIAS,
            normal_offset: DEFAULT_NORMAL_OFFSET,
            filter: DEFAULT_SHADOW_FILTER,
            receiver_plane: false,
        }
    }
}

/// Chosen for no visible acne (README, "Shadows"): acne inside lit regions is its own objective
/// (`sweep shadows --at-defaults`: specks and clusters apart from leaks at boundaries). At 2048²
/// and 1280×720, against the terminator-aware truth, slope bias 3 with a normal offset of 0.75
/// texels × sin θ leaves 3 acne pixels on the default scene (819 at the old default, slope 1
/// and no offset, most of them the terminator of the low-poly spheres), 3 on the grazing lesson,
/// 0 on the thin box and the off-screen caster, with leaks of 0.027 % of the default scene's
/// receivers (0.022 % before; the bound, 0.094 %). The depth bias' constant term is
/// left at 0: in D32 units (≈ 6e-8 of the light's depth range) the sweep could not tell 500
/// from 0. Filtering does not lower the error against a sharp sun.
pub const DEFAULT_SHADOW_FILTER: ShadowFilter = ShadowFilter::None;
pub const DEFAULT_SHADOW_SIZE: u32 = 2048;
pub const DEFAULT_SHADOW_BIAS: DepthBias = DepthBias {
    constant: 0.0,
    slope: 3.0,
};
/// Texels (× sin θ, see `forward_shading.glsl`).
pub const DEFAULT_NORMAL_OFFSET: f32 = 0.75;

/// Shadow filters (`--pcf`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
pub enum ShadowFilter {
    #[value(name = "none")]
    #[serde(rename = "none")]
    None,
    #[value(name = "3x3")]
    #[serde(rename = "3x3")]
    Pcf3x3,
    #[value(name = "5x5")]
    #[serde(rename = "5x5")]
    Pcf5x5,
    #[value(name = "poisson16")]
    #[serde(rename = "poisson16")]
    Poisson16,
}

impl ShadowFilter {
    pub const ALL: [ShadowFilter; 4] = [
        ShadowFilter::None,
        ShadowFilter::Pcf3x3,
        ShadowFilter::Pcf5x5,
        ShadowFilter::Poisson16,
    ];

    pub fn gpu_code(self) -> u32 {
        use crate::gpu_types::*;
        match self {
            ShadowFilter::None => SHADOW_FILTER_NONE,
            ShadowFilter::Pcf3x3 => SHADOW_FILTER_PCF3X3,
            ShadowFilter::Pcf5x5 => SHADOW_FILTER_PCF5X5,
            ShadowFilter::Poisson16 => SHADOW_FILTER_POISSON16,
        }
    }

    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            ShadowFilter::None => "none",
            ShadowFilter::Pcf3x3 => "3x3",
            ShadowFilter::Pcf5x5 => "5x5",
            ShadowFilter::Poisson16 => "poisson16",
        }
    }
}

/// The target of caster `index`'s map (`shadow_map`, then `shadow_map[1]`, …).
pub fn map_target(index: usize, size: u32) -> TargetDesc {
    let name = match index {
        0 => "shadow_map".to_string(),
        i => format!("shadow_map[{i}]"),
    };
    TargetDesc::new(&name, SHADOW_FORMAT)
        .size(TargetSize::Fixed(vk::Extent2D {
            width: size,
            height: size,
        }))
        .clear(Clear::Depth(SHADOW_CLEAR))
}

/// Timing labels of the shadow passes, by caster index ("shadow" is the first caster's).
pub const SHADOW_LABELS: [&str; MAX_SHADOW_CASTERS] =
    ["shadow", "shadow[1]", "shadow[2]", "shadow[3]"];
/// Depth bias as `vkCmdSetDepthBias` takes it. `constant` is in units of the depth format's
/// minimum resolvable difference (for D32 float, 2^(e − 23) with e the primitive's largest depth
/// exponent); `slope` multiplies the primitive's largest depth slope (Vulkan §28.10.4).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DepthBias {
    pub constant: f32,
    pub slope: f32,
}

/// One caster's depth pass.
pub struct ShadowPass {
    /// Which caster of the frame's list this pass renders.
    caster: usize,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    map: TargetId,
}

impl ShadowPass {
    /// The pass of caster `caster`, rendering into `map` (a [`map_target`]).
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        caster: usize,
        map: TargetId,
    ) -> Result<ShadowPass> {
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX)
            .size(std::mem::size_of::<ShadowDrawConstants>() as u32)];
        let layout = pipeline::layout(device, "shadow", &[frame_layout], &push)?;
        let vertex = shader::module(device, &shaders::SHADOW_VERT)?;
        let bindings = [vk::VertexInputBindingDescription {
            binding: 0,
            stride: std::mem::size_of::<Vertex>() as u32,
            input_rate: vk::VertexInputRate::VERTEX,
        }];
        let attributes = [vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(Vertex, position) as u32,
        }];
        let pipeline = pipeline::graphics(
            device,
            cache,
            &GraphicsDesc {
                name: "shadow",
                layout,
                vertex,
                fragment: None,
                vertex_bindings: &bindings,
                vertex_attributes: &attributes,
                cull_mode: vk::CullModeFlags::NONE,
                color_formats: &[],
                depth_format: Some(SHADOW_FORMAT),
                depth_compare: vk::CompareOp::LESS,
                depth_write: true,
                depth_bias: true,
                samples: vk::SampleCountFlags::TYPE_1,
                specialization: None,
            },
        );
        // SAFETY: the module is not needed once the pipeline exists (or failed).
        unsafe { device.raw.destroy_shader_module(vertex, None) };
        let pipeline = match pipeline {
            Ok(pipeline) => pipeline,
            Err(e) => {
                // SAFETY: nothing uses the layout yet.
                unsafe { device.raw.destroy_pipeline_layout(layout, None) };
                return Err(e);
            }
        };
        Ok(ShadowPass {
            caster,
            layout,
            pipeline,
            map,
        })
    }
}

impl Pass for ShadowPass {
    fn name(&self) -> &str {
        SHADOW_LABELS[self.caster]
    }

    fn uses(&self) -> Vec<Use> {
        vec![Use::write(self.map, Access::DepthAttachmentReadWrite)]
    }

    fn record(&self, r: &Recording) {
        let (device, cmd) = (r.device, r.cmd);
        let light_clip_from_world = r.inputs.casters[self.caster].light_clip_from_world;
        let bias = r.inputs.params.shadows.bias;
        let depth = r.attachment(self.map);
        let extent = r.graph.image(self.map).extent;
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent,
        };
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .depth_attachment(&depth);
        let raw = &device.raw;
        // y down: v = clip y · ½ + ½ then grows with the row, as texture v does.
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Down);
        // SAFETY: `cmd` is recording inside the rendering; the pipeline enables dynamic bias.
        unsafe {
            raw.cmd_set_depth_bias(cmd, bias.constant, 0.0, bias.slope);
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
        }
        r.scene.bind_geometry(device, cmd);
        for (draw, world_from_object) in r.scene.draws.iter().zip(r.inputs.transforms) {
            let constants = ShadowDrawConstants {
                light_clip_from_object: (light_clip_from_world * *world_from_object)
                    .to_cols_array_2d(),
            };
            // SAFETY: the push range matches the layout's.
            unsafe {
                raw.cmd_push_constants(
                    cmd,
                    self.layout,
                    vk::ShaderStageFlags::VERTEX,
                    0,
                    as_bytes(std::slice::from_ref(&constants)),
                )
            };
            draw.record(device, cmd);
        }
        // SAFETY: inside the rendering begun above.
        unsafe { raw.cmd_end_rendering(cmd) };
    }

    fn destroy(self: Box<Self>, device: &Device) {
        // SAFETY: the device is idle.
        unsafe {
            device.raw.destroy_pipeline(self.pipeline, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
        }
    }
}
