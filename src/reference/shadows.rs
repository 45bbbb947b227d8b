//! Ray-traced visibility of the key directional light for the pixels the GPU shaded, and the
//! classification of its shadow map against it.
//!
//! The GPU's analysis outputs give each pixel's world position, normal and shadow-map
//! visibility. A pixel is a **receiver** when something is drawn there and its normal faces the
//! light (n·l > 0; faces turned away are dark whatever the map says). For each receiver one ray
//! goes from the surface towards the light through the BVH: **acne** is truth lit but the map
//! shadowed (visibility < ½), **leak** (peter panning, light bleeding) is truth shadowed but the
//! map lit.
//!
//! **The shading terminator.** A smooth-shaded low-poly mesh (the default scene's spheres and
//! torus) has pixels whose interpolated normal faces the light while their flat triangle, or
//! the next one towards the light, does not: a ray from the flat triangle is blocked by the
//! mesh's own facets, and the lit side would darken in steps along the terminator although
//! nothing is meant to shadow it. The truth therefore starts each ray on the smooth surface the
//! vertex normals describe, as Hanika does ("Hacking the Shadow Terminator", *Ray Tracing Gems
//! II*, 2021, ch. 4): the point on its triangle is lifted onto each vertex's tangent plane where
//! it lies below it, and the three lifted points are blended by the barycentric weights. On flat
//! faces (vertex normals equal to the face's) the point does not move.

use glam::Vec3;

use crate::color::tonemap::{display_rgb, Operator, DEFAULT_REINHARD_WHITE};
use crate::frame::Analysis;
use crate::reference::bvh::{scene_triangles, scene_vertex_normals, Bvh};
use crate::scene::Scene;

/// The ray starts this far off the surface, as a fraction of the scene's bounding radius, so it
/// does not hit its own triangle: 1e-4 of the radius is ~10× below one texel of a 1024² map
/// covering the scene, so it hides no contact shadow a shadow map could show.
pub const RAY_OFFSET_FRACTION: f32 = 1e-4;
/// Map visibility below this counts as "shadowed" (PCF returns fractions).
pub const SHADOWED_BELOW: f32 = 0.5;

/// The scene's triangles with their vertex normals (world space, the BVH's build order), for the
/// terminator-aware ray origins.
pub struct Surfaces {
    pub positions: Vec<[Vec3; 3]>,
    pub normals: Vec<[Vec3; 3]>,
}

impl Surfaces {
    pub fn of(scene: &Scene) -> Surfaces {
        Surfaces {
            positions: scene_triangles(scene),
            normals: scene_vertex_normals(scene),
        }
    }

    /// The point of the smooth surface over `p` (on a triangle, shading normal `n`): the
    /// triangle found by a short probe along −n, then Hanika's lift (module notes). `p` itself
    /// when no triangle is within `probe` of it.
    pub fn smooth_point(&self, bvh: &Bvh, p: Vec3, n: Vec3, probe: f32) -> Vec3 {
        let Some(hit) = bvh.closest(p + n * probe, -n, 4.0 * probe) else {
            return p;
        };
        let [a, b, c] = self.positions[hit.triangle];
        let [na, nb, nc] = self.normals[hit.triangle];
        let w = [1.0 - hit.u - hit.v, hit.u, hit.v];
        let on_triangle = a * w[0] + b * w[1] + c * w[2];
        let lift = |vertex: Vec3, normal: Vec3| {
            on_triangle - normal * (on_triangle - vertex).dot(normal).min(0.0)
        };
        lift(a, na) * w[0] + lift(b, nb) * w[1] + lift(c, nc) * w[2]
    }
}

/// Where the key light's rays go: along one direction (a directional light), or to a point (a
/// point or spot light, the ray ending at it).
#[derive(Clone, Copy, Debug)]
pub enum LightRay {
    /// Towards the light (−its travel direction).
    Direction(Vec3),
    Position(Vec3),
}

/// Per pixel: None when not a receiver, else whether the light truly reaches it (from the
/// smooth surface's point when `surfaces` is given, else from the pixel's own point).
pub fn truth_visibility(
    bvh: &Bvh,
    analysis: &Analysis,
    light: LightRay,
    scene_radius: f32,
    surfaces: Option<&Surfaces>,
) -> Vec<Option<bool>> {
    let offset = scene_radius * RAY_OFFSET_FRACTION;
    let trace = |i: usize| -> Option<bool> {
        let p = analysis.position[i];
        let mut point = Vec3::new(p[0], p[1], p[2]);
        let (to_light, distance) = match light {
            LightRay::Direction(d) => (d.normalize(), f32::INFINITY),
            LightRay::Position(at) => ((at - point).normalize_or_zero(), (at - point).length()),
        };
        let n = Vec3::from_slice(&analysis.normal_visibility[i][..3]);
        if p[3] <= 0.0 || n.dot(to_light) <= 0.0 {
            return None;
        }
        let n = n.normalize_or_zero();
        if let Some(s) = surfaces {
            point = s.smooth_point(bvh, point, n, offset);
        }
        // A ray to a point light stops short of it by the offset (the lamp's own geometry, if
        // any, does not shadow it).
        let t_max = (distance - offset).max(0.0);
        Some(!bvh.occluded(point + n * offset, to_light, t_max))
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
    /// Visible acne inside lit regions: lit receivers the map shadows with no truly shadowed
    /// receiver within `BOUNDARY_PIXELS` (specks and stripes on lit faces), whose displayed
    /// colour differs from the truth's by more than `VISIBLE_CODES` (a speck a person sees; at
    /// the terminator, n·l ≈ 0 makes lit and shadowed display alike).
    pub acne_pixels: usize,
    /// Those pixels' 8-connected groups: one speck or one stripe each.
    pub acne_clusters: usize,
    /// Acne inside lit regions, visible or not.
    pub acne_pixels_raw: usize,
    /// Leaks: shadowed receivers the map lights (light through a contact, a detached shadow).
    pub leak_pixels: usize,
    /// Acne at shadow boundaries: lit receivers within `BOUNDARY_PIXELS` of a truly shadowed
    /// one that the map shadows (a shadow a pixel too wide).
    pub edge_pixels: usize,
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

/// A misclassified lit pixel this close (pixels, Chebyshev) to a truly shadowed one, or to a
/// surface turned from the light (an attached shadow: the terminator), is a boundary error, not
/// acne: shadow edges on the map's texel grid wander by a pixel or two.
pub const BOUNDARY_PIXELS: i64 = 2;
/// A speck is visible when a channel of its displayed sRGB8 colour differs from the truth's by
/// more than this many codes (one code is the display's own quantisation).
pub const VISIBLE_CODES: u8 = 1;

/// Per pixel, whether the displayed frames `reference` and `test` (sRGB8 RGB) differ visibly.
pub fn visible_differences(reference: &[u8], test: &[u8]) -> Vec<bool> {
    reference
        .chunks_exact(3)
        .zip(test.chunks_exact(3))
        .map(|(a, b)| (0..3).any(|c| a[c].abs_diff(b[c]) > VISIBLE_CODES))
        .collect()
}

/// The receivers of a `width`-wide frame classified against the truth: acne and leaks, and acne
/// split into specks inside lit regions (pixels and clusters; `visible`, when given, keeps only
/// the specks whose displayed colour differs from the truth's) and errors at shadow boundaries.
pub fn classify(
    truth: &[Option<bool>],
    analysis: &Analysis,
    width: usize,
    visible: Option<&[bool]>,
) -> Classification {
    let mut c = Classification::default();
    let height = truth.len() / width.max(1);
    let mut speck = vec![false; truth.len()];
    for (i, (truth_here, nv)) in truth.iter().zip(&analysis.normal_visibility).enumerate() {
        let Some(lit) = *truth_here else { continue };
        let map_lit = nv[3] >= SHADOWED_BELOW;
        c.receivers += 1;
        c.truly_shadowed += usize::from(!lit);
        c.acne += usize::from(lit && !map_lit);
        c.leak += usize::from(!lit && map_lit);
        if lit && !map_lit {
            let (x, y) = ((i % width) as i64, (i / width) as i64);
            let near_shadow = neighbours(x, y, BOUNDARY_PIXELS, width, height)
                .any(|j| in_shadow(truth, analysis, j));
            match near_shadow {
                true => c.edge_pixels += 1,
                false => speck[i] = true,
            }
        }
    }
    c.leak_pixels = c.leak;
    c.acne_pixels_raw = speck.iter().filter(|&&s| s).count();
    if let Some(visible) = visible {
        for (s, &v) in speck.iter_mut().zip(visible) {
            *s &= v;
        }
    }
    c.acne_pixels = speck.iter().filter(|&&s| s).count();
    c.acne_clusters = clusters(&speck, width, height);
    c
}

/// The classification as a picture (RGB8 per pixel): correctly lit white, correctly shadowed
/// grey, acne inside lit regions red, acne at boundaries yellow, leaks blue, no receiver black.
pub fn classification_map(truth: &[Option<bool>], analysis: &Analysis, width: usize) -> Vec<u8> {
    let height = truth.len() / width.max(1);
    let mut out = Vec::with_capacity(truth.len() * 3);
    for (i, (t, nv)) in truth.iter().zip(&analysis.normal_visibility).enumerate() {
        let map_lit = nv[3] >= SHADOWED_BELOW;
        let rgb = match (*t, map_lit) {
            (None, _) => [0, 0, 0],
            (Some(true), true) => [255, 255, 255],
            (Some(false), false) => [110, 110, 110],
            (Some(false), true) => [40, 90, 255],
            (Some(true), false) => {
                let (x, y) = ((i % width) as i64, (i / width) as i64);
                match neighbours(x, y, BOUNDARY_PIXELS, width, height)
                    .any(|j| in_shadow(truth, analysis, j))
                {
                    true => [255, 200, 0],
                    false => [255, 0, 0],
                }
            }
        };
        out.extend(rgb);
    }
    out
}

/// Whether pixel `j` is dark in the truth: a shadowed receiver (cast shadow), or a drawn surface
/// turned from the light (attached shadow: n·l ≤ 0, not a receiver). Both bound the lit regions.
fn in_shadow(truth: &[Option<bool>], analysis: &Analysis, j: usize) -> bool {
    match truth[j] {
        Some(lit) => !lit,
        None => analysis.position[j][3] > 0.0,
    }
}

/// The pixel indices within Chebyshev distance `r` of (x, y), inside the frame.
fn neighbours(x: i64, y: i64, r: i64, width: usize, height: usize) -> impl Iterator<Item = usize> {
    (-r..=r).flat_map(move |dy| {
        (-r..=r).filter_map(move |dx| {
            let (u, v) = (x + dx, y + dy);
            ((0..width as i64).contains(&u) && (0..height as i64).contains(&v))
                .then(|| v as usize * width + u as usize)
        })
    })
}

/// The 8-connected groups of the set pixels.
fn clusters(set: &[bool], width: usize, height: usize) -> usize {
    let mut seen = vec![false; set.len()];
    let mut count = 0;
    for start in 0..set.len() {
        if !set[start] || seen[start] {
            continue;
        }
        count += 1;
        seen[start] = true;
        let mut stack = vec![start];
        while let Some(i) = stack.pop() {
            let (x, y) = ((i % width) as i64, (i / width) as i64);
            for j in neighbours(x, y, 1, width, height) {
                if set[j] && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    count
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

/// NVIDIA ꟻLIP of two sRGB8 RGB images: the per-pixel error (0 identical … 1) and the error as
/// a magma-coloured RGB8 picture.
pub fn flip_error(reference: &[u8], test: &[u8], width: u32, height: u32) -> (Vec<f32>, Vec<u8>) {
    let reference = nv_flip::FlipImageRgb8::with_data(width, height, reference);
    let test = nv_flip::FlipImageRgb8::with_data(width, height, test);
    let error = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let picture = error.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    (error.to_vec(), picture)
}

/// Mean FLIP error (NVIDIA's ꟻLIP, LDR) of `test` against `reference`, both sRGB8 RGB.
pub fn flip_mean(reference: &[u8], test: &[u8], width: u32, height: u32) -> f64 {
    let reference = nv_flip::FlipImageRgb8::with_data(width, height, reference);
    let test = nv_flip::FlipImageRgb8::with_data(width, height, test);
    let error = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    f64::from(nv_flip::FlipPool::from_image(&error).mean())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 7×5 frame lit everywhere but column 3, classified against maps with chosen errors.
    #[test]
    fn acne_inside_lit_regions_is_told_from_boundary_errors_and_grouped() {
        let (w, h) = (7usize, 5usize);
        let truth: Vec<Option<bool>> = (0..w * h).map(|i| Some(i % w != 3)).collect();
        // Map: right except a pair of specks at (0, 0) and (0, 1), an edge error at (2, 4)
        // (next to the shadowed column), a leak at (3, 2).
        let mut visibility: Vec<f32> = truth
            .iter()
            .map(|t| f32::from(u8::from(t.unwrap())))
            .collect();
        for (x, y, v) in [(0, 0, 0.0), (0, 1, 0.0), (2, 4, 0.0), (3, 2, 1.0)] {
            visibility[y * w + x] = v;
        }
        let analysis = Analysis {
            position: vec![[0.0, 0.0, 0.0, 1.0]; w * h],
            normal_visibility: visibility.iter().map(|&v| [0.0, 1.0, 0.0, v]).collect(),
            key_direct: vec![[0.0; 4]; w * h],
        };
        let c = classify(&truth, &analysis, w, None);
        assert_eq!((c.acne, c.leak), (3, 1));
        assert_eq!((c.acne_pixels, c.acne_clusters), (2, 1), "{c:?}");
        assert_eq!((c.edge_pixels, c.leak_pixels), (1, 1), "{c:?}");
        // Told which pixels differ visibly, only those specks count.
        let mut visible = vec![false; w * h];
        visible[0] = true;
        let seen = classify(&truth, &analysis, w, Some(&visible));
        assert_eq!(
            (seen.acne_pixels, seen.acne_clusters, seen.acne_pixels_raw),
            (1, 1, 2)
        );
    }

    /// Hanika's lift: on a facet of a smooth mesh (vertex normals leaning outwards) the point
    /// rises above the flat triangle; on a flat face it stays.
    #[test]
    fn the_smooth_surface_rises_above_a_curved_facet_only() {
        let facet = [
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        let outward = facet.map(|v| (v + Vec3::Y * 2.0).normalize());
        let flat = [Vec3::Y; 3];
        let centre = (facet[0] + facet[1] + facet[2]) / 3.0;
        let bvh = Bvh::new(vec![facet]);
        let probe = 1e-3;
        let curved = Surfaces {
            positions: vec![facet],
            normals: vec![outward],
        };
        let raised = curved.smooth_point(&bvh, centre, Vec3::Y, probe);
        assert!(raised.y > 0.05, "{raised}");
        let plane = Surfaces {
            positions: vec![facet],
            normals: vec![flat],
        };
        let kept = plane.smooth_point(&bvh, centre, Vec3::Y, probe);
        assert!((kept - centre).length() < 1e-5, "{kept}");
    }
}
