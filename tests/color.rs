//! CPU colour references: the CIE 159:2004 worked example, published Lab/Luv pairs, round trips
//! over dense grids for every pair of spaces, and hard inputs.

use avance::color::cam02::{self, Surround, ViewingConditions};
use avance::color::{self, convert, Conditions, Space, Vec3};

const EXAMPLE_XYZ: Vec3 = [19.31, 23.93, 10.14];
const EXAMPLE_WHITE: Vec3 = [98.88, 90.0, 32.03];

fn example(l_a: f64) -> cam02::Appearance {
    let vc = ViewingConditions {
        adapting_luminance: l_a,
        background: 18.0,
        surround: Surround::Average,
    };
    cam02::forward(EXAMPLE_XYZ, EXAMPLE_WHITE, &vc)
}

fn assert_close(name: &str, got: f64, expected: f64, tolerance: f64) {
    assert!(
        (got - expected).abs() <= tolerance,
        "{name}: got {got:.6}, expected {expected} (±{tolerance})"
    );
}

#[test]
fn ciecam02_matches_the_cie_159_worked_example() {
    // CIE 159:2004 §9: (J, C, h, Q, M, s, H) for L_A = 200 and L_A = 20.
    let cases = [
        (
            200.0,
            [
                48.0314, 38.7789, 191.0452, 183.1240, 38.7789, 46.0177, 240.8885,
            ],
        ),
        (
            20.0,
            [
                47.6856, 36.0527, 185.3445, 113.8401, 29.7580, 51.1275, 232.6630,
            ],
        ),
    ];
    for (l_a, expected) in cases {
        let a = example(l_a);
        let got = [a.j, a.c, a.h, a.q, a.m, a.s, a.big_h];
        for (i, name) in ["J", "C", "h", "Q", "M", "s", "H"].iter().enumerate() {
            assert_close(&format!("L_A {l_a} {name}"), got[i], expected[i], 1e-4);
        }
        let vc = ViewingConditions {
            adapting_luminance: l_a,
            background: 18.0,
            surround: Surround::Average,
        };
        let back = cam02::jch_to_xyz([a.j, a.c, a.h], EXAMPLE_WHITE, &vc);
        for i in 0..3 {
            assert_close("inverse", back[i], EXAMPLE_XYZ[i], 1e-9);
        }
    }
}

fn srgb_grid(steps: usize, low: f64, high: f64) -> Vec<Vec3> {
    let mut grid = Vec::new();
    for r in 0..steps {
        for g in 0..steps {
            for b in 0..steps {
                let t = |i: usize| low + (high - low) * i as f64 / (steps - 1) as f64;
                grid.push([t(r), t(g), t(b)]);
            }
        }
    }
    grid
}

#[test]
fn lab_and_luv_match_published_values() {
    let conditions = Conditions::default();
    // sRGB primaries under D65 (Lindbloom's calculator, which uses D65 = (0.95047, 1, 1.08883);
    // the matrix and white here come from xy (0.3127, 0.3290), hence ±0.02).
    let cases: [(Vec3, Vec3, Vec3); 3] = [
        (
            [1.0, 0.0, 0.0],
            [53.2408, 80.0925, 67.2032],
            [53.2408, 175.0151, 37.7564],
        ),
        (
            [0.0, 1.0, 0.0],
            [87.7347, -86.1827, 83.1793],
            [87.7347, -83.0776, 107.3985],
        ),
        (
            [0.0, 0.0, 1.0],
            [32.2970, 79.1875, -107.8602],
            [32.2970, -9.4054, -130.3423],
        ),
    ];
    for (rgb, lab, luv) in cases {
        let got_lab = convert(Space::LinearSrgb, Space::Lab, rgb, &conditions);
        let got_luv = convert(Space::LinearSrgb, Space::Luv, rgb, &conditions);
        for i in 0..3 {
            assert_close(&format!("Lab of {rgb:?}"), got_lab[i], lab[i], 0.02);
            assert_close(&format!("Luv of {rgb:?}"), got_luv[i], luv[i], 0.02);
        }
    }
    // White is L = 100 with a = b = u = v = 0, exactly up to rounding.
    let white = convert(Space::Srgb, Space::Lab, [1.0; 3], &conditions);
    assert!(
        (white[0] - 100.0).abs() < 1e-9 && white[1].abs() < 1e-9 && white[2].abs() < 1e-9,
        "{white:?}"
    );
    // The piecewise CIE function is continuous at ε (both sides give 6/29).
    let e = color::CIE_EPSILON;
    let below = color::xyz_to_lab(
        [e * 0.999_999_999, e * 0.999_999_999, e * 0.999_999_999],
        [1.0; 3],
    );
    let above = color::xyz_to_lab(
        [e * 1.000_000_001, e * 1.000_000_001, e * 1.000_000_001],
        [1.0; 3],
    );
    assert!(
        (below[0] - above[0]).abs() < 1e-6,
        "L jumps at ε: {below:?} {above:?}"
    );
}

#[test]
fn the_srgb_matrix_is_derived_from_the_primaries() {
    let m = color::srgb_to_xyz_matrix();
    // Rec. 709 / sRGB luminance coefficients (IEC 61966-2-1 rounds them to 0.2126, 0.7152, 0.0722).
    assert_close("Y of R", m[1][0], 0.2126, 1e-4);
    assert_close("Y of G", m[1][1], 0.7152, 1e-4);
    assert_close("Y of B", m[1][2], 0.0722, 1e-4);
    let white = color::mul(&m, [1.0; 3]);
    let d65 = color::white_from_xy(color::D65_XY, 1.0);
    for i in 0..3 {
        assert_close("white", white[i], d65[i], 1e-12);
    }
    assert_close("luminance(1,1,1)", color::luminance([1.0; 3]), 1.0, 1e-12);
}

#[test]
fn every_pair_of_spaces_round_trips() {
    let conditions = Conditions::default();
    // In and a little out of gamut.
    let grid = srgb_grid(9, -0.1, 1.1);
    for from in Space::ALL {
        for to in Space::ALL {
            let mut worst = 0.0f64;
            for rgb in &grid {
                let xyz = convert(Space::LinearSrgb, Space::Xyz, *rgb, &conditions);
                let source = convert(Space::Xyz, from, xyz, &conditions);
                let there = convert(from, to, source, &conditions);
                let back = convert(to, from, there, &conditions);
                let back_xyz = convert(from, Space::Xyz, back, &conditions);
                for i in 0..3 {
                    worst = worst.max((back_xyz[i] - xyz[i]).abs());
                }
            }
            // In XYZ (white Y = 1): f64 round trips through cube roots and CIECAM02's powers.
            assert!(
                worst < 1e-9,
                "{from} → {to} → {from}: max XYZ error {worst:e}"
            );
        }
    }
}

/// Inputs that break naive formulas, as the source space sees them.
fn hard_inputs() -> Vec<Vec3> {
    let tiny = f64::from_bits(1); // the smallest denormal
    vec![
        [0.0, 0.0, 0.0],
        [-0.0, -0.0, -0.0],
        [tiny, tiny, tiny],
        [1e-300, 0.0, 1e-300],
        [1e30, 1e30, 1e30],
        [1e30, 0.0, 0.0],
        [-1.0, -0.5, -0.25],
        [-1e30, 1.0, 0.5],
        [1.5, -0.3, 0.2],
        [0.0, 1.0, 0.0],
        [360.0, 0.5, 0.5],
        [1e-12, 1e-12, 1e-12],
    ]
}

#[test]
fn hard_inputs_give_finite_outputs_in_every_space() {
    let named = Conditions::default();
    let dark = Conditions {
        cam02: ViewingConditions {
            adapting_luminance: 0.0,
            background: 0.0,
            surround: Surround::Dark,
        },
        ..Conditions::default()
    };
    for conditions in [named, dark] {
        for from in Space::ALL {
            for to in Space::ALL {
                for input in hard_inputs() {
                    let out = convert(from, to, input, &conditions);
                    assert!(
                        out.iter().all(|v| v.is_finite()),
                        "{from} → {to} of {input:?} gave {out:?} ({:?})",
                        conditions.cam02
                    );
                }
            }
        }
    }
}

#[test]
fn angles_are_in_0_360_and_grey_hue_is_zero() {
    let conditions = Conditions::default();
    for (space, index) in [
        (Space::Hsv, 0),
        (Space::Lchab, 2),
        (Space::Lchuv, 2),
        (Space::Cam02Jch, 2),
    ] {
        for rgb in srgb_grid(7, 0.0, 1.0) {
            let h = convert(Space::LinearSrgb, space, rgb, &conditions)[index];
            assert!((0.0..360.0).contains(&h), "{space} hue {h} of {rgb:?}");
        }
        let grey = convert(Space::LinearSrgb, space, [0.0; 3], &conditions)[index];
        assert_eq!(grey, 0.0, "{space}: black's hue");
    }
    assert_eq!(color::srgb_to_hsv([0.5, 0.5, 0.5]), [0.0, 0.0, 0.5]);
}

#[test]
fn black_in_xyy_takes_the_white_chromaticity() {
    let conditions = Conditions::default();
    let xyy = convert(Space::Xyz, Space::Xyy, [0.0; 3], &conditions);
    assert_close("x", xyy[0], color::D65_XY[0], 1e-12);
    assert_close("y", xyy[1], color::D65_XY[1], 1e-12);
    assert_eq!(xyy[2], 0.0);
}

#[test]
fn pow22_differs_from_srgb_most_in_the_shadows() {
    let (mut worst, mut at) = (0.0, 0.0);
    for i in 0..=10000 {
        let c = i as f64 / 10000.0;
        let d = (color::gamma22_encode(c) - color::srgb_encode(c)).abs();
        if d > worst {
            (worst, at) = (d, c);
        }
    }
    assert!(
        worst > 0.01 && at < 0.05,
        "pow 2.2 vs sRGB: max {worst} at {at}"
    );
    assert!((color::srgb_decode(color::srgb_encode(0.2)) - 0.2).abs() < 1e-15);
}

/// The rational the tonemap shader evaluates for the sRGB power segment stays within 1e-7 of the
/// exact curve on [0, 1] (its fit's maximum is 9.3e-8), is continuous at the toe and rises
/// monotonically: 8-bit codes cannot flip.
#[test]
fn the_shaders_rational_srgb_curve_matches_iec_61966_2_1_on_0_to_1() {
    let (mut worst, mut previous) = (0.0f64, -1.0f64);
    for i in 0..=1_000_000 {
        let c = i as f64 / 1e6;
        let fast = color::srgb_encode_unit(c);
        worst = worst.max((fast - color::srgb_encode(c)).abs());
        assert!(fast >= previous, "not monotonic at {c}");
        previous = fast;
    }
    for c in [0.0031308f64, 0.003130800001, 1.0] {
        worst = worst.max((color::srgb_encode_unit(c) - color::srgb_encode(c)).abs());
    }
    assert!(worst < 1e-7, "rational sRGB differs by {worst:e}");
}
