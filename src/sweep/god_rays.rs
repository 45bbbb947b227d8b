//! `avance sweep god-rays`: the screen-space shafts against ray-marched single scattering.
//!
//! - **Reference**: every pixel's view ray through a homogeneous, optically thin medium (no
//!   extinction: the screen-space method has none) from the eye to the first surface (the BVH of
//!   the opaque triangles) or, for the sky, to the far side of the scene's bounds. `steps`
//!   stratified points along it (a fixed jitter per pixel), each lit when the BVH sees the sun
//!   from it; in-scattered radiance ∝ lit length × the Henyey–Greenstein phase (g = 0.76,
//!   forward scattering) of the angle between the ray and the sun.
//! - **Normalisation**: the methods share no physical scale (the chapter's exposure is an
//!   artistic constant), so both images are divided by their mean over the frame and compared in
//!   shape: the RMSE of the normalised images, and their correlation (Pearson, 1 = the same
//!   pattern up to scale).
//! - **GPU shafts**: the post chain's image with god rays minus the image without (green).

use glam::{Mat4, Vec3};

use crate::error::Result;
use crate::frame::{Config, FrameParams, Renderer};
use crate::passes::god_rays;
use crate::reference::bvh::{scene_triangles, Bvh};
use crate::scene::camera::View;
use crate::scene::Scene;
use crate::sweep::{isolated, passes_ms};
use crate::vk::Context;

/// Henyey–Greenstein's asymmetry for the reference's phase function.
pub const PHASE_G: f64 = 0.76;

/// A view from the side of the scene opposite the sun, looking at it over the scene: the sun
/// and the scene in the frame, the shafts through the scene towards the eye.
pub fn facing_the_sun(scene: &Scene, to_sun: Vec3, aspect: f32) -> View {
    let centre = (scene.bounds.min + scene.bounds.max) * 0.5;
    let extent = (scene.bounds.max - scene.bounds.min).length().max(1e-3);
    let flat = Vec3::new(to_sun.x, 0.0, to_sun.z).normalize_or(Vec3::Z);
    let eye = centre - flat * extent * 0.9 + Vec3::Y * extent * 0.15;
    let target = centre + to_sun * extent * 0.35;
    let camera = crate::scene::Camera {
        name: "facing the sun".into(),
        world_from_view: Mat4::look_at_rh(eye, target, Vec3::Y).inverse(),
        yfov: 60f32.to_radians(),
        aspect_ratio: None,
        ymag: None,
    };
    crate::scene::camera::fit(Some(&camera), &scene.bounds, aspect)
}

/// The sweep's view: the scene's own camera where the sun is ahead of it (within 60° of its
/// axis: a lesson scene framed on its shafts), else [`facing_the_sun`].
pub fn sweep_view(scene: &Scene, to_sun: Vec3, aspect: f32) -> View {
    if let Some(camera) = &scene.camera {
        let view = crate::scene::camera::fit(Some(camera), &scene.bounds, aspect);
        if god_rays::sun_on_screen(&view, to_sun).1 >= 1.0 {
            return view;
        }
    }
    facing_the_sun(scene, to_sun, aspect)
}

/// The reference's in-scattered radiance per pixel (row-major, arbitrary scale).
pub fn reference(
    scene: &Scene,
    view: &View,
    width: u32,
    height: u32,
    steps: u32,
    to_sun: Vec3,
) -> Vec<f32> {
    let bvh = Bvh::new(scene_triangles(scene));
    let world_from_clip = view.clip_from_world().inverse();
    let eye = view.position;
    let far = god_rays::march_far(view, &scene.bounds);
    let g = PHASE_G;
    let mut out = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let ndc = glam::Vec2::new(
                (x as f32 + 0.5) / width as f32 * 2.0 - 1.0,
                1.0 - (y as f32 + 0.5) / height as f32 * 2.0,
            );
            let p = world_from_clip.project_point3(ndc.extend(0.5));
            let dir = (p - eye).normalize();
            let end = bvh.closest(eye, dir, far).map_or(far, |h| h.t);
            // A fixed jitter per pixel (the golden ratio sequence over the pixel index).
            let jitter = ((f64::from(y * width + x) + 0.5) * 0.618_033_988_75).fract() as f32;
            let dt = end / steps as f32;
            let mut lit = 0.0f32;
            for k in 0..steps {
                let point = eye + dir * ((k as f32 + jitter) * dt);
                if !bvh.occluded(point, to_sun, 4.0 * far) {
                    lit += dt;
                }
            }
            let cos = f64::from(dir.dot(to_sun));
            let phase = (1.0 - g * g)
                / (4.0 * std::f64::consts::PI * (1.0 + g * g - 2.0 * g * cos).powf(1.5));
            out.push(lit * phase as f32);
        }
    }
    out
}

/// The GPU's shafts at `view` (god rays on minus off, green) and the median GPU ms of the
/// god-ray passes over `timed` frames.
pub fn shafts(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    view: &View,
    config: god_rays::Config,
    timed: usize,
) -> Result<(Vec<f32>, Option<f64>)> {
    let image =
        |on: bool, timed: usize| -> Result<(Vec<[f32; 4]>, Vec<crate::frame::FrameStats>)> {
            let config = Config {
                god_rays: on.then_some(config),
                ..isolated(base)
            };
            let mut renderer = Renderer::new(context, scene, config)?;
            renderer.params = *params;
            renderer.set_view(scene, *view);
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
            result
        };
    let (with, stats) = image(true, timed)?;
    let (without, _) = image(false, 0)?;
    let shafts = with
        .iter()
        .zip(&without)
        .map(|(a, b)| a[1] - b[1])
        .collect();
    Ok((shafts, passes_ms(&stats, &|n| n.starts_with("god_rays"))))
}

/// The mean-normalised image as grey sRGB8 RGB (value / (2 × mean), clamped: the mean at
/// mid-grey), for FLIP.
fn grey8(values: &[f32]) -> Vec<u8> {
    let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / values.len().max(1) as f64;
    values
        .iter()
        .flat_map(|&v| {
            let g = crate::color::to_unorm8(crate::color::srgb_encode(
                (f64::from(v) / (2.0 * mean.max(1e-12))).clamp(0.0, 1.0),
            ));
            [g, g, g]
        })
        .collect()
}

/// Mean FLIP of the two mean-normalised images (each value / (2 × its mean), as grey).
pub fn flip(reference: &[f32], test: &[f32], width: u32, height: u32) -> f64 {
    crate::reference::shadows::flip_mean(&grey8(reference), &grey8(test), width, height)
}

/// (RMSE of the mean-normalised images, Pearson correlation).
pub fn compare(reference: &[f32], test: &[f32]) -> (f64, f64) {
    let n = reference.len() as f64;
    let mean = |v: &[f32]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
    let (mr, mt) = (mean(reference), mean(test));
    let (sr, st) = (mr.max(1e-12), mt.max(1e-12));
    let mut squares = 0.0;
    let (mut cov, mut vr, mut vt) = (0.0, 0.0, 0.0);
    for (&r, &t) in reference.iter().zip(test) {
        let (r, t) = (f64::from(r), f64::from(t));
        squares += (r / sr - t / st).powi(2);
        cov += (r - mr) * (t - mt);
        vr += (r - mr).powi(2);
        vt += (t - mt).powi(2);
    }
    let correlation = match vr > 0.0 && vt > 0.0 {
        true => cov / (vr * vt).sqrt(),
        false => 0.0,
    };
    ((squares / n).sqrt(), correlation)
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct GodRaysRow {
    pub method: god_rays::Method,
    pub samples: u32,
    /// The march's resolution (the radial blur's is always half).
    pub resolution: god_rays::Resolution,
    pub gpu_ms: Option<f64>,
    /// RMSE of the mean-normalised images.
    pub rmse: f64,
    /// Mean FLIP of the mean-normalised images shown as grey (the mean at mid-grey).
    pub flip_mean: f64,
    pub correlation: f64,
    /// Lower RMSE and lower FLIP than no shafts at all (the sweep's `off`).
    pub beats_off: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct GodRaysSweep {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub steps: u32,
    /// The shafts' error with god rays off, against the same truth.
    pub off: super::OffError,
    pub rows: Vec<GodRaysRow>,
}

/// The reference of `steps` steps per ray, then the shafts of each of `configs`, in the view
/// of [`sweep_view`]; `progress(done, total)` after each.
pub fn sweep_god_rays(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    steps: u32,
    configs: &[god_rays::Config],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<GodRaysSweep> {
    let (to_sun, _) = god_rays::sun(scene)?;
    let aspect = base.width as f32 / base.height as f32;
    let view = sweep_view(scene, to_sun, aspect);
    let truth = reference(scene, &view, base.width, base.height, steps, to_sun);
    // God rays off: no shafts, an image of zeros (its mean-normalised RMSE is the truth's RMS
    // over its mean, ≥ 1; its grey image black).
    let zeros = vec![0.0; truth.len()];
    let off = super::OffError {
        rmse: compare(&truth, &zeros).0,
        flip_mean: flip(&truth, &zeros, base.width, base.height),
    };
    progress(1, configs.len() + 1);
    let mut rows = Vec::new();
    for &config in configs {
        let (image, gpu_ms) = shafts(context, scene, base, params, &view, config, 5)?;
        let (rmse, correlation) = compare(&truth, &image);
        let flip_mean = flip(&truth, &image, base.width, base.height);
        rows.push(GodRaysRow {
            method: config.method,
            samples: config.samples,
            resolution: config.resolution,
            gpu_ms,
            rmse,
            flip_mean,
            correlation,
            beats_off: super::beats_off(rmse, flip_mean, off),
        });
        progress(rows.len() + 1, configs.len() + 1);
    }
    Ok(GodRaysSweep {
        scene: scene.path.display().to_string(),
        width: base.width,
        height: base.height,
        steps,
        off,
        rows,
    })
}

/// The course's radial blur's sample counts `sweep god-rays` runs, one row each.
pub const DEFAULT_SAMPLES: [u32; 4] = [16, 32, 64, 128];
/// The march's steps per view ray `sweep god-rays` runs, at full and at half resolution.
pub const DEFAULT_MARCH_STEPS: [u32; 4] = [8, 16, 32, 64];

/// Every row `sweep god-rays` runs: the radial blur at each of DEFAULT_SAMPLES, then the march
/// at each of DEFAULT_MARCH_STEPS, full and half resolution.
pub fn default_configs() -> Vec<god_rays::Config> {
    let radial = DEFAULT_SAMPLES.map(|samples| god_rays::Config {
        samples,
        ..god_rays::Config::default_for(god_rays::Method::Radial)
    });
    let resolutions = [god_rays::Resolution::Full, god_rays::Resolution::Half];
    let march = resolutions
        .into_iter()
        .flat_map(|r| DEFAULT_MARCH_STEPS.map(|steps| god_rays::Config::march(steps, r)));
    radial.into_iter().chain(march).collect()
}

/// The pictures of `sweep god-rays --images`, by file name: the reference (`reference.png`, of
/// `steps` steps per ray), the course's radial blur at its defaults (`radial.png`) and the
/// march at its defaults (`march.png`), in the sweep's view at `base`'s size, each as grey of
/// its value over twice its mean.
pub fn pictures(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    steps: u32,
) -> Result<[(&'static str, image::GrayImage); 3]> {
    let (width, height) = (base.width, base.height);
    let (to_sun, _) = god_rays::sun(scene)?;
    let view = sweep_view(scene, to_sun, width as f32 / height as f32);
    let truth = reference(scene, &view, width, height, steps, to_sun);
    let method = |m: god_rays::Method| -> Result<Vec<f32>> {
        let config = god_rays::Config::default_for(m);
        Ok(shafts(context, scene, base, params, &view, config, 0)?.0)
    };
    let radial = method(god_rays::Method::Radial)?;
    let march = method(god_rays::Method::March)?;
    Ok([
        ("reference.png", grey_image(&truth, width, height)),
        ("radial.png", grey_image(&radial, width, height)),
        ("march.png", grey_image(&march, width, height)),
    ])
}

/// `values` as a grey picture of `width`×`height`: each over twice the mean (the mean at
/// mid-grey), clamped, linear.
pub fn grey_image(values: &[f32], width: u32, height: u32) -> image::GrayImage {
    let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / values.len() as f64;
    let pixels = values
        .iter()
        .map(|&v| ((f64::from(v) / (2.0 * mean.max(1e-12))).clamp(0.0, 1.0) * 255.0) as u8)
        .collect();
    image::GrayImage::from_raw(width, height, pixels).expect("one value per pixel")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_comparison_is_scale_free() {
        let a = [1.0f32, 2.0, 3.0, 4.0];
        let b = a.map(|x| 10.0 * x);
        let (rmse, corr) = compare(&a, &b);
        assert!(rmse < 1e-9 && (corr - 1.0).abs() < 1e-9);
        let c = [4.0f32, 3.0, 2.0, 1.0];
        assert!((compare(&a, &c).1 + 1.0).abs() < 1e-9);
    }
}
