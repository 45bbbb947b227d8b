//! CIECAM02 (CIE 159:2004), forward and inverse, in f64.
//!
//! Where the published equations break, this implementation stays finite:
//! - **Negative cone responses** (out-of-gamut or negative XYZ): the post-adaptation
//!   compression is applied to |R′| and the sign restored, as CIE 159 §7 prescribes, so no
//!   fractional power of a negative number is taken.
//! - **L_A → 0 or Y_b → 0**: F_L → 0 makes J = 0/0, and n → 0 makes N_bb → ∞. L_A is clamped to
//!   [`MIN_ADAPTING_LUMINANCE`] and n = Y_b/Y_w to [`MIN_BACKGROUND_RATIO`]: the model is not
//!   defined below them, and these limits keep every output continuous and finite.
//! - **Black** and greys: |a|, |b| below [`ACHROMATIC_LIMIT`] (rounding noise) count as 0, so
//!   the hue is 0 and C = M = s = 0; J = 0 inverts to black.
//! - **Negative luminance** (A < 0, far outside the spectral locus): J is extended as an odd
//!   function of A/A_w, and C (with M and s) keeps the sign of t where t's denominator goes
//!   negative, so such colours round-trip instead of collapsing to J = 0 or C = 0. Inside the
//!   model's domain both are positive and the published equations are unchanged.

use std::f64::consts::PI;

use super::{invert, mul, Mat3, Vec3};

/// Smallest adapting luminance used, cd/m² (a moonless night sky is ~1e-3).
pub const MIN_ADAPTING_LUMINANCE: f64 = 1e-4;
/// Smallest background ratio n = Y_b / Y_w used (Y_b = 0.01 on a white of 100).
pub const MIN_BACKGROUND_RATIO: f64 = 1e-4;

/// Opponent values below this are rounding noise of an achromatic colour (exactly 0 in
/// arithmetic: R′a = G′a = B′a makes a = b = 0).
pub const ACHROMATIC_LIMIT: f64 = 1e-12;

/// CAT02 (CIE 159:2004 eq. 7.1).
pub const M_CAT02: Mat3 = [
    [0.7328, 0.4296, -0.1624],
    [-0.7036, 1.6975, 0.0061],
    [0.0030, 0.0136, 0.9834],
];
/// Hunt-Pointer-Estévez cone space, equal-energy normalised (eq. 7.13).
pub const M_HPE: Mat3 = [
    [0.38971, 0.68898, -0.07868],
    [-0.22981, 1.18340, 0.04641],
    [0.0, 0.0, 1.0],
];

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Surround {
    Average,
    Dim,
    Dark,
}

impl Surround {
    /// (F, c, N_c), CIE 159:2004 Table 1.
    pub fn factors(self) -> (f64, f64, f64) {
        match self {
            Surround::Average => (1.0, 0.69, 1.0),
            Surround::Dim => (0.9, 0.59, 0.9),
            Surround::Dark => (0.8, 0.525, 0.8),
        }
    }
}

#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct ViewingConditions {
    /// Adapting field luminance, cd/m².
    pub adapting_luminance: f64,
    /// Background luminance factor Y_b, on the white's scale (20 for a white of 100).
    pub background: f64,
    pub surround: Surround,
}

impl Default for ViewingConditions {
    /// The usual default: L_A = 63.66 cd/m² (20 % of a 318.31 cd/m² white, i.e. 1000 lux on a
    /// perfect diffuser), Y_b = 20 on the Y_w = 100 scale, average surround.
    fn default() -> ViewingConditions {
        ViewingConditions {
            adapting_luminance: 63.66,
            background: 20.0,
            surround: Surround::Average,
        }
    }
}

/// All correlates of one colour.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Appearance {
    pub j: f64,
    pub c: f64,
    pub h: f64,
    pub q: f64,
    pub m: f64,
    pub s: f64,
    /// Hue quadrature, [0, 400).
    pub big_h: f64,
}

/// The quantities that depend only on the white and the viewing conditions.
struct Derived {
    d_rgb: Vec3,
    f_l: f64,
    n: f64,
    n_bb: f64,
    z: f64,
    c: f64,
    n_c: f64,
    a_w: f64,
}

/// XYZ, the white and Y_b are on the scale CIE 159 uses (a perfect diffuser at Y = 100; its
/// worked example has Y_w = 90); `color::Conditions` scales relative whites (Y = 1) up to it.
fn derived(white: Vec3, vc: &ViewingConditions) -> Derived {
    let (f, c, n_c) = vc.surround.factors();
    let l_a = vc.adapting_luminance.max(MIN_ADAPTING_LUMINANCE);
    let rgb_w = mul(&M_CAT02, white);
    let y_w = white[1];
    let d = (f * (1.0 - (1.0 / 3.6) * ((-l_a - 42.0) / 92.0).exp())).clamp(0.0, 1.0);
    let d_rgb = rgb_w.map(|w| d * y_w / w + 1.0 - d);
    let k = 1.0 / (5.0 * l_a + 1.0);
    let k4 = k.powi(4);
    let f_l = 0.2 * k4 * (5.0 * l_a) + 0.1 * (1.0 - k4).powi(2) * (5.0 * l_a).cbrt();
    let n = (vc.background / y_w).max(MIN_BACKGROUND_RATIO);
    let n_bb = 0.725 * (1.0 / n).powf(0.2);
    let z = 1.48 + n.sqrt();
    let adapted_w = post_adaptation(cone(mul(&M_CAT02, white), d_rgb), f_l);
    let a_w = achromatic(adapted_w, n_bb);
    Derived {
        d_rgb,
        f_l,
        n,
        n_bb,
        z,
        c,
        n_c,
        a_w,
    }
}

/// CAT02 RGB, chromatically adapted, → HPE cone space.
fn cone(rgb: Vec3, d_rgb: Vec3) -> Vec3 {
    let adapted = [0, 1, 2].map(|i| d_rgb[i] * rgb[i]);
    mul(&M_HPE, mul(&invert(&M_CAT02), adapted))
}

/// Post-adaptation non-linear compression, sign-preserving for negative responses.
fn post_adaptation(cone: Vec3, f_l: f64) -> Vec3 {
    cone.map(|x| {
        let p = (f_l * x.abs() / 100.0).powf(0.42);
        (400.0 * p / (27.13 + p)).copysign(x) + 0.1
    })
}

fn achromatic(a: Vec3, n_bb: f64) -> f64 {
    (2.0 * a[0] + a[1] + a[2] / 20.0 - 0.305) * n_bb
}

fn eccentricity(h_degrees: f64) -> f64 {
    0.25 * ((h_degrees * PI / 180.0 + 2.0).cos() + 3.8)
}

/// Unique hues: (h_i, e_i, H_i), CIE 159:2004 Table 2.
const UNIQUE_HUES: [(f64, f64, f64); 5] = [
    (20.14, 0.8, 0.0),
    (90.0, 0.7, 100.0),
    (164.25, 1.0, 200.0),
    (237.53, 1.2, 300.0),
    (380.14, 0.8, 400.0),
];

fn hue_quadrature(h: f64) -> f64 {
    let hp = if h < UNIQUE_HUES[0].0 { h + 360.0 } else { h };
    let i = (0..4).rev().find(|&i| hp >= UNIQUE_HUES[i].0).unwrap_or(0);
    let (h1, e1, big_h1) = UNIQUE_HUES[i];
    let (h2, e2, _) = UNIQUE_HUES[i + 1];
    let quad = big_h1 + 100.0 * ((hp - h1) / e1) / ((hp - h1) / e1 + (h2 - hp) / e2);
    if quad >= 400.0 {
        quad - 400.0
    } else {
        quad
    }
}

/// XYZ (on the white's scale) → all CIECAM02 correlates.
pub fn forward(xyz: Vec3, white: Vec3, vc: &ViewingConditions) -> Appearance {
    let d = derived(white, vc);
    let adapted = post_adaptation(cone(mul(&M_CAT02, xyz), d.d_rgb), d.f_l);
    let noise = |v: f64| if v.abs() < ACHROMATIC_LIMIT { 0.0 } else { v };
    let a = noise(adapted[0] - 12.0 * adapted[1] / 11.0 + adapted[2] / 11.0);
    let b = noise((adapted[0] + adapted[1] - 2.0 * adapted[2]) / 9.0);
    let h = super::hue_degrees(b, a);
    let ratio = achromatic(adapted, d.n_bb) / d.a_w;
    let j = (100.0 * ratio.abs().powf(d.c * d.z)).copysign(ratio);
    let root_j = (j.abs() / 100.0).sqrt();
    let q = (4.0 / d.c) * root_j * (d.a_w + 4.0) * d.f_l.powf(0.25);
    let e_t = eccentricity(h);
    let denominator = adapted[0] + adapted[1] + 21.0 / 20.0 * adapted[2];
    // The denominator goes negative only far outside the spectral locus; t keeps its sign there
    // (and C, M, s with it) so the inverse recovers the colour.
    let t = if denominator != 0.0 {
        50000.0 / 13.0 * d.n_c * d.n_bb * e_t * a.hypot(b) / denominator
    } else {
        0.0
    };
    let c = (t.abs().powf(0.9) * root_j * (1.64 - 0.29f64.powf(d.n)).powf(0.73)).copysign(t);
    let m = c * d.f_l.powf(0.25);
    let s = if q > 0.0 {
        (100.0 * (m.abs() / q).sqrt()).copysign(m)
    } else {
        0.0
    };
    Appearance {
        j,
        c,
        h,
        q,
        m,
        s,
        big_h: hue_quadrature(h),
    }
}

/// J, C, h → XYZ on the white's scale (CIE 159:2004 §8).
pub fn jch_to_xyz(jch: Vec3, white: Vec3, vc: &ViewingConditions) -> Vec3 {
    let [j, c, h] = jch;
    if j == 0.0 {
        return [0.0; 3];
    }
    let d = derived(white, vc);
    let root_j = (j.abs() / 100.0).sqrt();
    let t = (c.abs() / (root_j * (1.64 - 0.29f64.powf(d.n)).powf(0.73)))
        .powf(1.0 / 0.9)
        .copysign(c);
    let e_t = eccentricity(h);
    let big_a = (d.a_w * (j.abs() / 100.0).powf(1.0 / (d.c * d.z))).copysign(j);
    let p2 = big_a / d.n_bb + 0.305;
    let p3 = 21.0 / 20.0;
    let (sin, cos) = h.to_radians().sin_cos();
    let (a, b) = if t == 0.0 {
        (0.0, 0.0)
    } else {
        let p1 = (50000.0 / 13.0 * d.n_c * d.n_bb) * e_t / t;
        if sin.abs() >= cos.abs() {
            let p4 = p1 / sin;
            let b = p2 * (2.0 + p3) * (460.0 / 1403.0)
                / (p4 + (2.0 + p3) * (220.0 / 1403.0) * (cos / sin) - 27.0 / 1403.0
                    + p3 * (6300.0 / 1403.0));
            (b * cos / sin, b)
        } else {
            let p5 = p1 / cos;
            let a = p2 * (2.0 + p3) * (460.0 / 1403.0)
                / (p5 + (2.0 + p3) * (220.0 / 1403.0)
                    - (27.0 / 1403.0 - p3 * (6300.0 / 1403.0)) * (sin / cos));
            (a, a * sin / cos)
        }
    };
    let adapted = [
        (460.0 * p2 + 451.0 * a + 288.0 * b) / 1403.0,
        (460.0 * p2 - 891.0 * a - 261.0 * b) / 1403.0,
        (460.0 * p2 - 220.0 * a - 6300.0 * b) / 1403.0,
    ];
    let cone_response = adapted.map(|x| {
        let v = x - 0.1;
        // |v| < 400 always for a valid J, C; the clamp keeps a wild input finite.
        let magnitude = v.abs().min(399.999_999);
        ((100.0 / d.f_l) * (27.13 * magnitude / (400.0 - magnitude)).powf(1.0 / 0.42)).copysign(v)
    });
    let rgb_c = mul(&M_CAT02, mul(&invert(&M_HPE), cone_response));
    let rgb = [0, 1, 2].map(|i| rgb_c[i] / d.d_rgb[i]);
    mul(&invert(&M_CAT02), rgb)
}
