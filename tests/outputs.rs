//! The forward pass's outputs on demand, against what the project computes from the analysis
//! outputs (world positions and shading normals, f32): depth reconstructs the world position
//! through the inverse projection, view-space normals are the shading normals seen from the
//! camera, and velocity is the reprojection of each visible point into the previous frame, for
//! camera motion and for an object that moved.

mod common;

use glam::{Mat4, Vec2, Vec3, Vec4};

use avance::frame::{Analysis, Config, DebugView, Renderer};
use avance::scene::camera::View;
use avance::scene::gltf::load;
use avance::scene::Scene;

const WIDTH: u32 = 160;
const HEIGHT: u32 = 90;

fn renderer(context: &avance::vk::Context, scene: &Scene, debug: DebugView) -> Renderer {
    let config = Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        analysis: true,
        debug: Some(debug),
        ..Config::default()
    };
    Renderer::new(context, scene, config).unwrap()
}

/// Pixel centres (x right, y down) with what the analysis saw there (None: background).
fn drawn(analysis: &Analysis) -> Vec<(usize, Vec2, Vec3)> {
    analysis
        .position
        .iter()
        .enumerate()
        .filter(|(_, p)| p[3] == 1.0)
        .map(|(i, p)| {
            let (x, y) = (i as u32 % WIDTH, i as u32 / WIDTH);
            (
                i,
                Vec2::new(x as f32 + 0.5, y as f32 + 0.5),
                Vec3::new(p[0], p[1], p[2]),
            )
        })
        .collect()
}

/// Where `world` lands in pixels (x right, y down) through `clip_from_world`.
fn pixel(clip_from_world: Mat4, world: Vec3) -> Vec2 {
    let c = clip_from_world * world.extend(1.0);
    let ndc = c.truncate() / c.w;
    Vec2::new(
        (ndc.x * 0.5 + 0.5) * WIDTH as f32,
        (0.5 - ndc.y * 0.5) * HEIGHT as f32,
    )
}

#[test]
fn depth_reconstructs_the_world_position() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let mut renderer = renderer(&context, &scene, DebugView::Depth);
    renderer.render(&context).unwrap();
    let depth = renderer.read_depth(&context.device).unwrap();
    let analysis = renderer.read_analysis(&context.device).unwrap().unwrap();
    let view: View = renderer.view;
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
    let world_from_clip = view.clip_from_world().inverse();
    let points = drawn(&analysis);
    assert!(points.len() > (WIDTH * HEIGHT / 2) as usize);
    let mut worst = 0.0f32;
    for &(i, centre, world) in &points {
        let ndc = Vec2::new(
            centre.x / WIDTH as f32 * 2.0 - 1.0,
            1.0 - centre.y / HEIGHT as f32 * 2.0,
        );
        let p = world_from_clip * Vec4::new(ndc.x, ndc.y, depth[i], 1.0);
        let reconstructed = p.truncate() / p.w;
        let distance = (world - view.position).length();
        worst = worst.max((reconstructed - world).length() / distance);
    }
    // D32 reversed-Z keeps ~2⁻²³ relative depth; the f32 inverse and the interpolated position
    // add a few ULP of the distance: 1e-4 of it is a wide margin that a wrong matrix exceeds.
    assert!(
        worst < 1e-4,
        "worst reconstruction error {worst} of the distance"
    );
    let background = analysis
        .position
        .iter()
        .zip(&depth)
        .filter(|(p, _)| p[3] == 0.0);
    for (_, &d) in background {
        assert_eq!(d, 0.0, "reversed-Z clears to the far plane, 0");
    }
}

#[test]
fn view_space_normals_are_the_shading_normals_seen_from_the_camera() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let mut renderer = renderer(&context, &scene, DebugView::Normals);
    renderer.render(&context).unwrap();
    let normals = renderer.read_normals(&context.device).unwrap();
    let analysis = renderer.read_analysis(&context.device).unwrap().unwrap();
    let view_from_world = renderer.view.view_from_world;
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
    let mut worst = 0.0f32;
    for (i, _, _) in drawn(&analysis) {
        let n = analysis.normal_visibility[i];
        let expected = view_from_world
            .transform_vector3(Vec3::new(n[0], n[1], n[2]))
            .normalize();
        let got = Vec3::from(normals[i]);
        worst = worst.max(got.angle_between(expected));
    }
    // 10 bits a component: steps of 2/1023 in n · ½ + ½, at most ≈ 0.17° of angle after
    // normalising; 0.3° leaves room for the f16-free but still rounded shading normal.
    assert!(
        worst.to_degrees() < 0.3,
        "worst normal error {}°",
        worst.to_degrees()
    );
    for (n, p) in normals.iter().zip(&analysis.position) {
        if p[3] == 0.0 {
            assert_eq!(*n, [0.0; 3], "background normals stay cleared");
        }
    }
}

#[test]
fn velocity_is_the_reprojection_into_the_previous_frame() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let mut renderer = renderer(&context, &scene, DebugView::Velocity);
    let sphere = scene.draws.iter().position(|d| d.name == "sphere").unwrap();
    let sphere_from_world = scene.draws[sphere].world_from_object;
    renderer.render(&context).unwrap();
    let previous = renderer.view.clip_from_world();
    // The camera slides right and the sphere moves up between the two frames.
    let camera_step = Vec3::new(0.3, 0.0, 0.0);
    renderer.view.view_from_world *= Mat4::from_translation(-camera_step);
    renderer.view.position += camera_step;
    let sphere_step = Vec3::new(0.0, 0.25, 0.0);
    renderer.set_draw_transform(
        sphere,
        Mat4::from_translation(sphere_step) * sphere_from_world,
    );
    renderer.render(&context).unwrap();
    let velocity = renderer.read_velocity(&context.device).unwrap();
    let analysis = renderer.read_analysis(&context.device).unwrap().unwrap();
    let current = renderer.view.clip_from_world();
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
    let sphere_bounds = scene.draws[sphere].bounds;
    let (mut worst, mut on_sphere) = (0.0f32, 0);
    for (i, _, world) in drawn(&analysis) {
        // The sphere's point was sphere_step lower a frame ago; everything else stood still.
        let moved = (sphere_bounds.center() + sphere_step - world).length()
            < (sphere_bounds.max.x - sphere_bounds.min.x) * 0.5 * 1.01;
        let before = if moved { world - sphere_step } else { world };
        on_sphere += usize::from(moved);
        let expected = pixel(current, world) - pixel(previous, before);
        let got = Vec2::from(velocity[i]);
        worst = worst.max((got - expected).length() / expected.length().max(1.0));
    }
    assert!(on_sphere > 100, "only {on_sphere} sphere pixels");
    // RG16F keeps 11 bits: a motion of m pixels is good to m · 2⁻¹¹; the interpolated clip
    // positions and the CPU's f32 add less. 1 % of the motion fails a wrong matrix or sign.
    assert!(worst < 0.01, "worst velocity error {worst} of the motion");
}
