//! The viewer's camera: an orbit around a target point (yaw, pitch, distance), panned in the
//! view plane and zoomed along the view direction, made from whatever camera the frame has now
//! (the file's, the default framing, an earlier orbit) and turned back into a [`Camera`] that
//! [`super::camera::fit`] fits near and far planes to.

use glam::{Mat4, Vec3};

use super::camera::View;
use super::{Aabb, Camera};

/// The steepest pitch, radians: short of the poles, where yaw is undefined.
pub const MAX_PITCH: f32 = 89.0 * std::f32::consts::PI / 180.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub target: Vec3,
    /// Eye to target, world units (> 0).
    pub distance: f32,
    /// Around +Y, radians; 0 looks down −Z (the eye on +Z of the target).
    pub yaw: f32,
    /// Above the target's horizontal plane, radians, within ±[`MAX_PITCH`].
    pub pitch: f32,
    /// The lens: a perspective field (radians) or an orthographic half height.
    pub yfov: f32,
    pub ymag: Option<f32>,
    /// The scene's size, to keep zoom and pan in proportion.
    radius: f32,
}

impl Orbit {
    /// The orbit that sees what `view` sees: its eye and direction, the target where the view
    /// axis passes closest to the centre of `bounds` (at least a hundredth of their radius ahead).
    pub fn from_view(view: &View, bounds: &Aabb) -> Orbit {
        let world_from_view = view.view_from_world.inverse();
        let eye = world_from_view.transform_point3(Vec3::ZERO);
        let forward = (-world_from_view.z_axis.truncate()).normalize_or(Vec3::NEG_Z);
        let (centre, radius) = match bounds.is_empty() {
            true => (Vec3::ZERO, 1.0),
            false => (bounds.center(), bounds.radius().max(1e-6)),
        };
        let distance = (centre - eye).dot(forward).max(radius * 0.01);
        let mut orbit = Orbit {
            target: eye + forward * distance,
            distance,
            yaw: 0.0,
            pitch: 0.0,
            yfov: view.yfov,
            ymag: view.ymag,
            radius,
        };
        let back = -forward;
        orbit.pitch = back.y.clamp(-1.0, 1.0).asin().clamp(-MAX_PITCH, MAX_PITCH);
        orbit.yaw = back.x.atan2(back.z);
        orbit
    }

    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vec3::new(sy * cp, sp, cy * cp)
    }

    pub fn world_from_view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye(), self.target, Vec3::Y).inverse()
    }

    /// Turns the eye around the target (radians; the pitch stops short of the poles).
    pub fn rotate(&mut self, yaw: f32, pitch: f32) {
        self.yaw = (self.yaw + yaw).rem_euclid(std::f32::consts::TAU);
        self.pitch = (self.pitch + pitch).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Moves eye and target together in the view plane, by fractions of the view's half height
    /// at the target (x right, y up): a drag across the whole window moves the scene with it.
    pub fn pan(&mut self, x: f32, y: f32) {
        let world_from_view = self.world_from_view();
        let right = world_from_view.x_axis.truncate();
        let up = world_from_view.y_axis.truncate();
        let half_height = match self.ymag {
            Some(ymag) => ymag,
            None => self.distance * (self.yfov * 0.5).tan(),
        };
        self.target += (right * x + up * y) * half_height;
    }

    /// Scales the distance (a perspective lens) or the half height (orthographic) by `factor`
    /// (< 1 comes closer), kept within a thousandth and a hundred times the scene's radius.
    pub fn zoom(&mut self, factor: f32) {
        let factor = if factor.is_finite() && factor > 0.0 {
            factor
        } else {
            1.0
        };
        let (lo, hi) = (self.radius * 1e-3, self.radius * 100.0);
        match &mut self.ymag {
            Some(ymag) => *ymag = (*ymag * factor).clamp(lo, hi),
            None => self.distance = (self.distance * factor).clamp(lo, hi),
        }
    }

    /// The camera at this orbit, for [`super::camera::fit`].
    pub fn camera(&self) -> Camera {
        Camera {
            name: "orbit".into(),
            world_from_view: self.world_from_view(),
            yfov: self.yfov,
            aspect_ratio: None,
            ymag: self.ymag,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::camera::fit;

    fn bounds() -> Aabb {
        Aabb {
            min: Vec3::new(-2.0, 0.0, -1.0),
            max: Vec3::new(2.0, 1.5, 3.0),
        }
    }

    fn close(a: Mat4, b: Mat4) -> bool {
        a.abs_diff_eq(b, 1e-4)
    }

    #[test]
    fn an_orbit_made_from_a_view_gives_that_view_back() {
        let view = fit(None, &bounds(), 16.0 / 9.0);
        let orbit = Orbit::from_view(&view, &bounds());
        let again = fit(Some(&orbit.camera()), &bounds(), 16.0 / 9.0);
        assert!(close(again.view_from_world, view.view_from_world));
        assert!((again.yfov - view.yfov).abs() < 1e-6);
        // The target is on the view axis, at the centre's depth.
        let target_in_view = view.view_from_world.transform_point3(orbit.target);
        assert!(target_in_view.x.abs() < 1e-4 && target_in_view.y.abs() < 1e-4);
    }

    #[test]
    fn a_full_turn_comes_back_and_the_pitch_stops_short_of_the_poles() {
        let view = fit(None, &bounds(), 1.0);
        let mut orbit = Orbit::from_view(&view, &bounds());
        let start = orbit.world_from_view();
        for _ in 0..8 {
            orbit.rotate(std::f32::consts::TAU / 8.0, 0.0);
        }
        assert!(close(orbit.world_from_view(), start));
        orbit.rotate(0.0, 10.0);
        assert_eq!(orbit.pitch, MAX_PITCH);
        orbit.rotate(0.0, -20.0);
        assert_eq!(orbit.pitch, -MAX_PITCH);
        assert!(orbit.world_from_view().is_finite());
    }

    #[test]
    fn pan_moves_eye_and_target_together_and_zoom_undoes_itself() {
        let view = fit(None, &bounds(), 1.0);
        let mut orbit = Orbit::from_view(&view, &bounds());
        let (eye, target) = (orbit.eye(), orbit.target);
        orbit.pan(0.5, -0.25);
        let moved = orbit.target - target;
        assert!(moved.length() > 0.0);
        assert!(
            (orbit.eye() - eye - moved).length() < 1e-4,
            "the view turned"
        );
        let distance = orbit.distance;
        orbit.zoom(0.5);
        orbit.zoom(2.0);
        assert!((orbit.distance - distance).abs() < 1e-5 * distance);
        orbit.zoom(f32::NAN);
        orbit.zoom(0.0);
        assert!((orbit.distance - distance).abs() < 1e-5 * distance);
        orbit.zoom(1e-30);
        assert!(orbit.distance > 0.0, "zoomed through the target");
    }
}
