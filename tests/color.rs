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
