//! Shadow pass (`shadow.vert.glsl`, no fragment shader): the scene's depth from the key
//! directional light into a D32 shadow map, with constant + slope-scaled depth bias.
//!
//! Standard depth (0 at the light's side, LESS), not reversed-Z: the projection is orthographic,
//! so depth is linear in distance and reversing it buys no precision. Both faces are drawn (no
//! culling), so open meshes and thin planes cast; alpha-MASK materials cast as solid.

use ash::vk;
use glam::Mat4;

use crate::error::Result;
use crate::gpu_scene::GpuScene;
use crate::gpu_types::{ShadowDrawConstants, Vertex};
use crate::scene::Scene;
use crate::shaders;
use crate::vk::buffer::as_bytes;
use crate::vk::image::{Image, ImageDesc};
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache};
use crate::vk::shader;
use crate::vk::Device;

pub const SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Standard depth clears to the far plane, 1.
const SHADOW_CLEAR: f32 = 1.0;

/// Depth bias as `vkCmdSetDepthBias` takes it. `constant` is in units of the depth format's
/// minimum resolvable difference (for D32 float, 2^(e − 23) with e the primitive's largest depth
/// exponent); `slope` multiplies the primitive's largest depth slope (Vulkan §28.10.4).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DepthBias {
    pub constant: f32,
    pub slope: f32,
}

struct ShadowDraw {
    world_from_object: Mat4,
    first_index: u32,
    index_count: u32,
    vertex_offset: i32,
}

pub struct ShadowPass {
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    pub map: Image,
    draws: Vec<ShadowDraw>,
}

impl ShadowPass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        scene: &Scene,
        size: u32,
    ) -> Result<ShadowPass> {
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX)
            .size(std::mem::size_of::<ShadowDrawConstants>() as u32)];
        let layout = pipeline::layout(device, "shadow", &[], &push)?;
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
                depth_bias: true,
            },
        );
        // SAFETY: the module is not needed once the pipeline exists (or failed).
        unsafe { device.raw.destroy_shader_module(vertex, None) };
        let pipeline = pipeline?;
        let map = Image::new(
            device,
            &ImageDesc {
                name: "shadow_map",
                format: SHADOW_FORMAT,
                extent: vk::Extent2D {
                    width: size,
                    height: size,
                },
                usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                    | vk::ImageUsageFlags::SAMPLED
                    | vk::ImageUsageFlags::TRANSFER_SRC,
                mip_levels: 1,
            },
        )?;
        let draws = scene
            .draws
            .iter()
            .map(|d| ShadowDraw {
                world_from_object: d.world_from_object,
                first_index: d.first_index,
                index_count: d.index_count,
                vertex_offset: d.vertex_offset,
            })
            .collect();
        Ok(ShadowPass {
            layout,
            pipeline,
            map,
            draws,
        })
    }

    /// Records the pass; `map` must be in DepthAttachmentReadWrite (the frame's barrier).
    pub fn record(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        gpu: &GpuScene,
        light_clip_from_world: Mat4,
        bias: DepthBias,
    ) {
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(self.map.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: SHADOW_CLEAR,
                    stencil: 0,
                },
            });
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: self.map.extent,
        };
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .depth_attachment(&depth);
        let raw = &device.raw;
        // SAFETY (whole block): `cmd` is recording; handles are live until the frame's fence;
        // the push range matches the layout.
        unsafe {
            // y down: v = clip y · ½ + ½ then grows with the row, as texture v does.
            pipeline::begin_rendering(device, cmd, &rendering, self.map.extent, ClipY::Down);
            raw.cmd_set_depth_bias(cmd, bias.constant, 0.0, bias.slope);
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            gpu.bind_geometry(device, cmd);
            for draw in &self.draws {
                let constants = ShadowDrawConstants {
                    light_clip_from_object: (light_clip_from_world * draw.world_from_object)
                        .to_cols_array_2d(),
                };
                raw.cmd_push_constants(
                    cmd,
                    self.layout,
                    vk::ShaderStageFlags::VERTEX,
                    0,
                    as_bytes(std::slice::from_ref(&constants)),
                );
                raw.cmd_draw_indexed(
                    cmd,
                    draw.index_count,
                    1,
                    draw.first_index,
                    draw.vertex_offset,
                    0,
                );
            }
            raw.cmd_end_rendering(cmd);
        }
    }

    pub fn destroy(self, device: &Device) {
        self.map.destroy(device);
        // SAFETY: the device is idle.
        unsafe {
            device.raw.destroy_pipeline(self.pipeline, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
        }
    }
}
