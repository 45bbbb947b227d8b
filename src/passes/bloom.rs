//! Bloom, two ways (`--bloom course|mip`), each a short chain of [`PostPass`]es:
//!
//! - **mip** (the default): `bloom_down[0..N]` builds a half-resolution mip chain of the HDR
//!   image with the 13-tap filter (the first level with the Karis average, so that a firefly
//!   does not blink), `bloom_up[N−2..=0]` walks back up with a 3×3 tent, averaging the levels, and
//!   `bloom_composite` mixes the result in: (1 − intensity) · hdr + intensity · bloom. No
//!   threshold: every pixel scatters a little, as a lens does, and the mix keeps the energy.
//!   What it approximates: the mean of N Gaussians, σ_k = √(4^(k+1) − 3/2) pixels
//!   ([`crate::reference::bloom::mip_sigmas`] derives them from the filters' variances).
//! - **course**: the course's version. `bloom_bright` keeps the bright parts (soft-knee
//!   threshold) at half resolution, `bloom_blur_h` and `bloom_blur_v` blur them with a
//!   separable Gaussian, `bloom_composite` adds them: hdr + intensity · bloom. What it
//!   approximates: the bright pass convolved with a Gaussian of σ pixels.
//!
//! Fragment passes: on lavapipe a colour-attachment store is cheaper than a storage-image store,
//! and each pass is timed by its own timestamps (docs/frame-cost.md). When the tonemap is the only
//! reader of the composite (no vignette or fisheye after it, and `Config::keep_post` off), the
//! composite is folded into the tonemap (`tonemap_*bloom.frag.glsl`): one full-resolution pass
//! and image fewer, the same arithmetic.

use crate::error::{Error, Result};
use crate::gpu_types::{spec, BloomConstants, BLOOM_COURSE, BLOOM_MIP};
use crate::graph::{TargetDesc, TargetId, TargetSize, TargetTable};
use crate::passes::post::{self, Input, PostDesc, PostPass, Push};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

use ash::vk;

/// Levels of the mip chain: the sixth level's Gaussian has σ ≈ 64 px, a glow a twentieth of a
/// 1280-wide frame.
pub const DEFAULT_LEVELS: u32 = 6;
/// Share of the image the mip bloom redistributes.
pub const DEFAULT_MIP_INTENSITY: f32 = 0.05;
/// The course's additive intensity, threshold (linear HDR brightness) and knee.
pub const DEFAULT_COURSE_INTENSITY: f32 = 0.5;
pub const DEFAULT_THRESHOLD: f32 = 1.0;
pub const DEFAULT_KNEE: f32 = 0.5;
/// σ of the course's Gaussian, full-resolution pixels.
pub const DEFAULT_SIGMA: f32 = 8.0;
/// The largest σ the CLI takes, full-resolution pixels: a 4K frame's width / 8; the taps are
/// also capped at the half image's larger side, beyond which they re-read the clamped edge.
pub const MAX_SIGMA: f32 = 512.0;
/// The course's blur truncates its Gaussian at 3σ (0.27 % of the weight left out, renormalised).
const BLUR_RADIUS_SIGMAS: f32 = 3.0;
/// Format of the bloom's images: half floats, like the HDR target (every value clamped to
/// HDR_LIMIT, see include/post.glsl).
pub const BLOOM_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Bright pass, separable Gaussian at half resolution, additive composite.
    Course,
    /// Karis-averaged 13-tap down chain, tent up chain, energy-conserving mix.
    Mip,
}

/// Creation time: which chain, and how deep.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    pub method: Method,
    /// Mip levels (mip method).
    pub levels: u32,
}

/// Per frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    pub intensity: f32,
    /// The course's bright pass.
    pub threshold: f32,
    pub knee: f32,
    /// The course's Gaussian, full-resolution pixels.
    pub sigma: f32,
}

impl Params {
    /// The defaults of `method`.
    pub fn default_for(method: Method) -> Params {
        Params {
            intensity: match method {
                Method::Course => DEFAULT_COURSE_INTENSITY,
                Method::Mip => DEFAULT_MIP_INTENSITY,
            },
            threshold: DEFAULT_THRESHOLD,
            knee: DEFAULT_KNEE,
            sigma: DEFAULT_SIGMA,
        }
    }
}

impl Default for Params {
    fn default() -> Params {
        Params::default_for(Method::Mip)
    }
}

/// The bloom's targets: the mip chains (or the course's half-resolution pair) and the output.
#[derive(Clone, Copy, Debug)]
pub struct Targets {
    pub down: TargetId,
    pub up: TargetId,
    pub half: [TargetId; 2],
    pub output: TargetId,
}

/// Declares the bloom's targets for `config` (all of them; only the used ones are allocated).
pub fn declare(table: &mut TargetTable, config: Option<Config>) -> Targets {
    let levels = config.map_or(1, |c| c.levels.max(1));
    let half = |name: &str| TargetDesc::new(name, BLOOM_FORMAT).size(TargetSize::Divided(2));
    Targets {
        down: table.add(half("bloom_down").mips(levels)),
        up: table.add(half("bloom_up").mips(levels.saturating_sub(1).max(1))),
        half: [
            table.add(half("bloom_half[0]")),
            table.add(half("bloom_half[1]")),
        ],
        output: table.add(TargetDesc::new("bloom_out", BLOOM_FORMAT)),
    }
}

/// The mip levels a half-resolution chain of a `width`×`height` frame can have (down to 1×1).
pub fn max_levels(width: u32, height: u32) -> u32 {
    let largest = width.div_ceil(2).max(height.div_ceil(2)).max(1);
    32 - largest.leading_zeros()
}

pub fn check(config: &Config, width: u32, height: u32) -> Result<()> {
    let max = max_levels(width, height);
    if config.levels == 0 || config.levels > max {
        return Err(Error::InvalidArgument(format!(
            "--bloom-levels {}: a {width}×{height} frame's half-resolution chain has 1..={max} levels",
            config.levels
        )));
    }
    Ok(())
}

fn constants(c: BloomConstants) -> Push {
    Push::of(&c)
}

const PUSH: u32 = std::mem::size_of::<BloomConstants>() as u32;

/// The target whose mip 0 holds the finished bloom, which the composite reads.
pub fn result(config: Config, targets: Targets) -> TargetId {
    match (config.method, config.levels) {
        (Method::Course, _) => targets.half[0],
        (Method::Mip, 0 | 1) => targets.down,
        (Method::Mip, _) => targets.up,
    }
}

/// Makes the chain's passes, in GPU order, reading `hdr`; without `composite`, the last one
/// (`bloom_composite`) is left to the tonemap, which folds it in.
#[allow(clippy::too_many_arguments)]
pub fn passes(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    config: Config,
    targets: Targets,
    hdr: TargetId,
    composite: bool,
) -> Result<Vec<PostPass>> {
    let mut descs = match config.method {
        Method::Mip => mip_descs(config.levels.max(1), targets, hdr),
        Method::Course => course_descs(targets, hdr),
    };
    if !composite {
        descs.pop();
    }
    post::make_all(device, cache, frame_layout, table, descs)
}

fn mip_descs(levels: u32, t: Targets, hdr: TargetId) -> Vec<PostDesc<'static>> {
    let mut descs = Vec::new();
    for k in 0..levels {
        let source = match k {
            // Bilinear: each of the 13 taps is one filtered sample at a texel corner.
            0 => Input::filtered(hdr),
            _ => Input::filtered(t.down).mip(k - 1),
        };
        descs.push(PostDesc {
            name: format!("bloom_down[{k}]"),
            fragment: &shaders::BLOOM_DOWN_FRAG,
            specialization: Specialization::new().with(spec::BLOOM_SPEC_KARIS, u32::from(k == 0)),
            inputs: vec![source],
            output: t.down,
            output_mip: Some(k),
            push_bytes: 0,
            constants: Box::new(|_| Push::none()),
        });
    }
    for m in (0..levels.saturating_sub(1)).rev() {
        let coarser = match m + 2 == levels {
            true => Input::texels(t.down).mip(m + 1),
            false => Input::texels(t.up).mip(m + 1),
        };
        // Every level ends with weight 1/N: the coarser accumulation holds N − 1 − m of them.
        let weight = (levels - 1 - m) as f32 / (levels - m) as f32;
        descs.push(PostDesc {
            name: format!("bloom_up[{m}]"),
            fragment: &shaders::BLOOM_UP_FRAG,
            specialization: Specialization::new(),
            inputs: vec![coarser, Input::texels(t.down).mip(m)],
            output: t.up,
            output_mip: Some(m),
            push_bytes: PUSH,
            constants: Box::new(move |_| {
                constants(BloomConstants {
                    weight,
                    ..BloomConstants::default()
                })
            }),
        });
    }
    // Sampled bilinearly at each pixel's centre (`bilinear_upsample`).
    let bloom = match levels {
        1 => Input::filtered(t.down).mip(0),
        _ => Input::filtered(t.up).mip(0),
    };
    descs.push(composite(BLOOM_MIP, hdr, bloom, t.output));
    descs
}

fn composite(mode: u32, hdr: TargetId, bloom: Input, output: TargetId) -> PostDesc<'static> {
    PostDesc {
        name: "bloom_composite".into(),
        fragment: &shaders::BLOOM_COMPOSITE_FRAG,
        specialization: Specialization::new().with(spec::BLOOM_SPEC_COMPOSITE, mode),
        inputs: vec![Input::texels(hdr), bloom],
        output,
        output_mip: None,
        push_bytes: PUSH,
        constants: Box::new(|inputs| {
            constants(BloomConstants {
                weight: inputs.params.bloom.intensity,
                ..BloomConstants::default()
            })
        }),
    }
}

fn course_descs(t: Targets, hdr: TargetId) -> Vec<PostDesc<'static>> {
    let [a, b] = t.half;
    let blur = |name: &str, from: TargetId, to: TargetId, horizontal: bool| PostDesc {
        name: name.into(),
        fragment: &shaders::BLOOM_BLUR_FRAG,
        specialization: Specialization::new(),
        inputs: vec![Input::texels(from)],
        output: to,
        output_mip: None,
        push_bytes: PUSH,
        constants: Box::new(move |inputs| {
            // σ in half-resolution texels.
            let sigma = (inputs.params.bloom.sigma * 0.5).max(0.0);
            let half = inputs.extent.width.max(inputs.extent.height).div_ceil(2);
            let radius = (sigma * BLUR_RADIUS_SIGMAS).ceil().min(half as f32);
            constants(BloomConstants {
                sigma,
                radius: radius as i32,
                horizontal: i32::from(horizontal),
                ..BloomConstants::default()
            })
        }),
    };
    vec![
        PostDesc {
            name: "bloom_bright".into(),
            fragment: &shaders::BLOOM_BRIGHT_FRAG,
            specialization: Specialization::new(),
            inputs: vec![Input::filtered(hdr)],
            output: a,
            output_mip: None,
            push_bytes: PUSH,
            constants: Box::new(|inputs| {
                let p = &inputs.params.bloom;
                constants(BloomConstants {
                    threshold: p.threshold,
                    knee: p.knee,
                    ..BloomConstants::default()
                })
            }),
        },
        blur("bloom_blur_h", a, b, true),
        blur("bloom_blur_v", b, a, false),
        composite(BLOOM_COURSE, hdr, Input::filtered(a), t.output),
    ]
}
