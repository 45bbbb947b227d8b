//! What every fullscreen pass shares (resolve, copy, tonemap): one triangle over the target
//! (`fullscreen.vert.glsl`), a fragment shader that reads one image with texelFetch through its
//! own set, and one colour attachment. Each pass keeps its own pipelines (specialized as it
//! needs) and states its own uses.

use ash::vk;

use crate::error::Result;
use crate::gpu_scene::sampler;
use crate::scene::{SamplerDesc, Wrap};
use crate::shaders::{self, Spirv};
use crate::vk::descriptor::{self, Binding};
use crate::vk::image::Image;
use crate::vk::pipeline::{self, ClipY, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::Device;

pub struct Fullscreen {
    /// The pass's own set (after the frame's, `FRAME_SET`) and its input's binding in it.
    set_index: u32,
    binding: u32,
    set_layout: vk::DescriptorSetLayout,
    pub layout: vk::PipelineLayout,
    vertex: vk::ShaderModule,
    fragment: vk::ShaderModule,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    /// Nearest, clamped: the shaders read texels with texelFetch, never filter.
    sampler: vk::Sampler,
}

impl Fullscreen {
    /// `fragment` reads its input at (`set_index`, `binding`) and takes `push_constant_bytes` of
    /// push constants (0: none).
    pub fn new(
        device: &Device,
        name: &str,
        frame_layout: vk::DescriptorSetLayout,
        fragment: &Spirv,
        (set_index, binding): (u32, u32),
        push_constant_bytes: u32,
    ) -> Result<Fullscreen> {
        let bindings: [Binding; 1] = [(
            binding,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::ShaderStageFlags::FRAGMENT,
        )];
        let set_layout = descriptor::set_layout(device, name, &bindings)?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::FRAGMENT)
            .size(push_constant_bytes)];
        let push: &[vk::PushConstantRange] = match push_constant_bytes {
            0 => &[],
            _ => &push,
        };
        let layout = pipeline::layout(device, name, &[frame_layout, set_layout], push)?;
        let pool = descriptor::pool(device, name, 1, &bindings)?;
        let set = descriptor::allocate(device, pool, set_layout, name)?;
        Ok(Fullscreen {
            set_index,
            binding,
            set_layout,
            layout,
            vertex: shader::module(device, &shaders::FULLSCREEN_VERT)?,
            fragment: shader::module(device, fragment)?,
            pool,
            set,
            sampler: sampler(
                device,
                &SamplerDesc {
                    mag_linear: false,
                    min_linear: false,
                    mipmap_linear: None,
                    wrap_u: Wrap::ClampToEdge,
                    wrap_v: Wrap::ClampToEdge,
                },
            )?,
        })
    }

    /// A pipeline writing a `format` attachment, the fragment shader specialized with `constants`.
    pub fn pipeline(
        &self,
        device: &Device,
        cache: &PipelineCache,
        name: &str,
        format: vk::Format,
        constants: &Specialization,
    ) -> Result<vk::Pipeline> {
        pipeline::fullscreen(
            device,
            cache,
            name,
            self.layout,
            self.vertex,
            self.fragment,
            format,
            constants,
        )
    }

    /// Points the input at `image`. The set must not be in use (before the first frame, or with
    /// the device idle).
    pub fn bind(&self, device: &Device, image: &Image) {
        descriptor::write_image(
            device,
            self.set,
            self.binding,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::DescriptorImageInfo {
                sampler: self.sampler,
                image_view: image.view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            },
        );
    }

    /// Draws the triangle with `pipeline` into `target` (its view covers `extent`), pushing
    /// `constants` when the layout has a push range.
    pub fn record(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        pipeline: vk::Pipeline,
        target: vk::RenderingAttachmentInfo,
        extent: vk::Extent2D,
        constants: &[u8],
    ) {
        let color = [target];
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .color_attachments(&color);
        let raw = &device.raw;
        // y down: gl_FragCoord then addresses the input's texels row by row.
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Down);
        // SAFETY: `cmd` is recording inside the rendering; the set and the push range match the
        // layout; the pipeline was made for the attachment's format.
        unsafe {
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
            raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                self.set_index,
                &[self.set],
                &[],
            );
            if !constants.is_empty() {
                raw.cmd_push_constants(
                    cmd,
                    self.layout,
                    vk::ShaderStageFlags::FRAGMENT,
                    0,
                    constants,
                );
            }
            raw.cmd_draw(cmd, 3, 1, 0, 0);
            raw.cmd_end_rendering(cmd);
        }
    }

    pub fn destroy(self, device: &Device) {
        // SAFETY: the device is idle; the pass destroyed its pipelines first.
        unsafe {
            device.raw.destroy_sampler(self.sampler, None);
            device.raw.destroy_descriptor_pool(self.pool, None);
            device.raw.destroy_shader_module(self.vertex, None);
            device.raw.destroy_shader_module(self.fragment, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}
