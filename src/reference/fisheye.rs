//! Ground truth for the fisheye pass: which direction each output pixel shows, and where that
//! direction lies in the rectilinear (pinhole) frame the pass resamples.
//!
//! # Radial models
//! A fisheye maps a direction at angle θ from the optical axis to image-plane distance r from
//! the centre, keeping its azimuth φ. With focal length f (Miyamoto, "Fish eye lens", JOSA 1964;
//! Kannala & Brandt, "A generic camera model and calibration method for conventional,
//! wide-angle, and fish-eye lenses", PAMI 2006):
//! - equidistant r = fθ (angles to the axis are kept),
//! - equisolid r = 2f sin(θ/2) (areas on the sphere are kept),
//! - stereographic r = 2f tan(θ/2) (conformal: angles and circles are kept),
//! - orthographic r = f sin θ (the hemisphere seen from afar; θ ≤ 90° only).
//!
//! All four agree to first order, r ≈ fθ, near the axis.
//!
//! # Pixels
//! `fov` is the full horizontal field of view across the output width, so f is chosen with
//! r = width/2 at θ = fov/2. Output pixel (x, y) has its centre at (x + ½, y + ½); the image centre
//! is (width/2, height/2), y grows downwards. With r the pixel's distance to the centre,
//! θ = angle(r/f) and φ = atan2(dy, dx), it shows the direction (sinθ cosφ, sinθ sinφ, cosθ) in
//! a camera frame looking down +z, x right and y down.
//!
//! # The rectilinear source
//! The pass resamples a pinhole render with the output's aspect ratio and half-width tangent
//! tan_x (tan_y = tan_x·height/width). A direction lands at normalised device coordinates
//! (tanθ cosφ / tan_x, tanθ sinφ / tan_y), inside the frame when both lie in [−1, 1].
//! Directions with θ ≥ 90° (possible when fov > 180°) lie behind the pinhole's image plane: no
//! single rectilinear frame can show them, and those pixels stay black. Towards 90° the
//! rectilinear frame needs tanθ → ∞, so its half angle is capped at `MAX_SOURCE_HALF_ANGLE`;
//! pixels beyond what the capped frame covers are black too, and `coverage` reports how many are
//! lit.

use std::f64::consts::{FRAC_PI_2, PI};

/// Largest half angle of the rectilinear source, in radians (80°). A pinhole frame spends
/// sec²θ pixels per radian at angle θ off axis (33× the centre's at 80°, and only
/// tan 40° / tan 80° ≈ 15 % of its width lies within ±40°), so a frame wider than 160° spends
/// most of its pixels on the edges and leaves the centre blurred.
pub const MAX_SOURCE_HALF_ANGLE: f64 = 80.0 * PI / 180.0;
/// Floor of `source_tan_x`, dimensionless: keeps the NDC division finite for a degenerate
/// output whose only pixel sits exactly on the axis.
const MIN_SOURCE_TAN: f64 = 1e-9;

/// A fisheye lens's radial mapping from angle off axis to image-plane distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// r = fθ.
    Equidistant,
    /// r = 2f sin(θ/2).
    Equisolid,
    /// r = 2f tan(θ/2).
    Stereographic,
    /// r = f sin θ.
    Orthographic,
}

/// r/f for a direction `theta` radians off the axis.
pub fn radius(model: Model, theta: f64) -> f64 {
    match model {
        Model::Equidistant => theta,
        Model::Equisolid => 2.0 * (theta / 2.0).sin(),
        Model::Stereographic => 2.0 * (theta / 2.0).tan(),
        Model::Orthographic => theta.sin(),
    }
}

/// The largest θ (radians) the model maps one-to-one onto a radius: 180° for equidistant,
/// equisolid and stereographic (the last reaches it only at r = ∞), 90° for orthographic.
pub fn max_angle(model: Model) -> f64 {
    match model {
        Model::Orthographic => FRAC_PI_2,
        _ => PI,
    }
}

/// The inverse of `radius`: θ for a given r/f, or None where the model maps no direction
/// (negative radius, orthographic r/f > 1, equisolid r/f > 2, equidistant r/f > π).
pub fn angle(model: Model, r_over_f: f64) -> Option<f64> {
    if r_over_f.is_nan() || r_over_f < 0.0 {
        return None;
    }
    let theta = match model {
        Model::Equidistant => (r_over_f <= PI).then_some(r_over_f)?,
        Model::Equisolid => (r_over_f <= 2.0).then(|| 2.0 * (r_over_f / 2.0).asin())?,
        Model::Stereographic => 2.0 * (r_over_f / 2.0).atan(),
        Model::Orthographic => (r_over_f <= 1.0).then(|| r_over_f.asin())?,
    };
    Some(theta)
}

/// A fisheye output: a radial model and its full horizontal field of view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fisheye {
    /// The radial mapping.
    pub model: Model,
    /// Full horizontal field of view in radians, from the left edge through the centre to the
    /// right edge of the output.
    pub fov: f64,
}

impl Fisheye {
    /// Focal length in pixels that puts the left and right edges (r = width/2) at θ = fov/2;
    /// None when the model cannot reach fov/2 (e.g. orthographic beyond 180°) or fov ≤ 0.
    pub fn focal_px(&self, width: usize) -> Option<f64> {
        let half = self.fov / 2.0;
        // Stereographic reaches 180° only at infinite radius (f64 tan(π/2) is merely huge).
        let reachable = match self.model {
            Model::Stereographic => half < max_angle(self.model),
            _ => half <= max_angle(self.model),
        };
        if !(half > 0.0 && reachable) || width == 0 {
            return None;
        }
        Some(width as f64 / 2.0 / radius(self.model, half))
    }

    /// (θ, φ) of output pixel (x, y)'s centre, or None where the model maps no direction there.
    pub fn pixel_angles(
        &self,
        width: usize,
        height: usize,
        x: usize,
        y: usize,
    ) -> Option<(f64, f64)> {
        let focal = self.focal_px(width)?;
        let offset_x = x as f64 + 0.5 - width as f64 / 2.0;
        let offset_y = y as f64 + 0.5 - height as f64 / 2.0;
        let theta = angle(self.model, offset_x.hypot(offset_y) / focal)?;
        Some((theta, offset_y.atan2(offset_x)))
    }

    /// The unit direction output pixel (x, y) shows, in the camera frame (x right, y down,
    /// looking down +z).
    pub fn direction(&self, width: usize, height: usize, x: usize, y: usize) -> Option<[f64; 3]> {
        let (theta, phi) = self.pixel_angles(width, height, x, y)?;
        Some([
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        ])
    }

    /// Where pixel (x, y)'s direction lies in a rectilinear source of half-width tangent `tan_x`
    /// (and tan_y = tan_x·height/width), as NDC in [−1, 1]²; None for θ ≥ 90°, outside the
    /// source, or where the model maps no direction.
    pub fn source_ndc(
        &self,
        width: usize,
        height: usize,
        x: usize,
        y: usize,
        tan_x: f64,
    ) -> Option<(f64, f64)> {
        let (theta, phi) = self.pixel_angles(width, height, x, y)?;
        if theta >= FRAC_PI_2 {
            return None;
        }
        let tan_y = tan_x * height as f64 / width as f64;
        let ndc_x = theta.tan() * phi.cos() / tan_x;
        let ndc_y = theta.tan() * phi.sin() / tan_y;
        (ndc_x.abs() <= 1.0 && ndc_y.abs() <= 1.0).then_some((ndc_x, ndc_y))
    }

    /// `source_ndc` as texture coordinates: ndc·½ + ½ (v grows downwards with y).
    pub fn source_uv(
        &self,
        width: usize,
        height: usize,
        x: usize,
        y: usize,
        tan_x: f64,
    ) -> Option<(f64, f64)> {
        let (ndc_x, ndc_y) = self.source_ndc(width, height, x, y, tan_x)?;
        Some((ndc_x * 0.5 + 0.5, ndc_y * 0.5 + 0.5))
    }

    /// The tan_x the source needs to cover pixel (x, y), or None when the pixel is not meant to
    /// be covered (no direction, or θ ≥ `MAX_SOURCE_HALF_ANGLE`).
    fn needed_tan_x(&self, width: usize, height: usize, x: usize, y: usize) -> Option<f64> {
        let (theta, phi) = self.pixel_angles(width, height, x, y)?;
        if theta >= MAX_SOURCE_HALF_ANGLE {
            return None;
        }
        let horizontal = (theta.tan() * phi.cos()).abs();
        let vertical = (theta.tan() * phi.sin()).abs() * width as f64 / height as f64;
        Some(horizontal.max(vertical))
    }

    /// The smallest source half-width tangent such that every output pixel with
    /// θ < `MAX_SOURCE_HALF_ANGLE` lands inside the source, capped at tan(`MAX_SOURCE_HALF_ANGLE`).
    ///
    /// Along a row |dy| is fixed and θ grows with |dx|, as do tanθ·|dx|/r and tanθ·|dy|/r
    /// (tanθ / radius(θ) increases with θ for all four models), so each row's need is greatest
    /// at its outermost pixels that are to be covered. Scanning each row inwards from both ends
    /// to its first such pixel therefore finds the exact maximum; it equals the border scan when
    /// every border pixel is below the cap, and stays exact when the cap cuts into the image
    /// (fov above 160°, where the need peaks on the ring θ ≈ 80°, not on the border). Where the
    /// cap binds, the pixels the capped frame misses stay black (see `coverage`).
    pub fn source_tan_x(&self, width: usize, height: usize) -> f64 {
        let mut needed: f64 = 0.0;
        for y in 0..height {
            let from_left = (0..width).find_map(|x| self.needed_tan_x(width, height, x, y));
            let from_right = (0..width)
                .rev()
                .find_map(|x| self.needed_tan_x(width, height, x, y));
            for need in from_left.into_iter().chain(from_right) {
                needed = needed.max(need);
            }
        }
        needed.min(MAX_SOURCE_HALF_ANGLE.tan()).max(MIN_SOURCE_TAN)
    }

    /// Fraction of output pixels that get a source sample with tan_x = `source_tan_x`.
    pub fn coverage(&self, width: usize, height: usize) -> f64 {
        if width == 0 || height == 0 {
            return 0.0;
        }
        let tan_x = self.source_tan_x(width, height);
        let covered = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .filter(|&(x, y)| self.source_ndc(width, height, x, y, tan_x).is_some())
            .count();
        covered as f64 / (width * height) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODELS: [Model; 4] = [
        Model::Equidistant,
        Model::Equisolid,
        Model::Stereographic,
        Model::Orthographic,
    ];
    /// One degree in radians.
    const DEGREE: f64 = PI / 180.0;

    fn derivative(function: impl Fn(f64) -> f64, at: f64) -> f64 {
        let step = 1e-6;
        (function(at + step) - function(at - step)) / (2.0 * step)
    }

    #[test]
    fn radius_angle_round_trip() {
        for model in MODELS {
            for step in 1..200 {
                let theta = max_angle(model) * step as f64 / 200.0;
                let back = angle(model, radius(model, theta)).expect("inside the model's range");
                assert!(
                    (back - theta).abs() < 1e-12,
                    "{model:?} θ = {theta}: {back}"
                );
            }
        }
    }

    #[test]
    fn angle_is_none_outside_the_models_range() {
        assert_eq!(angle(Model::Orthographic, 1.0 + 1e-9), None);
        assert_eq!(angle(Model::Equisolid, 2.0 + 1e-9), None);
        assert_eq!(angle(Model::Equidistant, PI + 1e-9), None);
        assert!(angle(Model::Stereographic, 1e6).is_some_and(|theta| theta < PI));
        for model in MODELS {
            assert_eq!(angle(model, -0.1), None);
        }
    }

    #[test]
    fn models_agree_to_first_order_near_the_axis() {
        for model in MODELS {
            for theta in [1e-4, 1e-3, 1e-2] {
                let error = (radius(model, theta) - theta).abs();
                assert!(
                    error <= theta.powi(3) / 5.0,
                    "{model:?} θ = {theta}: {error}"
                );
            }
        }
        // Away from the axis they differ, in this order.
        let radii = MODELS.map(|model| radius(model, 60.0 * DEGREE));
        assert!(radii[2] > radii[0] && radii[0] > radii[1] && radii[1] > radii[3]);
    }

    #[test]
    fn each_model_keeps_its_property() {
        for theta in [10.0, 45.0, 100.0, 150.0].map(|degrees| degrees * DEGREE) {
            let slope = |model| derivative(|t| radius(model, t), theta);
            // Equidistant: constant radial scale.
            assert!((slope(Model::Equidistant) - 1.0).abs() < 1e-8);
            // Stereographic: conformal, radial scale = tangential scale r / sin θ.
            let tangential = radius(Model::Stereographic, theta) / theta.sin();
            assert!((slope(Model::Stereographic) - tangential).abs() < 1e-6);
            // Equisolid: equal area, r dr = sin θ dθ; the stereographic one is not.
            let area = |model| radius(model, theta) * slope(model) / theta.sin();
            assert!((area(Model::Equisolid) - 1.0).abs() < 1e-6);
            assert!((area(Model::Stereographic) - 1.0).abs() > 1e-3);
        }
    }

    /// Stereographic images of circles on the sphere are circles; equidistant ones are not.
    #[test]
    fn stereographic_maps_circles_to_circles() {
        let spread = |model: Model| -> f64 {
            let axis_theta = 50.0 * DEGREE;
            let axis = [axis_theta.sin(), 0.0, axis_theta.cos()];
            let normal = [axis_theta.cos(), 0.0, -axis_theta.sin()];
            let binormal = [0.0, 1.0, 0.0];
            let radius_on_sphere: f64 = 30.0 * DEGREE;
            let points: Vec<(f64, f64)> = (0..36)
                .map(|step| {
                    let around = step as f64 * 10.0 * DEGREE;
                    let direction: Vec<f64> = (0..3)
                        .map(|axis_index| {
                            axis[axis_index] * radius_on_sphere.cos()
                                + radius_on_sphere.sin()
                                    * (around.cos() * normal[axis_index]
                                        + around.sin() * binormal[axis_index])
                        })
                        .collect();
                    let r = radius(model, direction[2].acos());
                    let phi = direction[1].atan2(direction[0]);
                    (r * phi.cos(), r * phi.sin())
                })
                .collect();
            // By symmetry the image circle's centre lies on the x axis, midway between the
            // points nearest and farthest from the axis.
            let centre = (points[0].0 + points[18].0) / 2.0;
            let distances: Vec<f64> = points
                .iter()
                .map(|&(px, py)| (px - centre).hypot(py))
                .collect();
            let largest = distances.iter().cloned().fold(f64::MIN, f64::max);
            let smallest = distances.iter().cloned().fold(f64::MAX, f64::min);
            largest - smallest
        };
        assert!(spread(Model::Stereographic) < 1e-12);
        assert!(spread(Model::Equidistant) > 1e-3);
    }

    #[test]
    fn focal_length_is_none_where_the_fov_is_unreachable() {
        let lens = |model, degrees: f64| Fisheye {
            model,
            fov: degrees * DEGREE,
        };
        assert_eq!(lens(Model::Orthographic, 190.0).focal_px(640), None);
        assert!(lens(Model::Orthographic, 180.0).focal_px(640).is_some());
        assert_eq!(lens(Model::Equidistant, 370.0).focal_px(640), None);
        assert_eq!(lens(Model::Stereographic, 360.0).focal_px(640), None);
        assert_eq!(lens(Model::Equisolid, 0.0).focal_px(640), None);
    }

    #[test]
    fn centre_pixel_maps_to_the_centre_of_the_source() {
        for model in MODELS {
            let lens = Fisheye {
                model,
                fov: 150.0 * DEGREE,
            };
            let tan_x = lens.source_tan_x(641, 481);
            assert_eq!(lens.source_ndc(641, 481, 320, 240, tan_x), Some((0.0, 0.0)));
            // Even sizes: the four central pixels are half a pixel off in each axis.
            let focal = lens.focal_px(640).unwrap();
            let (ndc_x, ndc_y) = lens.source_ndc(640, 480, 320, 240, tan_x).unwrap();
            assert!(ndc_x > 0.0 && ndc_x < 0.6 / focal / tan_x, "{ndc_x}");
            assert!(
                ndc_y > 0.0 && ndc_y < 0.6 / focal / (tan_x * 0.75),
                "{ndc_y}"
            );
        }
    }

    #[test]
    fn horizontal_edges_are_at_half_the_fov() {
        let cases = [
            (Model::Equidistant, 200.0),
            (Model::Equisolid, 180.0),
            (Model::Stereographic, 170.0),
            (Model::Orthographic, 150.0),
        ];
        let (width, height) = (640, 361);
        for (model, degrees) in cases {
            let lens = Fisheye {
                model,
                fov: degrees * DEGREE,
            };
            let focal = lens.focal_px(width).unwrap();
            let theta_of = |r: f64| angle(model, r / focal).unwrap();
            let edge = width as f64 / 2.0;
            let slope = derivative(theta_of, edge - 0.25).abs();
            for x in [0, width - 1] {
                let (theta, _) = lens.pixel_angles(width, height, x, height / 2).unwrap();
                let gap = lens.fov / 2.0 - theta;
                assert!(gap > 0.0 && gap < 0.5 * slope * 1.05, "{model:?}: {gap}");
            }
        }
    }

    #[test]
    fn directions_are_unit_and_keep_the_azimuth() {
        let lens = Fisheye {
            model: Model::Equisolid,
            fov: 190.0 * DEGREE,
        };
        let (width, height) = (64, 36);
        for y in 0..height {
            for x in 0..width {
                let direction = lens.direction(width, height, x, y).unwrap();
                let length = direction.iter().map(|c| c * c).sum::<f64>().sqrt();
                assert!((length - 1.0).abs() < 1e-12);
                let offset_x = x as f64 + 0.5 - 32.0;
                let offset_y = y as f64 + 0.5 - 18.0;
                let azimuth = direction[1].atan2(direction[0]);
                assert!((azimuth - offset_y.atan2(offset_x)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn lines_through_the_centre_stay_straight_in_the_source() {
        // A radial line of output pixels maps to a line through the source centre with the
        // same slope once NDC is scaled back by the tangents.
        let lens = Fisheye {
            model: Model::Stereographic,
            fov: 120.0 * DEGREE,
        };
        let (width, height) = (401, 301);
        let tan_x = lens.source_tan_x(width, height);
        let tan_y = tan_x * height as f64 / width as f64;
        for step in 1..100 {
            let (x, y) = (200 + step, 150 + step);
            let Some((ndc_x, ndc_y)) = lens.source_ndc(width, height, x, y, tan_x) else {
                continue;
            };
            assert!((ndc_y * tan_y / (ndc_x * tan_x) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn mirrored_pixels_mirror_the_source_coordinates() {
        let lens = Fisheye {
            model: Model::Equidistant,
            fov: 170.0 * DEGREE,
        };
        let (width, height) = (96, 54);
        let tan_x = lens.source_tan_x(width, height);
        for y in 0..height {
            for x in 0..width {
                let here = lens.source_ndc(width, height, x, y, tan_x);
                let across = lens.source_ndc(width, height, width - 1 - x, y, tan_x);
                let below = lens.source_ndc(width, height, x, height - 1 - y, tan_x);
                assert_eq!(here.is_some(), across.is_some());
                assert_eq!(here.is_some(), below.is_some());
                if let (Some(a), Some(b), Some(c)) = (here, across, below) {
                    assert!((a.0 + b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12);
                    assert!((a.0 - c.0).abs() < 1e-12 && (a.1 + c.1).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn source_tan_x_is_the_smallest_that_covers() {
        let (width, height) = (160, 90);
        for model in MODELS {
            for degrees in [60.0, 120.0, 170.0, 200.0, 260.0] {
                let lens = Fisheye {
                    model,
                    fov: degrees * DEGREE,
                };
                if lens.focal_px(width).is_none() {
                    continue;
                }
                let every_pixel = (0..height)
                    .flat_map(|y| (0..width).map(move |x| (x, y)))
                    .filter_map(|(x, y)| lens.needed_tan_x(width, height, x, y))
                    .fold(0.0, f64::max);
                let expected = every_pixel.min(MAX_SOURCE_HALF_ANGLE.tan());
                let tan_x = lens.source_tan_x(width, height);
                assert!(
                    (tan_x - expected).abs() < 1e-12 * expected,
                    "{model:?} {degrees}°"
                );
            }
        }
    }

    #[test]
    fn covered_pixels_are_those_below_the_cap_when_it_does_not_bind() {
        let lens = Fisheye {
            model: Model::Equisolid,
            fov: 120.0 * DEGREE,
        };
        let (width, height) = (160, 90);
        let tan_x = lens.source_tan_x(width, height);
        assert!(tan_x < MAX_SOURCE_HALF_ANGLE.tan());
        let mut lost_when_narrower = false;
        for y in 0..height {
            for x in 0..width {
                let (theta, _) = lens.pixel_angles(width, height, x, y).unwrap();
                let covered = lens.source_ndc(width, height, x, y, tan_x).is_some();
                assert_eq!(covered, theta < MAX_SOURCE_HALF_ANGLE);
                let narrower = lens.source_ndc(width, height, x, y, tan_x * (1.0 - 1e-9));
                lost_when_narrower |= covered && narrower.is_none();
            }
        }
        assert!(lost_when_narrower, "a narrower source must lose a pixel");
    }

    #[test]
    fn coverage_full_at_90_degrees_partial_at_200() {
        let (width, height) = (320, 180);
        let narrow = Fisheye {
            model: Model::Equidistant,
            fov: 90.0 * DEGREE,
        };
        assert_eq!(narrow.coverage(width, height), 1.0);
        let wide = Fisheye {
            model: Model::Equidistant,
            fov: 200.0 * DEGREE,
        };
        let coverage = wide.coverage(width, height);
        assert!(coverage > 0.3 && coverage < 1.0, "{coverage}");
        // Pixels behind the camera are never covered.
        let tan_x = wide.source_tan_x(width, height);
        assert_eq!(wide.source_ndc(width, height, 0, height / 2, tan_x), None);
    }
}
