//! The GLSL colour twins (f32, on the device) against the f64 references: every pair of spaces
//! over a dense grid, the CIE 159 worked example, and hard inputs.

mod common;

use avance::color::cam02::{Surround, ViewingConditions};
use avance::color::{convert, Conditions, Space, Vec3};
use avance::passes::color_convert::ColorConvertPass;

/// Largest GPU-vs-CPU difference allowed, measured in XYZ (white Y = 1) after mapping the GPU's
/// output back to XYZ in f64. f32 carries ~6e-8 relative error per operation; the longest chain
/// (CIECAM02: two 3×3 products, a 0.42 power, its inverse's 1/0.42 ≈ 2.4 power that amplifies
/// relative error 2.4×, and cancellation in the opponent channels) stays within ~1e-5. 5e-5
/// leaves a margin for drivers whose pow is only as exact as the Vulkan precision rules demand.
const XYZ_TOLERANCE: f64 = 5e-5;

fn grid(steps: usize) -> Vec<Vec3> {
    let t = |i: usize| i as f64 / (steps - 1) as f64;
    let mut values = Vec::new();
    for r in 0..steps {
        for g in 0..steps {
            for b in 0..steps {
                values.push([t(r), t(g), t(b)]);
            }
        }
    }
    values
}

#[test]
fn gpu_twins_match_the_cpu_for_every_pair_of_spaces() {
    let context = common::context();
    let pass = ColorConvertPass::new(&context).unwrap();
    let conditions = Conditions::default();
    let rgb = grid(11);
    let xyz: Vec<Vec3> = rgb
        .iter()
        .map(|c| convert(Space::LinearSrgb, Space::Xyz, *c, &conditions))
        .collect();
    let mut failures = Vec::new();
    for from in Space::ALL {
        let inputs: Vec<Vec3> = xyz
            .iter()
            .map(|v| convert(Space::Xyz, from, *v, &conditions))
            .collect();
        for to in Space::ALL {
            let gpu = pass.run(&context, from, to, &conditions, &inputs).unwrap();
            let mut worst = (0.0f64, [0.0; 3]);
            for (i, out) in gpu.values.iter().enumerate() {
                let out = out.map(f64::from);
                assert!(
                    out.iter().all(|v| v.is_finite()),
                    "{from} → {to}: {:?} gave {out:?}",
                    inputs[i]
                );
                let back = convert(to, Space::Xyz, out, &conditions);
                // The input as the GPU saw it (rounded to f32), so only the conversion's error counts.
                let seen = convert(
                    from,
                    Space::Xyz,
                    inputs[i].map(|v| f64::from(v as f32)),
                    &conditions,
                );
                let error = (0..3)
                    .map(|k| (back[k] - seen[k]).abs())
                    .fold(0.0, f64::max);
                if error > worst.0 {
                    worst = (error, rgb[i]);
                }
            }
            if worst.0 > XYZ_TOLERANCE {
                failures.push(format!(
                    "{from} → {to}: ΔXYZ {:.2e} at linear sRGB {:?}",
                    worst.0, worst.1
                ));
            }
        }
    }
    pass.destroy(&context);
    common::finish(context);
    assert!(
        failures.is_empty(),
        "beyond {XYZ_TOLERANCE:e}:\n{}",
        failures.join("\n")
    );
}

#[test]
fn gpu_ciecam02_matches_the_cie_159_worked_example() {
    let context = common::context();
    let pass = ColorConvertPass::new(&context).unwrap();
    let xyz = [19.31, 23.93, 10.14];
    for (l_a, expected) in [
        (200.0, [48.0314, 38.7789, 191.0452]),
        (20.0, [47.6856, 36.0527, 185.3445]),
    ] {
        let vc = ViewingConditions {
            adapting_luminance: l_a,
            background: 18.0,
            surround: Surround::Average,
        };
        let conditions = Conditions::absolute([98.88, 90.0, 32.03], vc);
        let jch = pass
            .run(&context, Space::Xyz, Space::Cam02Jch, &conditions, &[xyz])
            .unwrap()
            .values[0];
        // f32: J and C to 1e-3, h to 1e-3 degrees (the published values have 4 decimals).
        for k in 0..3 {
            assert!(
                (f64::from(jch[k]) - expected[k]).abs() < 1e-3,
                "L_A {l_a}: GPU {jch:?}, CIE {expected:?}"
            );
        }
        let back = pass
            .run(
                &context,
                Space::Cam02Jch,
                Space::Xyz,
                &conditions,
                &[jch.map(f64::from)],
            )
            .unwrap()
            .values[0];
        for k in 0..3 {
            assert!(
                (f64::from(back[k]) - xyz[k]).abs() < 1e-3,
                "inverse: {back:?}"
            );
        }
    }
    pass.destroy(&context);
    common::finish(context);
}

#[test]
fn gpu_hard_inputs_stay_finite_where_the_values_fit_in_f32() {
    let context = common::context();
    let pass = ColorConvertPass::new(&context).unwrap();
    let conditions = Conditions::default();
    let hard: Vec<Vec3> = vec![
        [0.0, 0.0, 0.0],
        [-0.0, -0.0, -0.0],
        [1e-40, 1e-40, 1e-40],
        [1e30, 1e30, 1e30],
        [-1.0, -0.5, -0.25],
        [1.5, -0.3, 0.2],
        [0.0, 1.0, 0.0],
        [360.0, 0.5, 0.5],
        [1e-12, 1e-12, 1e-12],
    ];
    for from in Space::ALL {
        for to in Space::ALL {
            let gpu = pass.run(&context, from, to, &conditions, &hard).unwrap();
            for (input, out) in hard.iter().zip(&gpu.values) {
                let input = input.map(|v| f64::from(v as f32));
                let cpu = convert(from, to, input, &conditions);
                // The twin works in f32 all the way: the result and the XYZ it passes through
                // must both be representable (sRGB 1e30 decodes to 1e72, which is not).
                let via = convert(from, Space::Xyz, input, &conditions);
                if cpu.iter().chain(&via).all(|v| v.abs() < 1e37) {
                    assert!(
                        out.iter().all(|v| v.is_finite()),
                        "{from} → {to} of {input:?}: GPU {out:?}, CPU {cpu:?}"
                    );
                }
            }
        }
    }
    pass.destroy(&context);
    common::finish(context);
}
