//! `avance sweep dof`: the depth-of-field gather against the lens it models, rendered as the
//! average of pinhole frames with the eye spread over the aperture.
//!
//! - **Reference**: `subframes` renders (a k × k stratified grid, jittered, mapped onto the
//!   aperture disc by Shirley and Chiu's concentric map), each with the eye moved by a lens
//!   offset d (view space, radius = `dof::Params::aperture`) and the image sheared by
//!   (P₀₀ d_x, P₁₁ d_y) / F in NDC so that the focus plane (view depth F) stays where it was:
//!   a point at depth z then moves by P · d · (1/F − 1/z), the thin lens's circle of confusion.
//!   The shadow maps stay fitted to the centre view. The HDR images are averaged.
//! - **Error**: as the motion blur sweep's (both through the frame's tone curve to sRGB8; RMSE of
//!   the display values and mean FLIP), over the whole image.

use glam::{Mat4, Vec2, Vec3};

use crate::error::{Error, Result};
use crate::frame::{Config, FrameParams, Renderer};
use crate::passes::dof;
use crate::scene::Scene;
use crate::sweep::motion_blur::error;
use crate::sweep::{isolated, passes_ms, HdrMean};
use crate::vk::Context;

/// Shirley and Chiu's concentric map of the unit square onto the unit disc (area-preserving).
pub fn concentric(u: f64, v: f64) -> (f64, f64) {
    let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let quarter = std::f64::consts::FRAC_PI_4;
    let (r, phi) = match a.abs() > b.abs() {
        true => (a, quarter * (b / a)),
        false => (b, 2.0 * quarter - quarter * (a / b)),
    };
    (r * phi.cos(), r * phi.sin())
}

/// The lens offsets of the reference: k × k = `count` (rounded up to a square) stratified points
/// on the unit disc, jittered by a fixed sequence (SplitMix64, seed 1).
pub fn lens_samples(count: u32) -> Vec<(f64, f64)> {
    let k = (f64::from(count)).sqrt().ceil() as u32;
    let mut state = 1u64;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..k * k)
        .map(|i| {
            let (x, y) = (i % k, i / k);
            concentric(
                (f64::from(x) + next()) / f64::from(k),
                (f64::from(y) + next()) / f64::from(k),
            )
        })
        .collect()
}

/// The reference: the mean HDR image over `subframes` lens positions.
pub fn reference(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    subframes: u32,
) -> Result<Vec<[f32; 4]>> {
    let mut renderer = Renderer::new(context, scene, isolated(base))?;
    renderer.params = *params;
    let centre = renderer.view;
    let lens = params.dof;
    let a = lens.aperture(centre.yfov);
    let (p00, p11) = (
        f64::from(centre.clip_from_view.x_axis.x),
        f64::from(centre.clip_from_view.y_axis.y),
    );
    let focus = f64::from(lens.focus_m);
    let (w, h) = (f64::from(base.width), f64::from(base.height));
    let mut run = || -> Result<Vec<[f32; 4]>> {
        let mut mean = HdrMean::default();
        let samples = lens_samples(subframes);
        for &(u, v) in &samples {
            let (dx, dy) = (a * u, a * v);
            let mut view = centre;
            view.view_from_world = Mat4::from_translation(-Vec3::new(dx as f32, dy as f32, 0.0))
                * centre.view_from_world;
            view.position = view.view_from_world.inverse().transform_point3(Vec3::ZERO);
            renderer.view = view;
            renderer.params.jitter = Vec2::new(
                (p00 * dx / focus * w * 0.5) as f32,
                (-p11 * dy / focus * h * 0.5) as f32,
            );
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

/// The frame with `config`'s depth of field (None: the pinhole frame): its HDR output and the
/// median GPU ms of the DOF passes (all `dof_*`, the half-resolution composite included) over
/// `timed` more frames.
pub fn focused(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    config: Option<dof::Config>,
    timed: usize,
) -> Result<(Vec<[f32; 4]>, Option<f64>)> {
    let mut renderer = Renderer::new(
        context,
        scene,
        Config {
            dof: config,
            ..isolated(base)
        },
    )?;
    renderer.params = *params;
    let mut run = || -> Result<(Vec<[f32; 4]>, Vec<crate::frame::FrameStats>)> {
        renderer.render(context)?;
        renderer.finish(&context.device)?;
        let image = renderer.read_post(&context.device)?;
        let mut stats = Vec::new();
        for _ in 0..timed {
            renderer.render(context)?;
            stats.extend(renderer.finish(&context.device)?);
        }
        Ok((image, stats))
    };
    let result = run();
    renderer.destroy(&context.device)?;
    let (image, stats) = result?;
    Ok((image, passes_ms(&stats, &|n| n.starts_with("dof_"))))
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct DofRow {
    /// None: the pinhole frame.
    pub samples: Option<u32>,
    pub resolution: Option<dof::Resolution>,
    pub gpu_ms: Option<f64>,
    pub rmse: f64,
    pub flip_mean: f64,
    /// Lower RMSE and lower FLIP than the first row, the effect off ([`super::beats_off`]).
    pub beats_off: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct DofSweep {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub lens: dof::Params,
    pub aperture: f64,
    pub subframes: u32,
    pub rows: Vec<DofRow>,
    /// The reference against one of more lens positions (the count rendered: a square), where
    /// asked (`--convergence`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub convergence: Option<Convergence>,
}

/// How far the reference has converged: its error against a reference of `subframes` lens
/// positions (more than its own). Small against the rows' errors, the rows measure the gather,
/// not the reference's noise.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Convergence {
    pub subframes: u32,
    pub rmse: f64,
    pub flip_mean: f64,
}

/// The pinhole frame, then every (samples, resolution) of `grid`, each against the
/// lens-sampled reference of `subframes` lens positions; `progress(done, total)` after each,
/// `images(name, hdr)` with the reference and each row's frame. With `convergence` (a number of
/// lens positions), the reference is also measured against one of that many.
#[allow(clippy::too_many_arguments)]
pub fn sweep_dof(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    (subframes, convergence): (u32, Option<u32>),
    grid: &[(u32, dof::Resolution)],
    progress: &mut dyn FnMut(usize, usize),
    images: &mut dyn FnMut(&str, &[[f32; 4]]),
) -> Result<DofSweep> {
    let total = grid.len() + 2 + usize::from(convergence.is_some());
    let truth = reference(context, scene, base, params, subframes)?;
    images("reference", &truth);
    let convergence = match convergence {
        Some(more) => {
            let finer = reference(context, scene, base, params, more)?;
            let (rmse, flip_mean) = error(params, &finer, &truth, base.width, base.height);
            Some(Convergence {
                subframes: lens_samples(more).len() as u32,
                rmse,
                flip_mean,
            })
        }
        None => None,
    };
    let done = 1 + usize::from(convergence.is_some());
    progress(done, total);
    let view = crate::scene::camera::fit(
        scene.camera.as_ref(),
        &scene.bounds,
        base.width as f32 / base.height as f32,
    );
    let mut rows = Vec::new();
    let settings = std::iter::once(None).chain(grid.iter().map(|&(samples, resolution)| {
        Some(dof::Config {
            samples,
            resolution,
            ..dof::Config::default()
        })
    }));
    for config in settings {
        let (image, gpu_ms) = focused(context, scene, base, params, config, 5)?;
        images(&image_name(config), &image);
        let (rmse, flip_mean) = error(params, &truth, &image, base.width, base.height);
        rows.push(DofRow {
            samples: config.map(|c| c.samples),
            resolution: config.map(|c| c.resolution),
            gpu_ms,
            rmse,
            flip_mean,
            beats_off: false,
        });
        progress(rows.len() + done, total);
    }
    mark_beats_off(&mut rows);
    Ok(DofSweep {
        scene: scene.path.display().to_string(),
        width: base.width,
        height: base.height,
        lens: params.dof,
        aperture: params.dof.aperture(view.yfov),
        subframes,
        rows,
        convergence,
    })
}

/// A row's picture name: `pinhole`, or `dof-SAMPLES-RESOLUTION`.
fn image_name(config: Option<dof::Config>) -> String {
    config.map_or("pinhole".to_string(), |c| {
        format!("dof-{}-{:?}", c.samples, c.resolution).to_lowercase()
    })
}

/// Each row's `beats_off` against the first row, the effect off.
fn mark_beats_off(rows: &mut [DofRow]) {
    let off = super::OffError {
        rmse: rows[0].rmse,
        flip_mean: rows[0].flip_mean,
    };
    for row in rows {
        row.beats_off = super::beats_off(row.rmse, row.flip_mean, off);
    }
}

/// The focal length of the lens `sweep dof` uses unless told otherwise, millimetres: a portrait
/// lens, wide open (a shallow depth of field).
pub const DEFAULT_FOCAL_MM: f32 = 85.0;
/// The default lens's f-number.
pub const DEFAULT_F_NUMBER: f32 = 1.4;
/// The nearest focus distance of the default lens, metres (the scene's centre may be nearer).
pub const MIN_FOCUS_M: f32 = 0.2;

/// The lens `sweep dof` uses unless told otherwise: [`DEFAULT_FOCAL_MM`] at
/// [`DEFAULT_F_NUMBER`], focused on the centre of the scene's bounds (at least [`MIN_FOCUS_M`]
/// away) in the view the renderer fits to `width`×`height`. An error for an orthographic
/// camera: the effect models a lens in front of a pinhole.
pub fn default_lens(scene: &Scene, width: u32, height: u32) -> Result<dof::Params> {
    let view = crate::scene::camera::fit(
        scene.camera.as_ref(),
        &scene.bounds,
        width as f32 / height as f32,
    );
    if view.ymag.is_some() {
        return Err(Error::Scene {
            path: scene.path.clone(),
            message: "the depth of field models a lens in front of a pinhole; the camera is \
                      orthographic"
                .into(),
        });
    }
    let centre = (scene.bounds.min + scene.bounds.max) * 0.5;
    let focus = -view.view_from_world.transform_point3(centre).z;
    Ok(dof::Params {
        focal_mm: DEFAULT_FOCAL_MM,
        f_number: DEFAULT_F_NUMBER,
        focus_m: focus.max(MIN_FOCUS_M),
    })
}

/// The rows `sweep dof` runs after the pinhole frame: (samples, resolution) for 8, 16, 32 and
/// 64 samples at full, then at half resolution.
pub fn default_grid() -> Vec<(u32, dof::Resolution)> {
    [dof::Resolution::Full, dof::Resolution::Half]
        .iter()
        .flat_map(|&r| [8, 16, 32, 64].map(move |s| (s, r)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The concentric map keeps points in the disc and spreads a grid evenly: the mean of 256
    /// stratified samples is near the centre and their mean squared radius near ½ (uniform).
    #[test]
    fn lens_samples_are_uniform_on_the_disc() {
        let s = lens_samples(256);
        assert_eq!(s.len(), 256);
        assert!(s.iter().all(|&(x, y)| x * x + y * y <= 1.0 + 1e-12));
        let (mx, my) = s.iter().fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
        assert!((mx / 256.0).abs() < 0.01 && (my / 256.0).abs() < 0.01);
        let r2 = s.iter().map(|&(x, y)| x * x + y * y).sum::<f64>() / 256.0;
        assert!((r2 - 0.5).abs() < 0.01, "{r2}");
    }
}
