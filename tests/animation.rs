//! glTF animation end to end (small files from `common::animated`, 160×90, validation on): a
//! translating triangle has the screen velocity its speed gives, at the scene time asked for; an
//! animated camera moves the view; malformed animations are errors naming what is wrong.

mod common;

use avance::frame::{Config, DebugView, Renderer};
use avance::scene::gltf::load;
use common::animated::{write, Spec};

const WIDTH: u32 = 160;
const HEIGHT: u32 = 90;

fn config(debug: Option<DebugView>) -> Config {
    Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        bloom: None,
        debug,
        ..Config::default()
    }
}

/// 10 units in 2 s along x: at T = 1 s the triangle is centred and its velocity over dt = 1/60 s
/// is the projection of 1/6 unit, (1/6) · (H/2) / (5 · tan(0.4)) pixels; the background has none.
#[test]
fn a_translating_node_has_the_velocity_of_its_speed() {
    let context = common::context();
    let scene = load(&write("slide", &Spec::default())).unwrap();
    assert!(scene.animation.is_some());
    let mut renderer = Renderer::new(&context, &scene, config(Some(DebugView::Velocity))).unwrap();
    let dt = 1.0 / 60.0;
    for time in [1.0 - dt, 1.0] {
        renderer.animate(&scene, time);
        renderer.render(&context).unwrap();
        renderer.finish(&context.device).unwrap();
    }
    let velocity = renderer.read_velocity(&context.device).unwrap();
    let centre = renderer
        .view
        .project(glam::Vec3::ZERO, WIDTH, HEIGHT)
        .unwrap();
    renderer.destroy(&context.device).unwrap();
    // The camera's fitted field is the file's 0.8 rad vertically.
    let expected = (10.0 / 2.0 * dt) * (HEIGHT as f32 / 2.0) / (5.0 * 0.4f32.tan());
    let moving: Vec<f32> = velocity
        .iter()
        .filter(|v| v[0].abs() > 0.01)
        .map(|v| v[0])
        .collect();
    assert!(moving.len() > 100, "{} moving pixels", moving.len());
    let mut sorted = moving.clone();
    sorted.sort_by(f32::total_cmp);
    let median = sorted[sorted.len() / 2];
    assert!(
        (median - expected).abs() < 0.03 * expected,
        "median x velocity {median} px, expected {expected}"
    );
    assert!(
        velocity.iter().all(|v| v[1].abs() < 0.01),
        "no vertical motion"
    );
    // At T = 1 the triangle is where the pose puts it: the middle of the frame.
    let at = (centre.0 as usize).min(WIDTH as usize - 1) + (centre.1 as usize) * WIDTH as usize;
    assert!(
        velocity[at][0].abs() > 0.01,
        "the centre pixel is on the triangle"
    );
    common::finish(context);
}

/// An animated camera moves the view: halfway through its 2 s from z = 5 to (2, 0, 9), the eye
/// is at (1, 0, 7).
#[test]
fn an_animated_camera_moves_the_view() {
    let context = common::context();
    let spec = Spec {
        camera_to: Some([2.0, 0.0, 9.0]),
        ..Spec::default()
    };
    let scene = load(&write("camera", &spec)).unwrap();
    let mut renderer = Renderer::new(&context, &scene, config(None)).unwrap();
    renderer.animate(&scene, 1.0);
    let eye = renderer.view.position;
    assert!(
        (eye - glam::Vec3::new(1.0, 0.0, 7.0)).length() < 1e-4,
        "{eye}"
    );
    renderer.render(&context).unwrap();
    renderer.finish(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
}

fn load_error(name: &str, spec: &Spec) -> String {
    match load(&write(name, spec)) {
        Ok(_) => panic!("{name}: loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn malformed_animations_are_errors_naming_the_problem() {
    let short = load_error(
        "short",
        &Spec {
            times: &[0.0, 1.0, 2.0],
            ..Spec::default()
        },
    );
    assert!(
        short.contains("slide") && short.contains("3 key times but 2 values"),
        "{short}"
    );
    let backwards = load_error(
        "backwards",
        &Spec {
            times: &[1.0, 0.5],
            ..Spec::default()
        },
    );
    assert!(backwards.contains("must increase"), "{backwards}");
    let cubic = load_error(
        "cubic",
        &Spec {
            interpolation: "CUBICSPLINE",
            ..Spec::default()
        },
    );
    assert!(cubic.contains("CUBICSPLINE"), "{cubic}");
    let matrix = load_error(
        "matrix",
        &Spec {
            matrix: true,
            ..Spec::default()
        },
    );
    assert!(matrix.contains("matrix"), "{matrix}");
    let unknown = load_error(
        "unknown",
        &Spec {
            target: 7,
            ..Spec::default()
        },
    );
    assert!(unknown.contains("targets node 7"), "{unknown}");
    // A rotation channel whose values are VEC3 (the gltf crate's reader would assert on it).
    let shape = load_error(
        "shape",
        &Spec {
            path: "rotation",
            ..Spec::default()
        },
    );
    assert!(shape.contains("Vec4"), "{shape}");
}

/// `render --time T` poses the animation at T with the frame before at T − dt: the velocity
/// debug view prints the triangle's 1.77 px (5 units/s over 1/60 s at this size).
#[test]
fn render_time_poses_the_animation_with_its_velocity() {
    let path = write("cli", &Spec::default());
    let out = path.with_extension("png");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_avance"))
        .args([
            "render",
            "--validate",
            "--width",
            "160",
            "--height",
            "90",
            "--time",
            "1.0",
        ])
        .args(["--debug", "velocity", "--scene"])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&output.stdout).to_string();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let largest: f32 = text
        .lines()
        .find_map(|l| l.strip_prefix("largest velocity: "))
        .and_then(|l| l.split_whitespace().next()?.parse().ok())
        .unwrap_or_else(|| panic!("no largest velocity in {text}"));
    let expected = (5.0 / 60.0) * 45.0 / (5.0 * 0.4f32.tan());
    assert!(
        (largest - expected).abs() < 0.03 * expected,
        "{largest} px, expected {expected}"
    );
}
