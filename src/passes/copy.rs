//! Copy baseline (`copy.comp.glsl`, `avance bench --baseline copy`): the HDR target copied into a
//! same-size image by a compute pass that does no arithmetic, timed under its own name, so that
//! every bandwidth-bound pass can be stated as a multiple of a copy measured in the same run.

use ash::vk;

use crate::error::Result;
use crate::gpu_scene::sampler;
use crate::gpu_types::binding;
use crate::graph::{Graph, TargetId, Use};
use crate::passes::{Pass, Recording};
use crate::scene::{SamplerDesc, Wrap};
use crate::shaders;
use crate::vk::descriptor::{self, Binding};
use crate::vk::pipeline::{self, PipelineCache};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

/// Workgroup edge of `copy.comp.glsl` (local_size_x = local_size_y = 8).
const WORKGROUP: u32 = 8;

fn bindings() -> [Binding; 2] {
    [
        (
            binding::COPY_BINDING_SOURCE,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::ShaderStageFlags::COMPUTE,
        ),
        (
            binding::COPY_BINDING_DESTINATION,
            vk::DescriptorType::STORAGE_IMAGE,
            vk::ShaderStageFlags::COMPUTE,
        ),
    ]
}

pub struct CopyPass {
    source: TargetId,
    destination: TargetId,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    sampler: vk::Sampler,
}

impl CopyPass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        source: TargetId,
        destination: TargetId,
    ) -> Result<CopyPass> {
        let set_layout = descriptor::set_layout(device, "copy", &bindings())?;
        let layout = pipeline::layout(device, "copy", &[frame_layout, set_layout], &[])?;
        let module = shader::module(device, &shaders::COPY_COMP)?;
        let pipeline = pipeline::compute(device, cache, "copy", layout, module);
        // SAFETY: the module is not needed once the pipeline exists (or failed).
        unsafe { device.raw.destroy_shader_module(module, None) };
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
            Use::read(self.source, Access::ComputeSampledRead),
            Use::write(self.destination, Access::ComputeStorageWrite),
        ]
    }

    fn bind(&mut self, device: &Device, graph: &Graph) {
        let kind = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        descriptor::write_image(
            device,
            self.set,
            binding::COPY_BINDING_SOURCE,
            kind,
            vk::DescriptorImageInfo {
                sampler: self.sampler,
                image_view: graph.image(self.source).view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            },
        );
        descriptor::write_image(
            device,
            self.set,
            binding::COPY_BINDING_DESTINATION,
            vk::DescriptorType::STORAGE_IMAGE,
            vk::DescriptorImageInfo {
                sampler: vk::Sampler::null(),
                image_view: graph.image(self.destination).view,
                image_layout: vk::ImageLayout::GENERAL,
            },
        );
    }

    fn record(&self, r: &Recording) {
        let extent = r.graph.image(self.destination).extent;
        let raw = &r.device.raw;
        // SAFETY: `cmd` is recording outside a rendering; the set matches the layout.
        unsafe {
            raw.cmd_bind_pipeline(r.cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            raw.cmd_bind_descriptor_sets(
                r.cmd,
                vk::PipelineBindPoint::COMPUTE,
                self.layout,
                binding::COPY_SET,
                &[self.set],
                &[],
            );
            raw.cmd_dispatch(
                r.cmd,
                extent.width.div_ceil(WORKGROUP),
                extent.height.div_ceil(WORKGROUP),
                1,
            );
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
