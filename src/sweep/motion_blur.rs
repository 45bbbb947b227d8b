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
