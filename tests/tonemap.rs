//! The GPU tonemap pass against the f64 CPU reference, over a ramp with the hard cases: 0,
//! denormals, 1e-8, 1, the white point 11.2, f16's max 65504, 1e30, +Inf, NaN and negatives.

mod common;

use ash::vk;

use avance::color::to_unorm8;
use avance::color::tonemap::{display_rgb, Operator, DEFAULT_REINHARD_WHITE};
use avance::passes::tonemap;
use avance::vk::Context;

/// Largest |GPU − CPU| allowed on the sRGB-encoded [0, 1] output. The f32 rational curves are
/// good to a few ULP (~3e-7 near 1); the sRGB `pow` is only as exact as Vulkan's precision rules
/// require (exp2 and log2 to 3 ULP, log2 to 2⁻²¹ absolute near 1), which after the 1/2.4 power
/// and ×1.055 allows ~1e-6. 1e-5 leaves a 10× margin and is still 1/390 of an 8-bit step.
/// AgX's degree-6 polynomial cancels terms of size ~40 to reach ~1, so f32 loses ~40 ULP
/// there: ~2.4e-6. (Measured on lavapipe, Mesa 22.3.6: 2.4e-7, and 2.3e-6 for AgX.)
const TOLERANCE: f64 = 1e-5;

fn ramp() -> Vec<f32> {
    let mut values = vec![
        0.0,
        -0.0,
        f32::from_bits(1),
        1e-40,
        1e-8,
        1e-4,
        0.0031308,
        0.5,
        1.0,
        2.0,
        11.2,
        100.0,
        65504.0,
        1e30,
        f32::MAX,
        f32::INFINITY,
        f32::NAN,
        -1.0,
        -f32::INFINITY,
    ];
    // Log-spaced from 1e-6 to 1e6: 12 decades, 340 values a decade.
    values.extend((0..4080).map(|i| 10f32.powf(-6.0 + i as f32 / 340.0)));
    values
}

/// The GPU tonemap of every value of the ramp (grey texels), into a `format` target: its bytes.
fn run(
    context: &Context,
    values: &[f32],
    format: vk::Format,
    operator: Operator,
    exposure_ev: f32,
) -> Vec<u8> {
    let params = tonemap::Params {
        operator,
        exposure_ev,
        white: DEFAULT_REINHARD_WHITE as f32,
        tearing_pattern: None,
    };
    let grey: Vec<[f32; 3]> = values.iter().map(|&v| [v; 3]).collect();
    tonemap::tonemap_texels(context, &params, true, format, &grey).unwrap()
}

/// The CPU value of every channel for a grey input (AgX's matrices make channels differ).
fn reference(operator: Operator, exposure_ev: f32, x: f32) -> [f64; 3] {
    let x = f64::from(x);
    display_rgb(
        operator,
        f64::from(exposure_ev),
        [x; 3],
        DEFAULT_REINHARD_WHITE,
        true,
    )
}

const CASES: [(Operator, f32); 8] = [
    (Operator::None, 0.0),
    (Operator::Reinhard, 0.0),
    (Operator::Reinhard, 2.5),
    (Operator::ReinhardExtended, 0.0),
    (Operator::Hable, 0.0),
    (Operator::Hable, -3.0),
    (Operator::Aces, 1.0),
    (Operator::Agx, 0.0),
];

#[test]
fn gpu_tonemap_matches_the_f64_reference_on_hard_inputs() {
    let context = common::context();
    let values = ramp();
    for (operator, exposure_ev) in CASES {
        let bytes = run(
            &context,
            &values,
            vk::Format::R32G32B32A32_SFLOAT,
            operator,
            exposure_ev,
        );
        let mut worst = (0.0f64, 0.0f32);
        for (i, &x) in values.iter().enumerate() {
            let texel = &bytes[i * 16..i * 16 + 16];
            let cpu_rgb = reference(operator, exposure_ev, x);
            for c in 0..3 {
                let gpu = f32::from_le_bytes(texel[c * 4..c * 4 + 4].try_into().unwrap());
                assert!(
                    gpu.is_finite() && (0.0..=1.0).contains(&gpu),
                    "{operator:?} EV {exposure_ev}: input {x:e} gave {gpu}"
                );
                let cpu = cpu_rgb[c];
                let error = (f64::from(gpu) - cpu).abs();
                if error > worst.0 {
                    worst = (error, x);
                }
            }
        }
        println!(
            "{operator:?} EV {exposure_ev}: max |GPU − CPU| = {:.3e} at input {:e}",
            worst.0, worst.1
        );
        assert!(
            worst.0 <= TOLERANCE,
            "{operator:?} EV {exposure_ev}: error {:e} at input {:e} exceeds {TOLERANCE:e}",
            worst.0,
            worst.1
        );
    }
    common::finish(context);
}

#[test]
fn eight_bit_output_is_within_one_code_of_the_reference() {
    let context = common::context();
    let values = ramp();
    for (operator, exposure_ev) in CASES {
        let bytes = run(
            &context,
            &values,
            vk::Format::R8G8B8A8_UNORM,
            operator,
            exposure_ev,
        );
        let mut exact = 0;
        for (i, &x) in values.iter().enumerate() {
            let cpu = to_unorm8(reference(operator, exposure_ev, x)[0]);
            let gpu = bytes[i * 4];
            assert!(
                gpu.abs_diff(cpu) <= 1,
                "{operator:?} EV {exposure_ev}: input {x:e}: GPU {gpu}, CPU {cpu}"
            );
            exact += usize::from(gpu == cpu);
        }
        // Off-by-one only where the exact value sits within float error of a rounding boundary.
        assert!(
            exact * 1000 >= values.len() * 995,
            "{operator:?}: only {exact} of {} codes exact",
            values.len()
        );
    }
    common::finish(context);
}
