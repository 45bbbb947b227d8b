//! Copy baseline (`fullscreen.vert.glsl` + `copy.frag.glsl`, `avance bench --baseline copy`): the
//! HDR target copied into a same-size image by a pass that does no arithmetic, timed under its
//! own name, so that every bandwidth-bound pass can be stated as a multiple of a copy measured in
//! the same run.
//!
//! A fragment pass, not a compute dispatch: it moves the bytes through the colour-attachment
//! store the frame's fullscreen passes use (the faster of lavapipe's two store paths), and on
//! lavapipe a compute dispatch is not bracketed by its own timestamps (a 720p compute copy read
//! 0.05 ms while it added 5–8 ms to the frame's wall-clock time; docs/frame-cost.md).

use ash::vk;

use crate::error::Result;
use crate::gpu_types::binding;
use crate::graph::{Graph, TargetId, Use};
use crate::passes::fullscreen::Fullscreen;
use crate::passes::{Pass, Recording};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::sync::Access;
use crate::vk::Device;

pub struct CopyPass {
    source: TargetId,
    destination: TargetId,
    fullscreen: Fullscreen,
    pipeline: vk::Pipeline,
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
        let fullscreen = Fullscreen::new(
            device,
            "copy",
            frame_layout,
            &shaders::COPY_FRAG,
            (binding::COPY_SET, binding::COPY_BINDING_SOURCE),
            0,
        )?;
        match fullscreen.pipeline(device, cache, "copy", format, &Specialization::new()) {
            Ok(pipeline) => Ok(CopyPass {
                source,
                destination,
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
        self.fullscreen.bind(device, graph.image(self.source));
    }

    fn record(&self, r: &Recording) {
        let extent = r.graph.image(self.destination).extent;
        let target = r.attachment(self.destination);
        self.fullscreen
            .record(r.device, r.cmd, self.pipeline, target, extent, &[]);
    }

    fn destroy(self: Box<Self>, device: &Device) {
        // SAFETY: the device is idle.
        unsafe { device.raw.destroy_pipeline(self.pipeline, None) };
        self.fullscreen.destroy(device);
    }
}
