//! God rays (320×180, validation on): with the sun straight ahead, shafts brighten the sky around
//! it; an occluder darkens the shafts behind it; a sun behind the camera adds nothing, and the
//! fade is continuous as it turns; off adds nothing.

mod common;

use avance::frame::{Config, Renderer};
use avance::passes::god_rays::{self, sun_on_screen};
use avance::scene::gltf::load;
use common::animated::{write, Spec};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;

fn base(on: bool) -> Config {
    Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        bloom: None,
        keep_post: true,
        god_rays: on.then(god_rays::Config::default),
        ..Config::default()
    }
}

/// The post chain's HDR image (what the tonemap reads).
fn render(
    context: &avance::vk::Context,
    scene: &avance::scene::Scene,
    config: Config,
    away: bool,
) -> Vec<[f32; 4]> {
    let mut renderer = Renderer::new(context, scene, config).unwrap();
    if away {
        // The triangle far below the view: nothing occludes the sun.
        renderer.set_draw_transform(
            0,
            glam::Mat4::from_translation(glam::Vec3::new(0.0, -1e4, 0.0)),
        );
    }
    renderer.render(context).unwrap();
    renderer.finish(&context.device).unwrap();
    let image = renderer.read_post(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    image
}

/// The shafts alone: the image with god rays minus the image without, green channel.
fn shafts(with: &[[f32; 4]], without: &[[f32; 4]]) -> Vec<f32> {
    with.iter().zip(without).map(|(a, b)| a[1] - b[1]).collect()
}

#[test]
fn an_occluder_darkens_the_shafts_behind_it() {
    let context = common::context();
    let scene = load(&write(
        "rays",
        &Spec {
            values: &[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
            sun_ahead: true,
            ..Spec::default()
        },
    ))
    .unwrap();
    let open = shafts(
        &render(&context, &scene, base(true), true),
        &render(&context, &scene, base(false), true),
    );
    let blocked = shafts(
        &render(&context, &scene, base(true), false),
        &render(&context, &scene, base(false), false),
    );
    // Rays from sky pixels just outside the triangle run back through it to the sun: there the
    // occluder takes its share; sky above the triangle's top, between it and the sun's
    // surroundings, is the region "behind" the occluder as seen along the rays.
    let at = |x: u32, y: u32| (y * WIDTH + x) as usize;
    let centre = (WIDTH / 2, HEIGHT / 2);
    assert!(
        open[at(centre.0, centre.1)] > 0.05,
        "shafts at the sun: {}",
        open[at(centre.0, centre.1)]
    );
    assert!(open.iter().all(|v| *v >= -1e-3), "god rays only add light");
    // Pixels 30 and 40 px to the left and right of the sun, level with it: behind the
    // triangle's flanks.
    for dx in [-40i32, -30, 30, 40] {
        let x = (centre.0 as i32 + dx) as u32;
        let (o, b) = (open[at(x, centre.1)], blocked[at(x, centre.1)]);
        assert!(
            b < o,
            "({x}, {}): {b} with the occluder, {o} without",
            centre.1
        );
    }
    common::finish(context);
}

/// The sun behind the camera: no shafts at all; its screen-space fade falls continuously to 0
/// as the view turns away (no step over 0.06 for 1° turns: the steepest of smoothstep(0, 0.5, cos)).
#[test]
fn a_sun_behind_adds_nothing_and_the_fade_is_continuous() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let view = avance::scene::camera::fit(
        scene.camera.as_ref(),
        &scene.bounds,
        WIDTH as f32 / HEIGHT as f32,
    );
    let (to_sun, _) = god_rays::sun(&scene).unwrap();
    let (_, fade) = sun_on_screen(&view, to_sun);
    assert_eq!(fade, 0.0, "the default scene's sun is behind its camera");
    let with = render(&context, &scene, base(true), false);
    let without = render(&context, &scene, base(false), false);
    assert!(with == without, "a sun behind the camera changed the image");
    let mut last: Option<f32> = None;
    for degrees in 0..360 {
        let mut v = view;
        v.view_from_world =
            glam::Mat4::from_rotation_y((degrees as f32).to_radians()) * view.view_from_world;
        let (_, f) = sun_on_screen(&v, to_sun);
        if let Some(l) = last {
            assert!((f - l).abs() < 0.06, "{degrees}°: fade {l} → {f}");
        }
        last = Some(f);
    }
    common::finish(context);
}

#[test]
fn god_rays_off_add_no_pass_and_no_target() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let report = |config: Config| common::graph_report(&context, &scene, config);
    let off = report(base(false));
    assert!(!off.passes.iter().any(|p| p.name.starts_with("god_rays")));
    assert!(!off.targets.iter().any(|t| t.name.starts_with("god_rays")));
    let on = report(base(true));
    let names: Vec<&str> = on.passes.iter().map(|p| p.name.as_str()).collect();
    assert!(names.contains(&"god_rays_occlusion") && names.contains(&"god_rays_composite"));
    let half = on.targets.iter().find(|t| t.name == "god_rays").unwrap();
    assert_eq!((half.width, half.height), (WIDTH / 2, HEIGHT / 2));
    common::finish(context);
}
