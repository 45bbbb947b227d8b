//! Weighted MSAA resolve (`fullscreen.vert.glsl` + `resolve.frag.glsl`, `--msaa-resolve
//! weighted`): the multisampled HDR colour into the single-sample HDR target, averaging the
//! samples in tonemapped space so that one bright sample does not alias the edge. The plain
//! average needs no pass: the forward rendering resolves into `hdr` itself.

use ash::vk;

use crate::error::Result;
use crate::gpu_scene::sampler;
use crate::gpu_types::{binding, spec};
use crate::graph::{Graph, TargetId, Use};
use crate::passes::{Pass, Recording};
use crate::scene::{SamplerDesc, Wrap};
use crate::shaders;
use crate::vk::descriptor::{self, Binding};
use crate::vk::pipeline::{self, ClipY, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

/// How the multisampled HDR colour becomes one value per pixel (`--msaa-resolve`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MsaaResolve {
    /// The samples' mean: the hardware resolve at the end of the forward rendering.
    Average,
    /// Σ wᵢcᵢ / Σ wᵢ with wᵢ = 1 / (1 + luma(cᵢ)) (Karis 2014): a resolve pass.
    Weighted,
}

/// Multisampling of the forward pass (`--msaa N`, N > 1): present means on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Config {
    pub samples: u32,
    pub resolve: MsaaResolve,
}

fn bindings() -> [Binding; 1] {
    [(
        binding::RESOLVE_BINDING_HDR,
        vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        vk::ShaderStageFlags::FRAGMENT,
    )]
}

pub struct ResolvePass {
    hdr_msaa: TargetId,
    hdr: TargetId,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    /// Unused by texelFetch on a multisampled image, but a combined image sampler needs one.
    sampler: vk::Sampler,
}

impl ResolvePass {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        samples: u32,
        format: vk::Format,
        hdr_msaa: TargetId,
        hdr: TargetId,
    ) -> Result<ResolvePass> {
        let set_layout = descriptor::set_layout(device, "resolve", &bindings())?;
        let layout = pipeline::layout(device, "resolve", &[frame_layout, set_layout], &[])?;
        let vertex = shader::module(device, &shaders::FULLSCREEN_VERT)?;
        let fragment = shader::module(device, &shaders::RESOLVE_FRAG)?;
        let constants = Specialization::new().with(spec::RESOLVE_SPEC_SAMPLES, samples);
        let pipeline = pipeline::fullscreen(
            device, cache, "resolve", layout, vertex, fragment, format, &constants,
        );
        // SAFETY: the modules are not needed once the pipeline exists (or failed).
        unsafe {
            device.raw.destroy_shader_module(vertex, None);
            device.raw.destroy_shader_module(fragment, None);
        }
        let pool = descriptor::pool(device, "resolve", 1, &bindings())?;
        let set = descriptor::allocate(device, pool, set_layout, "resolve")?;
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
        Ok(ResolvePass {
            hdr_msaa,
            hdr,
            set_layout,
            layout,
            pipeline: pipeline?,
            pool,
            set,
            sampler,
        })
    }
}

impl Pass for ResolvePass {
    fn name(&self) -> &str {
        "resolve"
    }

    fn uses(&self) -> Vec<Use> {
        vec![
            Use::read(self.hdr_msaa, Access::FragmentSampledRead),
            Use::write(self.hdr, Access::ColorAttachmentWrite),
        ]
    }

    fn bind(&mut self, device: &Device, graph: &Graph) {
        descriptor::write_image(
            device,
            self.set,
            binding::RESOLVE_BINDING_HDR,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::DescriptorImageInfo {
                sampler: self.sampler,
                image_view: graph.image(self.hdr_msaa).view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            },
        );
    }

    fn record(&self, r: &Recording) {
        let (device, cmd) = (r.device, r.cmd);
        let extent = r.graph.image(self.hdr).extent;
        let color = [r.attachment(self.hdr)];
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .color_attachments(&color);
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
                binding::RESOLVE_SET,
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
