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
    /// World → light clip space (orthographic, depth 0 at the light's side, 1 far).
    pub light_clip_from_world: Mat4,
    /// World → (u, v, depth) in [0, 1]: what the forward pass samples with.
    pub shadow_from_world: Mat4,
    /// World-space size of one shadow-map texel (the larger of its two sides).
    pub texel_world: f32,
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
    let light_clip_from_world = projection * light_view;
    // Clip (x, y) in [−1, 1] → uv in [0, 1]; the shadow pass uses a positive-height viewport,
    // so v grows with clip y, as it does with the framebuffer row.
    let uv_from_clip = Mat4::from_translation(Vec3::new(0.5, 0.5, 0.0))
        * Mat4::from_scale(Vec3::new(0.5, 0.5, 1.0));
    Some(ShadowFrustum {
        light_clip_from_world,
        shadow_from_world: uv_from_clip * light_clip_from_world,
        texel_world: (right - left).max(top - bottom) / size as f32,
        depth_range: far - near,
    })
}
