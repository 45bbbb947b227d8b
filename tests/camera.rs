//! The fitted reversed-Z depth range: the whole scene inside [0, 1], near at 1 and far at 0,
//! and sensible when the camera is inside the bounds or the scene is huge.

use glam::{Mat4, Vec3};

use avance::scene::camera::{fit, reversed_z_orthographic, reversed_z_perspective};
use avance::scene::{Aabb, Camera};

fn depth(projection: Mat4, view_depth: f32) -> f32 {
    let clip = projection * Vec3::new(0.0, 0.0, -view_depth).extend(1.0);
    clip.z / clip.w
}

#[test]
fn the_orthographic_projection_is_reversed_z_linear_and_depth_free_in_x_y() {
    let p = reversed_z_orthographic(2.0, 1.5, 0.25, 40.0);
    assert!((depth(p, 0.25) - 1.0).abs() < 1e-6);
    assert!(depth(p, 40.0).abs() < 1e-6);
    let middle = depth(p, (0.25 + 40.0) / 2.0);
    assert!((middle - 0.5).abs() < 1e-5, "linear in depth: {middle}");
    // A point's x, y on screen do not depend on its depth; the edges are at ±ymag·aspect, ±ymag.
    for d in [0.5, 10.0, 39.0] {
        let clip = p * glam::Vec4::new(3.0, 2.0, -d, 1.0);
        assert!((clip.x / clip.w - 1.0).abs() < 1e-6 && (clip.y / clip.w - 1.0).abs() < 1e-6);
    }
}

#[test]
fn reversed_z_maps_near_to_one_and_far_to_zero() {
    let p = reversed_z_perspective(0.8, 1.5, 0.25, 40.0);
    assert!((depth(p, 0.25) - 1.0).abs() < 1e-6);
    assert!(depth(p, 40.0).abs() < 1e-6);
    assert!(depth(p, 1.0) > depth(p, 2.0), "nearer must be greater");
}

fn corners_inside(bounds: &Aabb, camera: Option<&Camera>) -> f32 {
    let view = fit(camera, bounds, 16.0 / 9.0);
    assert!(
        view.near > 0.0 && view.far > view.near && view.near.is_finite() && view.far.is_finite()
    );
    let mut deepest: f32 = 1.0;
    for corner in bounds.corners() {
        let view_space = view.view_from_world.transform_point3(corner);
        if -view_space.z <= 0.0 {
            continue; // behind the camera: clipped by w, not by depth
        }
        let clip = view.clip_from_world() * corner.extend(1.0);
        let z = clip.z / clip.w;
        assert!(
            (0.0..=1.0).contains(&z),
            "corner {corner} has depth {z} outside [0, 1]"
        );
        deepest = deepest.min(z);
    }
    deepest
}

#[test]
fn the_default_camera_fits_the_bounds() {
    let bounds = Aabb {
        min: Vec3::new(-6.0, -0.1, -6.0),
        max: Vec3::new(6.0, 2.5, 6.0),
    };
    let deepest = corners_inside(&bounds, None);
    // The far plane hugs the farthest corner (1 % margin): its depth is just above 0.
    assert!(
        deepest < 0.05,
        "far plane not fitted: farthest corner at depth {deepest}"
    );
}

#[test]
fn a_camera_inside_the_bounds_still_gets_a_valid_range() {
    let bounds = Aabb {
        min: Vec3::splat(-10.0),
        max: Vec3::splat(10.0),
    };
    let camera = Camera {
        name: "inside".into(),
        world_from_view: Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0)),
        yfov: 1.0,
        aspect_ratio: None,
        ymag: None,
    };
    corners_inside(&bounds, Some(&camera));
}

#[test]
fn a_scene_scaled_by_1e4_keeps_its_depth_order() {
    let bounds = Aabb {
        min: Vec3::splat(-1e4),
        max: Vec3::splat(1e4),
    };
    let view = fit(None, &bounds, 1.0);
    let center = view.clip_from_world() * Vec3::ZERO.extend(1.0);
    let front = view.clip_from_world() * (view.position * 0.5).extend(1.0);
    assert!(
        front.z / front.w > center.z / center.w,
        "a point nearer the camera must have greater depth"
    );
}
