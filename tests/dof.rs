//! Depth of field (320×180, validation on): an infinite f-number gives the pinhole frame to the
//! bit; against the lens-sampled reference a defocused edge spreads as far as the reference's and
//! the in-focus plane stays sharp; an emissive spot out of focus spreads to the thin lens's
//! radius; both resolutions beat the pinhole on the default scene; off adds nothing.

mod common;

use avance::frame::{Config, FrameParams};
use avance::passes::dof;
use avance::scene::gltf::load;
use avance::sweep::dof::{focused, reference};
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

/// A still triangle 5 units away (the animated test file at rest): focused at 2.5 with a wide
/// aperture, its edge spreads like the lens-sampled reference's (within 2 px), and the
/// reference's own spread is what the circle of confusion predicts (2r ± 2 px: a disc's edge
/// profile runs from −r to r); focused on it, it stays as sharp as the pinhole frame.
#[test]
fn a_defocused_edge_spreads_like_the_lens_and_the_focus_plane_stays_sharp() {
    let context = common::context();
    let scene = load(&write(
        "dof",
        &Spec {
            values: &[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
            ..Spec::default()
        },
    ))
    .unwrap();
    let lens = |focus_m| dof::Params {
        focal_mm: 85.0,
        f_number: 1.4,
        focus_m,
    };
    let config = Some(dof::Config::default());
    let mut params = FrameParams {
        dof: lens(2.5),
        ..FrameParams::default()
    };
    let truth = reference(&context, &scene, &base(), &params, 256).unwrap();
    let (gpu, _) = focused(&context, &scene, &base(), &params, config, 0).unwrap();
    let (pinhole, _) = focused(&context, &scene, &base(), &params, None, 0).unwrap();
    let view = avance::scene::camera::fit(
        scene.camera.as_ref(),
        &scene.bounds,
        WIDTH as f32 / HEIGHT as f32,
    );
    let r = params.dof.radius(&view, HEIGHT, 5.0) as f32;
    assert!(r > 4.0, "a visible blur: r = {r} px");
    let (exact, got, sharp) = (spread_of(&truth), spread_of(&gpu), spread_of(&pinhole));
    assert!(
        (exact - 2.0 * r).abs() <= 2.0,
        "the reference spreads {exact} px, the circle of confusion is {r} px"
    );
    assert!(
        (got - exact).abs() <= 2.0,
        "the gather spreads {got} px, the reference {exact}"
    );
    assert!(sharp <= 2.0, "the pinhole edge spreads {sharp} px");
    params.dof = lens(5.0);
    let (in_focus, _) = focused(&context, &scene, &base(), &params, config, 0).unwrap();
    assert!(
        spread_of(&in_focus) <= sharp + 1.0,
        "focused on it, the edge blurs"
    );
    common::finish(context);
}

/// f-number → ∞: every circle of confusion is 0 and the gather returns each pixel as it is.
#[test]
fn an_infinite_f_number_is_the_pinhole() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let params = FrameParams {
        dof: dof::Params {
            focal_mm: 50.0,
            f_number: 1e9,
            focus_m: 3.0,
        },
        ..FrameParams::default()
    };
    let (pinhole, _) = focused(&context, &scene, &base(), &params, None, 0).unwrap();
    for resolution in [dof::Resolution::Full, dof::Resolution::Half] {
        let config = dof::Config {
            resolution,
            ..dof::Config::default()
        };
        let (lens, _) = focused(&context, &scene, &base(), &params, Some(config), 0).unwrap();
        assert!(
            pinhole == lens,
            "{resolution:?}: an in-focus frame is not the pinhole's"
        );
    }
    common::finish(context);
}

#[test]
fn dof_off_adds_no_pass_and_no_target() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let report = |config: Config| common::graph_report(&context, &scene, config);
    let off = report(base());
    assert!(!off.passes.iter().any(|p| p.name.starts_with("dof")));
    assert!(!off.targets.iter().any(|t| t.name.starts_with("dof")));
    let on = report(Config {
        dof: Some(dof::Config::default()),
        ..base()
    });
    let names: Vec<&str> = on.passes.iter().map(|p| p.name.as_str()).collect();
    let at = |name: &str| names.iter().position(|n| *n == name).unwrap();
    assert!(
        at("forward") < at("dof_coc") && at("dof_gather") < at("tonemap"),
        "{names:?}"
    );
    common::finish(context);
}

/// On its lesson scene (a row of objects from 1 m to 30 m, focused on the middle), at 160×90
/// against a reference of 32 lens positions: the default gather is nearer the lens than the
/// pinhole frame in RMSE and in FLIP (issue 23; its 0.6× target is for 320×180 and up, where the
/// report's sweep measures it: at 160×90 the default is at about 0.8× and 0.6×).
#[test]
fn on_the_dof_lesson_the_default_is_nearer_the_lens_than_the_pinhole() {
    let context = common::context();
    let path = format!("{}/assets/lesson-dof.glb", env!("CARGO_MANIFEST_DIR"));
    let scene = load(std::path::Path::new(&path)).unwrap();
    let base = Config {
        width: 160,
        height: 90,
        ..Config::default()
    };
    let params = FrameParams {
        dof: avance::sweep::dof::default_lens(&scene, base.width, base.height).unwrap(),
        ..FrameParams::default()
    };
    let d = dof::Config::default();
    let sweep = avance::sweep::dof::sweep_dof(
        &context,
        &scene,
        &base,
        &params,
        (32, None),
        &[(d.samples, d.resolution)],
        &mut |_, _| {},
        &mut |_, _| {},
    )
    .unwrap();
    let (pinhole, default) = (&sweep.rows[0], &sweep.rows[1]);
    assert!(pinhole.samples.is_none() && default.samples == Some(d.samples));
    let (rmse, flip) = (
        default.rmse / pinhole.rmse,
        default.flip_mean / pinhole.flip_mean,
    );
    assert!(
        default.beats_off && rmse < 1.0 && flip < 1.0,
        "the default's RMSE {:.4} and FLIP {:.4} against the pinhole's {:.4} and {:.4} \
         ({rmse:.2}× and {flip:.2}×)",
        default.rmse,
        default.flip_mean,
        pinhole.rmse,
        pinhole.flip_mean
    );
    common::finish(context);
}

/// The default scene at 320×180 (85 mm f/1.4 on its centre: radii up to 6 px), against 32 lens
/// positions: both resolutions beat the pinhole frame in RMSE and in FLIP. Measured: pinhole
/// 0.0214 / 0.0094; full 0.0159 / 0.0089, half 0.0160 / 0.0087 (against 128 lens positions). Before
/// the small discs were gathered a pixel at a time, every pixel of the disc a tap, the spiral's
/// points put several taps on one texel and none on its neighbour: full 0.0167 / 0.0092 and half
/// 0.0182 / 0.0105, which fails the half-resolution FLIP. Before the tap's distance was its
/// texel's, an in-focus bright neighbour bled into a blurred background pixel a tap under a pixel
/// out (full: FLIP 0.0108); before the downsample left in-focus pixels out of a defocused block,
/// half resolution was 1.5× the pinhole's RMSE (0.0312).
#[test]
fn on_the_default_scene_both_resolutions_are_nearer_the_lens_than_the_pinhole() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let params = FrameParams {
        dof: avance::sweep::dof::default_lens(&scene, WIDTH, HEIGHT).unwrap(),
        ..FrameParams::default()
    };
    let samples = dof::Config::default().samples;
    let sweep = avance::sweep::dof::sweep_dof(
        &context,
        &scene,
        &base(),
        &params,
        (32, None),
        &[
            (samples, dof::Resolution::Full),
            (samples, dof::Resolution::Half),
        ],
        &mut |_, _| {},
        &mut |_, _| {},
    )
    .unwrap();
    let (pinhole, full, half) = (&sweep.rows[0], &sweep.rows[1], &sweep.rows[2]);
    assert!(
        full.rmse < pinhole.rmse && full.flip_mean < pinhole.flip_mean,
        "full resolution: RMSE {:.4} and FLIP {:.4} against the pinhole's {:.4} and {:.4}",
        full.rmse,
        full.flip_mean,
        pinhole.rmse,
        pinhole.flip_mean
    );
    assert!(
        half.rmse < pinhole.rmse && half.flip_mean < pinhole.flip_mean,
        "half resolution: RMSE {:.4} and FLIP {:.4} against the pinhole's {:.4} and {:.4}",
        half.rmse,
        half.flip_mean,
        pinhole.rmse,
        pinhole.flip_mean
    );
    common::finish(context);
}

/// One of the DOF lesson's emissive spots, alone (every other spot dark), out of focus at
/// 320×180: its light, the difference between the frame with it lit and with it dark, spreads
/// over a disc of the radius the thin lens gives (within 20 %). Measured by the light's second
/// moment about its centre, which is r² / 2 for a uniform disc, less the pinhole's (the spot's
/// own size). Measured: 11.05 px against 10.91 (the first spot of the row with a circle of 5 to
/// 12 px); with the largest radius clipped to 6 px by hand, 5.89.
#[test]
fn an_emissive_spot_out_of_focus_spreads_to_the_thin_lens_radius() {
    let context = common::context();
    let path = format!("{}/assets/lesson-dof.glb", env!("CARGO_MANIFEST_DIR"));
    let scene_with = |lit: Option<usize>| {
        let mut scene = load(std::path::Path::new(&path)).unwrap();
        let spot = scene.draws[lit.unwrap_or(0)].material;
        let mut alone = scene.materials[spot].clone();
        if lit.is_none() {
            alone.emissive = glam::Vec3::ZERO;
        }
        for draw in scene
            .draws
            .iter_mut()
            .filter(|d| d.name.starts_with("spot"))
        {
            draw.material = scene.materials.len();
        }
        scene.materials.push(alone.clone());
        scene.materials.push(alone);
        if let Some(i) = lit {
            scene.draws[i].material = scene.materials.len() - 1;
            // Every other spot dark.
            let dark = scene.materials.len() - 2;
            scene.materials[dark].emissive = glam::Vec3::ZERO;
        }
        scene
    };
    let probe = load(std::path::Path::new(&path)).unwrap();
    let lens = avance::sweep::dof::default_lens(&probe, WIDTH, HEIGHT).unwrap();
    let view = avance::scene::camera::fit(
        probe.camera.as_ref(),
        &probe.bounds,
        WIDTH as f32 / HEIGHT as f32,
    );
    // The spot whose circle is between 5 and 12 px (inside the default 16-px limit).
    let (index, r, centre) = probe
        .draws
        .iter()
        .enumerate()
        .filter(|(_, d)| d.name.starts_with("spot"))
        .filter_map(|(i, d)| {
            let c = 0.5 * (d.bounds.min + d.bounds.max);
            let z = (view.view_from_world * c.extend(1.0)).z.abs();
            let r = lens.radius(&view, HEIGHT, f64::from(z)).abs();
            let (x, y, _) = view.project(c, WIDTH, HEIGHT)?;
            (5.0..=12.0).contains(&r).then_some((i, r, (x, y)))
        })
        .next()
        .expect("a spot with a circle of 5 to 12 px");
    let params = FrameParams {
        dof: lens,
        ..FrameParams::default()
    };
    let light = |config: Option<dof::Config>| {
        let render = |lit| {
            focused(&context, &scene_with(lit), &base(), &params, config, 0)
                .unwrap()
                .0
        };
        let (on, off) = (render(Some(index)), render(None));
        let luma = |c: &[f32; 4]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let (mut total, mut moment) = (0.0f64, 0.0f64);
        for (i, (a, b)) in on.iter().zip(&off).enumerate() {
            let (x, y) = (
                (i as u32 % WIDTH) as f32 + 0.5,
                (i as u32 / WIDTH) as f32 + 0.5,
            );
            let d2 = (x - centre.0).powi(2) + (y - centre.1).powi(2);
            let w = f64::from((luma(a) - luma(b)).max(0.0));
            if d2 <= (2.0 * r as f32 + 4.0).powi(2) {
                total += w;
                moment += w * f64::from(d2);
            }
        }
        moment / total
    };
    let (blurred, sharp) = (light(Some(dof::Config::default())), light(None));
    let measured = (2.0 * (blurred - sharp)).max(0.0).sqrt();
    assert!(
        (measured - r).abs() <= 0.2 * r,
        "the spot's light spreads to {measured:.2} px, the thin lens gives {r:.2} px"
    );
    common::finish(context);
}

/// The default largest radius follows the frame's height (16 px up to 180 lines, 32 at 360) and
/// the near field's tiles follow it, across a resize too (the frame is rebuilt with them); a
/// largest radius set by hand stays, its tiles an even number of pixels.
#[test]
fn the_largest_radius_and_its_tiles_follow_the_height() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let tiles = |renderer: &avance::frame::Renderer| {
        let report = renderer.graph_report();
        let t = report
            .targets
            .iter()
            .find(|t| t.name == "dof_tiles")
            .unwrap();
        (t.width, t.height)
    };
    let config = Config {
        width: 160,
        height: 90,
        dof: Some(dof::Config::default()),
        ..base()
    };
    let mut renderer = avance::frame::Renderer::new(&context, &scene, config).unwrap();
    assert_eq!(tiles(&renderer), (10, 6), "16-pixel tiles at 160×90");
    renderer.render(&context).unwrap();
    renderer.resize(&context, &scene, 320, 360).unwrap();
    assert_eq!(tiles(&renderer), (10, 12), "32-pixel tiles at 320×360");
    renderer.render(&context).unwrap();
    renderer.finish(&context.device).unwrap();
    let post = renderer.read_post(&context.device).unwrap();
    assert!(post.iter().all(|t| t.iter().all(|c| c.is_finite())));
    renderer.destroy(&context.device).unwrap();
    let fixed = Config {
        width: 320,
        height: 360,
        dof: Some(dof::Config {
            max_radius: Some(16.0),
            ..dof::Config::default()
        }),
        ..base()
    };
    let renderer = avance::frame::Renderer::new(&context, &scene, fixed).unwrap();
    assert_eq!(tiles(&renderer), (20, 23), "16-pixel tiles as asked");
    renderer.destroy(&context.device).unwrap();
    // At half resolution an odd radius's tiles stay even (20 px: 10 half-resolution pixels), so
    // that the tiles of the full frame are the gather's: 160×105 half-resolution pixels.
    let half = Config {
        width: 320,
        height: 210,
        dof: Some(dof::Config {
            max_radius: Some(19.0),
            resolution: dof::Resolution::Half,
            ..dof::Config::default()
        }),
        ..base()
    };
    let mut renderer = avance::frame::Renderer::new(&context, &scene, half).unwrap();
    assert_eq!(
        tiles(&renderer),
        (16, 11),
        "20-pixel tiles for a 19-pixel radius"
    );
    renderer.render(&context).unwrap();
    renderer.finish(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
}

/// The half-resolution composite's compute kernel (a 5 × 5 window slid down columns of 16
/// pixels in registers) writes what the fragment kernel writes, texel for texel, on the DOF
/// lesson at 160×90 (not a whole number of 16-pixel tiles: the last row of tiles half outside),
/// where both the small discs of the grid and the wide ones of the half-resolution gather are
/// there to compare.
#[test]
fn the_compute_composite_writes_what_the_fragment_composite_writes() {
    use avance::passes::tile::{Kernel, Kernels};
    let context = common::context();
    let path = format!("{}/assets/lesson-dof.glb", env!("CARGO_MANIFEST_DIR"));
    let scene = load(std::path::Path::new(&path)).unwrap();
    let params = FrameParams {
        dof: avance::sweep::dof::default_lens(&scene, 160, 90).unwrap(),
        ..FrameParams::default()
    };
    let config = |kernel: Kernel| Config {
        width: 160,
        height: 90,
        kernels: Kernels::all(kernel),
        ..base()
    };
    let render = |kernel: Kernel, dof: Option<dof::Config>| {
        focused(&context, &scene, &config(kernel), &params, dof, 0)
            .unwrap()
            .0
    };
    let lens = Some(dof::Config::default());
    let (fragment, compute) = (
        render(Kernel::Fragment, lens),
        render(Kernel::Compute, lens),
    );
    let pinhole = render(Kernel::Fragment, None);
    common::assert_same_texels("dof_composite", &fragment, &compute, 160);
    let blurred = (0..fragment.len())
        .filter(|&i| fragment[i] != pinhole[i])
        .count();
    assert!(
        blurred > fragment.len() / 4,
        "{blurred} texels differ from the pinhole's"
    );
    common::finish(context);
}
