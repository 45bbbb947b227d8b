//! How a benchmark measures the frame: [`WARMUP_FRAMES`] thrown away, then frames with two in
//! flight timed by their timestamps and by the wall clock; and the scene features a run can
//! take out ([`Feature`], [`strip`]) to time what each costs against the same scene with it.
//! `avance bench`, `avance report speed` and the windowed bench measure through these.

use crate::error::Result;
use crate::frame::{Config, FrameParams, FrameStats, Renderer};
use crate::scene::{LightKind, Scene};
use crate::vk::Context;

/// What `--without` removes from a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Feature {
    NormalMaps,
    EmissiveTextures,
    BaseColorTextures,
    /// Alpha MASK materials become opaque.
    AlphaMask,
    /// Double-sided materials become single-sided (back faces culled).
    DoubleSided,
    /// Point and spot lights (directional lights stay).
    LocalLights,
}

/// Takes `feature` out of every material of `scene` (or, for local lights, out of its lights).
pub fn strip(scene: &mut Scene, feature: Feature) {
    for m in &mut scene.materials {
        match feature {
            Feature::NormalMaps => m.normal_texture = None,
            Feature::EmissiveTextures => m.emissive_texture = None,
            Feature::BaseColorTextures => m.base_color_texture = None,
            Feature::AlphaMask => m.alpha_cutoff = None,
            Feature::DoubleSided => m.double_sided = false,
            Feature::LocalLights => {}
        }
    }
    if feature == Feature::LocalLights {
        scene.lights.retain(|l| l.kind == LightKind::Directional);
    }
}

/// Frames rendered and discarded before a benchmark measures.
pub const WARMUP_FRAMES: usize = 5;

/// The stats of `frames` frames after [`WARMUP_FRAMES`], rendered with `config` and `params`,
/// and the wall-clock ms per measured frame (first submit to last completion, over
/// the frame count): with frames in flight it is the device's throughput, and it counts work
/// that timestamps miss (on lavapipe, compute dispatches run outside their timestamps).
pub fn measure_wall(
    context: &Context,
    scene: &Scene,
    config: Config,
    params: FrameParams,
    frames: usize,
) -> Result<(Vec<FrameStats>, f64)> {
    measure_wall_with(context, scene, config, params, frames, |_, _| {})
}

/// [`measure_wall`] with `before_frame(renderer, time)` called before each frame is rendered,
/// after the scene's animation at the frame's time (frame i at i/60 s): `avance bench
/// --camera-path` moves the camera there.
pub fn measure_wall_with(
    context: &Context,
    scene: &Scene,
    config: Config,
    params: FrameParams,
    frames: usize,
    mut before_frame: impl FnMut(&mut Renderer, f32),
) -> Result<(Vec<FrameStats>, f64)> {
    let device = &context.device;
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params = params;
    let result = (|| -> Result<(Vec<FrameStats>, f64)> {
        let mut stats = Vec::with_capacity(frames + WARMUP_FRAMES);
        // An animated scene plays at 60 frames per second of scene time, frame by frame.
        let mut frame = 0u32;
        let mut next = |renderer: &mut Renderer| {
            let time = frame as f32 / 60.0;
            renderer.animate(scene, time);
            before_frame(renderer, time);
            frame += 1;
            renderer.render(context)
        };
        for _ in 0..WARMUP_FRAMES {
            stats.extend(next(&mut renderer)?);
        }
        stats.extend(renderer.finish(device)?);
        let start = std::time::Instant::now();
        for _ in 0..frames {
            stats.extend(next(&mut renderer)?);
        }
        stats.extend(renderer.finish(device)?);
        let wall_ms = start.elapsed().as_secs_f64() * 1e3 / frames.max(1) as f64;
        Ok((stats.split_off(WARMUP_FRAMES), wall_ms))
    })();
    renderer.destroy(device)?;
    result
}
