//! Temporal anti-aliasing (`taa.frag.glsl`). Each frame's projection is moved by a sub-pixel
//! offset from the Halton (2, 3) sequence ([`jitter`]), and this pass, right after the forward
//! pass (and the MSAA resolve, for `--aa msaa-taa`), blends the jittered frame into a history
//! reprojected by the velocity target: over frames every pixel integrates its footprint, which
//! is what a supersampled image does in one frame.
//!
//! - **Targets**: `taa_history`, a history pair (RGBA16F: colour and the pixel's linear depth,
//!   for the disocclusion test), and `taa_out`, the resolved image the post chain reads instead
//!   of `hdr`. The pass writes both at once (two colour attachments).
//! - **Rejection**: history off screen, at another depth (disocclusion) or invalid (the first
//!   frame, a resize, [`crate::frame::Renderer::cut`]) is dropped; the rest is held to the
//!   neighbourhood (clamp or variance clip, [`Clip`]).
//! - **Still frames**: while the camera, every draw and every setting stay as they were (only
//!   the jitter moves), the current frame's weight keeps falling as 1/n up to
//!   [`Params::still_samples`] and neither rejection applies, so the history converges to the
//!   mean of the jitter positions ([`next_samples`]). With the moving average alone a sub-pixel
//!   wire's pixels move by `blend` × its contrast every frame, and its jittered depth reads as a
//!   disocclusion where it is in one sample and not the next (`sweep aa` on `lesson-aa`: a
//!   flicker of 1.14 codes, 0.076 now).
//! - **Descriptor sets**: the history pair swaps every frame, so the pass keeps one set per
//!   parity and records with the one whose history input is the previous frame's image.
//! - **Kernels**: a fragment shader writing two colour attachments, or `taa.comp.glsl`, which
//!   reads each tile's neighbourhood once into shared memory and stores both outputs
//!   ([`crate::passes::tile`]); the same inputs, constants and results.

use std::cell::Cell;

use ash::vk;
use glam::Vec2;

use crate::error::Result;
use crate::gpu_types::{
    binding, spec, TaaConstants, TAA_BILINEAR, TAA_BOX, TAA_CATMULL_ROM, TAA_CLAMP, TAA_CROSS,
    TAA_VARIANCE,
};
use crate::graph::{Graph, TargetDesc, TargetId, Use};
use crate::passes::forward::HDR_FORMAT;
use crate::passes::fullscreen::{Bound, Fullscreen, InputKind};
use crate::passes::tile::{Kernel, Program, Shape as TileShape, TileKernel};
use crate::passes::{FrameInputs, FrameParams, Pass, Recording};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

/// How the history is held to the current frame's 3×3 neighbourhood (YCoCg).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Clip {
    /// Clamp to the neighbourhood's min/max box.
    Clamp,
    /// Clip towards the centre of the min/max box narrowed to mean ± gamma σ (tighter: less
    /// ghosting, a little more flicker).
    Variance,
}

/// How the history is read at the reprojected position.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum History {
    /// One bilinear tap: blurs the history a little every frame under sub-pixel motion.
    Bilinear,
    /// A Catmull-Rom filter in 5 bilinear taps: sharp, 4 more texel fetches.
    CatmullRom,
}

/// Which neighbours bound the history's colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Neighbourhood {
    /// The pixel and its 4 edge neighbours.
    Cross,
    /// The 3×3 block.
    Box,
}

/// Creation-time settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    pub clip: Clip,
    pub history: History,
    /// The cross by default: the neighbourhood acts only in motion (a still view keeps its
    /// history whole), and there the cross ghosts less and costs 4 fetches fewer (`sweep aa`,
    /// 320×180: ghosting 0.0276 against 0.0335 on the default scene and 0.116 against 0.126 on
    /// the AA lesson, pan 0.0158 against 0.0161 and 0.0376 against 0.0372; along the tunnel's
    /// camera path at 1280×720, 12.1 against 13.5 copies).
    pub neighbourhood: Neighbourhood,
    /// Jitter positions before the sequence repeats (Halton (2, 3), indices 1…n). 8 by default:
    /// with a blend of 0.1 the history weighs about the last 10–20 frames, which a cycle of 8
    /// fills evenly and one of 16 does not (`sweep aa`, 320×180: edge RMSE 0.052 against 0.059,
    /// and less flicker, ghosting and pan blur).
    pub jitter_count: u32,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            clip: Clip::Variance,
            history: History::CatmullRom,
            neighbourhood: Neighbourhood::Cross,
            jitter_count: 8,
        }
    }
}

/// Per-frame settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    /// The current frame's weight (exponential moving average; 0.1 ≈ the last 10 frames).
    pub blend: f32,
    /// Variance clip: the box is mean ± gamma σ.
    pub clip_gamma: f32,
    /// Relative change of linear depth past which the history is another surface.
    pub depth_tolerance: f32,
    /// Frames a still view accumulates with equal weights ([`next_samples`]): while nothing
    /// but the jitter changes, the current frame's weight falls from `blend` to 1 / this, so
    /// the history converges to the mean of the jitter positions instead of moving with each
    /// one (at most `1 / blend`: the moving average alone). 64, eight cycles of the default
    /// jitter: `sweep aa` on `lesson-aa` after 512 still frames, 32 / 64 / 128 / 256 give a
    /// flicker of 0.091 / 0.045 / 0.023 / 0.011 codes and FLIP 0.0121 / 0.0125 / 0.0135 / 0.0138
    /// (the RGBA16F history rounds each ever smaller step).
    pub still_samples: f32,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            blend: 0.1,
            clip_gamma: 1.0,
            depth_tolerance: 0.05,
            still_samples: 64.0,
        }
    }
}

/// The frames the history stands for after this one, from `samples` before it: 1 where there
/// is no history; one more each frame up to `1 / blend` (the moving average's length, reached
/// after a reset by equal weights rather than by the first frame's weight decaying), and up to
/// `still_samples` while the frame is `still` (the camera, every draw and every setting as in
/// the last frame: the true image is the same, only the jitter moved). The current frame's
/// weight is 1 / the result.
pub fn next_samples(samples: f32, history_valid: bool, still: bool, params: &Params) -> f32 {
    if !history_valid {
        return 1.0;
    }
    let moving = 1.0 / params.blend;
    let cap = if still {
        params.still_samples.max(moving)
    } else {
        moving
    };
    (samples + 1.0).min(cap)
}

/// Frames a still with TAA renders before it is written: the history is then the mean of 32
/// jittered frames with equal weights ([`next_samples`]), four cycles of the default 8 jitters.
pub const SETTLE_FRAMES: u32 = 32;

/// The radical inverse of `index` in `base` (the Halton sequence's coordinate).
pub fn halton(mut index: u32, base: u32) -> f32 {
    let mut result = 0.0f64;
    let mut scale = 1.0f64 / f64::from(base);
    while index > 0 {
        result += scale * f64::from(index % base);
        index /= base;
        scale /= f64::from(base);
    }
    result as f32
}

/// The sub-pixel offset of frame `frame` (pixels, in [−½, ½)²): Halton (2, 3) point
/// 1 + frame mod `count` (index 0 is the origin, a corner of every stratum), centred.
pub fn jitter(frame: u64, count: u32) -> Vec2 {
    let index = (frame % u64::from(count.max(1))) as u32 + 1;
    Vec2::new(halton(index, 2) - 0.5, halton(index, 3) - 0.5)
}

/// How far the jitter reaches with `samples` MSAA samples: a pixel's full width alone, 1/√n of
/// it with n samples. MSAA's samples already spread over the pixel (4×: one per quadrant), so a
/// full-pixel jitter on top would integrate the pixel's box twice (a tent two pixels wide: a
/// blurrier image than the supersampled reference; `sweep aa` at 320×180: edge RMSE 0.081 and a
/// flicker of 0.23 codes unscaled, 0.064 and 0.077 scaled, TAA alone 0.052); scaled, each sample
/// sweeps its own share of the pixel.
pub fn jitter_scale(samples: u32) -> f32 {
    1.0 / (samples.max(1) as f32).sqrt()
}

/// The pass's targets.
#[derive(Clone, Copy, Debug)]
pub struct Targets {
    pub history: TargetId,
    pub output: TargetId,
}

pub fn declare(table: &mut crate::graph::TargetTable) -> Targets {
    Targets {
        history: table.add(TargetDesc::new("taa_history", HDR_FORMAT).history()),
        output: table.add(TargetDesc::new("taa_out", HDR_FORMAT)),
    }
}

/// What the pass reads: the jittered frame, its velocity and depth (single-sample).
#[derive(Clone, Copy, Debug)]
pub struct Inputs {
    pub hdr: TargetId,
    pub velocity: TargetId,
    pub depth: TargetId,
}

/// The inputs' kinds, in binding order: current, velocity, depth, history.
const INPUTS: [InputKind; 4] = [
    InputKind::Texels,
    InputKind::Texels,
    InputKind::Texels,
    InputKind::Filtered,
];

pub struct TaaPass {
    shape: Program,
    inputs: Inputs,
    targets: Targets,
    /// The history image each set reads, so that a frame picks the set of its parity.
    history_views: [vk::ImageView; 2],
    /// The fragment kernel's pipeline for a still frame with a valid history (`taa_still`
    /// alone: two fetches); null for the compute kernel.
    still_pipeline: vk::Pipeline,
    /// The last frame's settings (the jitter zeroed), and whether this frame is motionless
    /// ([`FrameInputs::motionless`]) with the same settings ([`next_samples`]).
    last_params: Option<FrameParams>,
    still: bool,
    /// The frames the history stands for ([`next_samples`]), counted as frames are recorded.
    samples: Cell<f32>,
}

impl TaaPass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        (config, kernel): (Config, Kernel),
        inputs: Inputs,
        targets: Targets,
    ) -> Result<TaaPass> {
        let specialization = specialization(config);
        let push_bytes = std::mem::size_of::<TaaConstants>() as u32;
        let mut still_pipeline = vk::Pipeline::null();
        let shape = match kernel {
            Kernel::Fragment => {
                let (fullscreen, [pipeline, still]) =
                    fragment(device, cache, frame_layout, &specialization)?;
                still_pipeline = still;
                Program::Fragment {
                    fullscreen,
                    pipeline,
                }
            }
            Kernel::Compute => {
                let shape = TileShape {
                    inputs: &INPUTS,
                    outputs: 2,
                    sets: 2,
                    push_bytes,
                };
                let tile = TileKernel::new(
                    device,
                    cache,
                    "taa",
                    frame_layout,
                    (&shaders::TAA_COMP, shape),
                    &specialization,
                )?;
                Program::Compute(tile)
            }
        };
        Ok(TaaPass {
            shape,
            inputs,
            targets,
            history_views: [vk::ImageView::null(); 2],
            still_pipeline,
            last_params: None,
            still: false,
            samples: Cell::new(0.0),
        })
    }
}

/// The kernels' specialization constants from the configuration.
fn specialization(config: Config) -> Specialization {
    let clip = match config.clip {
        Clip::Clamp => TAA_CLAMP,
        Clip::Variance => TAA_VARIANCE,
    };
    let history = match config.history {
        History::Bilinear => TAA_BILINEAR,
        History::CatmullRom => TAA_CATMULL_ROM,
    };
    let neighbourhood = match config.neighbourhood {
        Neighbourhood::Cross => TAA_CROSS,
        Neighbourhood::Box => TAA_BOX,
    };
    Specialization::new()
        .with(spec::TAA_SPEC_CLIP, clip)
        .with(spec::TAA_SPEC_HISTORY, history)
        .with(spec::TAA_SPEC_NEIGHBOURHOOD, neighbourhood)
}

/// The fragment kernel: its fullscreen shape (two sets) and pipelines (two attachments): the
/// full resolve and the still frame's.
fn fragment(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    specialization: &Specialization,
) -> Result<(Fullscreen, [vk::Pipeline; 2])> {
    let bindings: Vec<(u32, InputKind)> = INPUTS
        .iter()
        .enumerate()
        .map(|(i, &kind)| (binding::POST_BINDING_SOURCE + i as u32, kind))
        .collect();
    let fullscreen = Fullscreen::with_sets(
        device,
        "taa",
        frame_layout,
        &shaders::TAA_FRAG,
        binding::POST_SET,
        &bindings,
        std::mem::size_of::<TaaConstants>() as u32,
        2,
    )?;
    let formats = [HDR_FORMAT, HDR_FORMAT];
    let still = specialization.clone().with(spec::TAA_SPEC_STILL, 1);
    let full = fullscreen.pipeline_formats(device, cache, "taa", &formats, specialization);
    let still = fullscreen.pipeline_formats(device, cache, "taa_still", &formats, &still);
    match (full, still) {
        (Ok(full), Ok(still)) => Ok((fullscreen, [full, still])),
        (full, still) => {
            for pipeline in [full.as_ref().ok(), still.as_ref().ok()]
                .into_iter()
                .flatten()
            {
                // SAFETY: the pipeline was never used.
                unsafe { device.raw.destroy_pipeline(*pipeline, None) };
            }
            fullscreen.destroy(device);
            Err(full.and(still).unwrap_err())
        }
    }
}

impl Pass for TaaPass {
    fn name(&self) -> &str {
        "taa"
    }

    fn uses(&self) -> Vec<Use> {
        let (read, write) = self.shape.accesses();
        let read = |t| Use::read(t, read);
        vec![
            read(self.inputs.hdr),
            read(self.inputs.velocity),
            read(self.inputs.depth),
            read(self.targets.history).previous(),
            Use::write(self.targets.output, write),
            Use::write(self.targets.history, write),
        ]
    }

    fn bind(&mut self, device: &Device, graph: &Graph) {
        // One set reads the image the next frame calls previous, the other the one after.
        let pair = [
            graph.previous(self.targets.history).view,
            graph.image(self.targets.history).view,
        ];
        for (set, &history) in pair.iter().enumerate() {
            let views = [
                graph.image(self.inputs.hdr).view,
                graph.image(self.inputs.velocity).view,
                graph.image(self.inputs.depth).view,
                history,
            ];
            match &self.shape {
                Program::Fragment { fullscreen, .. } => {
                    fullscreen.bind_set(device, set, &views.map(Bound::View));
                }
                // The set that reads one image of the pair writes the other.
                Program::Compute(tile) => {
                    let output = graph.image(self.targets.output).view;
                    tile.bind(device, set, &views, &[output, pair[1 - set]]);
                }
            }
        }
        self.history_views = pair;
    }

    fn prepare(&mut self, _: &Device, _: &PipelineCache, inputs: &FrameInputs) -> Result<()> {
        let mut params = *inputs.params;
        params.jitter = Vec2::ZERO;
        // Nothing moved (the renderer's test) and no setting changed. (After a cut or a resize
        // the renderer has no previous camera and calls the frame motionless, but the history
        // is not valid then, which restarts it whatever this says.)
        self.still = inputs.motionless && self.last_params.as_ref() == Some(&params);
        self.last_params = Some(params);
        Ok(())
    }

    fn record(&self, r: &Recording) {
        let previous = r.graph.previous(self.targets.history).view;
        let set = usize::from(self.history_views[0] != previous);
        let p = &r.inputs.params.taa;
        // A still-frame weight no lower than the moving average's: the classic resolve alone.
        let still = self.still && p.still_samples * p.blend > 1.0;
        let samples = next_samples(self.samples.get(), r.graph.history_valid(), still, p);
        self.samples.set(samples);
        let constants = TaaConstants {
            blend: 1.0 / samples,
            clip_gamma: p.clip_gamma,
            depth_tolerance: p.depth_tolerance,
            history_valid: u32::from(r.graph.history_valid()),
            still: u32::from(still),
        };
        let constants = crate::vk::buffer::as_bytes(std::slice::from_ref(&constants));
        let (fullscreen, pipeline) = match &self.shape {
            Program::Fragment {
                fullscreen,
                pipeline,
            } => match still && r.graph.history_valid() {
                true => (fullscreen, self.still_pipeline),
                false => (fullscreen, *pipeline),
            },
            Program::Compute(tile) => {
                let frame = (r.frame_set, set);
                tile.record(r.device, r.cmd, frame, r.graph.extent(), constants);
                return;
            }
        };
        // SAFETY: `cmd` is recording; set FRAME_SET of the layout is the frame's set layout.
        unsafe {
            r.device.raw.cmd_bind_descriptor_sets(
                r.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                fullscreen.layout,
                binding::FRAME_SET,
                &[r.frame_set],
                &[],
            )
        };
        let attachments = [
            r.attachment(self.targets.output),
            r.attachment(self.targets.history),
        ];
        fullscreen.record_set(
            r.device,
            r.cmd,
            pipeline,
            set,
            &attachments,
            r.graph.extent(),
            constants,
        );
    }

    fn destroy(self: Box<Self>, device: &Device) {
        if self.still_pipeline != vk::Pipeline::null() {
            // SAFETY: the device is idle.
            unsafe { device.raw.destroy_pipeline(self.still_pipeline, None) };
        }
        self.shape.destroy(device);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// After a reset the weights are equal up to the moving average's length; a still frame
    /// goes on to `still_samples`; the first frame that is not still is back to the moving
    /// average; an invalid history starts over.
    #[test]
    fn the_history_counts_its_frames() {
        let p = Params::default();
        let mut n = next_samples(40.0, false, true, &p);
        assert_eq!(n, 1.0);
        for expected in 2..=10 {
            n = next_samples(n, true, false, &p);
            assert_eq!(n, expected as f32);
        }
        assert_eq!(next_samples(n, true, false, &p), 10.0);
        for _ in 0..100 {
            n = next_samples(n, true, true, &p);
        }
        assert_eq!(n, p.still_samples);
        assert_eq!(next_samples(n, true, false, &p), 10.0);
    }

    #[test]
    fn halton_is_the_radical_inverse() {
        assert_eq!(halton(1, 2), 0.5);
        assert_eq!(halton(2, 2), 0.25);
        assert_eq!(halton(3, 2), 0.75);
        assert!((halton(1, 3) - 1.0 / 3.0).abs() < 1e-7);
        assert!((halton(5, 3) - 7.0 / 9.0).abs() < 1e-7);
    }

    /// 16 jitters lie in the pixel, fill each quarter of x exactly (base 2), each quarter of y
    /// to within one (base 3), and average near the pixel's centre.
    #[test]
    fn sixteen_jitters_spread_over_the_pixel() {
        let (mut xs, mut ys) = ([0u32; 4], [0u32; 4]);
        let mut sum = Vec2::ZERO;
        for frame in 0..16 {
            let j = jitter(frame, 16);
            assert!(j.x >= -0.5 && j.x < 0.5 && j.y >= -0.5 && j.y < 0.5, "{j}");
            xs[((j.x + 0.5) * 4.0) as usize] += 1;
            ys[((j.y + 0.5) * 4.0) as usize] += 1;
            sum += j;
        }
        assert_eq!(xs, [4; 4]);
        assert!(ys.iter().all(|&c| (3..=5).contains(&c)), "{ys:?}");
        assert!((sum / 16.0).length() < 0.07, "{}", sum / 16.0);
        assert_eq!(jitter(3, 16), jitter(19, 16));
    }
}
