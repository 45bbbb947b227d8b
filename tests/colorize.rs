//! The colorize compute pass against its f64 reference, and the properties each method promises.

mod common;

use avance::color::colorize::{self, Method, BACKGROUND_GREY, TARGET_LUMINANCE};
use avance::color::luminance;
use avance::passes::colorize::ColorizePass;

/// f32 hue and bisection against f64: a hue error of ~1e-5° moves Y of a clamped (unreachable)
/// pixel by ~1e-7; the bisection ends within 2⁻²⁴ of V; the f32 sRGB decode adds ~1e-6. 1e-4 is
/// a wide margin that still catches a wrong band, hue or method (those move Y by > 1e-2).
const Y_TOLERANCE: f64 = 1e-4;

fn face() -> image::GrayImage {
    image::open(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/face-grey.png"))
        .unwrap()
        .into_luma8()
}

#[test]
fn gpu_colorize_matches_the_reference_and_keeps_its_promises() {
    let context = common::context();
    let pass = ColorizePass::new(&context).unwrap();
    let grey = face();
    // Seed 7 puts blues among the face hues, where `v` cannot reach the target.
    let (bands, hue) = (5, colorize::hue_from_seed(7));
    let mut luminances = Vec::new();
    for method in Method::ALL {
        let out = pass.run(&context, &grey, hue, bands, method).unwrap();
        let mut worst = 0.0f64;
        for (i, &g) in grey.as_raw().iter().enumerate() {
            let cpu = luminance(colorize::colorize_pixel(
                f64::from(g) / 255.0,
                hue,
                bands,
                method,
            ));
            worst = worst.max((f64::from(out.luminance[i]) - cpu).abs());
        }
        assert!(
            worst < Y_TOLERANCE,
            "{}: max |Y_gpu − Y_cpu| = {worst:e}",
            method.name()
        );
        let spread = colorize::spread(&out.luminance, grey.as_raw());
        assert!(
            spread.max <= TARGET_LUMINANCE + Y_TOLERANCE,
            "{}: overshoots: {spread:?}",
            method.name()
        );
        if matches!(method, Method::VS | Method::Lab) {
            assert!(
                spread.min >= TARGET_LUMINANCE - Y_TOLERANCE,
                "{} must reach the target: {spread:?}",
                method.name()
            );
        }
        luminances.push(out.luminance);
    }
    let (v, v_s20) = (&luminances[0], &luminances[1]);
    let face_pixels: Vec<usize> = (0..v.len())
        .filter(|&i| f64::from(grey.as_raw()[i]) / 255.0 < BACKGROUND_GREY)
        .collect();
    assert!(
        face_pixels.iter().any(|&i| v[i] < 0.4),
        "this seed should give `v` unreachable hues"
    );
    assert!(
        face_pixels.iter().all(|&i| v_s20[i] >= v[i] - 1e-6),
        "more freedom must never end farther from the target"
    );
    pass.destroy(&context);
    common::finish(context);
}

#[test]
fn bands_take_distinct_hues_around_the_complement() {
    let base = 30.0;
    let hues: Vec<f64> = (0..4)
        .map(|band| colorize::face_hue((band as f64 + 0.5) / 4.0 * BACKGROUND_GREY, base, 4))
        .collect();
    // Band centres: complement 210° + (k − 1.5) · 42.5°.
    for (k, h) in hues.iter().enumerate() {
        let expected = 210.0 + (k as f64 - 1.5) * 42.5;
        assert!(
            (h - expected).abs() < 1e-9,
            "band {k}: {h} (expected {expected})"
        );
    }
    let s = colorize::hue_from_seed(1);
    assert!((0.0..360.0).contains(&s) && s != colorize::hue_from_seed(2));
}
