//! The HDR post chain (auto exposure, bloom, vignette, fisheye) on lavapipe with validation,
//! against the project's f64 references (`src/reference/`): each pass is fed chosen HDR images
//! through the `upload` pass (`Config::hdr_input`), so the GPU and the CPU see the same texels.
//! Then the hard cases: a black frame, a firefly, NaN and ±Inf, dt = 0 and 10 s, the hard-case
//! corpus through every pass, an emissive of 1e6 in a real scene.

mod common;

use avance::frame::{Config, FrameParams, Renderer};
use avance::passes::bloom::{self, Method};
use avance::passes::exposure::{self, Metered};
use avance::passes::fisheye::{self, Model};
use avance::passes::vignette::{self, Mode};
use avance::reference::bloom::{reference_course, reference_mip, simulate_mip_chain, Image};
use avance::reference::exposure as cpu;
use avance::scene::gltf::load;
use avance::scene::Scene;
use avance::vk::Context;

const WIDTH: u32 = 160;
const HEIGHT: u32 = 90;

/// A config whose `hdr` is uploaded, with no post pass unless `post` adds one.
fn input_config(post: impl FnOnce(&mut Config)) -> Config {
    let mut config = Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        hdr_input: true,
        shadows: None,
        bloom: None,
        // The tests read the post chain's image.
        keep_post: true,
        ..Config::default()
    };
    post(&mut config);
    config
}

fn scene() -> Scene {
    load(&common::default_scene()).unwrap()
}

/// Renders `frames` (each with its texels and exposure dt) and returns the renderer.
fn run(
    context: &Context,
    config: Config,
    params: FrameParams,
    frames: &[(&[[f32; 4]], f32)],
) -> Renderer {
    let mut renderer = Renderer::new(context, &scene(), config).unwrap();
    renderer.params = params;
    for (texels, dt) in frames {
        renderer.set_hdr_input(texels.to_vec());
        renderer.params.exposure.dt = Some(*dt);
        renderer.render(context).unwrap();
    }
    renderer.finish(&context.device).unwrap();
    renderer
}

fn metered(context: &Context, frames: &[(&[[f32; 4]], f32)], params: FrameParams) -> Metered {
    metered_with(context, frames, params, exposure::Config::default())
}

fn metered_with(
    context: &Context,
    frames: &[(&[[f32; 4]], f32)],
    params: FrameParams,
    exposure: exposure::Config,
) -> Metered {
    let config = input_config(|c| c.exposure = Some(exposure));
    let mut renderer = run(context, config, params, frames);
    let state = renderer.read_exposure(&context.device).unwrap().unwrap();
    renderer.destroy(&context.device).unwrap();
    state
}

/// A deterministic image spanning 20 stops: a log-luminance ramp with hash noise, and colour.
fn ramp() -> Vec<[f32; 4]> {
    (0..WIDTH * HEIGHT)
        .map(|i| {
            let (x, y) = (i % WIDTH, i / WIDTH);
            let noise = ((i.wrapping_mul(2654435761) >> 8) % 1000) as f32 / 1000.0;
            let ev = -12.0 + 20.0 * (x as f32 + noise) / WIDTH as f32;
            let v = ev.exp2();
            [v, v * (0.5 + y as f32 / HEIGHT as f32), v * 0.8, 1.0]
        })
        .collect()
}

fn bins() -> cpu::Bins {
    exposure::Config::default().bins()
}

/// What the CPU reference meters from `texels`, as the GPU stores them (half floats).
fn reference(
    texels: &[[f32; 4]],
    params: &exposure::Params,
    stride: u32,
) -> (cpu::Histogram, Option<f64>) {
    let stored: Vec<[f32; 4]> = texels
        .iter()
        .map(|t| t.map(|c| half::f16::from_f32(c).to_f32()))
        .collect();
    let metered = exposure::metered_texels(&stored, WIDTH, HEIGHT, stride);
    let histogram = cpu::histogram(&bins(), &metered);
    let target = cpu::target_ev(&bins(), &histogram, &params.metering());
    (histogram, target)
}

/// The GPU's metering of `texels` against the f64 reference's: counts, histogram, target.
fn check_against_reference(
    state: &Metered,
    texels: &[[f32; 4]],
    params: &FrameParams,
    stride: u32,
) {
    let (histogram, target) = reference(texels, &params.exposure, stride);
    assert_eq!(
        u64::from(state.finite),
        histogram.finite(),
        "stride {stride}"
    );
    assert_eq!(state.non_finite, 0);
    // Per bin within one texel's move across an edge: the cumulative counts never differ by
    // more than the texels of one bin.
    let mut gpu_cdf = 0i64;
    let mut cpu_cdf = 0i64;
    let widest = *histogram.counts.iter().max().unwrap() as i64;
    for (g, c) in state.histogram.iter().zip(&histogram.counts) {
        gpu_cdf += i64::from(*g);
        cpu_cdf += *c as i64;
        assert!(
            (gpu_cdf - cpu_cdf).abs() <= widest,
            "{gpu_cdf} vs {cpu_cdf}"
        );
    }
    let width = bins().width();
    let target = target.unwrap();
    assert!(
        (f64::from(state.target_ev) - target).abs() <= width,
        "GPU target {} vs f64 {target} (bin {width} EV, stride {stride})",
        state.target_ev
    );
    assert_eq!(
        state.ev, state.target_ev,
        "a first frame applies its target"
    );
}

#[test]
fn the_exposure_matches_the_f64_reference_within_one_bin() {
    let context = common::context();
    let texels = ramp();
    let params = FrameParams::default();
    // Every texel (the stride a 160×90 frame gets), then one in 3×3 (what a 720p frame gets).
    for stride in [1, 3] {
        let config = exposure::Config {
            stride: Some(stride),
            ..exposure::Config::default()
        };
        let state = metered_with(&context, &[(&texels, 0.0)], params, config);
        check_against_reference(&state, &texels, &params, stride);
    }
    common::finish(context);
}

#[test]
fn exposure_hard_cases_black_firefly_non_finite() {
    let context = common::context();
    let params = FrameParams::default();
    let (lo, hi) = params.exposure.range;
    let count = (WIDTH * HEIGHT) as usize;
    // All black: every texel in bin 0 (no log of 0), metered at the bottom, clamped to MAX.
    let black = vec![[0.0f32, 0.0, 0.0, 1.0]; count];
    let state = metered(&context, &[(&black, 0.0)], params);
    assert_eq!(state.histogram[0] as usize, count);
    assert_eq!(
        state.target_ev, hi,
        "a black frame opens the exposure to its maximum"
    );
    // One 1e6 firefly in a dark frame: the 50–95 % window leaves it out entirely.
    let dark = vec![[0.01f32, 0.01, 0.01, 1.0]; count];
    let mut firefly = dark.clone();
    firefly[count / 2] = [1e6, 1e6, 1e6, 1.0];
    let plain = metered(&context, &[(&dark, 0.0)], params);
    let fired = metered(&context, &[(&firefly, 0.0)], params);
    let moved = (fired.target_ev - plain.target_ev).abs();
    assert!(moved < 1e-4, "one firefly moved the exposure by {moved} EV");
    assert!(fired.target_ev > lo && fired.target_ev < hi);
    // NaN and ±Inf texels (and 1e30, +Inf once stored as half): counted, excluded, never spread.
    let mut broken = dark.clone();
    for (i, v) in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30]
        .into_iter()
        .enumerate()
    {
        broken[i * 97] = [v, 0.5, 0.5, 1.0];
    }
    let state = metered(&context, &[(&broken, 0.0)], params);
    assert_eq!(state.non_finite, 4);
    assert_eq!(state.finite as usize, count - 4);
    // Same window, four texels fewer: the same bin's centre (to f32 rounding of the mean).
    assert!(state.ev.is_finite(), "{}", state.ev);
    assert!(
        (state.target_ev - plain.target_ev).abs() < 1e-4,
        "{} vs {}",
        state.target_ev,
        plain.target_ev
    );
    common::finish(context);
}

#[test]
fn adaptation_holds_at_dt_zero_and_arrives_after_ten_seconds() {
    let context = common::context();
    let count = (WIDTH * HEIGHT) as usize;
    let dark = vec![[0.01f32, 0.01, 0.01, 1.0]; count];
    let bright = vec![[4.0f32, 4.0, 4.0, 1.0]; count];
    let params = FrameParams::default();
    // dt = 0: the exposure stays where the dark frame put it, whatever the new target.
    let held = metered(&context, &[(&dark, 0.0), (&bright, 0.0)], params);
    let dark_ev = metered(&context, &[(&dark, 0.0)], params).ev;
    let bright_ev = metered(&context, &[(&bright, 0.0)], params).ev;
    assert_eq!(held.ev, dark_ev);
    assert_eq!(held.target_ev, bright_ev);
    // One step of 1/60 s moves by the f64 formula's amount, towards the brighter scene's EV.
    let (up, down) = params.exposure.adapt;
    let step = metered(&context, &[(&dark, 0.0), (&bright, 1.0 / 60.0)], params);
    let expected = cpu::adapt(
        f64::from(dark_ev),
        f64::from(bright_ev),
        1.0 / 60.0,
        f64::from(up),
        f64::from(down),
    );
    assert!(
        (f64::from(step.ev) - expected).abs() < 1e-4,
        "{} vs {expected}",
        step.ev
    );
    // dt = 10 s (20 τ of light adaptation): arrived, without overshoot.
    let long = metered(&context, &[(&dark, 0.0), (&bright, 10.0)], params);
    assert!((long.ev - bright_ev).abs() < 1e-3 && long.ev >= bright_ev);
    // Back to dark over the same dt moves less: dark adaptation is slower.
    let light_step = metered(&context, &[(&dark, 0.0), (&bright, 0.5)], params);
    let dark_step = metered(&context, &[(&bright, 0.0), (&dark, 0.5)], params);
    let fraction = |m: &Metered, from: f32, to: f32| (m.ev - from) / (to - from);
    assert!(fraction(&light_step, dark_ev, bright_ev) > fraction(&dark_step, bright_ev, dark_ev));
    common::finish(context);
}

/// The hard-case corpus of the roadmap, tiled over the frame on a dim background.
fn corpus() -> Vec<[f32; 4]> {
    let cases = [
        0.0,
        -0.0,
        1e-7,
        6e-8,
        65504.0,
        65520.0,
        1e30,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        -3.0,
        1e6,
    ];
    (0..WIDTH * HEIGHT)
        .map(|i| {
            let (x, y) = (i % WIDTH, i / WIDTH);
            if (x / 4 + y / 4) % 3 == 0 {
                let v = cases[(i as usize / 3) % cases.len()];
                [v, 0.2, v, 1.0]
            } else {
                [0.05, 0.05, 0.05, 1.0]
            }
        })
        .collect()
}

fn assert_finite(texels: &[[f32; 4]], what: &str) {
    let bad = texels
        .iter()
        .filter(|t| t[..3].iter().any(|c| !c.is_finite() || *c < 0.0))
        .count();
    assert_eq!(bad, 0, "{what}: {bad} non-finite or negative texels");
}

/// Each post effect alone on the corpus: a pass's own output, not only the chain's end.
#[test]
fn each_post_pass_alone_leaves_the_corpus_finite() {
    let context = common::context();
    let texels = corpus();
    let fisheye = fisheye::Config {
        model: Model::Orthographic,
        fov_degrees: 170.0,
    };
    type Setting = Box<dyn Fn(&mut Config)>;
    let alone: [(&str, Setting); 7] = [
        (
            "mip bloom",
            Box::new(|c| {
                c.bloom = Some(bloom::Config {
                    method: Method::Mip,
                    levels: 4,
                })
            }),
        ),
        (
            "course bloom",
            Box::new(|c| {
                c.bloom = Some(bloom::Config {
                    method: Method::Course,
                    levels: 1,
                })
            }),
        ),
        (
            "mip bloom folded into the tonemap",
            Box::new(|c| {
                c.keep_post = false;
                c.bloom = Some(bloom::Config {
                    method: Method::Mip,
                    levels: 4,
                })
            }),
        ),
        (
            "course bloom folded into the tonemap",
            Box::new(|c| {
                c.keep_post = false;
                c.bloom = Some(bloom::Config {
                    method: Method::Course,
                    levels: 1,
                })
            }),
        ),
        ("vignette", Box::new(|c| c.vignette = Some(Mode::Artistic))),
        ("fisheye", Box::new(move |c| c.fisheye = Some(fisheye))),
        (
            "exposure",
            Box::new(|c| c.exposure = Some(exposure::Config::default())),
        ),
    ];
    for (name, set) in alone {
        let config = input_config(|c| set(c));
        let mut renderer = run(&context, config, FrameParams::default(), &[(&texels, 0.0)]);
        if name != "exposure" && !name.contains("folded") {
            assert_finite(&renderer.read_post(&context.device).unwrap(), name);
        }
        // The display is 8-bit; the tonemap of what the pass left must not be NaN-black blocks:
        // the corpus's dim background stays lit around every hard texel.
        let display = renderer.read_display(&context.device).unwrap();
        let dark = display.pixels().filter(|p| p.0[..3] == [0, 0, 0]).count();
        // (The fisheye's uncovered corners are black by design: a 170° orthographic frame leaves
        // about a tenth of a 16:9 image outside its circle.)
        let pixels = (WIDTH * HEIGHT) as usize;
        assert!(dark < pixels / 5, "{name}: {dark} of {pixels} pixels black");
        renderer.destroy(&context.device).unwrap();
    }
    common::finish(context);
}

#[test]
fn the_hard_case_corpus_leaves_no_non_finite_pixel_after_any_post_pass() {
    let context = common::context();
    let texels = corpus();
    let fisheye = fisheye::Config {
        model: Model::Equisolid,
        fov_degrees: 150.0,
    };
    for method in [Method::Mip, Method::Course] {
        let config = input_config(|c| {
            c.exposure = Some(exposure::Config::default());
            c.bloom = Some(bloom::Config { method, levels: 5 });
            c.vignette = Some(Mode::Natural);
            c.fisheye = Some(fisheye);
        });
        let params = FrameParams {
            bloom: bloom::Params::default_for(method),
            ..FrameParams::default()
        };
        let mut renderer = run(&context, config, params, &[(&texels, 0.0), (&texels, 0.1)]);
        assert_finite(&renderer.read_post(&context.device).unwrap(), "post chain");
        let state = renderer.read_exposure(&context.device).unwrap().unwrap();
        assert!(state.ev.is_finite() && state.non_finite > 0);
        renderer.destroy(&context.device).unwrap();
    }
    common::finish(context);
}

/// An f64 image of texels.
fn image(texels: &[[f32; 4]]) -> Image {
    let mut image = Image::new(WIDTH as usize, HEIGHT as usize);
    for (i, t) in texels.iter().enumerate() {
        let (x, y) = (i % WIDTH as usize, i / WIDTH as usize);
        image.set(x, y, [t[0], t[1], t[2]].map(f64::from));
    }
    image
}

/// Root-mean-square difference over every channel.
fn rmse(a: &Image, b: &Image) -> f64 {
    let sum: f64 = a
        .texels
        .iter()
        .zip(&b.texels)
        .flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]).powi(2)))
        .sum();
    (sum / (a.texels.len() * 3) as f64).sqrt()
}

/// A dim gradient with three small bright lights: what a bloom is for.
fn lights() -> Vec<[f32; 4]> {
    (0..WIDTH * HEIGHT)
        .map(|i| {
            let (x, y) = ((i % WIDTH) as i32, (i / WIDTH) as i32);
            let base = 0.05 + 0.1 * x as f32 / WIDTH as f32;
            let lit = [(40, 30), (100, 60), (130, 20)]
                .iter()
                .any(|&(cx, cy)| (x - cx).abs() <= 1 && (y - cy).abs() <= 1);
            let v = if lit { 50.0 } else { base };
            [v, v * 0.8, v * 0.6, 1.0]
        })
        .collect()
}

fn bloomed(
    context: &Context,
    method: Method,
    levels: u32,
    intensity: Option<f32>,
    texels: &[[f32; 4]],
) -> Vec<[f32; 4]> {
    let config = input_config(|c| c.bloom = Some(bloom::Config { method, levels }));
    let mut params = FrameParams {
        bloom: bloom::Params::default_for(method),
        ..FrameParams::default()
    };
    if let Some(intensity) = intensity {
        params.bloom.intensity = intensity;
    }
    let mut renderer = run(context, config, params, &[(texels, 0.0)]);
    let post = renderer.read_post(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    post
}

#[test]
fn mip_bloom_is_its_cpu_twin_and_nearer_the_sum_of_gaussians_than_no_bloom() {
    let context = common::context();
    // Blocks of a dim level and black, all bloom (intensity 1): the Karis average (not in the
    // twin) weighs a 0.01 box 1/1.007 against a black one, so the GPU chain is within 0.4 % of
    // the linear chain the CPU simulates, texel for texel.
    let flat: Vec<[f32; 4]> = (0..WIDTH * HEIGHT)
        .map(|i| match (i % WIDTH / 20 + i / WIDTH / 15) % 2 {
            0 => [0.01, 0.01, 0.01, 1.0],
            _ => [0.0, 0.0, 0.0, 1.0],
        })
        .collect();
    let levels = 4;
    let gpu = image(&bloomed(&context, Method::Mip, levels, Some(1.0), &flat));
    let twin = simulate_mip_chain(&image(&flat), levels as usize, 1.0);
    let mean = twin.texels.iter().map(|t| t[0]).sum::<f64>() / twin.texels.len() as f64;
    let twin_error = rmse(&gpu, &twin) / mean;
    // Half-float rounding of each level (2^-11) and the Karis weights: a wrong tap, weight or
    // offset moves whole blocks' edges by tens of percent.
    assert!(
        twin_error < 0.01,
        "GPU chain vs its f64 twin: RMSE {twin_error} of the mean"
    );
    let intensity = f64::from(bloom::DEFAULT_MIP_INTENSITY);
    // Against what it approximates: closer than leaving the image alone, and the energy kept.
    let texels = lights();
    let hdr = image(&texels);
    let gpu = image(&bloomed(&context, Method::Mip, 5, None, &texels));
    let truth = reference_mip(&hdr, 5, intensity);
    let (error, untouched) = (rmse(&gpu, &truth), rmse(&hdr, &truth));
    assert!(
        error < 0.5 * untouched,
        "bloom RMSE {error}, no bloom {untouched}"
    );
    let energy = |i: &Image| i.texels.iter().map(|t| t[0]).sum::<f64>();
    let kept = energy(&gpu) / energy(&hdr);
    assert!(
        (kept - 1.0).abs() < 0.02,
        "the mip bloom changed the energy by {kept}"
    );
    common::finish(context);
}

/// Odd sizes: the first level rounds up (97×55 → 49×28), its last column and row read the
/// clamped edge, and the chain still equals its twin.
#[test]
fn mip_bloom_is_its_cpu_twin_at_odd_sizes() {
    let context = common::context();
    let (width, height) = (97u32, 55u32);
    let texels: Vec<[f32; 4]> = (0..width * height)
        .map(|i| match (i % width / 9 + i / width / 7) % 2 {
            0 => [0.01, 0.01, 0.01, 1.0],
            _ => [0.0, 0.0, 0.0, 1.0],
        })
        .collect();
    let mut config = input_config(|c| {
        c.bloom = Some(bloom::Config {
            method: Method::Mip,
            levels: 4,
        })
    });
    (config.width, config.height) = (width, height);
    let mut params = FrameParams::default();
    params.bloom.intensity = 1.0;
    let mut renderer = run(&context, config, params, &[(&texels, 0.0)]);
    let gpu = renderer.read_post(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    let to_image = |t: &[[f32; 4]]| {
        let mut image = Image::new(width as usize, height as usize);
        image.texels = t
            .iter()
            .map(|t| [t[0], t[1], t[2]].map(f64::from))
            .collect();
        image
    };
    let twin = simulate_mip_chain(&to_image(&texels), 4, 1.0);
    let mean = twin.texels.iter().map(|t| t[0]).sum::<f64>() / twin.texels.len() as f64;
    let error = rmse(&to_image(&gpu), &twin) / mean;
    assert!(
        error < 0.01,
        "GPU chain vs its f64 twin at {width}×{height}: RMSE {error} of the mean"
    );
    common::finish(context);
}

#[test]
fn course_bloom_approaches_the_blurred_bright_pass() {
    let context = common::context();
    let texels = lights();
    let hdr = image(&texels);
    let p = bloom::Params::default_for(Method::Course);
    let gpu = image(&bloomed(&context, Method::Course, 1, None, &texels));
    let truth = reference_course(
        &hdr,
        f64::from(p.threshold),
        f64::from(p.knee),
        f64::from(p.sigma),
        f64::from(p.intensity),
    );
    let (error, untouched) = (rmse(&gpu, &truth), rmse(&hdr, &truth));
    assert!(
        error < 0.5 * untouched,
        "bloom RMSE {error}, no bloom {untouched}"
    );
    // The course's bloom adds light: more energy than the input.
    let energy = |i: &Image| i.texels.iter().map(|t| t[0]).sum::<f64>();
    assert!(energy(&gpu) > energy(&hdr));
    common::finish(context);
}

/// A texture the warp's sampling shows: a smooth two-axis gradient.
fn gradient() -> Vec<[f32; 4]> {
    (0..WIDTH * HEIGHT)
        .map(|i| {
            let (x, y) = ((i % WIDTH) as f32, (i / WIDTH) as f32);
            [x / WIDTH as f32, y / HEIGHT as f32, 0.5, 1.0]
        })
        .collect()
}

#[test]
fn each_fisheye_mapping_matches_its_f64_twin() {
    let context = common::context();
    let texels = gradient();
    let source = image(&texels);
    for (model, fov) in [
        (Model::Equidistant, 170.0),
        (Model::Equisolid, 140.0),
        (Model::Stereographic, 120.0),
        (Model::Orthographic, 160.0),
    ] {
        let f = fisheye::Config {
            model,
            fov_degrees: fov,
        };
        let config = input_config(|c| c.fisheye = Some(f));
        let mut renderer = run(&context, config, FrameParams::default(), &[(&texels, 0.0)]);
        let gpu = renderer.read_post(&context.device).unwrap();
        renderer.destroy(&context.device).unwrap();
        let twin = f.fisheye();
        let tan_x = twin.source_tan_x(WIDTH as usize, HEIGHT as usize);
        let (mut worst, mut black_mismatch) = (0.0f64, 0);
        for (i, g) in gpu.iter().enumerate() {
            let (x, y) = (i % WIDTH as usize, i / WIDTH as usize);
            let black = g[0] == 0.0 && g[1] == 0.0;
            match (
                twin.source_uv(WIDTH as usize, HEIGHT as usize, x, y, tan_x),
                black,
            ) {
                (Some((u, v)), false) => {
                    let c = source.bilinear(u * f64::from(WIDTH), v * f64::from(HEIGHT));
                    let d = (f64::from(g[0]) - c[0])
                        .abs()
                        .max((f64::from(g[1]) - c[1]).abs());
                    worst = worst.max(d);
                }
                // f32 and f64 disagree on pixels that sit on the coverage's edge.
                (Some(_), true) | (None, false) => black_mismatch += 1,
                (None, true) => {}
            }
        }
        // A gradient of 1/160 per pixel (1/90 vertically): 0.006 is about half a pixel.
        assert!(worst < 0.006, "{model:?}: worst difference {worst}");
        assert!(
            black_mismatch <= (WIDTH + HEIGHT) as usize,
            "{model:?}: {black_mismatch} pixels disagree on coverage"
        );
    }
    common::finish(context);
}

#[test]
fn vignetting_multiplies_by_its_f64_factor() {
    let context = common::context();
    let white = vec![[1.0f32, 1.0, 1.0, 1.0]; (WIDTH * HEIGHT) as usize];
    for mode in [Mode::Natural, Mode::Artistic] {
        let config = input_config(|c| c.vignette = Some(mode));
        let mut renderer = run(&context, config, FrameParams::default(), &[(&white, 0.0)]);
        let gpu = renderer.read_post(&context.device).unwrap();
        let view = renderer.render_view();
        renderer.destroy(&context.device).unwrap();
        let aspect = WIDTH as f32 / HEIGHT as f32;
        let (tx, ty) = vignette::tan_half(view.yfov, aspect);
        let params = vignette::Params::default();
        let mut darkest = 1.0f32;
        for (i, g) in gpu.iter().enumerate() {
            let (x, y) = ((i as u32 % WIDTH) as f64, (i as u32 / WIDTH) as f64);
            let ndc = (
                (x + 0.5) / f64::from(WIDTH) * 2.0 - 1.0,
                (y + 0.5) / f64::from(HEIGHT) * 2.0 - 1.0,
            );
            let factor = vignette::factor(
                mode,
                &params,
                (f64::from(tx), f64::from(ty)),
                ndc,
                f64::from(aspect),
            );
            // Half-float storage: 2^-11 relative.
            assert!(
                (f64::from(g[0]) - factor).abs() < 1e-3,
                "{mode:?} at {x},{y}: {} vs {factor}",
                g[0]
            );
            darkest = darkest.min(g[0]);
        }
        assert!(
            darkest < 0.8,
            "{mode:?}: the corners are not darker ({darkest})"
        );
    }
    common::finish(context);
}

#[test]
fn an_emissive_of_a_million_stores_the_half_float_ceiling_not_infinity() {
    let context = common::context();
    let mut scene = scene();
    for m in &mut scene.materials {
        if m.emissive.max_element() > 0.0 {
            m.emissive *= 1e6;
        }
    }
    assert!(scene
        .materials
        .iter()
        .any(|m| m.emissive.max_element() > 1e5));
    let config = Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        exposure: Some(exposure::Config::default()),
        keep_post: true,
        ..Config::default()
    };
    let mut renderer = Renderer::new(&context, &scene, config).unwrap();
    renderer.render(&context).unwrap();
    let hdr = renderer.read_hdr(&context.device).unwrap();
    assert_finite(&hdr, "forward");
    let brightest = hdr.iter().map(|t| t[0]).fold(0.0f32, f32::max);
    assert_eq!(brightest, 65504.0, "the emissive should reach the ceiling");
    assert_finite(&renderer.read_post(&context.device).unwrap(), "bloom");
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
}

/// A window shrunk below what the bloom's levels need rebuilds the chain with fewer levels, and
/// growing back restores them; the exposure's buffers and every pass stay valid throughout.
#[test]
fn resizing_below_the_bloom_chain_rebuilds_it() {
    let context = common::context();
    let scene = scene();
    let config = Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 2,
        exposure: Some(exposure::Config::default()),
        keep_post: true,
        ..Config::default()
    };
    let mut renderer = Renderer::new(&context, &scene, config).unwrap();
    let downs = |r: &Renderer| {
        r.graph_report()
            .passes
            .iter()
            .filter(|p| p.name.starts_with("bloom_down"))
            .count()
    };
    assert_eq!(downs(&renderer), bloom::DEFAULT_LEVELS as usize);
    for (w, h, levels) in [(24, 12, 4), (WIDTH, HEIGHT, bloom::DEFAULT_LEVELS)] {
        renderer.render(&context).unwrap();
        renderer.resize(&context, &scene, w, h).unwrap();
        assert_eq!(downs(&renderer), levels as usize, "{w}×{h}");
        for _ in 0..3 {
            renderer.render(&context).unwrap();
        }
        let post = renderer.read_post(&context.device).unwrap();
        assert_eq!(post.len(), (w * h) as usize);
        assert_finite(&post, "after resize");
        assert!(renderer
            .read_exposure(&context.device)
            .unwrap()
            .unwrap()
            .ev
            .is_finite());
    }
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
}

/// The bloom's composite folded into the tonemap (the default frame) gives the image the
/// separate `bloom_composite` pass gives, within one 8-bit code (the separate pass stores its
/// result as half floats first), and the folded frame has one pass and one target fewer.
#[test]
fn the_folded_bloom_composite_is_the_separate_one() {
    let context = common::context();
    let scene = scene();
    let render = |keep_post: bool, method: Method| {
        let config = Config {
            width: WIDTH,
            height: HEIGHT,
            frames_in_flight: 1,
            exposure: Some(exposure::Config::default()),
            bloom: Some(bloom::Config { method, levels: 5 }),
            keep_post,
            ..Config::default()
        };
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        renderer.params.bloom = bloom::Params::default_for(method);
        renderer.params.bloom.intensity *= 4.0;
        renderer.render(&context).unwrap();
        let display = renderer.read_display(&context.device).unwrap();
        let report = renderer.graph_report();
        if !keep_post {
            assert!(
                renderer.read_post(&context.device).is_err(),
                "no post image when folded"
            );
        }
        renderer.destroy(&context.device).unwrap();
        let passes: Vec<String> = report.passes.into_iter().map(|p| p.name).collect();
        let targets: Vec<String> = report.targets.into_iter().map(|t| t.name).collect();
        (display, passes, targets)
    };
    for method in [Method::Mip, Method::Course] {
        let (folded, folded_passes, folded_targets) = render(false, method);
        let (separate, separate_passes, separate_targets) = render(true, method);
        let worst = folded
            .pixels()
            .zip(separate.pixels())
            .flat_map(|(a, b)| (0..3).map(move |c| a.0[c].abs_diff(b.0[c])))
            .max()
            .unwrap();
        assert!(
            worst <= 1,
            "{method:?}: folded and separate differ by {worst} codes"
        );
        assert!(!folded_passes.iter().any(|p| p == "bloom_composite"));
        assert!(separate_passes.iter().any(|p| p == "bloom_composite"));
        assert!(
            !folded_targets.iter().any(|t| t == "bloom_out"),
            "{folded_targets:?}"
        );
        assert!(separate_targets.iter().any(|t| t == "bloom_out"));
    }
    common::finish(context);
}

/// With no fisheye after it, the vignetting is folded into the tonemap (after the folded bloom):
/// the same display within a code of the separate passes (the post image kept), and neither the
/// vignette pass nor its image, nor the bloom's composite, exists.
#[test]
fn the_folded_vignetting_is_the_separate_one() {
    let context = common::context();
    let scene = scene();
    let render = |keep_post: bool, mode: Option<Mode>| {
        let config = Config {
            width: WIDTH,
            height: HEIGHT,
            frames_in_flight: 1,
            bloom: Some(bloom::Config {
                method: Method::Mip,
                levels: 5,
            }),
            vignette: mode,
            keep_post,
            ..Config::default()
        };
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        renderer.params.vignette.intensity = 0.9;
        renderer.render(&context).unwrap();
        let display = renderer.read_display(&context.device).unwrap();
        let report = renderer.graph_report();
        renderer.destroy(&context.device).unwrap();
        let passes: Vec<String> = report.passes.into_iter().map(|p| p.name).collect();
        let targets: Vec<String> = report.targets.into_iter().map(|t| t.name).collect();
        (display, passes, targets)
    };
    let (plain, _, _) = render(false, None);
    for mode in [Mode::Natural, Mode::Artistic] {
        let (folded, folded_passes, folded_targets) = render(false, Some(mode));
        let (separate, separate_passes, _) = render(true, Some(mode));
        let worst = folded
            .pixels()
            .zip(separate.pixels())
            .flat_map(|(a, b)| (0..3).map(move |c| a.0[c].abs_diff(b.0[c])))
            .max()
            .unwrap();
        assert!(
            worst <= 1,
            "{mode:?}: folded and separate differ by {worst} codes"
        );
        for pass in ["vignette", "bloom_composite"] {
            assert!(
                !folded_passes.iter().any(|p| p == pass),
                "{folded_passes:?}"
            );
            assert!(
                separate_passes.iter().any(|p| p == pass),
                "{separate_passes:?}"
            );
        }
        assert!(
            !folded_targets.iter().any(|t| t == "vignette_out"),
            "{folded_targets:?}"
        );
        // The falloff is there: the frame darker in all than without vignetting.
        let sum = |image: &image::RgbaImage| {
            image
                .pixels()
                .map(|p| u64::from(p.0[0]) + u64::from(p.0[1]) + u64::from(p.0[2]))
                .sum::<u64>()
        };
        assert!(sum(&folded) < sum(&plain), "{mode:?}: no darkening");
    }
    common::finish(context);
}

#[test]
fn off_means_absent_and_each_pass_has_its_name() {
    let context = common::context();
    let scene = scene();
    let base = Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        bloom: None,
        ..Config::default()
    };
    let names = |config: Config| {
        let renderer = Renderer::new(&context, &scene, config).unwrap();
        let report = renderer.graph_report();
        renderer.destroy(&context.device).unwrap();
        let passes: Vec<String> = report.passes.into_iter().map(|p| p.name).collect();
        let targets: Vec<String> = report.targets.into_iter().map(|t| t.name).collect();
        (passes, targets)
    };
    let (passes, targets) = names(base);
    assert_eq!(passes, ["shadow", "forward", "tonemap"]);
    assert!(targets
        .iter()
        .all(|t| !t.starts_with("bloom") && !t.starts_with("exposure")));
    let (passes, targets) = names(Config {
        exposure: Some(exposure::Config::default()),
        bloom: Some(bloom::Config {
            method: Method::Mip,
            levels: 3,
        }),
        vignette: Some(Mode::Artistic),
        fisheye: Some(fisheye::Config {
            model: Model::Stereographic,
            fov_degrees: 120.0,
        }),
        ..base
    });
    let expected = [
        "shadow",
        "forward",
        "exposure_histogram",
        "exposure",
        "bloom_down[0]",
        "bloom_down[1]",
        "bloom_down[2]",
        "bloom_up[1]",
        "bloom_up[0]",
        "bloom_composite",
        "vignette",
        "fisheye",
        "tonemap",
    ];
    assert_eq!(passes, expected);
    for t in [
        "exposure_histogram",
        "exposure",
        "bloom_down",
        "bloom_up",
        "bloom_out",
    ] {
        assert!(
            targets.iter().any(|n| n == t),
            "{t} not allocated: {targets:?}"
        );
    }
    assert!(!targets.iter().any(|n| n.starts_with("bloom_half")));
    common::finish(context);
}
