//! The view and projection, with the depth range fitted to the scene.
//!
//! Depth is **reversed-Z with a finite range** fitted to the scene bounds: near maps to 1, far
//! to 0, and a D32 float buffer keeps nearly constant relative precision over the whole range.
//! An infinite far plane would cost little precision with reversed-Z, but the bounds are known,
//! so the frustum is fitted to them: nothing past the scene is inside it, and later passes that
//! reconstruct positions from depth (SSAO, DOF, motion blur) get a range that means something.

use glam::{Mat4, Vec3};

use crate::scene::{Aabb, Camera};

/// Smallest near/far ratio: when the camera is inside the bounds, near is far × this. With
/// reversed-Z in f32 depth, 1e-5 still leaves ~2⁻²³-relative precision across the range.
const MIN_NEAR_FAR_RATIO: f32 = 1e-5;
/// Slack around the bounds so geometry exactly on a bound plane is not clipped by rounding.
const DEPTH_RANGE_MARGIN: f32 = 1.01;
/// Vertical field of view of the default camera, radians (45°).
const DEFAULT_YFOV: f32 = std::f32::consts::FRAC_PI_4;
/// Direction from the scene centre to the default camera: above, in front and to the right.
const DEFAULT_VIEW_DIRECTION: Vec3 = Vec3::new(0.55, 0.45, 1.0);

#[derive(Clone, Copy, Debug)]
pub struct View {
    pub position: Vec3,
    pub view_from_world: Mat4,
    /// Right-handed, y up in clip space: the pass flips y with a negative viewport height.
    pub clip_from_view: Mat4,
    pub near: f32,
    pub far: f32,
    /// Vertical field of view, radians; 0 for an orthographic view.
    pub yfov: f32,
    /// An orthographic view's half height, view units; None: perspective.
    pub ymag: Option<f32>,
}

impl View {
    pub fn clip_from_world(&self) -> Mat4 {
        self.clip_from_view * self.view_from_world
    }

    /// Pixel coordinates (x right, y down, origin top-left) and depth of a world point, or None
    /// when it is behind the camera.
    pub fn project(&self, world: Vec3, width: u32, height: u32) -> Option<(f32, f32, f32)> {
        let clip = self.clip_from_world() * world.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some((
            (ndc.x * 0.5 + 0.5) * width as f32,
            (0.5 - ndc.y * 0.5) * height as f32,
            ndc.z,
        ))
    }
}

/// The file's camera (its aspect ratio replaced by the image's), else a default camera that
/// frames the bounding sphere. Near and far are fitted to the bounds' corners either way.
pub fn fit(camera: Option<&Camera>, bounds: &Aabb, aspect: f32) -> View {
    let bounds = if bounds.is_empty() {
        Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        }
    } else {
        *bounds
    };
    let ymag = camera.and_then(|c| c.ymag);
    let (view_from_world, yfov) = match camera {
        Some(camera) => (camera.world_from_view.inverse(), camera.yfov),
        None => {
            let center = bounds.center();
            let radius = bounds.radius().max(1e-6);
            let distance = radius / (DEFAULT_YFOV * 0.5).sin();
            let eye = center + DEFAULT_VIEW_DIRECTION.normalize() * distance;
            (Mat4::look_at_rh(eye, center, Vec3::Y), DEFAULT_YFOV)
        }
    };
    // View space looks down −Z: the depth of a point is −z.
    let depths = bounds
        .corners()
        .map(|c| -view_from_world.transform_point3(c).z);
    let farthest = depths.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let nearest = depths.iter().copied().fold(f32::INFINITY, f32::min);
    let far = if farthest > 0.0 {
        farthest * DEPTH_RANGE_MARGIN
    } else {
        1.0
    };
    let near = (nearest / DEPTH_RANGE_MARGIN).max(far * MIN_NEAR_FAR_RATIO);
    let clip_from_view = match ymag {
        Some(ymag) => reversed_z_orthographic(ymag, aspect, near, far),
        None => reversed_z_perspective(yfov, aspect, near, far),
    };
    View {
        position: view_from_world.inverse().transform_point3(Vec3::ZERO),
        view_from_world,
        clip_from_view,
        near,
        far,
        yfov: if ymag.is_some() { 0.0 } else { yfov },
        ymag,
    }
}

/// Orthographic projection of half height `ymag` (half width `ymag · aspect`) with depth 1 at
/// `near` and 0 at `far`, linear in between: glam's [0, 1]-depth projection with the two planes
/// swapped, as for the perspective one.
pub fn reversed_z_orthographic(ymag: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let xmag = ymag * aspect;
    Mat4::orthographic_rh(-xmag, xmag, -ymag, ymag, far, near)
}

/// `view` with another vertical field of view (the fisheye's wider source frame), same depth
/// range.
pub fn with_yfov(view: &View, yfov: f32, aspect: f32) -> View {
    View {
        clip_from_view: reversed_z_perspective(yfov, aspect, view.near, view.far),
        yfov,
        ymag: None,
        ..*view
    }
}

/// Perspective projection with depth 1 at `near` and 0 at `far`: glam's [0, 1]-depth projection
/// with the two planes swapped.
pub fn reversed_z_perspective(yfov: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    Mat4::perspective_rh(yfov, aspect, far, near)
}
