//! `avance sweep motion-blur`: the reconstruction filter against the average of sub-frame
//! renders over the exposure.
//!
//! - **Motion**: a pose function of scene time (the file's animation, and for the default scene
//!   the sphere sliding and the camera turning). A blurred frame at time T is rendered after a
//!   frame at T − dt (its velocity is the motion over dt); the reference averages `subframes`
//!   sharp HDR renders at times spread evenly (stratified, centred) over the exposure
//!   [T − s·dt/2, T + s·dt/2] (s the shutter), which is what a film or sensor integrates.
//! - **Error**: both HDR images through the same CPU tone curve (the frame's operator and
//!   exposure) to sRGB8; RMSE of the display values (0…1) and mean FLIP, over the whole image.

use crate::error::Result;
use crate::frame::{Config, FrameParams, FrameStats, Renderer};
use crate::passes::motion_blur;
use crate::reference::shadows::{display_rgb8, flip_mean};
use crate::scene::Scene;
use crate::sweep::{isolated, passes_ms, HdrMean};
use crate::vk::Context;

/// Puts the renderer's scene in its state at a scene time.
pub type PoseFn<'a> = &'a dyn Fn(&mut Renderer, &Scene, f32);

/// The shared settings of a measurement.
pub struct Exposure {
    pub time: f32,
    pub dt: f32,
    pub shutter: f32,
}

/// Frames per second of the sweep's scene time (the velocity is the motion over 1/30 s).
pub const SWEEP_FPS: f32 = 30.0;
/// The scene time the sweep measures at, seconds (after a frame at 1 − 1/30 s).
const SWEEP_TIME: f32 = 1.0;
/// The sliding draw's speed, as a fraction of the scene's bounding-box diagonal per second.
const SLIDE_PER_SECOND: f32 = 0.9;
/// The camera's turn, pixels per second at a frame of TURN_HEIGHT pixels (8 px a frame at 30
/// fps), scaled with the height.
const TURN_PIXELS_PER_SECOND: f32 = 240.0;
const TURN_HEIGHT: f32 = 180.0;

/// The exposure `sweep motion-blur` measures: at 1 s, one frame at [`SWEEP_FPS`] after the
/// previous, the shutter open `shutter` of the frame interval.
pub fn sweep_exposure(shutter: f32) -> Exposure {
    Exposure {
        time: SWEEP_TIME,
        dt: 1.0 / SWEEP_FPS,
        shutter,
    }
}

/// The rows `sweep motion-blur` runs after the sharp frame: (samples, tile) for samples 5, 9,
/// 15, 31 and tiles 10, 20, 40 pixels.
pub fn default_grid() -> Vec<(u32, u32)> {
    [5, 9, 15, 31]
        .iter()
        .flat_map(|&s| [10, 20, 40].map(move |t| (s, t)))
        .collect()
}

/// The motion of `sweep motion-blur` at `width`×`height`, as a pose of scene time: an animated
/// scene plays its animation; another has its second draw ([`super::aa::moving_draw`]) slide
/// along x at 90 % of the scene's extent per second and its camera (fitted to the aspect) turn
/// 240 px per second at 180 px of height, as the height scales.
pub fn sweep_pose(scene: &Scene, width: u32, height: u32) -> impl Fn(&mut Renderer, &Scene, f32) {
    let aspect = width as f32 / height as f32;
    let start = crate::scene::camera::fit(scene.camera.as_ref(), &scene.bounds, aspect);
    let moving = super::aa::moving_draw(scene);
    let speed = SLIDE_PER_SECOND * (scene.bounds.max - scene.bounds.min).length();
    let turn = TURN_PIXELS_PER_SECOND * height as f32 / TURN_HEIGHT;
    move |r: &mut Renderer, scene: &Scene, t: f32| {
        if scene.animation.is_some() {
            r.animate(scene, t);
            return;
        }
        if let Some(i) = moving {
            let rest = scene.draws[i].world_from_object;
            let slide = glam::Mat4::from_translation(glam::Vec3::new(speed * t, 0.0, 0.0));
            r.set_draw_transform(i, slide * rest);
        }
        r.set_view(scene, super::aa::panned(&start, turn * t, height));
    }
}

/// The reference: the mean HDR image of `subframes` sharp renders over the exposure.
pub fn reference(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    exposure: &Exposure,
    subframes: u32,
    pose: PoseFn,
) -> Result<Vec<[f32; 4]>> {
    let mut renderer = Renderer::new(context, scene, isolated(base))?;
    renderer.params = *params;
    let mut run = || -> Result<Vec<[f32; 4]>> {
        let mut mean = HdrMean::default();
        let span = exposure.shutter * exposure.dt;
        for k in 0..subframes {
            let t = exposure.time - 0.5 * span + (k as f32 + 0.5) / subframes as f32 * span;
            pose(&mut renderer, scene, t);
            renderer.render(context)?;
            renderer.finish(&context.device)?;
            mean.add(&renderer.read_hdr(&context.device)?);
        }
        Ok(mean.mean())
    };
    let result = run();
    renderer.destroy(&context.device)?;
    result
}

/// One blurred frame (None: motion blur off, the sharp frame) at the exposure's time, after a
/// frame dt before it; its HDR output and the median GPU ms of the motion blur passes over
/// `timed` more renders of the same pair.
#[allow(clippy::too_many_arguments)]
pub fn blurred(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    exposure: &Exposure,
    config: Option<motion_blur::Config>,
    pose: PoseFn,
    timed: usize,
) -> Result<(Vec<[f32; 4]>, Option<f64>)> {
    let config = Config {
        motion_blur: config,
        ..isolated(base)
    };
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params = *params;
    renderer.params.motion_blur.shutter = exposure.shutter;
    let mut run = || -> Result<(Vec<[f32; 4]>, Vec<FrameStats>)> {
        let mut stats = Vec::new();
        let mut image = Vec::new();
        for round in 0..=timed {
            for t in [exposure.time - exposure.dt, exposure.time] {
                pose(&mut renderer, scene, t);
                renderer.render(context)?;
                let finished = renderer.finish(&context.device)?;
                if round > 0 && t == exposure.time {
                    stats.extend(finished);
                }
            }
            if round == 0 {
                image = renderer.read_post(&context.device)?;
            }
        }
        Ok((image, stats))
    };
    let result = run();
    renderer.destroy(&context.device)?;
    let (image, stats) = result?;
    Ok((image, passes_ms(&stats, &|n| n.starts_with("motion_blur"))))
}

/// RMSE of the display values and mean FLIP of `test` against `reference` (HDR, same size),
/// both through `params`' tone curve.
pub fn error(
    params: &FrameParams,
    reference: &[[f32; 4]],
    test: &[[f32; 4]],
    width: u32,
    height: u32,
) -> (f64, f64) {
    let t = params.tonemap;
    let a = display_rgb8(reference, t.operator, t.exposure_ev);
    let b = display_rgb8(test, t.operator, t.exposure_ev);
    let sum: f64 = a
        .iter()
        .zip(&b)
        .map(|(&x, &y)| (f64::from(x) - f64::from(y)).powi(2))
        .sum();
    let rmse = (sum / a.len() as f64).sqrt() / 255.0;
    (rmse, flip_mean(&a, &b, width, height))
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct MotionBlurRow {
    /// None: motion blur off (the sharp frame).
    pub samples: Option<u32>,
    pub tile: Option<u32>,
    pub gpu_ms: Option<f64>,
    pub rmse: f64,
    pub flip_mean: f64,
    /// Lower RMSE and lower FLIP than the first row, the effect off ([`super::beats_off`]).
    pub beats_off: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct MotionBlurSweep {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub time: f32,
    pub dt: f32,
    pub shutter: f32,
    pub subframes: u32,
    pub rows: Vec<MotionBlurRow>,
}

/// The sharp frame, then every (samples, tile) of the grid.
#[allow(clippy::too_many_arguments)]
pub fn sweep_motion_blur(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    exposure: &Exposure,
    subframes: u32,
    grid: &[(u32, u32)],
    pose: PoseFn,
    progress: &mut dyn FnMut(usize, usize),
    images: &mut dyn FnMut(&str, &[[f32; 4]]),
) -> Result<MotionBlurSweep> {
    let total = grid.len() + 2;
    let truth = reference(context, scene, base, params, exposure, subframes, pose)?;
    images("reference", &truth);
    progress(1, total);
    let mut rows = Vec::new();
    let settings = std::iter::once(None).chain(
        grid.iter()
            .map(|&(samples, tile)| Some(motion_blur::Config { samples, tile })),
    );
    for config in settings {
        let (image, gpu_ms) = blurred(context, scene, base, params, exposure, config, pose, 5)?;
        let name = config.map_or("sharp".to_string(), |c| {
            format!("motion-blur-{}-{}", c.samples, c.tile)
        });
        images(&name, &image);
        let (rmse, flip_mean) = error(params, &truth, &image, base.width, base.height);
        rows.push(MotionBlurRow {
            samples: config.map(|c| c.samples),
            tile: config.map(|c| c.tile),
            gpu_ms,
            rmse,
            flip_mean,
            beats_off: false,
        });
        progress(rows.len() + 1, total);
    }
    // The first row is the effect off.
    let off = super::OffError {
        rmse: rows[0].rmse,
        flip_mean: rows[0].flip_mean,
    };
    for row in &mut rows {
        row.beats_off = super::beats_off(row.rmse, row.flip_mean, off);
    }
    Ok(MotionBlurSweep {
        scene: scene.path.display().to_string(),
        width: base.width,
        height: base.height,
        time: exposure.time,
        dt: exposure.dt,
        shutter: exposure.shutter,
        subframes,
        rows,
    })
}
