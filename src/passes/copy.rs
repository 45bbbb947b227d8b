//! Copy baseline (`fullscreen.vert.glsl` + `copy.frag.glsl`, `avance bench --baseline copy`): the
//! HDR target copied into a same-size image by a pass that does no arithmetic, timed under its
//! own name, so that every bandwidth-bound pass can be stated as a multiple of a copy measured in
//! the same run.
//!
//! A fragment pass, not a compute dispatch: it moves the bytes through the colour-attachment
//! store the frame's fullscreen passes use (the faster of lavapipe's two store paths), and on
//! lavapipe a compute dispatch is not bracketed by its own timestamps (a 720p compute copy read
//! 0.05 ms while it added 5–7 ms to the frame's wall-clock time; README, "Speed").

use ash::vk;

use crate::error::Result;
use crate::gpu_scene::sampler;
use crate::gpu_types::binding;
use crate::graph::{Graph, TargetId, Use};
use crate::passes::{Pass, Recording};
use crate::scene::{SamplerDesc, Wrap};
use crate::shaders;
use crate::vk::descriptor::{self, Binding};
use crate::vk::pipeline::{self, ClipY, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

fn bindings() -> [Binding; 1] {
    [(
        binding::COPY_BINDING_SOURCE,
        vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        vk::ShaderStageFlags::FRAGMENT,
    )]
}

pub struct CopyPass {
    source: TargetId,
    destination: TargetId,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    /// Nearest, clamped: the shader reads texels with texelFetch.
    sampler: vk::Sampler,
}

impl CopyPass {
    /// Copies `source` into `destination`, both of `format`.
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        format: vk::Format,
        source: TargetId,
        destination: TargetId,
    ) -> Result<CopyPass> {
        let set_layout = descriptor::set_layout(device, "copy", &bindings())?;
        let layout = pipeline::layout(device, "copy", &[frame_layout, set_layout], &[])?;
        let vertex = shader::module(device, &shaders::FULLSCREEN_VERT)?;
        let fragment = shader::module(device, &shaders::COPY_FRAG)?;
        let pipeline = pipeline::fullscreen(
            device,
            cache,
            "copy",
            layout,
            vertex,
            fragment,
            format,
            &Specialization::new(),
        );
        // SAFETY: the modules are not needed once the pipeline exists (or failed).
        unsafe {
            device.raw.destroy_shader_module(vertex, None);
            device.raw.destroy_shader_module(fragment, None);
        }
        let pool = descriptor::pool(device, "copy", 1, &bindings())?;
        let set = descriptor::allocate(device, pool, set_layout, "copy")?;
        let sampler = sampler(
            device,
            &SamplerDesc {
                mag_linear: false,
                min_linear: false,
                mipmap_linear: None,
                wrap_u: Wrap::ClampToEdge,
                wrap_v: Wrap::ClampToEdge,
            },
        )?;
        Ok(CopyPass {
            source,
            destination,
            set_layout,
            layout,
            pipeline: pipeline?,
            pool,
            set,
            sampler,
        })
    }
}

impl Pass for CopyPass {
    fn name(&self) -> &str {
        "copy"
    }

    fn uses(&self) -> Vec<Use> {
        vec![
            Use::read(self.source, Access::FragmentSampledRead),
            // Every pixel is written by the fullscreen triangle: nothing to load or clear.
            Use::write(self.destination, Access::ColorAttachmentWrite),
        ]
    }

    fn bind(&mut self, device: &Device, graph: &Graph) {
        descriptor::write_image(
            device,
            self.set,
            binding::COPY_BINDING_SOURCE,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::DescriptorImageInfo {
                sampler: self.sampler,
                image_view: graph.image(self.source).view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            },
        );
    }

    fn record(&self, r: &Recording) {
        let (device, cmd) = (r.device, r.cmd);
        let extent = r.graph.image(self.destination).extent;
        let color = [r.attachment(self.destination)];
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .color_attachments(&color);
        // y down: gl_FragCoord then addresses the source's texels row by row.
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Down);
        // SAFETY: `cmd` is recording inside the rendering; the set matches the layout.
        unsafe {
            device
                .raw
                .cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            device.raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                binding::COPY_SET,
                &[self.set],
                &[],
            );
            device.raw.cmd_draw(cmd, 3, 1, 0, 0);
            device.raw.cmd_end_rendering(cmd);
        }
    }

    fn destroy(self: Box<Self>, device: &Device) {
        // SAFETY: the device is idle.
        unsafe {
            device.raw.destroy_sampler(self.sampler, None);
            device.raw.destroy_descriptor_pool(self.pool, None);
            device.raw.destroy_pipeline(self.pipeline, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}
