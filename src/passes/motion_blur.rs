//! Motion blur (`--motion-blur SHUTTER`), McGuire et al. 2012, "A Reconstruction Filter for
//! Plausible Motion Blur": the velocity target (pixels moved since the previous frame) times the
//! shutter (the exposure as a fraction of the frame interval) is each pixel's blur during the
//! exposure, centred on the frame's time.
//!
//! 1. `motion_blur_tiles`: each K×K tile's largest blur (`--motion-blur-tile K`, default 20: the
//!    largest blur radius, longer ones clamped).
//! 2. `motion_blur_neighbours`: each tile's largest over its 3 × 3 tiles: every blur that can
//!    reach a pixel.
//! 3. `motion_blur`: the reconstruction, `--motion-blur-samples N` taps along the dominant blur,
//!    each foreground (in front of the centre or the same surface, by a soft depth compare over
//!    `soft_depth`: it counts where the centre lies on its trail) or background (behind: it
//!    counts where the centre's own motion uncovers it), weighted by the time it shows at the
//!    centre, spacing / (2 r); the centre's colour takes the rest of the exposure. McGuire's
//!    structure with exact-coverage weights instead of the paper's cones (which shortened a test
//!    edge's blur to 7 px where the sub-frame average spread 11). A pixel whose neighbourhood
//!    moves less than half a pixel is returned exactly: a still frame is unchanged.
//!
//! It runs on the scene's HDR image (after the outlines and TAA, before exposure and bloom), so
//! blurred highlights bloom as moving lights do. Reference: the average of sub-frame renders
//! over the exposure (`src/sweep/motion_blur.rs`).

use ash::vk;

use crate::error::Result;
use crate::gpu_types::{spec, MotionBlurConstants};
use crate::graph::{TargetDesc, TargetId, TargetSize, TargetTable};
use crate::passes::forward::{HDR_FORMAT, VELOCITY_FORMAT};
use crate::passes::post::{Input, PostDesc, PostPass, Push};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

/// Creation-time settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    /// Taps along the dominant blur.
    pub samples: u32,
    /// Tile edge K, pixels: the largest blur radius.
    pub tile: u32,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            samples: 15,
            tile: 20,
        }
    }
}

/// Per frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    /// The exposure as a fraction of the frame interval (0.5: a 180° shutter).
    pub shutter: f32,
    /// View-depth extent over which the foreground and background weights fade, world units.
    pub soft_depth: f32,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            shutter: 0.5,
            soft_depth: 0.1,
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Targets {
    pub tiles: TargetId,
    pub neighbours: TargetId,
    pub output: TargetId,
}

pub fn declare(table: &mut TargetTable, config: Option<Config>) -> Targets {
    let tile = config.map_or(Config::default().tile, |c| c.tile).max(1);
    Targets {
        tiles: table.add(
            TargetDesc::new("motion_blur_tiles", VELOCITY_FORMAT).size(TargetSize::Divided(tile)),
        ),
        neighbours: table.add(
            TargetDesc::new("motion_blur_neighbours", VELOCITY_FORMAT)
                .size(TargetSize::Divided(tile)),
        ),
        output: table.add(TargetDesc::new("motion_blur_out", HDR_FORMAT)),
    }
}

/// What the reconstruction reads besides its tiles.
#[derive(Clone, Copy, Debug)]
pub struct Sources {
    pub colour: TargetId,
    pub velocity: TargetId,
    pub depth: TargetId,
}

pub fn passes(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    config: Config,
    targets: Targets,
    sources: Sources,
) -> Result<Vec<PostPass>> {
    let tile = config.tile.max(1) as i32;
    let constants = move |inputs: &crate::passes::FrameInputs| {
        let p = &inputs.params.motion_blur;
        Push::of(&MotionBlurConstants {
            shutter: p.shutter,
            tile,
            soft_depth: p.soft_depth,
            pad0: 0.0,
        })
    };
    let size = std::mem::size_of::<MotionBlurConstants>() as u32;
    let descs = vec![
        PostDesc {
            name: "motion_blur_tiles".into(),
            fragment: &shaders::MOTION_BLUR_TILES_FRAG,
            specialization: Specialization::new(),
            inputs: vec![Input::texels(sources.velocity)],
            output: targets.tiles,
            output_mip: None,
            push_bytes: size,
            constants: Box::new(constants),
        },
        PostDesc {
            name: "motion_blur_neighbours".into(),
            fragment: &shaders::MOTION_BLUR_NEIGHBOURS_FRAG,
            specialization: Specialization::new(),
            inputs: vec![Input::texels(targets.tiles)],
            output: targets.neighbours,
            output_mip: None,
            push_bytes: 0,
            constants: Box::new(|_| Push::none()),
        },
        PostDesc {
            name: "motion_blur".into(),
            fragment: &shaders::MOTION_BLUR_FRAG,
            specialization: Specialization::new()
                .with(spec::MOTION_BLUR_SPEC_SAMPLES, config.samples),
            inputs: vec![
                Input::texels(sources.colour),
                Input::texels(sources.velocity),
                Input::texels(sources.depth),
                Input::texels(targets.neighbours),
            ],
            output: targets.output,
            output_mip: None,
            push_bytes: size,
            constants: Box::new(constants),
        },
    ];
    let made = crate::passes::post::make_all(device, cache, frame_layout, table, descs)?;
    with_still_pipelines(device, cache, table, config, made)
}

/// A motionless frame's velocity is 0: the tiles are 0 and the reconstruction returns every
/// pixel as it is (what the full passes compute there, without the K² velocity fetches of a
/// tile and the neighbourhood's), so their still pipelines write just that. On an error the
/// passes are destroyed.
fn with_still_pipelines(
    device: &Device,
    cache: &PipelineCache,
    table: &TargetTable,
    config: Config,
    mut made: Vec<PostPass>,
) -> Result<Vec<PostPass>> {
    let still = Specialization::new().with(spec::MOTION_BLUR_SPEC_STILL, 1);
    let reconstruction = still
        .clone()
        .with(spec::MOTION_BLUR_SPEC_SAMPLES, config.samples);
    let result = made[0]
        .add_still(device, cache, table, &still)
        .and_then(|()| made[2].add_still(device, cache, table, &reconstruction));
    match result {
        Ok(()) => Ok(made),
        Err(e) => {
            for pass in made {
                crate::passes::Pass::destroy(Box::new(pass), device);
            }
            Err(e)
        }
    }
}
