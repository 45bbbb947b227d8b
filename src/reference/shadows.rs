//! Ray-traced visibility of the key directional light for the pixels the GPU shaded, and the
//! classification of its shadow map against it.
//!
//! The GPU's analysis outputs give each pixel's world position, normal and shadow-map
//! visibility. A pixel is a **receiver** when something is drawn there and its normal faces the
//! light (n·l > 0; faces turned away are dark whatever the map says). For each receiver one ray
//! goes from the surface towards the light through the BVH: **acne** is truth lit but the map
//! shadowed (visibility < ½), **leak** (peter panning, light bleeding) is truth shadowed but the
//! map lit.

use glam::Vec3;

use crate::color::tonemap::{display_rgb, Operator, DEFAULT_REINHARD_WHITE};
use crate::frame::Analysis;
use crate::reference::bvh::Bvh;

/// The ray starts this far off the surface, as a fraction of the scene's bounding radius, so it
/// does not hit its own triangle: 1e-4 of the radius is ~10× below one texel of a 1024² map
/// covering the scene, so it hides no contact shadow a shadow map could show.
pub const RAY_OFFSET_FRACTION: f32 = 1e-4;
/// Map visibility below this counts as "shadowed" (PCF returns fractions).
pub const SHADOWED_BELOW: f32 = 0.5;

/// Per pixel: None when not a receiver, else whether the light truly reaches it.
pub fn truth_visibility(
    bvh: &Bvh,
    analysis: &Analysis,
    to_light: Vec3,
    scene_radius: f32,
) -> Vec<Option<bool>> {
    let to_light = to_light.normalize();
    let offset = scene_radius * RAY_OFFSET_FRACTION;
    let trace = |i: usize| -> Option<bool> {
        let p = analysis.position[i];
        let n = Vec3::from_slice(&analysis.normal_visibility[i][..3]);
        if p[3] <= 0.0 || n.dot(to_light) <= 0.0 {
            return None;
        }
        let origin = Vec3::new(p[0], p[1], p[2]) + n.normalize_or_zero() * offset;
        Some(!bvh.occluded(origin, to_light, f32::INFINITY))
    };
    let count = analysis.position.len();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(8);
    let chunk = count.div_ceil(threads).max(1);
    let mut result = vec![None; count];
    std::thread::scope(|scope| {
        for (part, out) in result.chunks_mut(chunk).enumerate() {
            let trace = &trace;
            scope.spawn(move || {
                for (k, slot) in out.iter_mut().enumerate() {
                    *slot = trace(part * chunk + k);
                }
            });
        }
    });
    result
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Classification {
    pub receivers: usize,
    pub acne: usize,
    pub leak: usize,
    /// Receivers the ray finds in shadow.
    pub truly_shadowed: usize,
}

impl Classification {
    fn percent(&self, count: usize) -> f64 {
        if self.receivers == 0 {
            0.0
        } else {
            100.0 * count as f64 / self.receivers as f64
        }
    }

    pub fn acne_pct(&self) -> f64 {
        self.percent(self.acne)
    }

    pub fn leak_pct(&self) -> f64 {
        self.percent(self.leak)
    }

    pub fn misclassified_pct(&self) -> f64 {
        self.percent(self.acne + self.leak)
    }
}

pub fn classify(truth: &[Option<bool>], analysis: &Analysis) -> Classification {
    let mut c = Classification::default();
    for (truth, nv) in truth.iter().zip(&analysis.normal_visibility) {
        let Some(lit) = *truth else { continue };
        let map_lit = nv[3] >= SHADOWED_BELOW;
        c.receivers += 1;
        c.truly_shadowed += usize::from(!lit);
        c.acne += usize::from(lit && !map_lit);
        c.leak += usize::from(!lit && map_lit);
    }
    c
}

/// The frame as the ray-traced visibility would shade it: radiance is linear in the key light's
/// visibility, so truth = hdr + (v_truth − v_map) · key_direct.
pub fn truth_hdr(hdr: &[[f32; 4]], analysis: &Analysis, truth: &[Option<bool>]) -> Vec<[f32; 4]> {
    hdr.iter()
        .enumerate()
        .map(|(i, c)| match truth[i] {
            None => *c,
            Some(lit) => {
                let delta = f32::from(u8::from(lit)) - analysis.normal_visibility[i][3];
                let k = analysis.key_direct[i];
                [
                    c[0] + delta * k[0],
                    c[1] + delta * k[1],
                    c[2] + delta * k[2],
                    c[3],
                ]
            }
        })
        .collect()
}

/// HDR → sRGB8 RGB with the f64 reference tone curve, for FLIP.
pub fn display_rgb8(hdr: &[[f32; 4]], operator: Operator, exposure_ev: f32) -> Vec<u8> {
    hdr.iter()
        .flat_map(|c| {
            let rgb = [c[0], c[1], c[2]].map(f64::from);
            display_rgb(
                operator,
                f64::from(exposure_ev),
                rgb,
                DEFAULT_REINHARD_WHITE,
                true,
            )
            .map(crate::color::to_unorm8)
        })
        .collect()
}

/// Mean FLIP error (NVIDIA's ꟻLIP, LDR) of `test` against `reference`, both sRGB8 RGB.
pub fn flip_mean(reference: &[u8], test: &[u8], width: u32, height: u32) -> f64 {
    let reference = nv_flip::FlipImageRgb8::with_data(width, height, reference);
    let test = nv_flip::FlipImageRgb8::with_data(width, height, test);
    let error = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    f64::from(nv_flip::FlipPool::from_image(&error).mean())
}
