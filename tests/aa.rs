//! Anti-aliasing against a 16-sample supersampled reference (160×90, validation on): every
//! method lowers the edge error below no AA; FXAA leaves flat regions alone; TAA converges on a
//! static frame and drops the history where an object left; each method adds nothing when off.

mod common;

use avance::frame::{Config, FrameParams, Renderer};
use avance::passes::taa;
use avance::scene::gltf::load;
use avance::sweep::aa::{moving_draw, sweep_aa, Method};

const WIDTH: u32 = 160;
const HEIGHT: u32 = 90;

fn base() -> Config {
    Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        bloom: None,
        ..Config::default()
    }
}

fn taa_method(msaa: u32) -> Method {
    Method {
        msaa,
        fxaa: None,
        taa: Some(taa::Config::default()),
    }
}

/// Edge RMSE at 160×90 (`avance sweep aa --width 160 --height 90`, lavapipe): none 0.132, 4×
/// MSAA 0.073, FXAA 0.085, TAA 0.051, MSAA + TAA 0.052. Each method must beat none by a margin
/// (0.85×, TAA 0.5×); TAA frames differ under jitter, the others not at all.
#[test]
fn every_method_lowers_the_edge_error() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let four = avance::frame::supported_msaa(&context.device).contains(&4);
    let mut methods = vec![
        Method::NONE,
        Method {
            fxaa: Some(Default::default()),
            ..Method::NONE
        },
        taa_method(1),
    ];
    if four {
        methods.push(Method {
            msaa: 4,
            ..Method::NONE
        });
        methods.push(taa_method(4));
    }
    let sweep = sweep_aa(
        &context,
        &scene,
        &base(),
        &FrameParams::default(),
        &methods,
        &mut |_, _| {},
    )
    .unwrap();
    assert!(sweep.edge_pixels > 100, "{} edge pixels", sweep.edge_pixels);
    let none = &sweep.rows[0];
    for row in &sweep.rows[1..] {
        assert!(
            row.edge_rmse < 0.85 * none.edge_rmse,
            "{}: edge RMSE {:.4} against none's {:.4}",
            row.method,
            row.edge_rmse,
            none.edge_rmse
        );
        assert!(row.rmse < none.rmse, "{}: RMSE {:.4}", row.method, row.rmse);
    }
    let taa_row = sweep.rows.iter().find(|r| r.method == "taa").unwrap();
    assert!(
        taa_row.edge_rmse < 0.5 * none.edge_rmse,
        "TAA edge RMSE {:.4} against none's {:.4}",
        taa_row.edge_rmse,
        none.edge_rmse
    );
    // Converged: what changes between frames is the last jitter's share, well under a code on
    // average (measured 0.24), while the non-temporal methods repeat their frame exactly.
    assert!(
        taa_row.stability < 1.0,
        "TAA changes {:.3} codes",
        taa_row.stability
    );
    for row in sweep.rows.iter().filter(|r| r.taa.is_none()) {
        assert_eq!(row.stability, 0.0, "{} changes between frames", row.method);
    }
    common::finish(context);
}

/// A shallow white-over-black edge (slope 1/8) uploaded as the HDR image, displayed linearly:
/// FXAA must blend across the edge (the staircase's steps), towards each pixel's exact coverage,
/// which lowers the error near the edge to well under the aliased image's (0.6×). Blending
/// along the edge instead (the orientation test reversed) leaves most of the staircase.
#[test]
fn fxaa_blends_a_staircase_towards_its_coverage() {
    use avance::color::tonemap::Operator;
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let line = |x: f64| 30.3 + x / 8.0;
    let (w, h) = (WIDTH as usize, HEIGHT as usize);
    let hard: Vec<[f32; 4]> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
            let white = if y < line(x) { 1.0 } else { 0.0 };
            [white, white, white, 1.0]
        })
        .collect();
    // Each pixel's white area, 64 columns per pixel (the line is straight within a column).
    let coverage: Vec<f64> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f64, (i / w) as f64);
            (0..64)
                .map(|k| (line(x + (k as f64 + 0.5) / 64.0) - y).clamp(0.0, 1.0))
                .sum::<f64>()
                / 64.0
        })
        .collect();
    let display = |fxaa_on: bool| {
        let config = Config {
            hdr_input: true,
            shadows: None,
            fxaa: fxaa_on.then(Default::default),
            ..base()
        };
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        renderer.params.tonemap.operator = Operator::None;
        renderer.params.tonemap.exposure_ev = 0.0;
        renderer.set_hdr_input(hard.clone());
        renderer.render(&context).unwrap();
        renderer.finish(&context.device).unwrap();
        let image = renderer.read_display(&context.device).unwrap();
        renderer.destroy(&context.device).unwrap();
        image
    };
    let error = |image: &image::RgbaImage| {
        let (mut sum, mut n) = (0.0f64, 0usize);
        for y in 0..h {
            for x in 0..w {
                if (y as f64 + 0.5 - line(x as f64 + 0.5)).abs() > 3.0 {
                    continue;
                }
                let exact = avance::color::srgb_encode(coverage[y * w + x]);
                let got = f64::from(image.get_pixel(x as u32, y as u32)[1]) / 255.0;
                sum += (got - exact).powi(2);
                n += 1;
            }
        }
        (sum / n as f64).sqrt()
    };
    let (plain, smoothed) = (error(&display(false)), error(&display(true)));
    assert!(
        smoothed < 0.6 * plain,
        "edge RMSE {smoothed:.4} with FXAA against {plain:.4} without"
    );
    common::finish(context);
}

fn render_display(context: &avance::vk::Context, config: Config, frames: u32) -> image::RgbaImage {
    let scene = load(&common::default_scene()).unwrap();
    let mut renderer = Renderer::new(context, &scene, config).unwrap();
    for _ in 0..frames {
        renderer.render(context).unwrap();
        renderer.finish(&context.device).unwrap();
    }
    let image = renderer.read_display(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    image
}

fn luma(p: &image::Rgba<u8>) -> f32 {
    (0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2])) / 255.0
}

/// Where the 3×3 neighbourhood's luma range is under FXAA's absolute threshold (flat sky,
/// flat ground), FXAA returns the pixel exactly; it does change some edge pixels.
#[test]
fn fxaa_leaves_a_flat_interior_unchanged() {
    let context = common::context();
    let plain = render_display(&context, base(), 1);
    let fxaa = render_display(
        &context,
        Config {
            fxaa: Some(Default::default()),
            ..base()
        },
        1,
    );
    let threshold = avance::passes::fxaa::Params::default().edge_min;
    let (mut flat, mut changed_edges) = (0, 0);
    for y in 1..HEIGHT - 1 {
        for x in 1..WIDTH - 1 {
            let around: Vec<f32> = (0..9)
                .map(|k| luma(plain.get_pixel(x + k % 3 - 1, y + k / 3 - 1)))
                .collect();
            let range = around.iter().cloned().fold(f32::MIN, f32::max)
                - around.iter().cloned().fold(f32::MAX, f32::min);
            let (a, b) = (plain.get_pixel(x, y), fxaa.get_pixel(x, y));
            if range < threshold {
                flat += 1;
                assert_eq!(a, b, "flat pixel ({x}, {y}) changed");
            } else if a != b {
                changed_edges += 1;
            }
        }
    }
    assert!(flat > (WIDTH * HEIGHT / 2) as usize, "{flat} flat pixels");
    assert!(
        changed_edges > 100,
        "FXAA changed {changed_edges} edge pixels"
    );
    common::finish(context);
}

/// An object jumps away and stays: after 4 frames the pixels it left show what is behind it (no
/// more than 1 % still nearer the object's colour, and within 3 codes on average of the same
/// frame rendered without the object ever there).
#[test]
fn taa_drops_the_history_an_object_left() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let moving = moving_draw(&scene).unwrap();
    let away = glam::Mat4::from_translation(glam::Vec3::new(0.0, 0.0, -40.0))
        * scene.draws[moving].world_from_object;
    let config = Config {
        taa: Some(taa::Config::default()),
        ..base()
    };
    let device = &context.device;
    // Settled with the object in place, then moved away.
    let mut renderer = Renderer::new(&context, &scene, config).unwrap();
    let frames = |renderer: &mut Renderer, n: u32| {
        for _ in 0..n {
            renderer.render(&context).unwrap();
            renderer.finish(device).unwrap();
        }
    };
    frames(&mut renderer, taa::SETTLE_FRAMES);
    let before = renderer.read_display(device).unwrap();
    renderer.set_draw_transform(moving, away);
    frames(&mut renderer, 4);
    let after = renderer.read_display(device).unwrap();
    renderer.destroy(device).unwrap();
    // The same pose from the start, as many frames (the same jitter phase): no history of the
    // object at all.
    let mut clean = Renderer::new(&context, &scene, config).unwrap();
    clean.set_draw_transform(moving, away);
    frames(&mut clean, taa::SETTLE_FRAMES + 4);
    let reference = clean.read_display(device).unwrap();
    clean.destroy(device).unwrap();
    let vacated: Vec<(u32, u32)> = (0..HEIGHT)
        .flat_map(|y| (0..WIDTH).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            (luma(before.get_pixel(x, y)) - luma(reference.get_pixel(x, y))).abs() > 0.05
        })
        .collect();
    assert!(vacated.len() > 100, "{} vacated pixels", vacated.len());
    // A ghost: a vacated pixel still nearer the object's colour than what is behind it. (A
    // freshly disoccluded pixel's history restarts from one jittered frame, so edges there are
    // not yet smooth after 4 frames: that is not a ghost, and the mean error stays small.)
    let distance = |a: &image::Rgba<u8>, b: &image::Rgba<u8>| -> u32 {
        (0..3).map(|c| u32::from(a[c].abs_diff(b[c]))).sum()
    };
    let ghosts = vacated
        .iter()
        .filter(|&&(x, y)| {
            let a = after.get_pixel(x, y);
            distance(a, before.get_pixel(x, y)) < distance(a, reference.get_pixel(x, y))
        })
        .count();
    assert!(
        ghosts * 100 <= vacated.len(),
        "{ghosts} of {} vacated pixels look like the object that left",
        vacated.len()
    );
    let mean = vacated
        .iter()
        .map(|&(x, y)| distance(after.get_pixel(x, y), reference.get_pixel(x, y)) as f64 / 3.0)
        .sum::<f64>()
        / vacated.len() as f64;
    assert!(
        mean < 3.0,
        "vacated pixels differ by {mean:.2} codes on average"
    );
    common::finish(context);
}

/// On the AA lesson (wires, a fence, a grating), with its moving wire: TAA's trail behind the
/// moving object is no worse than no AA's (ghosting RMSE over the pixels it left or entered), and
/// MSAA + TAA's edge error is at or under TAA's (`sweep aa --scene assets/lesson-aa.glb
/// --width 160 --height 90`: ghosting 0.101 against 0.135; edge RMSE 0.037 against 0.048).
#[test]
fn on_the_aa_lesson_taa_trails_no_more_than_no_aa_and_msaa_adds_to_it() {
    let context = common::context();
    let path = format!("{}/assets/lesson-aa.glb", env!("CARGO_MANIFEST_DIR"));
    let scene = load(std::path::Path::new(&path)).unwrap();
    let four = avance::frame::supported_msaa(&context.device).contains(&4);
    let mut methods = vec![Method::NONE, taa_method(1)];
    if four {
        methods.push(taa_method(4));
    }
    let params = FrameParams::default();
    let sweep = sweep_aa(&context, &scene, &base(), &params, &methods, &mut |_, _| {}).unwrap();
    let (none, taa_row) = (&sweep.rows[0], &sweep.rows[1]);
    assert!(
        taa_row.ghosting_rmse <= none.ghosting_rmse,
        "TAA's ghosting {:.4} against no AA's {:.4}",
        taa_row.ghosting_rmse,
        none.ghosting_rmse
    );
    if let Some(msaa_taa) = sweep.rows.get(2) {
        assert!(
            msaa_taa.edge_rmse <= taa_row.edge_rmse,
            "MSAA + TAA's edge RMSE {:.4} against TAA's {:.4}",
            msaa_taa.edge_rmse,
            taa_row.edge_rmse
        );
    }
    common::finish(context);
}

/// The mean absolute change between consecutive displays of `frames` more frames after TAA's
/// settling, in 8-bit codes (the sweep's stability).
fn still_flicker(
    context: &avance::vk::Context,
    scene: &avance::scene::Scene,
    config: Config,
    params: FrameParams,
    frames: u32,
) -> f64 {
    let device = &context.device;
    let mut renderer = Renderer::new(context, scene, config).unwrap();
    renderer.params = params;
    let mut displays = Vec::new();
    for frame in 0..taa::SETTLE_FRAMES + frames {
        renderer.render(context).unwrap();
        renderer.finish(device).unwrap();
        if frame >= taa::SETTLE_FRAMES {
            displays.push(renderer.read_display(device).unwrap());
        }
    }
    renderer.destroy(device).unwrap();
    let change: u64 = displays
        .windows(2)
        .map(|pair| {
            pair[0]
                .pixels()
                .zip(pair[1].pixels())
                .map(|(a, b)| (0..3).map(|c| u64::from(a[c].abs_diff(b[c]))).sum::<u64>())
                .sum::<u64>()
        })
        .sum();
    change as f64 / (3 * WIDTH * HEIGHT * (frames - 1)) as f64
}

/// A still view of the AA lesson's sub-pixel wires: with the classic resolve alone (the moving
/// average, its disocclusion test and clip) each wire pixel moves by blend × its contrast every
/// frame, and a wire's jittered depth reads as a disocclusion where it is in one sample and not
/// the next, so the frame flickers; a still frame's history keeps every sample with equal
/// weights, and the flicker falls more than tenfold (measured at 160×90: 2.94 codes against
/// 0.128; `sweep aa` at 320×180: 1.14 against 0.076, the bound 0.1).
#[test]
fn a_still_view_converges_instead_of_flickering() {
    let context = common::context();
    let path = format!("{}/assets/lesson-aa.glb", env!("CARGO_MANIFEST_DIR"));
    let scene = load(std::path::Path::new(&path)).unwrap();
    let config = Config {
        taa: Some(taa::Config::default()),
        ..base()
    };
    let still = still_flicker(&context, &scene, config, FrameParams::default(), 8);
    let mut classic = FrameParams::default();
    classic.taa.still_samples = 1.0;
    let moving = still_flicker(&context, &scene, config, classic, 8);
    assert!(
        still < 0.1 * moving,
        "a still view flickers {still:.3} codes (the classic resolve: {moving:.3})"
    );
    common::finish(context);
}

/// A still view's TAA output is the equal-weight mean of its jittered frames (in the resolve's
/// compressed space c / (1 + max c)), computed here from each frame's HDR image: what the still
/// pipeline's two fetches must give (within the RGBA16F history's rounding over 16 frames, which
/// expanding a bright pixel from the compressed space magnifies: measured 4.4e-3 at worst). The
/// classic resolve (`--taa-still-samples 1`) is not that mean: its weight stops at 1/10 and its
/// clip and disocclusion test act.
#[test]
fn a_still_view_is_the_mean_of_its_jittered_frames() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let config = Config {
        taa: Some(taa::Config::default()),
        ..base()
    };
    let compress = |c: [f32; 4]| {
        let m = 1.0 + c[0].max(c[1]).max(c[2]);
        [c[0] / m, c[1] / m, c[2] / m]
    };
    let expand = |c: [f64; 3]| {
        let m = (1.0 - c[0].max(c[1]).max(c[2])).max(1.0 / 65504.0);
        [c[0] / m, c[1] / m, c[2] / m]
    };
    let worst = |params: FrameParams| -> f64 {
        let device = &context.device;
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        renderer.params = params;
        let mut sum = vec![[0.0f64; 3]; (WIDTH * HEIGHT) as usize];
        let frames = 16;
        for _ in 0..frames {
            renderer.render(&context).unwrap();
            for (s, c) in sum.iter_mut().zip(renderer.read_hdr(device).unwrap()) {
                let c = compress(c);
                (0..3).for_each(|k| s[k] += f64::from(c[k]) / f64::from(frames));
            }
        }
        let resolved = renderer.read_post(device).unwrap();
        renderer.destroy(device).unwrap();
        sum.iter()
            .zip(&resolved)
            .map(|(s, r)| {
                let mean = expand(*s);
                (0..3)
                    .map(|k| (mean[k] - f64::from(r[k])).abs() / mean[k].abs().max(1.0))
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    };
    let still = worst(FrameParams::default());
    let mut classic = FrameParams::default();
    classic.taa.still_samples = 1.0;
    let moving_average = worst(classic);
    assert!(
        still < 1e-2 && moving_average > 10.0 * still,
        "largest relative difference from the mean of the jittered frames: {still:.2e} (the \
         classic resolve: {moving_average:.2e})"
    );
    common::finish(context);
}

/// A camera cut drops the history: the frame after `Renderer::cut` is exactly the frame a blend
/// of 1 (the current frame alone) gives at the same jitter.
#[test]
fn a_camera_cut_starts_the_history_over() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let config = Config {
        taa: Some(taa::Config::default()),
        ..base()
    };
    let after = |cut: bool| {
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        for _ in 0..taa::SETTLE_FRAMES {
            renderer.render(&context).unwrap();
            renderer.finish(&context.device).unwrap();
        }
        match cut {
            true => renderer.cut(),
            false => renderer.params.taa.blend = 1.0,
        }
        renderer.render(&context).unwrap();
        renderer.finish(&context.device).unwrap();
        let image = renderer.read_display(&context.device).unwrap();
        renderer.destroy(&context.device).unwrap();
        image
    };
    let (cut, current_only) = (after(true), after(false));
    assert!(
        cut == current_only,
        "the frame after a cut kept some history"
    );
    // And the settled frame is not that (the test can fail).
    let settled = render_display(&context, config, taa::SETTLE_FRAMES + 1);
    assert!(settled != cut);
    common::finish(context);
}

/// Off means absent: no fxaa/taa pass, no ldr or taa target; on, they are there, and TAA's
/// history is a history pair read by the pass that writes it.
#[test]
fn aa_off_adds_no_pass_and_no_target() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let report = |config: Config| common::graph_report(&context, &scene, config);
    let off = report(base());
    assert!(!off
        .passes
        .iter()
        .any(|p| p.name == "fxaa" || p.name == "taa"));
    assert!(!off
        .targets
        .iter()
        .any(|t| t.name == "ldr" || t.name.starts_with("taa")));
    let on = report(Config {
        fxaa: Some(Default::default()),
        taa: Some(taa::Config::default()),
        ..base()
    });
    let names: Vec<&str> = on.passes.iter().map(|p| p.name.as_str()).collect();
    let at = |name: &str| names.iter().position(|n| *n == name).unwrap();
    assert!(at("forward") < at("taa") && at("taa") < at("tonemap") && at("tonemap") < at("fxaa"));
    let taa_pass = &on.passes[at("taa")];
    assert!(taa_pass.reads.iter().any(|t| t == "velocity"));
    assert!(taa_pass.writes.iter().any(|t| t == "taa_history"));
    assert!(
        taa_pass.reads.iter().any(|t| t == "taa_history (previous)"),
        "{:?}",
        taa_pass.reads
    );
    assert!(on.targets.iter().any(|t| t.name == "ldr"));
    common::finish(context);
}

/// TAA's compute kernel (a shared tile of the frame's colours and depths) writes what the
/// fragment kernel writes, texel for texel, over frames in which an object moves (so that
/// reprojection, the disocclusion test and the clip all take part) with both history filters;
/// at 160×90 the last row of tiles is half outside the image.
#[test]
fn taa_compute_writes_what_the_fragment_kernel_writes() {
    use avance::passes::tile::{Kernel, Kernels};
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let moving = moving_draw(&scene).unwrap();
    let start = scene.draws[moving].world_from_object;
    let device = &context.device;
    let render = |kernel: Kernel, history: taa::History| {
        let config = Config {
            taa: Some(taa::Config {
                history,
                ..taa::Config::default()
            }),
            kernels: Kernels::all(kernel),
            ..base()
        };
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        for frame in 0..6 {
            let step = glam::Vec3::new(0.05 * frame as f32, 0.0, 0.0);
            renderer.set_draw_transform(moving, glam::Mat4::from_translation(step) * start);
            renderer.render(&context).unwrap();
            renderer.finish(device).unwrap();
        }
        let post = renderer.read_post(device).unwrap();
        renderer.destroy(device).unwrap();
        post
    };
    for history in [taa::History::CatmullRom, taa::History::Bilinear] {
        let fragment = render(Kernel::Fragment, history);
        let compute = render(Kernel::Compute, history);
        let what = format!("taa, {history:?}");
        common::assert_same_texels(&what, &fragment, &compute, WIDTH as usize);
    }
    common::finish(context);
}
