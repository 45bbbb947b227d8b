//! Weighted MSAA resolve (`fullscreen.vert.glsl` + `resolve.frag.glsl`, `--msaa-resolve
//! weighted`): the multisampled HDR colour into the single-sample HDR target, averaging the
//! samples in tonemapped space so that one bright sample does not alias the edge. The plain
//! average needs no pass: the forward rendering resolves into `hdr` itself.

use ash::vk;

use crate::error::Result;
use crate::gpu_types::{binding, spec};
use crate::graph::{Graph, TargetId, Use};
use crate::passes::fullscreen::Fullscreen;
use crate::passes::{Pass, Recording};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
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

pub struct ResolvePass {
    hdr_msaa: TargetId,
    hdr: TargetId,
    fullscreen: Fullscreen,
    pipeline: vk::Pipeline,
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
        let fullscreen = Fullscreen::new(
            device,
            "resolve",
            frame_layout,
            &shaders::RESOLVE_FRAG,
            (binding::RESOLVE_SET, binding::RESOLVE_BINDING_HDR),
            0,
        )?;
        let constants = Specialization::new().with(spec::RESOLVE_SPEC_SAMPLES, samples);
        match fullscreen.pipeline(device, cache, "resolve", format, &constants) {
            Ok(pipeline) => Ok(ResolvePass {
                hdr_msaa,
                hdr,
                fullscreen,
                pipeline,
            }),
            Err(e) => {
                fullscreen.destroy(device);
                Err(e)
            }
        }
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
        self.fullscreen.bind(device, graph.image(self.hdr_msaa));
    }

    fn record(&self, r: &Recording) {
        let extent = r.graph.image(self.hdr).extent;
        let target = r.attachment(self.hdr);
        self.fullscreen
            .record(r.device, r.cmd, self.pipeline, target, extent, &[]);
    }

    fn destroy(self: Box<Self>, device: &Device) {
        // SAFETY: the device is idle.
        unsafe { device.raw.destroy_pipeline(self.pipeline, None) };
        self.fullscreen.destroy(device);
    }
}
