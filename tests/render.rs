//! Small headless renders of the default scene (256×256, under validation) with checks that can
//! fail: lighting direction, HDR emission, background, toon band counts, sRGB encoding paths.

mod common;

use std::collections::BTreeSet;

use glam::Vec3;

use avance::color::tonemap::Operator;
use avance::frame::{Config, Renderer, Toon, BACKGROUND_RADIANCE};
use avance::passes::tonemap::DisplayEncoding;
use avance::scene::camera::View;
use avance::scene::gltf::load;
use avance::scene::Scene;

const SIZE: u32 = 256;

struct Frame {
    scene: Scene,
    view: View,
    hdr: Vec<[f32; 4]>,
    display: image::RgbaImage,
}

impl Frame {
    fn hdr_at(&self, x: f32, y: f32) -> [f32; 4] {
        let (x, y) = (x.floor() as u32, y.floor() as u32);
        assert!(
            x < SIZE && y < SIZE,
            "pixel ({x}, {y}) is outside the image"
        );
        self.hdr[(y * SIZE + x) as usize]
    }

    fn pixel_of(&self, world: Vec3) -> (f32, f32) {
        let (x, y, _) = self
            .view
            .project(world, SIZE, SIZE)
            .expect("point in front of the camera");
        (x, y)
    }
}

fn render(toon: Toon, encoding: DisplayEncoding) -> Frame {
    render_with(toon, encoding, true)
}

fn render_with(toon: Toon, encoding: DisplayEncoding, shadows: bool) -> Frame {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let config = Config {
        width: SIZE,
        height: SIZE,
        encoding,
        frames_in_flight: 1,
        shadows: shadows.then(Default::default),
        // The display is checked against the tonemapped forward image: no post pass between.
        bloom: None,
        ..Config::default()
    };
    let device = &context.device;
    let mut renderer = Renderer::new(&context, &scene, config).unwrap();
    renderer.params.toon = toon;
    renderer.params.tonemap.operator = Operator::Hable;
    renderer.params.tonemap.exposure_ev = 1.0;
    renderer.render(&context).unwrap();
    let stats = renderer.finish(device).unwrap();
    let names: Vec<&str> = stats[0].passes.iter().map(|p| p.name.as_str()).collect();
    let expected: &[&str] = if shadows {
        &["shadow", "forward", "tonemap"]
    } else {
        &["forward", "tonemap"]
    };
    assert_eq!(
        names, expected,
        "the timing table lists exactly the passes that ran"
    );
    let hdr = renderer.read_hdr(device).unwrap();
    let display = renderer.read_display(device).unwrap();
    let view = renderer.view;
    renderer.destroy(device).unwrap();
    common::finish(context);
    Frame {
        scene,
        view,
        hdr,
        display,
    }
}

/// Pixels of the course-pink sphere: base (1, 0.5, 0.5) × a grey-ish light, so g/r ≈ 0.5 and
/// b ≈ g (a little more where the white specular lobe adds to all three). Nothing else in the
/// default scene has that hue.
fn is_sphere_colour(rgb: [f32; 4]) -> bool {
    rgb[0] > 0.0
        && (0.4..0.65).contains(&(rgb[1] / rgb[0]))
        && (0.8..1.2).contains(&(rgb[2] / rgb[1].max(1e-9)))
}

/// Sphere pixels inside 95 % of its projected radius.
fn sphere_pixels(frame: &Frame) -> Vec<[f32; 4]> {
    let draw = frame.scene.draw_named("sphere").unwrap();
    let center = draw.bounds.center();
    let radius = (draw.bounds.max.x - draw.bounds.min.x) * 0.5;
    let (cx, cy) = frame.pixel_of(center);
    let right = frame
        .view
        .view_from_world
        .inverse()
        .transform_vector3(Vec3::X);
    let (ex, ey) = frame.pixel_of(center + right * radius);
    let pixel_radius = ((ex - cx).powi(2) + (ey - cy).powi(2)).sqrt() * 0.95;
    let mut pixels = Vec::new();
    for y in 0..SIZE {
        for x in 0..SIZE {
            let (dx, dy) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
            let texel = frame.hdr[(y * SIZE + x) as usize];
            if dx * dx + dy * dy < pixel_radius * pixel_radius && is_sphere_colour(texel) {
                pixels.push(texel);
            }
        }
    }
    assert!(
        pixels.len() > 500,
        "only {} sphere pixels found",
        pixels.len()
    );
    pixels
}

#[test]
fn lighting_emission_and_background() {
    let frame = render(Toon::Off, DisplayEncoding::Shader);
    let draw = frame.scene.draw_named("sphere").unwrap();
    let (center, radius) = (
        draw.bounds.center(),
        (draw.bounds.max.x - draw.bounds.min.x) * 0.5,
    );
    // Two points on the camera-facing half of the sphere: one turned towards the sun, one away.
    let to_camera = (frame.view.position - center).normalize();
    let to_light = -frame.scene.lights[0].direction;
    let across = (to_light - to_camera * to_light.dot(to_camera)).normalize();
    let lit = center + radius * (0.6 * across + 0.8 * to_camera);
    let unlit = center + radius * (-0.6 * across + 0.8 * to_camera);
    let (lit_pixel, unlit_pixel) = (frame.pixel_of(lit), frame.pixel_of(unlit));
    let (lit_hdr, unlit_hdr) = (
        frame.hdr_at(lit_pixel.0, lit_pixel.1),
        frame.hdr_at(unlit_pixel.0, unlit_pixel.1),
    );
    assert!(
        is_sphere_colour(lit_hdr) && is_sphere_colour(unlit_hdr),
        "probe points missed the sphere: {lit_hdr:?} {unlit_hdr:?}"
    );
    assert!(
        common::luminance(lit_hdr) > 4.0 * common::luminance(unlit_hdr),
        "lit side {lit_hdr:?} is not clearly brighter than the unlit side {unlit_hdr:?}"
    );

    let orb = frame
        .scene
        .draw_named("emissive_orb")
        .unwrap()
        .bounds
        .center();
    let (x, y) = frame.pixel_of(orb);
    let emission = frame.hdr_at(x, y);
    assert!(
        emission[0] > 1.0,
        "the emissive orb should exceed 1.0 in HDR, got {emission:?}"
    );

    // The top row looks past the ground into the background. The clear colour is converted to
    // f16 with the driver's rounding (lavapipe truncates 0.02 to 0.019989): allow one f16 step.
    let is_background = |texel: [f32; 4]| {
        texel
            .iter()
            .zip(BACKGROUND_RADIANCE)
            .all(|(a, b)| (a - b).abs() <= b * 2f32.powi(-10))
    };
    assert!(
        is_background(frame.hdr_at(1.0, 1.0)),
        "{:?}",
        frame.hdr_at(1.0, 1.0)
    );
    let top_row_background = (0..SIZE)
        .filter(|&x| is_background(frame.hdr[x as usize]))
        .count();
    assert!(
        top_row_background > SIZE as usize / 2,
        "only {top_row_background} background pixels on the top row"
    );
    // Where nothing is drawn the display shows the tonemapped background, not black or white.
    let shown = frame.display.get_pixel(1, 1).0;
    assert!(
        shown[2] > shown[0] && shown[2] < 128,
        "background displays as {shown:?}"
    );
}

fn distinct_levels(pixels: &[[f32; 4]]) -> BTreeSet<[u32; 3]> {
    pixels
        .iter()
        .map(|p| [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()])
        .collect()
}

#[test]
fn toon_bands_give_exactly_n_shades_across_the_lit_sphere() {
    for bands in [3, 5] {
        let frame = render(Toon::Bands(bands), DisplayEncoding::Shader);
        let levels = distinct_levels(&sphere_pixels(&frame));
        assert_eq!(
            levels.len(),
            bands as usize,
            "--toon {bands}: {} shades: {levels:?}",
            levels.len()
        );
    }
}

#[test]
fn course_toon_gives_its_four_shades_of_the_base_colour() {
    let frame = render(Toon::Course, DisplayEncoding::Shader);
    let pixels = sphere_pixels(&frame);
    let levels = distinct_levels(&pixels);
    assert_eq!(levels.len(), 4, "{levels:?}");
    let mut reds: Vec<f32> = levels.iter().map(|l| f32::from_bits(l[0])).collect();
    reds.sort_by(f32::total_cmp);
    // The sphere's base colour is (1, 0.5, 0.5): the shades are 0.2, 0.4, 0.6, 1.0 of it (in f16).
    for (red, expected) in reds.iter().zip([0.2f32, 0.4, 0.6, 1.0]) {
        assert!((red - expected).abs() < 1e-3, "shades {reds:?}");
    }
}

#[test]
fn shader_and_hardware_srgb_encodings_agree_within_one_code() {
    let shader = render(Toon::Off, DisplayEncoding::Shader);
    let hardware = render(Toon::Off, DisplayEncoding::Hardware);
    let mut worst = 0;
    for (a, b) in shader.display.pixels().zip(hardware.display.pixels()) {
        for c in 0..3 {
            worst = worst.max(a.0[c].abs_diff(b.0[c]));
        }
    }
    assert!(worst <= 1, "the two sRGB encodings differ by {worst} codes");
}

#[test]
fn shadows_off_records_no_shadow_pass_and_shadows_darken_the_ground() {
    // render_with asserts the timing table: no "shadow" entry when shadows are off.
    let without = render_with(Toon::Off, DisplayEncoding::Shader, false);
    let with = render_with(Toon::Off, DisplayEncoding::Shader, true);
    let darker = without
        .hdr
        .iter()
        .zip(&with.hdr)
        .filter(|(a, b)| common::luminance(**b) < 0.5 * common::luminance(**a))
        .count();
    assert!(
        darker > (SIZE * SIZE / 50) as usize,
        "only {darker} pixels are in shadow"
    );
}

#[test]
fn a_gpu_load_is_its_own_timed_pass_and_only_when_asked() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let config = Config {
        width: 64,
        height: 64,
        frames_in_flight: 1,
        gpu_load_ms: Some(1.0),
        bloom: None,
        ..Config::default()
    };
    let mut renderer = Renderer::new(&context, &scene, config).unwrap();
    renderer.render(&context).unwrap();
    let stats = renderer.finish(&context.device).unwrap();
    let names: Vec<&str> = stats[0].passes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["shadow", "gpu_load", "forward", "tonemap"]);
    assert!(stats[0].passes[1].gpu_ms.is_some());
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
}

/// A texture over the device's limit is refused before the scene allocates anything, and a
/// failed renderer leaves no allocation behind (gpu-allocator's live count is unchanged).
#[test]
fn a_scene_the_device_cannot_hold_leaves_no_allocation_behind() {
    let context = common::context();
    let mut scene = load(&common::default_scene()).unwrap();
    let limit = context.device.properties.limits.max_image_dimension2_d;
    scene.textures[0].width = limit + 1;
    let before = context.device.live_allocations();
    let config = Config {
        width: 64,
        height: 64,
        frames_in_flight: 1,
        ..Config::default()
    };
    let error = match Renderer::new(&context, &scene, config) {
        Ok(_) => panic!("a texture over the device limit was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(error.contains("over the device limit"), "{error}");
    assert_eq!(
        context.device.live_allocations(),
        before,
        "the failed upload leaked"
    );
    common::finish(context);
}
