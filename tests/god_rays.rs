//! God rays (320×180, validation on): with the sun straight ahead, shafts brighten the sky around
//! it; an occluder darkens the shafts behind it; a sun behind the camera adds nothing, and the
//! fade is continuous as it turns; off adds nothing. The march through the shadow map: a
//! medium that nothing shadows is the closed form, the shadow of an occluder is darker than the
//! open air beside it, a sun behind adds nothing, and without a key-light map it is an error.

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
        // The course's radial blur (the march's own tests are below).
        god_rays: on.then(|| god_rays::Config::default_for(god_rays::Method::Radial)),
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

/// The march at full or half resolution, with a scattering strong enough that the shafts stand
/// well above the HDR image's half-float steps.
fn march(resolution: god_rays::Resolution) -> Config {
    Config {
        god_rays: Some(god_rays::Config::march(32, resolution)),
        ..base(false)
    }
}

const MARCH_SCATTERING: f32 = 0.05;

fn render_march(
    context: &avance::vk::Context,
    scene: &avance::scene::Scene,
    config: Config,
    away: bool,
) -> (Vec<[f32; 4]>, avance::scene::camera::View) {
    let mut renderer = Renderer::new(context, scene, config).unwrap();
    renderer.params.god_rays.scattering = MARCH_SCATTERING;
    if away {
        renderer.set_draw_transform(
            0,
            glam::Mat4::from_translation(glam::Vec3::new(0.0, -1e4, 0.0)),
        );
    }
    let view = renderer.view;
    renderer.render(context).unwrap();
    renderer.finish(&context.device).unwrap();
    let image = renderer.read_post(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    (image, view)
}

/// Henyey–Greenstein with the reference's g (src/sweep/god_rays.rs PHASE_G), per steradian.
fn phase(cos: f64) -> f64 {
    let g = avance::sweep::god_rays::PHASE_G;
    (1.0 - g * g) / (4.0 * std::f64::consts::PI * (1.0 + g * g - 2.0 * g * cos).powf(1.5))
}

/// Nothing in the way of the sun (the occluder moved far below): every view ray is sky, lit
/// over its whole length, so the march is the closed form σ_s · π · colour · p(θ) · far, pixel
/// by pixel, within 2 %.
#[test]
fn the_march_of_an_unshadowed_medium_is_the_closed_form() {
    let context = common::context();
    let scene = load(&write(
        "march-open",
        &Spec {
            values: &[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
            sun_ahead: true,
            ..Spec::default()
        },
    ))
    .unwrap();
    let (to_sun, colour) = god_rays::sun(&scene).unwrap();
    let (without, _) = render_march(&context, &scene, base(false), true);
    let (with, view) = render_march(&context, &scene, march(god_rays::Resolution::Full), true);
    let gpu = shafts(&with, &without);
    let far = f64::from(god_rays::march_far(&view, &scene.bounds));
    let (_, fade) = sun_on_screen(&view, to_sun);
    assert_eq!(fade, 1.0, "the sun is ahead");
    let world_from_clip = view.clip_from_world().inverse();
    let mut worst = (0.0f64, 0, 0.0, 0.0);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let ndc = glam::Vec2::new(
                (x as f32 + 0.5) / WIDTH as f32 * 2.0 - 1.0,
                1.0 - (y as f32 + 0.5) / HEIGHT as f32 * 2.0,
            );
            let p = world_from_clip.project_point3(ndc.extend(0.5));
            let dir = (p - view.position).normalize();
            let closed = f64::from(MARCH_SCATTERING)
                * std::f64::consts::PI
                * f64::from(colour.y)
                * phase(f64::from(dir.dot(to_sun)))
                * far;
            let i = (y * WIDTH + x) as usize;
            let error = (f64::from(gpu[i]) - closed).abs() / closed;
            if error > worst.0 {
                worst = (error, i, f64::from(gpu[i]), closed);
            }
        }
    }
    assert!(
        worst.0 <= 0.02,
        "pixel {}: march {} against the closed form {} ({:.2} %)",
        worst.1,
        worst.2,
        worst.3,
        100.0 * worst.0
    );
    common::finish(context);
}

/// On the god-ray lesson (the sun low behind a colonnade), the reference says which view rays
/// run through the columns' shadows: over the fifth of the pixels whose rays it lights least
/// and the fifth it lights most (the open air beside), the march lights the same fraction of
/// the rays within 0.1. Both resolutions, 160×90.
#[test]
fn the_march_darkens_the_columns_shadows_where_the_reference_does() {
    use avance::reference::bvh::{scene_triangles, Bvh};
    use avance::sweep::god_rays::{reference, shafts, sweep_view};
    let context = common::context();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/lesson-god-rays.glb");
    let scene = load(&path).unwrap();
    let (width, height) = (160u32, 90u32);
    let (to_sun, colour) = god_rays::sun(&scene).unwrap();
    let view = sweep_view(&scene, to_sun, width as f32 / height as f32);
    let truth = reference(&scene, &view, width, height, 64, to_sun);
    // Each pixel's ray, unshadowed: its length to the first surface (or the sky's far end) ×
    // the phase; the reference over it is the lit fraction of the ray.
    let bvh = Bvh::new(scene_triangles(&scene));
    let far = god_rays::march_far(&view, &scene.bounds);
    let world_from_clip = view.clip_from_world().inverse();
    let unshadowed: Vec<f64> = (0..width * height)
        .map(|i| {
            let (x, y) = (i % width, i / width);
            let ndc = glam::Vec2::new(
                (x as f32 + 0.5) / width as f32 * 2.0 - 1.0,
                1.0 - (y as f32 + 0.5) / height as f32 * 2.0,
            );
            let dir = (world_from_clip.project_point3(ndc.extend(0.5)) - view.position).normalize();
            let end = bvh.closest(view.position, dir, far).map_or(far, |h| h.t);
            f64::from(end) * phase(f64::from(dir.dot(to_sun)))
        })
        .collect();
    let lit_ref: Vec<f64> = truth
        .iter()
        .zip(&unshadowed)
        .map(|(&t, &u)| f64::from(t) / u)
        .collect();
    let base = Config {
        width,
        height,
        frames_in_flight: 1,
        ..Config::default()
    };
    let mut params = avance::frame::FrameParams::default();
    params.god_rays.scattering = MARCH_SCATTERING;
    let scale = f64::from(MARCH_SCATTERING) * std::f64::consts::PI * f64::from(colour.y);
    for resolution in [god_rays::Resolution::Full, god_rays::Resolution::Half] {
        let config = god_rays::Config::march(32, resolution);
        let (gpu, _) = shafts(&context, &scene, &base, &params, &view, config, 0).unwrap();
        let mean_where = |keep: &dyn Fn(f64) -> bool| {
            let lit: Vec<f64> = (0..gpu.len())
                .filter(|&i| keep(lit_ref[i]))
                .map(|i| f64::from(gpu[i]) / (scale * unshadowed[i]))
                .collect();
            (lit.iter().sum::<f64>() / lit.len().max(1) as f64, lit.len())
        };
        // The fifth of the pixels the reference lights least and the fifth it lights most.
        let mut sorted = lit_ref.clone();
        sorted.sort_by(f64::total_cmp);
        let (low, high) = (sorted[sorted.len() / 5], sorted[sorted.len() * 4 / 5]);
        let (shadowed, _) = mean_where(&|f| f <= low);
        let (open, _) = mean_where(&|f| f >= high);
        let class_mean = |keep: &dyn Fn(f64) -> bool| {
            let v: Vec<f64> = lit_ref.iter().copied().filter(|&f| keep(f)).collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        let (ref_shadowed, ref_open) = (class_mean(&|f| f <= low), class_mean(&|f| f >= high));
        assert!(
            ref_open - ref_shadowed > 0.3,
            "the lesson's shadows: {ref_shadowed} against {ref_open}"
        );
        assert!(
            (shadowed - ref_shadowed).abs() < 0.1 && (open - ref_open).abs() < 0.1,
            "{resolution:?}: the march lights {shadowed:.3} of the rays the reference lights \
             {ref_shadowed:.3} of (its darkest fifth), {open:.3} where it lights {ref_open:.3} \
             (its brightest fifth)"
        );
    }
    common::finish(context);
}

/// The default scene's sun is behind its camera: the march adds nothing, bit for bit; and
/// without the key light's shadow map the march is a clear error.
#[test]
fn the_march_adds_nothing_with_the_sun_behind_and_needs_the_shadow_map() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    for resolution in [god_rays::Resolution::Full, god_rays::Resolution::Half] {
        let (with, _) = render_march(&context, &scene, march(resolution), false);
        let (without, _) = render_march(&context, &scene, base(false), false);
        assert!(
            with == without,
            "{resolution:?}: a sun behind the camera changed the image"
        );
    }
    let unshadowed = Config {
        shadows: None,
        ..march(god_rays::Resolution::Half)
    };
    let error = Renderer::new(&context, &scene, unshadowed)
        .err()
        .expect("an error");
    assert!(error.to_string().contains("shadow map"), "{error}");
    common::finish(context);
}

/// The half-resolution march's upsample as a compute kernel (a 4×4 window of half-resolution
/// texels slid down columns in registers) writes what the fragment kernel writes, texel for
/// texel, on the god-ray lesson at 160×90 (not a whole number of 16-pixel tiles), where its
/// shafts are there to compare.
#[test]
fn the_compute_upsample_writes_what_the_fragment_upsample_writes() {
    use avance::passes::tile::{Kernel, Kernels};
    let context = common::context();
    let path = format!("{}/assets/lesson-god-rays.glb", env!("CARGO_MANIFEST_DIR"));
    let scene = load(std::path::Path::new(&path)).unwrap();
    let config = |kernel: Kernel, on: bool| Config {
        width: 160,
        height: 90,
        kernels: Kernels::all(kernel),
        god_rays: on.then(|| god_rays::Config::march(16, god_rays::Resolution::Half)),
        ..base(false)
    };
    let fragment = render_march(&context, &scene, config(Kernel::Fragment, true), false).0;
    let compute = render_march(&context, &scene, config(Kernel::Compute, true), false).0;
    let without = render_march(&context, &scene, config(Kernel::Fragment, false), false).0;
    common::assert_same_texels("god_rays_upsample", &fragment, &compute, 160);
    let lit = shafts(&fragment, &without)
        .iter()
        .filter(|s| **s > 1e-3)
        .count();
    assert!(lit > fragment.len() / 4, "{lit} texels with shafts");
    common::finish(context);
}
