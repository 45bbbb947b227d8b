//! SSAO against the ray-traced ambient occlusion of the same pixels (small frames, validation
//! on): an open plane stays open, a concave corner closes, a depth discontinuity leaves no halo,
//! the default setting beats the classic 64-sample hemisphere, the AO touches the ambient term
//! only, and SSAO off adds no pass and no target.

mod common;

use avance::frame::{Config, FrameParams, Renderer, AMBIENT_RADIANCE};
use avance::passes::ssao::{self, Blur, Method, Resolution};
use avance::reference::ao::AoSettings;
use avance::scene::gltf::load;
use avance::scene::Scene;
use avance::sweep::ssao::{measure, truth, AoTruth};

const WIDTH: u32 = 160;
const HEIGHT: u32 = 90;
/// Rays per pixel of the truth here: 64 stratified rays, a standard error ≤ 1/16 per pixel at
/// AO = ½ (far less on the mostly open pixels); the tests compare means over many pixels.
const RAYS: u32 = 64;

fn asset(name: &str) -> Scene {
    load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets")
            .join(name),
    )
    .unwrap()
}

fn base() -> Config {
    Config {
        width: WIDTH,
        height: HEIGHT,
        ..Config::default()
    }
}

fn truth_of(context: &avance::vk::Context, scene: &Scene) -> AoTruth {
    let settings = AoSettings {
        radius: ssao::DEFAULT_RADIUS,
        rays: RAYS,
        seed: 7,
    };
    truth(context, scene, &base(), &FrameParams::default(), &settings).unwrap()
}

fn setting(method: Method) -> ssao::Config {
    ssao::Config {
        method,
        ..ssao::Config::default()
    }
}

/// The SSAO a setting applies at each pixel of `scene`'s view.
fn applied(
    context: &avance::vk::Context,
    scene: &Scene,
    config: ssao::Config,
    truth: &AoTruth,
) -> Vec<f32> {
    measure(
        context,
        scene,
        &base(),
        &FrameParams::default(),
        config,
        truth,
    )
    .unwrap()
    .1
}

fn mean(values: impl Iterator<Item = f32>) -> f32 {
    let (sum, n) = values.fold((0.0, 0), |(s, n), v| (s + v, n + 1));
    assert!(n > 0, "no pixel selected");
    sum / n as f32
}

/// The ground of the corner scene without its walls: nothing but an open plane, whose truth is
/// 1 everywhere. The normal-aware estimators must not occlude it with itself; the crysis sphere,
/// half of which is always under the surface, comes out at about ½ (the course's grey walls).
#[test]
fn an_open_plane_is_unoccluded_and_crysis_is_grey() {
    let context = common::context();
    let mut scene = asset("ssao-corner.glb");
    scene.draws.retain(|d| d.name == "ground");
    let truth = truth_of(&context, &scene);
    let drawn: Vec<usize> = (0..truth.ao.len())
        .filter(|&i| truth.ao[i].is_some())
        .collect();
    assert!(
        drawn.len() > (WIDTH * HEIGHT / 3) as usize,
        "the plane fills the view"
    );
    assert!(drawn.iter().all(|&i| truth.ao[i] == Some(1.0)));
    for method in [Method::Hemisphere, Method::Horizon] {
        for resolution in [Resolution::Full, Resolution::Half] {
            let config = ssao::Config {
                resolution,
                ..setting(method)
            };
            let ao = applied(&context, &scene, config, &truth);
            let m = mean(drawn.iter().map(|&i| ao[i]));
            let low = drawn.iter().map(|&i| ao[i]).fold(1.0f32, f32::min);
            assert!(
                m > 0.99,
                "{method:?} {resolution:?}: mean {m} on an open plane"
            );
            assert!(low > 0.9, "{method:?} {resolution:?}: a pixel at {low}");
        }
    }
    let ao = applied(&context, &scene, setting(Method::Crysis), &truth);
    let m = mean(drawn.iter().map(|&i| ao[i]));
    assert!(
        (0.4..0.65).contains(&m),
        "crysis on a plane: {m}, expected about ½"
    );
    common::finish(context);
}

/// Where two walls meet the ground the truth falls to ½ on each crease and towards ¼ at the
/// corner (an open quadrant of the hemisphere). Over the pixels whose truth is below 0.6 (the
/// creases and the corner), each estimator must recover a share of the truth's occlusion
/// (1 − AO): half for the horizon estimator, which integrates the same cosine-weighted
/// visibility, and an eighth for the hemisphere, whose kernel crowds near the point (distances
/// growing quadratically to R) and so under-counts occluders R away (the sweep's +0.027 bias);
/// and the open pixels (truth ≥ 0.99) must stay above 0.97.
#[test]
fn a_concave_corner_is_occluded() {
    let context = common::context();
    let scene = asset("ssao-corner.glb");
    let truth = truth_of(&context, &scene);
    let select = |keep: &dyn Fn(f32) -> bool| -> Vec<usize> {
        (0..truth.ao.len())
            .filter(|&i| truth.ao[i].is_some_and(keep))
            .collect()
    };
    let (creases, open) = (select(&|t| t < 0.6), select(&|t| t >= 0.99));
    assert!(creases.len() > 100, "{} crease pixels", creases.len());
    let truth_occlusion = 1.0 - mean(creases.iter().map(|&i| truth.ao[i].unwrap()));
    for (method, share) in [(Method::Horizon, 0.5), (Method::Hemisphere, 0.125)] {
        let ao = applied(&context, &scene, setting(method), &truth);
        let occlusion = 1.0 - mean(creases.iter().map(|&i| ao[i]));
        let in_open = mean(open.iter().map(|&i| ao[i]));
        assert!(
            occlusion >= share * truth_occlusion && in_open > 0.97,
            "{method:?}: occlusion {occlusion} in the creases (truth {truth_occlusion}), \
             {in_open} in the open"
        );
    }
    common::finish(context);
}

/// A sphere 3.9 m in front of a wall (R = 0.5 m): the wall pixels next to its silhouette, open
/// in the truth, must stay open; the range check (hemisphere) and the distance falloff (horizon)
/// drop the sphere as an occluder (without the range check the hemisphere's rim falls to 0.91,
/// its lowest pixel to 0.75).
#[test]
fn a_depth_discontinuity_leaves_no_halo() {
    let context = common::context();
    let scene = asset("ssao-halo.glb");
    let truth = truth_of(&context, &scene);
    let (w, h) = (WIDTH as i32, HEIGHT as i32);
    let depth = |x: i32, y: i32| truth.view_depth[(y * w + x) as usize];
    let sphere = |x: i32, y: i32| depth(x, y).is_some_and(|d| d < 6.0);
    // Open wall pixels (truth ≥ 0.98, depth ≈ 8 m) within 4 pixels of a sphere pixel.
    let mut rim = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let wall =
                depth(x, y).is_some_and(|d| d > 7.0) && truth.ao[i].is_some_and(|t| t >= 0.98);
            let near = (-4..=4).any(|dy: i32| {
                (-4..=4).any(|dx: i32| {
                    let (u, v) = (x + dx, y + dy);
                    (0..w).contains(&u) && (0..h).contains(&v) && sphere(u, v)
                })
            });
            if wall && near {
                rim.push(i);
            }
        }
    }
    assert!(
        rim.len() > 50,
        "{} wall pixels around the sphere",
        rim.len()
    );
    for method in [Method::Hemisphere, Method::Horizon] {
        for resolution in [Resolution::Full, Resolution::Half] {
            let config = ssao::Config {
                resolution,
                ..setting(method)
            };
            let ao = applied(&context, &scene, config, &truth);
            let m = mean(rim.iter().map(|&i| ao[i]));
            let low = rim.iter().map(|&i| ao[i]).fold(1.0f32, f32::min);
            assert!(
                m > 0.97 && low > 0.85,
                "{method:?} {resolution:?}: a halo on the wall, mean {m}, lowest {low}"
            );
        }
    }
    common::finish(context);
}

/// The default setting against the truth on the default scene: its RMSE is below the classic
/// 64-sample hemisphere's (4×4 noise, box blur, full resolution), the goal the sweep measured
/// it against, and below 0.08 (the classic's RMSE in the 320×180 sweep).
#[test]
fn the_default_setting_beats_the_classic_hemisphere() {
    let context = common::context();
    let scene = asset("default.glb");
    let truth = truth_of(&context, &scene);
    let params = FrameParams::default();
    let error = |config| {
        measure(&context, &scene, &base(), &params, config, &truth)
            .unwrap()
            .0
    };
    let default = error(ssao::Config::default());
    let classic = error(ssao::Config {
        method: Method::Hemisphere,
        samples: 64,
        noise: true,
        blur: Blur::Box,
        resolution: Resolution::Full,
    });
    assert!(
        default.rmse < classic.rmse && default.rmse < 0.08,
        "default {default:?} against the classic {classic:?}"
    );
    common::finish(context);
}

/// SSAO changes the ambient term and nothing else: every pixel is at most the ambient radiance
/// darker than without it, never brighter, and no pixel the forward pass drew is lost to the
/// EQUAL depth test over the prepass (with 4× MSAA too).
#[test]
fn the_ao_darkens_the_ambient_term_only() {
    let context = common::context();
    let scene = asset("default.glb");
    for msaa in [None, Some(4)] {
        let hdr = |ssao_config: Option<ssao::Config>| {
            let config = Config {
                frames_in_flight: 1,
                msaa: msaa.map(|samples| avance::passes::resolve::Config {
                    samples,
                    resolve: avance::passes::resolve::MsaaResolve::Average,
                }),
                bloom: None,
                ssao: ssao_config,
                ..base()
            };
            let mut renderer = Renderer::new(&context, &scene, config).unwrap();
            renderer.render(&context).unwrap();
            renderer.finish(&context.device).unwrap();
            let hdr = renderer.read_hdr(&context.device).unwrap();
            renderer.destroy(&context.device).unwrap();
            hdr
        };
        let (plain, occluded) = (hdr(None), hdr(Some(ssao::Config::default())));
        // Half-float steps of the largest radiance here (≤ 64): 2⁻⁵; the ambient ≤ 0.035.
        let ambient = AMBIENT_RADIANCE.max_element() + 1.0 / 32.0;
        let mut darkened = 0;
        for (p, o) in plain.iter().zip(&occluded) {
            for c in 0..3 {
                let d = p[c] - o[c];
                let tolerance = 1e-3 * p[c].abs().max(1.0);
                assert!(
                    d >= -tolerance && d <= ambient,
                    "{msaa:?}: {p:?} without SSAO, {o:?} with it"
                );
                if d > 1e-4 {
                    darkened += 1;
                }
            }
        }
        assert!(
            darkened > 100,
            "{msaa:?}: SSAO darkened {darkened} channels"
        );
    }
    common::finish(context);
}

/// Off means absent: no prepass, no SSAO pass, no SSAO target; on, the forward pass reads the
/// prepass's depth instead of writing its own.
#[test]
fn ssao_off_adds_no_pass_and_no_target() {
    let context = common::context();
    let scene = asset("default.glb");
    let report = |ssao_config| {
        let config = Config {
            frames_in_flight: 1,
            ssao: ssao_config,
            ..base()
        };
        let renderer = Renderer::new(&context, &scene, config).unwrap();
        let report = renderer.graph_report();
        renderer.destroy(&context.device).unwrap();
        report
    };
    let off = report(None);
    let names = |r: &avance::graph::GraphReport| -> Vec<String> {
        r.passes.iter().map(|p| p.name.clone()).collect()
    };
    assert!(!names(&off)
        .iter()
        .any(|n| n == "prepass" || n.starts_with("ssao")));
    assert!(!off.targets.iter().any(|t| t.name.starts_with("ssao")));
    let on = report(Some(ssao::Config::default()));
    let passes = names(&on);
    let at = |name: &str| passes.iter().position(|n| n == name);
    assert!(
        at("prepass") < at("ssao")
            && at("ssao") < at("ssao_blur")
            && at("ssao_blur") < at("forward"),
        "{passes:?}"
    );
    let ssao_target = on.targets.iter().find(|t| t.name == "ssao").unwrap();
    assert_eq!(
        (ssao_target.width, ssao_target.height),
        (WIDTH / 2, HEIGHT / 2),
        "half resolution by default"
    );
    let forward = on.passes.iter().find(|p| p.name == "forward").unwrap();
    assert!(forward.reads.iter().any(|t| t == "depth"));
    assert!(!forward.writes.iter().any(|t| t == "depth"));
    common::finish(context);
}
