//! Shadow maps against the ray-traced truth (small frames, validation on): bias trades acne for
//! leaks, the default is accurate, casters outside the view still cast, and the hard cases stay
//! finite.

mod common;

use glam::{Mat4, Vec3};

use avance::frame::{Config, DepthBias, Renderer, ShadowFilter};
use avance::passes::shadow;
use avance::reference::shadows::Classification;
use avance::scene::gltf::load;
use avance::scene::{Aabb, Camera, Scene};
use avance::sweep::Truth;

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;

fn asset(name: &str) -> Scene {
    load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets")
            .join(name),
    )
    .unwrap()
}

struct Measured {
    classification: Classification,
    flip: f64,
    hdr_finite: bool,
    view: avance::scene::camera::View,
}

/// A shadow map of `size`² with `params`.
#[derive(Clone, Copy)]
struct Shadows {
    size: u32,
    params: shadow::Params,
}

impl Default for Shadows {
    fn default() -> Shadows {
        Shadows {
            size: shadow::Config::default().size,
            params: shadow::Params::default(),
        }
    }
}

fn measure(scene: &Scene, shadows: Shadows) -> Measured {
    let context = common::context();
    let config = Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        analysis: true,
        shadows: Some(shadow::Config {
            size: shadows.size,
            ..shadow::Config::default()
        }),
        ..Config::default()
    };
    let mut renderer = Renderer::new(&context, scene, config).unwrap();
    renderer.params.shadows = shadows.params;
    renderer.render(&context).unwrap();
    renderer.finish(&context.device).unwrap();
    let analysis = renderer.read_analysis(&context.device).unwrap().unwrap();
    let truth = Truth::new(scene, &analysis).unwrap();
    let error = truth.measure(&context, &mut renderer).unwrap();
    let hdr = renderer.read_hdr(&context.device).unwrap();
    let view = renderer.view;
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
    Measured {
        classification: error.classification,
        flip: error.flip_mean,
        hdr_finite: hdr.iter().flatten().all(|v| v.is_finite()),
        view,
    }
}

fn with(bias: (f32, f32), normal_offset: f32, filter: ShadowFilter) -> Shadows {
    Shadows {
        size: 1024,
        params: shadow::Params {
            bias: DepthBias {
                constant: bias.0,
                slope: bias.1,
            },
            normal_offset,
            filter,
            receiver_plane: false,
        },
    }
}

#[test]
fn no_bias_means_acne_a_large_bias_means_leaks() {
    let scene = asset("default.glb");
    let default = measure(
        &scene,
        Shadows {
            size: 1024,
            ..Shadows::default()
        },
    )
    .classification;
    let unbiased = measure(&scene, with((0.0, 0.0), 0.0, ShadowFilter::None)).classification;
    let overbiased = measure(&scene, with((0.0, 24.0), 4.0, ShadowFilter::None)).classification;
    assert!(
        unbiased.acne_pct() > 10.0 * default.acne_pct().max(0.01),
        "acne: unbiased {:.3} %, default {:.3} %",
        unbiased.acne_pct(),
        default.acne_pct()
    );
    assert!(
        overbiased.leak_pct() > 2.0 * default.leak_pct().max(0.01),
        "leak: over-biased {:.3} %, default {:.3} %",
        overbiased.leak_pct(),
        default.leak_pct()
    );
    // From the sweep of the default scene (docs/effects/shadows.md): the default settings misclassify well under
    // 1 % of the receivers at 1280×720; at this test's 320×180 edges weigh 4× more, so 1.5 %.
    assert!(
        default.misclassified_pct() < 1.5,
        "default misclassifies {:.3} %",
        default.misclassified_pct()
    );
}

/// PCF taps reach neighbouring texels, where the slope bias alone leaves acne; moving the lookup
/// one texel along the normal removes much of it (the sweep's PCF rows use exactly that).
/// Measured at 320×180 with a 1024² map: 0.182 % → 0.108 % acne; an offset that had no effect
/// would give the same numbers, so 0.8× is the bound.
#[test]
fn a_normal_offset_removes_acne_of_pcf() {
    let scene = asset("default.glb");
    let without = measure(&scene, with((0.0, 1.0), 0.0, ShadowFilter::Pcf3x3));
    let offset = measure(&scene, with((0.0, 1.0), 1.0, ShadowFilter::Pcf3x3));
    let (a, b) = (
        offset.classification.acne_pct(),
        without.classification.acne_pct(),
    );
    assert!(
        a < 0.8 * b,
        "acne with a 1-texel normal offset {a:.3} %, without {b:.3} %"
    );
    assert!(
        offset.flip < without.flip,
        "FLIP against the ray-traced frame: {} with the offset, {} without",
        offset.flip,
        without.flip
    );
}

#[test]
fn peter_panning_shows_at_the_base_of_the_thin_box() {
    let scene = asset("shadow-thin-box.glb");
    let default = measure(
        &scene,
        Shadows {
            size: 1024,
            ..Shadows::default()
        },
    );
    let overbiased = measure(&scene, with((0.0, 24.0), 6.0, ShadowFilter::None));
    assert!(
        default.classification.truly_shadowed > 1000,
        "the wall should cast: {:?}",
        default.classification
    );
    assert!(
        overbiased.classification.leak > 2 * default.classification.leak.max(10),
        "{:?} vs {:?}",
        overbiased.classification,
        default.classification
    );
    assert!(
        overbiased.flip > default.flip,
        "FLIP: over-biased {} default {}",
        overbiased.flip,
        default.flip
    );
}

#[test]
fn a_caster_outside_the_view_still_shadows_the_visible_ground() {
    let scene = asset("shadow-offscreen-caster.glb");
    let measured = measure(&scene, Shadows::default());
    let tower = scene.draw_named("tower").unwrap().bounds;
    let inside = tower
        .corners()
        .iter()
        .filter_map(|c| measured.view.project(*c, WIDTH, HEIGHT))
        .any(|(x, y, z)| {
            (0.0..WIDTH as f32).contains(&x)
                && (0.0..HEIGHT as f32).contains(&y)
                && (0.0..=1.0).contains(&z)
        });
    assert!(
        !inside,
        "the tower must be outside the camera's view for this test to mean anything"
    );
    let c = measured.classification;
    assert!(
        c.truly_shadowed as f64 > 0.02 * c.receivers as f64,
        "the tower's shadow does not reach the view: {c:?}"
    );
    // If the light frustum missed the tower, its whole shadow would leak.
    assert!(
        (c.leak as f64) < 0.1 * c.truly_shadowed as f64,
        "the map misses the off-screen caster: {c:?}"
    );
}

#[test]
fn a_light_parallel_to_the_ground_stays_finite() {
    let mut scene = asset("default.glb");
    scene.lights[0].direction = Vec3::X;
    let measured = measure(&scene, Shadows::default());
    assert!(measured.hdr_finite, "NaN or Inf in the HDR image");
    assert!(measured.flip.is_finite());
}

#[test]
fn a_camera_inside_the_scene_bounds_stays_finite() {
    let mut scene = asset("default.glb");
    let eye = Vec3::new(0.5, 1.0, 0.8);
    scene.camera = Some(Camera {
        name: "inside".into(),
        world_from_view: Mat4::look_at_rh(eye, Vec3::new(-2.0, 0.8, 0.0), Vec3::Y).inverse(),
        yfov: 1.0,
        aspect_ratio: None,
        ymag: None,
    });
    let measured = measure(&scene, Shadows::default());
    assert!(measured.hdr_finite && measured.classification.receivers > 0);
}

#[test]
fn a_scene_scaled_by_1e4_keeps_its_shadows() {
    let reference = measure(&asset("default.glb"), Shadows::default()).classification;
    let mut scene = asset("default.glb");
    let scale = Mat4::from_scale(Vec3::splat(1e4));
    for draw in &mut scene.draws {
        draw.world_from_object = scale * draw.world_from_object;
        draw.bounds = Aabb {
            min: draw.bounds.min * 1e4,
            max: draw.bounds.max * 1e4,
        };
    }
    scene.bounds = Aabb {
        min: scene.bounds.min * 1e4,
        max: scene.bounds.max * 1e4,
    };
    if let Some(camera) = &mut scene.camera {
        camera.world_from_view =
            scale * camera.world_from_view * Mat4::from_scale(Vec3::splat(1e-4));
    }
    let scaled = measure(&scene, Shadows::default());
    assert!(scaled.hdr_finite);
    // Depth bias and normal offset are in texels, and the frustum is fitted: the same shadows.
    let c = scaled.classification;
    assert!(
        (c.misclassified_pct() - reference.misclassified_pct()).abs() < 0.5,
        "scaled {c:?} vs {reference:?}"
    );
}

/// Acne as its own objective (issue: no visible acne): at the defaults there is no acne inside
/// lit regions (specks and stripes more than two pixels from any cast or attached shadow) on
/// the default scene and the four lesson scenes, at 320×180 with the default 2048² map (none at
/// 1280×720 either, visible or not), while the old default (slope 1, no normal offset) leaves
/// specks on the default scene, most of them the low-poly spheres' terminator.
#[test]
fn the_defaults_leave_no_acne_inside_lit_regions() {
    let mut worst = Vec::new();
    let names = [
        "default.glb",
        "shadow-grazing.glb",
        "shadow-thin-box.glb",
        "shadow-offscreen-caster.glb",
        "shadow-point.glb",
    ];
    for name in names {
        let c = measure(&asset(name), Shadows::default()).classification;
        worst.push((name, c.acne_pixels, c.acne_clusters, c.leak_pct()));
    }
    for &(name, pixels, clusters, leak) in &worst {
        assert!(
            pixels == 0 && clusters == 0 && leak < 0.2,
            "{name}: {pixels} acne pixels in {clusters} clusters, {leak:.3} % leaks ({worst:?})"
        );
    }
    let old = Shadows {
        params: shadow::Params {
            bias: DepthBias {
                constant: 0.0,
                slope: 1.0,
            },
            normal_offset: 0.0,
            ..shadow::Params::default()
        },
        ..Shadows::default()
    };
    // The old default's specks, over the same five scenes: 7 at this size (at 1280×720: 345, 30,
    // 1, 240 and 831), so the measure does see acne where there is some.
    let before: usize = names
        .iter()
        .map(|name| measure(&asset(name), old).classification.acne_pixels)
        .sum();
    assert!(
        before >= 5,
        "the old default: {before} acne pixels, the new: none"
    );
}

/// A point light casts through its cube map (six faces in a 3 × 2 atlas): against the rays to
/// the lamp, the defaults misclassify a small fraction of the receivers (0.020 % at 1280×720 in
/// the sweep; a small frame weighs edges more, so 0.5 %), and without bias the cube's faces
/// are as acne-ridden as any map (38.8 % at 1280×720), which the test requires to be > 10×.
#[test]
fn a_point_light_casts_through_its_cube_as_the_truth_says() {
    let scene = asset("shadow-point.glb");
    assert_eq!(scene.lights[0].kind, avance::scene::LightKind::Point);
    let default = measure(&scene, Shadows::default()).classification;
    assert!(
        default.truly_shadowed > 1000,
        "the lamp's shadows are in view: {default:?}"
    );
    assert!(
        default.misclassified_pct() < 0.5,
        "the defaults misclassify {:.3} %: {default:?}",
        default.misclassified_pct()
    );
    let unbiased = measure(
        &scene,
        Shadows {
            params: shadow::Params {
                bias: DepthBias {
                    constant: 0.0,
                    slope: 0.0,
                },
                normal_offset: 0.0,
                ..shadow::Params::default()
            },
            ..Shadows::default()
        },
    )
    .classification;
    assert!(
        unbiased.acne_pct() > 10.0 * default.acne_pct().max(0.01),
        "unbiased {:.3} % acne, default {:.3} %",
        unbiased.acne_pct(),
        default.acne_pct()
    );
}

/// Culling the faces turned away from the light on closed draws keeps the map: the faces turned
/// towards it hold every texel's nearest depth, so only outline texels, where a back face's
/// biased depth can fall under a grazing front face's, may differ (measured 0.09–0.11 % of
/// texels at 2048²; bounded here at 1 %). A wrong cull (the faces towards the light culled)
/// leaves the far sides in the map, off by the objects' thickness nearly everywhere they cover.
#[test]
fn culling_closed_draws_keeps_the_shadow_map() {
    let context = common::context();
    for name in ["default.glb", "dense.glb"] {
        let scene = asset(name);
        let map = |cull| {
            let config = Config {
                width: 160,
                height: 90,
                frames_in_flight: 1,
                debug: Some(avance::frame::DebugView::ShadowMap),
                shadows: Some(shadow::Config { size: 512, cull }),
                ..Config::default()
            };
            let mut renderer = Renderer::new(&context, &scene, config).unwrap();
            renderer.render(&context).unwrap();
            let (_, depths) = renderer.read_shadow_map(&context.device).unwrap().unwrap();
            renderer.destroy(&context.device).unwrap();
            depths
        };
        let (culled, both) = (
            map(shadow::ShadowCull::Closed),
            map(shadow::ShadowCull::None),
        );
        let covered = both.iter().filter(|&&d| d < 1.0).count();
        assert!(covered > both.len() / 4, "{name}: {covered} texels drawn");
        let differing = culled
            .iter()
            .zip(&both)
            .filter(|(a, b)| (*a - *b).abs() > 1e-5)
            .count();
        assert!(
            differing * 100 < both.len(),
            "{name}: {differing} of {} texels differ",
            both.len()
        );
    }
    common::finish(context);
}
