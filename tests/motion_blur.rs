//! Motion blur (160×90 … 320×180, validation on): a still frame is unchanged; a sliding
//! triangle's blurred edge is as long as its motion × the shutter; the blurred frame is nearer the
//! average of sub-frame renders than the sharp frame is; off adds nothing.

mod common;

use avance::frame::{Config, FrameParams, Renderer};
use avance::passes::motion_blur;
use avance::scene::gltf::load;
use avance::scene::Scene;
use avance::sweep::motion_blur::{blurred, error, reference, Exposure};
use common::animated::{spread, write, Spec};

fn spread_of(hdr: &[[f32; 4]]) -> f32 {
    spread(hdr, WIDTH, HEIGHT)
}

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;

fn base() -> Config {
    Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        bloom: None,
        ..Config::default()
    }
}

fn animate(renderer: &mut Renderer, scene: &Scene, time: f32) {
    renderer.animate(scene, time);
}

/// Nothing moves: the frame with motion blur is the frame without it, to the bit.
#[test]
fn a_still_frame_is_unchanged() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let display = |config: Config| {
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        for _ in 0..2 {
            renderer.render(&context).unwrap();
            renderer.finish(&context.device).unwrap();
        }
        let image = renderer.read_display(&context.device).unwrap();
        renderer.destroy(&context.device).unwrap();
        image
    };
    let sharp = display(base());
    let blurred = display(Config {
        motion_blur: Some(motion_blur::Config::default()),
        ..base()
    });
    assert!(sharp == blurred, "motion blur changed a still frame");
    common::finish(context);
}

/// The triangle slides 5 units/s; over dt = 0.2 s that is 1 unit, (H/2) / (5 tan 0.4) = 42.6 px
/// at this size. With shutter s its edge spreads over s × 42.6 px: a box blur's 5–95 % spread is
/// 0.9 × that. The sub-frame average must show it (within 1.5 px: it is what the test measures
/// against) and the reconstruction must match the average's spread within 2.5 px, for s = 0.25
/// and 0.5.
#[test]
fn the_blur_is_as_long_as_the_motion_times_the_shutter() {
    let context = common::context();
    let scene = load(&write("mb-length", &Spec::default())).unwrap();
    let config = Some(motion_blur::Config::default());
    let params = FrameParams::default();
    let pixels_per_unit = (HEIGHT as f32 / 2.0) / (5.0 * 0.4f32.tan());
    for shutter in [0.25, 0.5] {
        let exposure = Exposure {
            time: 1.0,
            dt: 0.2,
            shutter,
        };
        let (hdr, _) = blurred(
            &context,
            &scene,
            &base(),
            &params,
            &exposure,
            config,
            &animate,
            0,
        )
        .unwrap();
        let truth = reference(&context, &scene, &base(), &params, &exposure, 64, &animate).unwrap();
        let expected = 0.9 * shutter * pixels_per_unit;
        let (got, exact) = (spread_of(&hdr), spread_of(&truth));
        assert!(
            (exact - expected).abs() <= 1.5,
            "shutter {shutter}: the sub-frame average spreads {exact} px, expected {expected:.1}"
        );
        assert!(
            (got - exact).abs() <= 2.5,
            "shutter {shutter}: the blur spreads {got} px, the sub-frame average {exact}"
        );
    }
    common::finish(context);
}

/// Against 128 sub-frames over the exposure, the blurred frame's error is under half the sharp
/// frame's.
#[test]
fn the_blurred_frame_is_nearer_the_sub_frame_average() {
    let context = common::context();
    let scene = load(&write("mb-reference", &Spec::default())).unwrap();
    let exposure = Exposure {
        time: 1.0,
        dt: 0.1,
        shutter: 0.5,
    };
    let params = FrameParams::default();
    let truth = reference(&context, &scene, &base(), &params, &exposure, 128, &animate).unwrap();
    let run = |config| {
        blurred(
            &context,
            &scene,
            &base(),
            &params,
            &exposure,
            config,
            &animate,
            0,
        )
    };
    let (sharp, _) = run(None).unwrap();
    let (soft, _) = run(Some(motion_blur::Config::default())).unwrap();
    let (sharp_rmse, _) = error(&params, &truth, &sharp, WIDTH, HEIGHT);
    let (soft_rmse, _) = error(&params, &truth, &soft, WIDTH, HEIGHT);
    assert!(
        soft_rmse < 0.5 * sharp_rmse,
        "RMSE {soft_rmse:.4} blurred against {sharp_rmse:.4} sharp"
    );
    common::finish(context);
}

#[test]
fn motion_blur_off_adds_no_pass_and_no_target() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let report = |config: Config| common::graph_report(&context, &scene, config);
    let off = report(base());
    assert!(!off.passes.iter().any(|p| p.name.starts_with("motion_blur")));
    assert!(!off
        .targets
        .iter()
        .any(|t| t.name.starts_with("motion_blur")));
    let on = report(Config {
        motion_blur: Some(motion_blur::Config::default()),
        ..base()
    });
    let names: Vec<&str> = on.passes.iter().map(|p| p.name.as_str()).collect();
    let at = |name: &str| names.iter().position(|n| *n == name).unwrap();
    assert!(at("forward") < at("motion_blur_tiles") && at("motion_blur") < at("tonemap"));
    let tiles = on
        .targets
        .iter()
        .find(|t| t.name == "motion_blur_tiles")
        .unwrap();
    assert_eq!(
        (tiles.width, tiles.height),
        (WIDTH.div_ceil(20), HEIGHT.div_ceil(20))
    );
    common::finish(context);
}
