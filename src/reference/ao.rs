//! Ray-traced ambient occlusion for the pixels of a rendered frame: the ground truth that a
//! screen-space approximation (SSAO) is measured against.
//!
//! **Definition.** The ambient occlusion of a surface point p with unit normal n is the
//! cosine-weighted fraction of the hemisphere around n that is open within a radius R:
//!
//! ```text
//! AO(p, n) = (1/π) ∫_{n·ω > 0} V_R(p, ω) (n·ω) dω,   V_R = 0 if the ray p + tω hits
//!                                                       anything at t < R, else 1
//! ```
//!
//! so 1 is fully open and 0 fully enclosed; an occluder farther than R does not count.
//!
//! **Estimator.** Directions are drawn with density (n·ω)/π, which cancels the integrand's
//! cosine: AO ≈ (1/N) Σ V_R(ω_i), the fraction of N rays that travel R unobstructed. Malley's
//! method makes the cosine density (Pharr, Jakob & Humphreys, *PBRT* 3rd ed. §13.6.3): a point
//! (x, y) uniform on the unit disc, lifted to z = √(1 − x² − y²), is cosine-distributed on the
//! hemisphere. The unit square goes to the disc by Shirley & Chiu's concentric map (1997, "A Low
//! Distortion Map Between Disk and Square"), which keeps equal-area cells compact. The square's
//! points are **stratified**: for N = k² one jittered point in each cell of a k × k grid, else the
//! R2 sequence (Roberts 2018, "The Unreasonable Effectiveness of Quasirandom Sequences") shifted
//! by a random toroidal offset (Cranley & Patterson 1976). Every point is uniform on its own, so
//! the estimate is unbiased; the strata have equal measure, so its standard error is at most the
//! independent samples' √(AO(1 − AO)/N), and for a visibility boundary that is a smooth curve
//! it falls as N^(−3/4) (Mitchell 1996, "Consequences of Stratified Sampling in Graphics").
//!
//! **Randomness.** The jitter of pixel i comes from SplitMix64 (Steele, Lea & Flood 2014) seeded
//! from (seed, i) alone: a pixel's value does not depend on the thread that computed it, nor on
//! the order of the pixels.
//!
//! **Geometry.** The hemisphere is the *shading* normal's, read from the analysis outputs
//! (interpolated vertex normal, bent by the normal map): the normal a screen-space pass has. The
//! basis around it is Duff et al.'s (2017, "Building an Orthonormal Basis, Revisited"), through
//! glam's `any_orthonormal_pair`. The rays start `SURFACE_OFFSET_FRACTION` of the scene radius
//! along the normal, so a flat surface does not occlude itself. Where the shading normal leans
//! away from the triangle's own plane (a smooth mesh near its silhouette, a strong normal map),
//! part of its hemisphere lies below that plane: those rays hit the point's own or neighbouring
//! triangles and count as occluded. That darkening is part of the truth defined here, not a
//! bug; the geometric normal is not among the analysis outputs.

use std::sync::Mutex;

use glam::Vec3;

use crate::frame::Analysis;
use crate::reference::bvh::Bvh;

/// Rays per pixel by default: 16 × 16 strata, a standard error ≤ ½/√256 = 0.031 (the
/// independent samples' worst case, at AO = ½); stratified it is several times lower.
pub const DEFAULT_RAYS: u32 = 256;
/// The rays start this far off the surface along the normal, as a fraction of the scene's
/// bounding radius, so they do not hit the point's own triangle. The analysis positions are f32,
/// interpolated by the rasteriser, with an error of a few 2⁻²⁴-relative ulps: 1e-4 is ~1000×
/// that. It is the shadow truth's offset (`shadows::RAY_OFFSET_FRACTION`), for the same reason;
/// against an AO radius of ≥ 1 % of the scene radius it hides occluders within 1 % of R.
pub const SURFACE_OFFSET_FRACTION: f32 = 1e-4;
/// Pixels a thread takes from the frame at a time: small enough that threads finish together
/// (the cost per pixel varies with the geometry), large enough that taking them costs nothing.
const PIXELS_PER_TASK: usize = 256;
/// The plastic number g, the real root of x³ = x + 1: R2's step is (1/g, 1/g²) (Roberts 2018).
const PLASTIC_NUMBER: f64 = 1.324_717_957_244_746;
/// SplitMix64's increment, 2⁶⁴/φ (Steele, Lea & Flood 2014).
const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// What the ambient occlusion integrates over and how many rays estimate it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AoSettings {
    /// The occlusion radius R, world units: occluders farther than this do not count.
    pub radius: f32,
    /// Rays per pixel, ≥ 1 (0 is taken as 1); `DEFAULT_RAYS` by default. A square number uses
    /// the jittered grid, any other the shifted R2 sequence.
    pub rays: u32,
    /// Seeds every pixel's jitter, together with the pixel's index.
    pub seed: u64,
}

/// Per pixel: None where nothing is drawn, else the unoccluded fraction in [0, 1] (1 = open).
/// A drawn pixel whose normal is zero or not finite has no hemisphere and is None too.
pub fn ray_traced_ao(
    bvh: &Bvh,
    analysis: &Analysis,
    scene_radius: f32,
    settings: &AoSettings,
) -> Vec<Option<f32>> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    ao_on_threads(bvh, analysis, scene_radius, settings, threads)
}

/// The same for one point (used by the above and by tests). `normal` need not be unit length
/// but must not be zero; `pixel` picks the jitter, so two pixels at one point differ.
pub fn ao_at(
    bvh: &Bvh,
    position: Vec3,
    normal: Vec3,
    scene_radius: f32,
    settings: &AoSettings,
    pixel: u64,
) -> f32 {
    let rays = settings.rays.max(1);
    let normal = normal.normalize();
    let (tangent, bitangent) = normal.any_orthonormal_pair();
    let origin = position + normal * (scene_radius * SURFACE_OFFSET_FRACTION);
    let mut random = SplitMix64::for_pixel(settings.seed, pixel);
    let strata = Strata::new(rays, &mut random);
    let open = (0..rays)
        .filter(|&ray| {
            let (x, y, z) = cosine_hemisphere(strata.point(ray, &mut random));
            let direction = tangent * x + bitangent * y + normal * z;
            !bvh.occluded(origin, direction, settings.radius)
        })
        .count();
    open as f32 / rays as f32
}

/// `ray_traced_ao` on `threads` threads; the result is the same for any count.
fn ao_on_threads(
    bvh: &Bvh,
    analysis: &Analysis,
    scene_radius: f32,
    settings: &AoSettings,
    threads: usize,
) -> Vec<Option<f32>> {
    let mut result = vec![None; analysis.position.len()];
    {
        let tasks = Mutex::new(result.chunks_mut(PIXELS_PER_TASK).enumerate());
        let threads = threads.clamp(1, analysis.position.len().div_ceil(PIXELS_PER_TASK).max(1));
        std::thread::scope(|scope| {
            for _ in 0..threads {
                scope.spawn(|| loop {
                    // The lock is held only to take the next task, which cannot panic.
                    let Some((task, pixels)) = tasks.lock().expect("task list").next() else {
                        break;
                    };
                    for (k, slot) in pixels.iter_mut().enumerate() {
                        let pixel = task * PIXELS_PER_TASK + k;
                        *slot = pixel_ao(bvh, analysis, pixel, scene_radius, settings);
                    }
                });
            }
        });
    }
    result
}

fn pixel_ao(
    bvh: &Bvh,
    analysis: &Analysis,
    pixel: usize,
    scene_radius: f32,
    settings: &AoSettings,
) -> Option<f32> {
    let [x, y, z, drawn] = analysis.position[pixel];
    let normal = Vec3::from_slice(&analysis.normal_visibility[pixel][..3]);
    let has_hemisphere = normal.is_finite() && normal.length_squared() > 0.0;
    if drawn <= 0.0 || !has_hemisphere {
        return None;
    }
    let position = Vec3::new(x, y, z);
    Some(ao_at(
        bvh,
        position,
        normal,
        scene_radius,
        settings,
        pixel as u64,
    ))
}

/// Where a pixel's points on the unit square come from.
enum Strata {
    /// N = side²: ray i is jittered in cell (i mod side, i div side).
    Grid { side: u32 },
    /// Any other N: ray i is the R2 point i shifted by `offset`, modulo 1.
    Sequence { offset: [f64; 2] },
}

impl Strata {
    fn new(rays: u32, random: &mut SplitMix64) -> Strata {
        let side = f64::from(rays).sqrt().round() as u32;
        if side * side == rays {
            Strata::Grid { side }
        } else {
            Strata::Sequence {
                offset: [random.unit(), random.unit()],
            }
        }
    }

    /// Ray `ray`'s point in [0, 1)², uniform over the square on its own.
    fn point(&self, ray: u32, random: &mut SplitMix64) -> [f64; 2] {
        match *self {
            Strata::Grid { side } => {
                let cell = [ray % side, ray / side];
                cell.map(|c| (f64::from(c) + random.unit()) / f64::from(side))
            }
            Strata::Sequence { offset } => {
                let step = [
                    1.0 / PLASTIC_NUMBER,
                    1.0 / (PLASTIC_NUMBER * PLASTIC_NUMBER),
                ];
                [0, 1].map(|axis| (offset[axis] + f64::from(ray) * step[axis]).fract())
            }
        }
    }
}

/// Malley's method: the concentric map's point on the unit disc, lifted to the hemisphere
/// around +z. Returns (x, y, z) in the tangent frame, cosine-distributed when `square` is
/// uniform.
fn cosine_hemisphere(square: [f64; 2]) -> (f32, f32, f32) {
    let [a, b] = square.map(|s| 2.0 * s - 1.0);
    let (radius, angle) = if a == 0.0 && b == 0.0 {
        (0.0, 0.0)
    } else if a * a > b * b {
        (a, std::f64::consts::FRAC_PI_4 * (b / a))
    } else {
        (
            b,
            std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_4 * (a / b),
        )
    };
    let (x, y) = (radius * angle.cos(), radius * angle.sin());
    let z = (1.0 - x * x - y * y).max(0.0).sqrt();
    (x as f32, y as f32, z as f32)
}

/// SplitMix64 (Steele, Lea & Flood 2014; the constants of Vigna's reference `splitmix64.c`).
struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator for one pixel: the state hashes the hashed seed with the pixel index, so
    /// neighbouring pixels and seeds start at unrelated points of the cycle.
    fn for_pixel(seed: u64, pixel: u64) -> SplitMix64 {
        SplitMix64 {
            state: mix(mix(seed) ^ pixel),
        }
    }

    fn next(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        mix(self.state)
    }

    /// Uniform in [0, 1) with the 53 bits an f64 holds.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// SplitMix64's output function (Stafford's "Mix13" variant of the MurmurHash3 finaliser).
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two triangles of the quad a b c d (in order around it).
    fn quad(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> [[Vec3; 3]; 2] {
        [[a, b, c], [a, c, d]]
    }

    /// The floor z = 0 over [−extent, extent]².
    fn floor(extent: f32) -> [[Vec3; 3]; 2] {
        let corner = |x: f32, y: f32| Vec3::new(x * extent, y * extent, 0.0);
        quad(
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        )
    }

    /// The twelve triangles of the closed box [min, max].
    fn closed_box(min: Vec3, max: Vec3) -> Vec<[Vec3; 3]> {
        let corner = |i: usize| {
            Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        };
        let faces = [
            [0, 1, 3, 2],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 3, 7, 5],
        ];
        faces
            .iter()
            .flat_map(|f| quad(corner(f[0]), corner(f[1]), corner(f[2]), corner(f[3])))
            .collect()
    }

    /// The floor and the plane x = `distance`, both reaching 2R past anything a ray of length R
    /// from the origin could touch: within R the wall is the infinite half-space's.
    fn floor_and_wall(distance: f32, radius: f32) -> Bvh {
        let reach = 2.0 * radius;
        let wall = |y: f32, z: f32| Vec3::new(distance, y * reach, z * reach);
        let mut triangles = floor(distance + reach).to_vec();
        triangles.extend(quad(
            wall(-1.0, 0.0),
            wall(1.0, 0.0),
            wall(1.0, 1.0),
            wall(-1.0, 1.0),
        ));
        Bvh::new(triangles)
    }

    /// The exact AO at the origin, normal +z, with an infinite wall at x = d and radius R.
    /// Malley's map makes ω's projection (ω_x, ω_y) uniform on the unit disc, so the AO is the
    /// disc's open area over π. The ray meets the wall at t = d / ω_x, which is < R exactly
    /// where ω_x > a = d / R: the circular segment of area acos(a) − a√(1 − a²) is occluded.
    fn wall_truth(distance: f64, radius: f64) -> f64 {
        let a = (distance / radius).min(1.0);
        1.0 - (a.acos() - a * (1.0 - a * a).sqrt()) / std::f64::consts::PI
    }

    /// The independent samples' standard error for N rays, an upper bound for stratified ones.
    fn standard_error(ao: f64, rays: u32) -> f64 {
        (ao * (1.0 - ao) / f64::from(rays)).sqrt()
    }

    const WALL_RADIUS: f32 = 1.0;
    const SCENE_RADIUS: f32 = 10.0;

    fn wall_ao(distance: f32, rays: u32, seed: u64, pixel: u64) -> f32 {
        let bvh = floor_and_wall(distance, WALL_RADIUS);
        let settings = AoSettings {
            radius: WALL_RADIUS,
            rays,
            seed,
        };
        ao_at(&bvh, Vec3::ZERO, Vec3::Z, SCENE_RADIUS, &settings, pixel)
    }

    #[test]
    fn a_point_on_an_open_plane_is_fully_open() {
        // A tilted plane off the origin, so that its points are rounded off it as a
        // rasteriser's would be: without the offset, rays from below it hit it at once.
        let (u, v) = (
            Vec3::new(0.8, 0.1, -0.3).normalize(),
            Vec3::new(0.2, 0.9, 0.7),
        );
        let v = (v - u * u.dot(v)).normalize();
        let (centre, extent) = (Vec3::new(31.3, -7.1, 12.7), 1000.0);
        let corner = |a: f32, b: f32| centre + (u * a + v * b) * extent;
        let plane = quad(
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        );
        let bvh = Bvh::new(plane.to_vec());
        let normal = u.cross(v);
        for (rays, seed) in [(DEFAULT_RAYS, 0), (1000, 7)] {
            let settings = AoSettings {
                radius: 10.0,
                rays,
                seed,
            };
            for pixel in 0..64 {
                let (a, b) = (pixel as f32 * 0.013 - 0.4, (pixel as f32 * 0.7).sin() * 0.3);
                let position = centre + (u * a + v * b) * extent;
                let ao = ao_at(&bvh, position, normal, extent, &settings, pixel);
                assert_eq!(ao, 1.0, "pixel {pixel}, {rays} rays");
            }
        }
    }

    #[test]
    fn a_point_inside_a_closed_box_within_the_radius_is_fully_occluded() {
        // A deep narrow box, 0.2 × 0.2 × 2; its farthest corner is 2.005 from the floor's
        // centre, inside R = 3, so every ray hits a wall or the lid.
        let bvh = Bvh::new(closed_box(
            Vec3::new(-0.1, -0.1, 0.0),
            Vec3::new(0.1, 0.1, 2.0),
        ));
        let settings = AoSettings {
            radius: 3.0,
            rays: DEFAULT_RAYS,
            seed: 1,
        };
        let ao = ao_at(&bvh, Vec3::ZERO, Vec3::Z, 2.0, &settings, 0);
        assert_eq!(ao, 0.0);
    }

    #[test]
    fn a_point_beside_an_infinite_wall_matches_the_circular_segment() {
        // The square count takes the grid, 1000 the R2 sequence.
        for rays in [4096, 1000] {
            for distance in [0.1, 0.25, 0.5, 0.75, 0.95, 1.5] {
                let truth = wall_truth(f64::from(distance), f64::from(WALL_RADIUS));
                let ao = f64::from(wall_ao(distance, rays, 3, 0));
                let tolerance = 3.0 * standard_error(truth, rays) + 1e-6;
                assert!(
                    (ao - truth).abs() <= tolerance,
                    "d = {distance}, {rays} rays: {ao} vs {truth} ± {tolerance}"
                );
            }
        }
    }

    #[test]
    fn the_same_seed_repeats_and_another_seed_differs_within_its_error() {
        let truth = wall_truth(0.5, f64::from(WALL_RADIUS));
        let tolerance = 3.0 * standard_error(truth, DEFAULT_RAYS);
        let pixels = |seed: u64| {
            (0..16)
                .map(|p| wall_ao(0.5, DEFAULT_RAYS, seed, p))
                .collect::<Vec<_>>()
        };
        let (first, again, other) = (pixels(11), pixels(11), pixels(12));
        assert_eq!(first, again);
        assert_ne!(first, other);
        for ao in first.iter().chain(&other) {
            assert!(
                (f64::from(*ao) - truth).abs() <= tolerance,
                "{ao} vs {truth} ± {tolerance}"
            );
        }
    }

    #[test]
    fn the_error_shrinks_at_least_as_fast_as_one_over_root_n_and_stratification_beats_it() {
        let truth = wall_truth(0.5, f64::from(WALL_RADIUS));
        // Root-mean-square error over 64 pixels' independent jitters at the same point.
        let rms = |rays: u32| {
            let squares: f64 = (0..64)
                .map(|pixel| (f64::from(wall_ao(0.5, rays, 5, pixel)) - truth).powi(2))
                .sum();
            (squares / 64.0).sqrt()
        };
        // Grid counts, then R2 counts; each step is 16× the rays, where 1/√N gives ¼ the error.
        for counts in [[16, 256, 4096], [15, 250, 4000]] {
            let errors = counts.map(rms);
            for (rays, error) in counts.iter().zip(errors) {
                assert!(
                    error <= standard_error(truth, *rays),
                    "{rays} rays: rms {error}"
                );
            }
            // Stratified, the error is far below the independent samples' (0.14 and 0.09 of it
            // at the largest counts when this was written; independent rays would give ~1).
            let largest = counts[2];
            assert!(
                errors[2] <= standard_error(truth, largest) / 2.0,
                "{largest} rays: rms {errors:?}"
            );
            for step in errors.windows(2) {
                // 3 rather than 4: the RMS of 64 samples is itself uncertain by ~10 %.
                assert!(step[1] <= step[0] / 3.0, "{counts:?}: rms {errors:?}");
            }
        }
    }

    /// An open floor, a closed box around x = 100 and a wall at x = −19.5.
    fn floor_box_and_wall() -> Bvh {
        let enclosure = (Vec3::new(99.9, -0.1, 0.0), Vec3::new(100.1, 0.1, 2.0));
        let wall = |y: f32, z: f32| Vec3::new(-19.5, y * 6.0, z * 6.0);
        let mut triangles = floor(50.0).to_vec();
        triangles.extend(closed_box(enclosure.0, enclosure.1));
        triangles.extend(quad(
            wall(-1.0, 0.0),
            wall(1.0, 0.0),
            wall(1.0, 1.0),
            wall(-1.0, 1.0),
        ));
        Bvh::new(triangles)
    }

    /// `pixels` pixels cycling through five cases: background, the open floor, inside the box,
    /// drawn with no normal, beside the wall.
    fn five_cases(pixels: usize) -> Analysis {
        let drawn = |x: f32| [x, 0.0, 0.0, 1.0];
        let pattern = [
            ([0.0; 4], Vec3::Z),
            (drawn(0.0), Vec3::Z),
            (drawn(100.0), Vec3::Z),
            (drawn(3.0), Vec3::ZERO),
            (drawn(-20.0), Vec3::Z),
        ];
        Analysis {
            position: (0..pixels).map(|i| pattern[i % 5].0).collect(),
            normal_visibility: (0..pixels)
                .map(|i| pattern[i % 5].1.extend(1.0).to_array())
                .collect(),
            key_direct: vec![[0.0; 4]; pixels],
        }
    }

    #[test]
    fn ray_traced_ao_is_none_off_the_geometry_and_the_same_on_any_thread_count() {
        let bvh = floor_box_and_wall();
        // The five cases repeated so that the frame spans several tasks.
        let analysis = five_cases(3 * PIXELS_PER_TASK + 7);
        let settings = AoSettings {
            radius: 3.0,
            rays: 64,
            seed: 9,
        };
        let result = ray_traced_ao(&bvh, &analysis, 100.0, &settings);
        for (i, ao) in result.iter().enumerate() {
            let expected = match i % 5 {
                0 | 3 => None,
                1 => Some(1.0),
                2 => Some(0.0),
                _ => Some(ao_at(
                    &bvh,
                    Vec3::new(-20.0, 0.0, 0.0),
                    Vec3::Z,
                    100.0,
                    &settings,
                    i as u64,
                )),
            };
            assert_eq!(*ao, expected, "pixel {i}");
        }
        let beside_wall: Vec<f32> = result
            .iter()
            .skip(4)
            .step_by(5)
            .flatten()
            .copied()
            .collect();
        assert!(
            beside_wall.iter().all(|ao| *ao > 0.0 && *ao < 1.0),
            "{beside_wall:?}"
        );
        assert!(
            beside_wall.windows(2).any(|w| w[0] != w[1]),
            "every pixel got the same jitter"
        );
        for threads in [1, 3] {
            assert_eq!(
                ao_on_threads(&bvh, &analysis, 100.0, &settings, threads),
                result
            );
        }
    }
}
