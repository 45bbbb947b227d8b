//! Outlines (160×90 … 320×180, validation on): the inverted hull rings an isolated object on
//! every side, its width in pixels holds at two distances (and in world units it shrinks), Sobel
//! draws no line inside a flat face but does on silhouettes, and outlines off add nothing.

mod common;

use avance::frame::{Config, Renderer};
use avance::passes::outline;
use avance::scene::gltf::load;
use avance::scene::Scene;
use glam::{Mat4, Vec3};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;
/// A colour no surface of the default scene has, bright enough to stay saturated after the
/// tone curve.
const MAGENTA: [f32; 3] = [40.0, 0.0, 40.0];

fn base(outline_config: Option<outline::Config>) -> Config {
    Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        bloom: None,
        outline: outline_config,
        ..Config::default()
    }
}

fn hull(pixels: bool) -> outline::Config {
    outline::Config {
        hull: true,
        sobel: false,
        glow: None,
        pixels,
        normals: outline::HullNormals::Smooth,
    }
}

fn is_outline(p: &image::Rgba<u8>) -> bool {
    p[0] > 150 && p[2] > 150 && p[1] < 60
}

/// Renders `scene` with every draw but `keep` moved far out of view and `keep` at `transform`;
/// returns the display and where `keep`'s centre projects.
fn render_alone(
    context: &avance::vk::Context,
    scene: &Scene,
    config: Config,
    width_param: f32,
    keep: usize,
    transform: Mat4,
) -> (image::RgbaImage, (f32, f32)) {
    let mut renderer = Renderer::new(context, scene, config).unwrap();
    renderer.params.outline.width = width_param;
    renderer.params.outline.color = MAGENTA;
    for i in 0..scene.draws.len() {
        let t = match i == keep {
            true => transform,
            false => Mat4::from_translation(Vec3::new(0.0, -1.0e4, 0.0)),
        };
        renderer.set_draw_transform(i, t);
    }
    renderer.render(context).unwrap();
    renderer.finish(&context.device).unwrap();
    let image = renderer.read_display(&context.device).unwrap();
    // The draw's bounds are in world space, at its file transform.
    let file = scene.draws[keep].world_from_object;
    let centre = (transform * file.inverse()).transform_point3(scene.draws[keep].bounds.center());
    let (x, y, _) = renderer.view.project(centre, WIDTH, HEIGHT).unwrap();
    renderer.destroy(&context.device).unwrap();
    (image, (x, y))
}

/// From `start` along `step`, the length of the first run of outline pixels.
fn run_length(image: &image::RgbaImage, start: (f32, f32), step: (i32, i32)) -> u32 {
    let (mut x, mut y) = (start.0 as i32, start.1 as i32);
    let mut run = 0;
    let inside = |x: i32, y: i32| x >= 0 && y >= 0 && x < WIDTH as i32 && y < HEIGHT as i32;
    while inside(x, y) {
        let p = image.get_pixel(x as u32, y as u32);
        if is_outline(p) {
            run += 1;
        } else if run > 0 {
            break;
        }
        x += step.0;
        y += step.1;
    }
    run
}

fn sphere(scene: &Scene) -> usize {
    scene
        .draws
        .iter()
        .position(|d| d.name == "sphere")
        .expect("the default scene's sphere")
}

/// The hull alone around the sphere: outline pixels left, right, above and below it, each run
/// 3 pixels wide (±1) at the sphere's distance and at half of it; in world units the run is
/// about twice as wide at half the distance.
#[test]
fn the_hull_rings_an_object_and_its_pixel_width_holds_with_distance() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let s = sphere(&scene);
    let far = scene.draws[s].world_from_object;
    // The same sphere at half the distance from the camera (the depth range is fitted to the
    // scene: farther, it would leave the frustum).
    let camera = avance::scene::camera::fit(
        scene.camera.as_ref(),
        &scene.bounds,
        WIDTH as f32 / HEIGHT as f32,
    )
    .position;
    let centre = scene.draws[s].bounds.center();
    let near = Mat4::from_translation((camera - centre) * 0.5) * far;
    let directions = [(1, 0), (-1, 0), (0, 1), (0, -1)];
    let mut widths = Vec::new();
    for transform in [far, near] {
        let (image, at) = render_alone(&context, &scene, base(Some(hull(true))), 3.0, s, transform);
        let runs: Vec<u32> = directions
            .iter()
            .map(|&d| run_length(&image, at, d))
            .collect();
        for (run, d) in runs.iter().zip(directions) {
            assert!(
                (2..=4).contains(run),
                "outline run {run} px towards {d:?} (3 px asked), runs {runs:?}"
            );
        }
        widths.push(runs);
    }
    // World units: 0.1 at both distances; the far run is about half the near one.
    let mut world = Vec::new();
    for transform in [far, near] {
        let (image, at) =
            render_alone(&context, &scene, base(Some(hull(false))), 0.1, s, transform);
        world.push(run_length(&image, at, (1, 0)));
    }
    assert!(
        world[0] >= 2 && (world[0] as f32) < 0.75 * world[1] as f32,
        "world-unit widths {world:?} (pixel widths {widths:?})"
    );
    common::finish(context);
}

/// Sobel alone: no line inside a flat face (a block of one plane and one colour in the plain
/// frame), and lines along the silhouettes and creases.
#[test]
fn sobel_draws_silhouettes_and_creases_but_not_flat_faces() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    // The display, and the depth (read back with the depth debug view's export).
    let render = |config: Config| {
        let config = Config {
            debug: Some(avance::frame::DebugView::Depth),
            ..config
        };
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        renderer.params.outline.color = MAGENTA;
        renderer.render(&context).unwrap();
        renderer.finish(&context.device).unwrap();
        let image = renderer.read_display(&context.device).unwrap();
        let depth = renderer.read_depth(&context.device).unwrap();
        renderer.destroy(&context.device).unwrap();
        (image, depth)
    };
    let (plain, depth) = render(base(None));
    let (sobel, _) = render(base(Some(outline::Config {
        hull: false,
        sobel: true,
        ..hull(true)
    })));
    let (mut flat, mut lines) = (0, 0);
    for y in 2..HEIGHT - 2 {
        for x in 2..WIDTH - 2 {
            // Flat: one plane (reversed-Z depth affine in the pixel position: every second
            // difference in the 5×5 block under 0.2 % of the depth, no background) of one
            // colour (within 2 codes), not saturated (an emissive ball is one colour over its
            // curved surface): a flat face, evenly lit.
            let centre = plain.get_pixel(x, y);
            let at = |px: u32, py: u32| depth[(py * WIDTH + px) as usize];
            let d = at(x, y);
            let is_flat = d > 0.0
                && (0..3).all(|c| centre[c] < 250)
                && (0..25).all(|k| {
                    let (px, py) = (x + k % 5 - 2, y + k / 5 - 2);
                    let p = plain.get_pixel(px, py);
                    (0..3).all(|c| p[c].abs_diff(centre[c]) <= 2) && at(px, py) > 0.0
                })
                && (0..9).all(|k| {
                    let (px, py) = (x + k % 3 - 1, y + k / 3 - 1);
                    let second_x = at(px + 1, py) + at(px - 1, py) - 2.0 * at(px, py);
                    let second_y = at(px, py + 1) + at(px, py - 1) - 2.0 * at(px, py);
                    second_x.abs().max(second_y.abs()) < 0.002 * d
                });
            let line = is_outline(sobel.get_pixel(x, y));
            if is_flat {
                flat += 1;
                assert!(!line, "a line at ({x}, {y}) inside a flat region");
            }
            lines += usize::from(line);
        }
    }
    assert!(flat > 10_000, "{flat} flat pixels");
    assert!(lines > 300, "{lines} line pixels");
    common::finish(context);
}

/// Off means absent: no outline pass or target; on (both, with glow), every pass in order.
#[test]
fn outlines_off_add_no_pass_and_no_target() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let report = |config: Config| common::graph_report(&context, &scene, config);
    let off = report(base(None));
    assert!(!off.passes.iter().any(|p| p.name.starts_with("outline")));
    assert!(!off.targets.iter().any(|t| t.name.starts_with("outline")));
    let on = report(base(Some(outline::Config {
        sobel: true,
        glow: Some(4),
        ..hull(true)
    })));
    let names: Vec<&str> = on.passes.iter().map(|p| p.name.as_str()).collect();
    let at = |name: &str| names.iter().position(|n| *n == name).unwrap();
    assert!(
        at("forward") < at("outline_hull")
            && at("outline_hull") < at("outline_glow_h")
            && at("outline_glow_v") < at("outline_composite")
            && at("outline_composite") < at("tonemap"),
        "{names:?}"
    );
    let tonemap = &on.passes[at("tonemap")];
    assert!(
        tonemap.reads.iter().any(|t| t == "outline_out"),
        "{:?}",
        tonemap.reads
    );
    common::finish(context);
}

/// The sphere alone, moved 0.15 units along x between two frames; the pixels whose velocity is
/// the sphere's (x within half of the object's median, y small).
fn moving_pixels(context: &avance::vk::Context, scene: &Scene, outline: bool) -> (usize, f32) {
    let config = Config {
        debug: Some(avance::frame::DebugView::Velocity),
        ..base(outline.then(|| hull(true)))
    };
    let mut renderer = Renderer::new(context, scene, config).unwrap();
    renderer.params.outline.width = 4.0;
    let keep = sphere(scene);
    let at_file = scene.draws[keep].world_from_object;
    for dx in [0.0, 0.15] {
        for i in 0..scene.draws.len() {
            let t = match i == keep {
                true => Mat4::from_translation(Vec3::new(dx, 0.0, 0.0)) * at_file,
                false => Mat4::from_translation(Vec3::new(0.0, -1.0e4, 0.0)),
            };
            renderer.set_draw_transform(i, t);
        }
        renderer.render(context).unwrap();
        renderer.finish(&context.device).unwrap();
    }
    let velocity = renderer.read_velocity(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    let mut xs: Vec<f32> = velocity
        .iter()
        .filter(|v| v[0] > 0.1)
        .map(|v| v[0])
        .collect();
    xs.sort_by(f32::total_cmp);
    let median = xs.get(xs.len() / 2).copied().unwrap_or(0.0);
    let count = velocity
        .iter()
        .filter(|v| (v[0] - median).abs() < 0.5 * median && v[1].abs() < 0.5 * median)
        .count();
    (count, median)
}

/// The hull's pixels write the velocity of their object (TAA reprojects an outline with it,
/// motion blur smears it with it): with the hull on, a ring of pixels around the moving sphere
/// more moves at the sphere's speed, about its perimeter × the 4-pixel width; without the
/// hull's velocity the ring would keep the still background's zero.
#[test]
fn the_hull_moves_with_its_object_in_the_velocity() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let (alone, speed) = moving_pixels(&context, &scene, false);
    let (outlined, outlined_speed) = moving_pixels(&context, &scene, true);
    assert!(speed > 0.5 && alone > 100, "{alone} pixels at {speed} px");
    assert!(
        (outlined_speed - speed).abs() < 0.2 * speed,
        "the outlined sphere moves {outlined_speed} px, alone {speed}"
    );
    // The sphere's disc of `alone` pixels has perimeter 2√(π·alone); the ring is about 4 wide.
    let ring = 2.0 * (std::f32::consts::PI * alone as f32).sqrt() * 4.0;
    let extra = outlined as f32 - alone as f32;
    assert!(
        extra > 0.5 * ring && extra < 2.0 * ring,
        "{extra} more moving pixels with the hull; a 4-pixel ring is about {ring}"
    );
    common::finish(context);
}

/// The composite's compute kernel (a shared tile of normals and depths, a sliding 3×3 window)
/// writes what the fragment kernel writes, texel for texel, with the hull, its glow and Sobel on
/// at a size that is not a whole number of tiles (160×90: the last row of tiles half outside);
/// and the lines are there to compare.
#[test]
fn the_compute_composite_writes_what_the_fragment_composite_writes() {
    use avance::passes::tile::{Kernel, Kernels};
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let render = |kernel: Kernel| {
        let config = Config {
            width: 160,
            height: 90,
            kernels: Kernels::all(kernel),
            ..base(Some(outline::Config {
                sobel: true,
                glow: Some(4),
                ..hull(true)
            }))
        };
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        renderer.params.outline.color = MAGENTA;
        renderer.render(&context).unwrap();
        renderer.finish(&context.device).unwrap();
        let post = renderer.read_post(&context.device).unwrap();
        renderer.destroy(&context.device).unwrap();
        post
    };
    let fragment = render(Kernel::Fragment);
    let compute = render(Kernel::Compute);
    common::assert_same_texels("outline_composite", &fragment, &compute, 160);
    let lines = fragment.iter().filter(|t| t[..3] == MAGENTA).count();
    assert!(lines > 100, "{lines} outline texels");
    common::finish(context);
}
