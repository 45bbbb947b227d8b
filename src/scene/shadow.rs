//! The directional light's shadow frustum, fitted to what can cast onto visible receivers.
//!
//! Receivers are what the camera can see: the box around the camera frustum's corners, cut by
//! the scene bounds. The light's orthographic frustum covers the receivers across (x, y) and
//! extends in depth from the receivers' far side back *towards the light* to the nearest scene
//! bound, so a caster outside the camera's view still lands in the map. Nothing else is covered:
//! every texel is spent where a visible shadow can fall.

use glam::{Mat4, Vec3, Vec4};

use crate::scene::camera::View;
use crate::scene::Aabb;

/// Texels of margin around the receivers across (x, y): the widest filter (PCF 5×5, Poisson
/// radius 2.5) reads this far beyond its centre texel.
const FILTER_MARGIN_TEXELS: f32 = 3.0;
/// Relative slack in depth so receivers exactly on the far plane are inside.
const DEPTH_MARGIN: f32 = 0.01;

#[derive(Clone, Copy, Debug)]
pub struct ShadowFrustum {
    /// World → light clip space (depth 0 at the light's side, 1 far; standard Z).
    pub light_clip_from_world: Mat4,
    /// World size of one texel: constant for an orthographic map, per unit of light-space depth
    /// for a perspective (spot) map.
    pub texel_scale: f32,
    pub perspective: bool,
    /// Depth extent of the frustum, world units.
    pub depth_range: f32,
}

/// The camera frustum's eight corners in world space.
pub fn camera_corners(view: &View) -> [Vec3; 8] {
    let inverse = view.clip_from_world().inverse();
    let mut corners = [Vec3::ZERO; 8];
    for (i, corner) in corners.iter_mut().enumerate() {
        let x = if i & 1 == 0 { -1.0 } else { 1.0 };
        let y = if i & 2 == 0 { -1.0 } else { 1.0 };
        // Reversed-Z: depth 1 is the near plane, 0 the far plane.
        let z = if i & 4 == 0 { 1.0 } else { 0.0 };
        let p = inverse * Vec4::new(x, y, z, 1.0);
        *corner = p.truncate() / p.w;
    }
    corners
}

/// None when the camera sees nothing of the scene (no receivers) or the light has no direction.
pub fn fit_directional(
    view: &View,
    scene: &Aabb,
    direction: Vec3,
    size: u32,
) -> Option<ShadowFrustum> {
    let direction = direction.try_normalize()?;
    let mut seen = Aabb::EMPTY;
    for c in camera_corners(view) {
        seen.extend(c);
    }
    let receivers = Aabb {
        min: seen.min.max(scene.min),
        max: seen.max.min(scene.max),
    };
    if receivers.is_empty() {
        return None;
    }
    let up = if direction.y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let light_view = Mat4::look_to_rh(receivers.center(), direction, up);
    let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for c in receivers.corners() {
        let p = light_view.transform_point3(c);
        min = min.min(p);
        max = max.max(p);
    }
    // Towards the light is +z in light view space: anything up to the scene's nearest bound casts.
    let toward_light = scene
        .corners()
        .iter()
        .map(|c| light_view.transform_point3(*c).z)
        .fold(max.z, f32::max);
    let (near, far) = (-toward_light, -min.z);
    let depth_range = (far - near).max(f32::MIN_POSITIVE);
    let (near, far) = (
        near - depth_range * DEPTH_MARGIN,
        far + depth_range * DEPTH_MARGIN,
    );
    let texel_guess = (max.x - min.x).max(max.y - min.y) / size as f32;
    let pad = texel_guess * FILTER_MARGIN_TEXELS;
    let (left, right, bottom, top) = (min.x - pad, max.x + pad, min.y - pad, max.y + pad);
    let projection = Mat4::orthographic_rh(left, right, bottom, top, near, far);
    // The shadow pass uses a positive-height viewport, so v = clip y · ½ + ½ grows with the
    // framebuffer row, as texture v does: the forward pass maps clip (x, y) to uv that way.
    Some(ShadowFrustum {
        light_clip_from_world: projection * light_view,
        texel_scale: (right - left).max(top - bottom) / size as f32,
        perspective: false,
        depth_range: far - near,
    })
}

/// Smallest near/far ratio of a spot light's frustum, when the scene surrounds the light:
/// standard-Z perspective depth keeps ~far/near × 2⁻²⁴ resolution at the far plane, so 1e-3
/// still resolves 1e-4 of the range there.
const SPOT_MIN_NEAR_FAR_RATIO: f32 = 1e-3;
/// Widest spot frustum: a perspective projection degenerates at 180°.
const SPOT_MAX_FOV: f32 = 170.0 * std::f32::consts::PI / 180.0;

/// A spot light's perspective frustum: its outer cone, depth fitted to the scene bounds. None
/// when the whole scene is behind the light.
pub fn fit_spot(
    position: Vec3,
    direction: Vec3,
    outer_cone: f32,
    scene: &Aabb,
    size: u32,
) -> Option<ShadowFrustum> {
    let direction = direction.try_normalize()?;
    let up = if direction.y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    let light_view = Mat4::look_to_rh(position, direction, up);
    let depths = scene.corners().map(|c| -light_view.transform_point3(c).z);
    let far = depths.iter().copied().fold(f32::NEG_INFINITY, f32::max) * (1.0 + DEPTH_MARGIN);
    if far <= 0.0 {
        return None;
    }
    let nearest = depths.iter().copied().fold(f32::INFINITY, f32::min) * (1.0 - DEPTH_MARGIN);
    let near = nearest.max(far * SPOT_MIN_NEAR_FAR_RATIO);
    let fov = (2.0 * outer_cone).clamp(1e-3, SPOT_MAX_FOV);
    Some(ShadowFrustum {
        light_clip_from_world: Mat4::perspective_rh(fov, 1.0, near, far) * light_view,
        // A texel at light-space depth d is 2 d tan(fov/2) / size wide.
        texel_scale: 2.0 * (fov * 0.5).tan() / size as f32,
        perspective: true,
        depth_range: far - near,
    })
}
