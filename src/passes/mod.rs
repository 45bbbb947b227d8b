//! One pass per file, named like its shaders. A pass owns its pipelines, layouts and descriptors,
//! declares what it reads and writes ([`Pass::uses`]), and records into a command buffer it is
//! given; the frame graph ([`crate::graph`]) allocates the targets and places the barriers, and
//! [`crate::frame`] lists the passes in GPU order.
//!
//! Each effect keeps its creation-time configuration in its own file (`Option<Config>` in the
//! frame's [`crate::frame::Config`]: present means on) and its per-frame parameters in a separate
//! struct of [`FrameParams`], read at each frame's recording.

pub mod bloom;
pub mod busy;
pub mod classic;
pub mod color_convert;
pub mod colorize;
pub mod copy;
pub mod dof;
pub mod exposure;
pub mod fisheye;
pub mod forward;
pub mod fullscreen;
pub mod fxaa;
pub mod god_rays;
pub mod motion_blur;
pub mod outline;
pub mod overlay;
pub mod post;
pub mod prepass;
pub mod resolve;
pub mod shadow;
pub mod ssao;
pub mod taa;
pub mod tile;
pub mod tonemap;
pub mod upload;
pub mod vignette;

use ash::vk;
use glam::{Mat4, Vec2};

use crate::error::Result;
use crate::gpu_scene::GpuScene;
use crate::graph::{Graph, Use};
use crate::scene::camera::View;
use crate::scene::shadow::ShadowFrustum;
use crate::vk::pipeline::PipelineCache;
use crate::vk::Device;

/// What may change from one frame to the next; [`crate::frame::Renderer::params`] is read at each frame's
/// recording. A change that needs another pipeline variant (toon mode, shadow filter, tone curve)
/// creates it on first use.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FrameParams {
    pub toon: forward::Toon,
    pub shadows: shadow::Params,
    pub tonemap: tonemap::Params,
    pub exposure: exposure::Params,
    pub bloom: bloom::Params,
    pub vignette: vignette::Params,
    pub ssao: ssao::Params,
    pub fxaa: fxaa::Params,
    pub taa: taa::Params,
    pub outline: outline::Params,
    pub motion_blur: motion_blur::Params,
    pub dof: dof::Params,
    pub god_rays: god_rays::Params,
    /// Sub-pixel offset of the projection, pixels: TAA sets it each frame (Halton (2, 3));
    /// 0 otherwise.
    #[serde(skip)]
    pub jitter: Vec2,
}

impl Default for FrameParams {
    fn default() -> FrameParams {
        FrameParams {
            toon: forward::Toon::Off,
            shadows: shadow::Params::default(),
            tonemap: tonemap::Params::default(),
            exposure: exposure::Params::default(),
            bloom: bloom::Params::default(),
            vignette: vignette::Params::default(),
            ssao: ssao::Params::default(),
            fxaa: fxaa::Params::default(),
            taa: taa::Params::default(),
            outline: outline::Params::default(),
            motion_blur: motion_blur::Params::default(),
            dof: dof::Params::default(),
            god_rays: god_rays::Params::default(),
            jitter: Vec2::ZERO,
        }
    }
}

/// What the CPU knows of the frame being recorded; every pass sees the same.
pub struct FrameInputs<'a> {
    pub view: &'a View,
    pub params: &'a FrameParams,
    /// The fitted frusta of the shadow casters, in caster order.
    pub casters: &'a [ShadowFrustum],
    /// Each draw's world transform this frame and in the previous frame (object motion).
    pub transforms: &'a [Mat4],
    pub previous_transforms: &'a [Mat4],
    /// The frame slot being recorded (which per-slot buffers are free to write).
    pub slot: usize,
    /// The frame's extent and its aspect ratio (width / height).
    pub extent: vk::Extent2D,
    pub aspect: f32,
    /// Seconds since the previous frame was submitted (0 for the first).
    pub dt: f32,
    /// Nothing moved since the previous frame (the camera, unjittered, and every draw's
    /// transform as they were, or no previous frame): the velocity target is 0 everywhere, and
    /// passes that only act on motion may record their still pipeline
    /// ([`post::PostPass::add_still`]).
    pub motionless: bool,
    /// The HDR image the `upload` pass writes instead of the forward pass (`Config::hdr_input`):
    /// RGBA, row-major from the top.
    pub hdr_input: Option<&'a [[f32; 4]]>,
}

/// Everything a pass records with.
pub struct Recording<'a> {
    pub device: &'a Device,
    pub cmd: vk::CommandBuffer,
    pub graph: &'a Graph,
    /// This pass's index in the graph (for its attachments' planned load/store ops).
    pub pass: usize,
    /// The slot's shared frame set (`FRAME_SET`: view, projection, their inverses, the previous
    /// frame's `clip_from_world`, jitter, time).
    pub frame_set: vk::DescriptorSet,
    pub scene: &'a GpuScene,
    pub inputs: &'a FrameInputs<'a>,
}

impl Recording<'_> {
    /// The rendering attachment of `target` in this pass (view, layout, planned load/store ops).
    pub fn attachment(
        &self,
        target: crate::graph::TargetId,
    ) -> vk::RenderingAttachmentInfo<'static> {
        self.graph.attachment(self.pass, target)
    }
}

/// A pass of the frame.
pub trait Pass {
    /// The name of the pass everywhere: timing label, debug label, JSON key.
    fn name(&self) -> &str;

    /// What the pass reads and writes, in GPU order within the pass.
    fn uses(&self) -> Vec<Use>;

    /// Points the pass's descriptors at the graph's images: after the graph allocates them and
    /// after each resize (the device is idle then).
    fn bind(&mut self, _device: &Device, _graph: &Graph) {}

    /// CPU work before recording: per-slot uniforms, the pipeline variant this frame's parameters
    /// ask for (created on first use and kept).
    fn prepare(
        &mut self,
        _device: &Device,
        _cache: &PipelineCache,
        _inputs: &FrameInputs,
    ) -> Result<()> {
        Ok(())
    }

    /// Records the pass; the graph has recorded its barriers.
    fn record(&self, recording: &Recording);

    fn destroy(self: Box<Self>, device: &Device);
}
