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
    /// A point light's cube: its six faces' near and far planes around `position`
    /// ([`cube_face_clip_from_world`]); None for one-face maps.
    pub cube: Option<Cube>,
}

/// A point light's cube map, stored as a 3 × 2 atlas of its faces in one 2D depth target (face
/// k at column k mod 3, row k div 3): +x, −x, +y, −y, +z, −z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cube {
    pub position: Vec3,
    pub near: f32,
    pub far: f32,
}

/// Each face's (axis, right, up): a point at d from the light lands on the face whose axis is
/// d's major component, at (s, t) = (d·right, d·up) / (d·axis) — the cube-map convention of the
/// Vulkan spec (§16.5.4, "Cube map face selection"), which `forward_shading.glsl` repeats.
pub const CUBE_FACES: [[Vec3; 3]; 6] = [
    [Vec3::X, Vec3::NEG_Z, Vec3::NEG_Y],
    [Vec3::NEG_X, Vec3::Z, Vec3::NEG_Y],
    [Vec3::Y, Vec3::X, Vec3::Z],
    [Vec3::NEG_Y, Vec3::X, Vec3::NEG_Z],
    [Vec3::Z, Vec3::X, Vec3::NEG_Y],
    [Vec3::NEG_Z, Vec3::NEG_X, Vec3::NEG_Y],
];

/// World → clip of cube face `face`: clip (x, y) = (d·right, d·up), w = d·axis (the distance
/// along the face's axis), depth = far/(far − near) · (1 − near/w) (standard Z, LESS), for
/// d = p − position.
pub fn cube_face_clip_from_world(cube: &Cube, face: usize) -> Mat4 {
    let [axis, right, up] = CUBE_FACES[face];
    let (n, f) = (cube.near, cube.far);
    let (a, b) = (f / (f - n), f * n / (f - n));
    let row = |v: Vec3, w: f32| Vec4::new(v.x, v.y, v.z, w - v.dot(cube.position));
    let z = Vec4::new(
        axis.x * a,
        axis.y * a,
        axis.z * a,
        -a * axis.dot(cube.position) - b,
    );
    // The four rows, transposed into glam's columns.
    Mat4::from_cols(row(right, 0.0), row(up, 0.0), z, row(axis, 0.0)).transpose()
}

/// Smallest near/far ratio of a point light's cube (as a spot light's).
const POINT_MIN_NEAR_FAR_RATIO: f32 = 1e-3;

/// A point light's cube: far at the scene bound farthest from the light, near at the nearest
/// (or far × 1e-3 when the light is inside the bounds). Faces of `size` texels.
pub fn fit_point(position: Vec3, scene: &Aabb, size: u32) -> Option<ShadowFrustum> {
    let far = scene
        .corners()
        .iter()
        .map(|c| (*c - position).abs().max_element())
        .fold(0.0f32, f32::max)
        * (1.0 + DEPTH_MARGIN);
    if far.is_nan() || far <= 0.0 {
        return None;
    }
    let outside = (scene.min - position)
        .max(position - scene.max)
        .max(Vec3::ZERO);
    let nearest = outside.max_element() * (1.0 - DEPTH_MARGIN);
    let near = nearest.max(far * POINT_MIN_NEAR_FAR_RATIO);
    Some(ShadowFrustum {
        light_clip_from_world: Mat4::IDENTITY,
        // A face spans 90°: at distance w along its axis a texel is 2 w / size wide.
        texel_scale: 2.0 / size as f32,
        perspective: true,
        depth_range: far - near,
        cube: Some(Cube {
            position,
            near,
            far,
        }),
    })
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
        cube: None,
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
        cube: None,
    })
}
