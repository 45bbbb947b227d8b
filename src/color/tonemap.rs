//! Tone curves in f64: the references for `shaders-glsl/include/tonemap.glsl`. Every curve is
//! finite for every input, ±Inf and NaN included: NaN and negative inputs map to 0, and each
//! rational curve is evaluated in powers of 1/x above x = 1 so that huge inputs reach the limit
//! instead of Inf/Inf.

use super::Vec3;

/// Hable's filmic curve constants (GDC 2010, Uncharted 2), as the course gives them.
pub mod hable {
    pub const A: f64 = 0.22; // shoulder strength
    pub const B: f64 = 0.30; // linear strength
    pub const C: f64 = 0.10; // linear angle
    pub const D: f64 = 0.20; // toe strength
    pub const E: f64 = 0.01; // toe numerator
    pub const F: f64 = 0.30; // toe denominator
    pub const W: f64 = 11.2; // linear white point
}

/// Narkowicz's fit of the ACES RRT + ODT (2015, "ACES Filmic Tone Mapping Curve"):
/// x(ax + b) / (x(cx + d) + e), applied to x × 0.6 as in his post (the fit's exposure).
pub mod aces {
    pub const A: f64 = 2.51;
    pub const B: f64 = 0.03;
    pub const C: f64 = 2.43;
    pub const D: f64 = 0.59;
    pub const E: f64 = 0.14;
    pub const EXPOSURE: f64 = 0.6;
}

/// AgX (Troy Sobotka), in the compact form popularised by Benjamin Wrensch: an "inset" matrix
/// that pulls primaries towards white, log2 encoding over [MIN_EV, MAX_EV], a polynomial fit of
/// the default sigmoid, the inverse ("outset") matrix, and a 2.2 power back to display-linear.
pub mod agx {
    pub const MIN_EV: f64 = -12.47393;
    pub const MAX_EV: f64 = 4.026069;
    /// Rows: output channel; columns: input channel.
    pub const INSET: [[f64; 3]; 3] = [
        [0.842479062253094, 0.0784335999999992, 0.0792237451477643],
        [0.0423282422610123, 0.878468636469772, 0.0791661274605434],
        [0.0423756549057051, 0.0784336, 0.879142973793104],
    ];
    /// Polynomial fit of the sigmoid on [0, 1], highest power first (degree 6).
    pub const SIGMOID: [f64; 7] = [15.5, -40.14, 31.96, -6.868, 0.4298, 0.1191, -0.00232];
    /// The sigmoid's output is display-encoded with this power.
    pub const DISPLAY_GAMMA: f64 = 2.2;
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Operator {
    /// Clamp to [0, 1].
    None,
    /// x / (1 + x).
    Reinhard,
    /// x (1 + x / W²) / (1 + x): Reinhard with white point W mapped to 1.
    ReinhardExtended,
    /// Hable's filmic curve, normalised by its value at the white point W = 11.2.
    Hable,
    /// Narkowicz's ACES fit.
    Aces,
    /// AgX (inset, log2, sigmoid, outset).
    Agx,
}

impl Operator {
    pub const ALL: [Operator; 6] = [
        Operator::None,
        Operator::Reinhard,
        Operator::ReinhardExtended,
        Operator::Hable,
        Operator::Aces,
        Operator::Agx,
    ];

    /// `TONEMAP_*` in `gpu_types.glsl`.
    pub fn gpu_code(self) -> u32 {
        self as u32
    }
}

/// Default white point of extended Reinhard: Hable's W, so the two shoulders can be compared.
pub const DEFAULT_REINHARD_WHITE: f64 = hable::W;

pub fn reinhard(x: f64) -> f64 {
    if x > 1.0 {
        1.0 / (1.0 / x + 1.0)
    } else {
        x / (1.0 + x)
    }
}

/// Above 1: (1 + x/W²) / (1/x + 1); unbounded, clamped by the caller.
pub fn reinhard_extended(x: f64, white: f64) -> f64 {
    let w2 = white * white;
    if x > 1.0 {
        (1.0 + x / w2) / (1.0 / x + 1.0)
    } else {
        x * (1.0 + x / w2) / (1.0 + x)
    }
}

/// F(x) = (x(Ax + CB) + DE) / (x(Ax + B) + DF) − E/F.
pub fn hable_partial(x: f64) -> f64 {
    use hable::*;
    if x <= 1.0 {
        return (x * (A * x + C * B) + D * E) / (x * (A * x + B) + D * F) - E / F;
    }
    let r = 1.0 / x;
    (A + r * (C * B + r * (D * E))) / (A + r * (B + r * (D * F))) - E / F
}

pub fn hable(x: f64) -> f64 {
    hable_partial(x) / hable_partial(hable::W)
}

pub fn aces(x: f64) -> f64 {
    use aces::*;
    let x = x * EXPOSURE;
    if x <= 1.0 {
        return x * (A * x + B) / (x * (C * x + D) + E);
    }
    let r = 1.0 / x;
    (A + r * B) / (C + r * (D + r * E))
}

fn agx_sigmoid(x: f64) -> f64 {
    agx::SIGMOID.iter().fold(0.0, |acc, &k| acc * x + k)
}

/// AgX of one linear sRGB triple, display-linear out.
pub fn agx(rgb: Vec3) -> Vec3 {
    use agx::*;
    let inset = super::mul(&INSET, rgb);
    let curved = inset.map(|v| {
        // log2 of 0 is −Inf; the clamp below takes it to 0 like any value under MIN_EV.
        let encoded = ((v.max(0.0).log2() - MIN_EV) / (MAX_EV - MIN_EV)).clamp(0.0, 1.0);
        agx_sigmoid(encoded)
    });
    let outset = super::mul(&super::invert(&INSET), curved);
    outset.map(|v| v.max(0.0).powf(DISPLAY_GAMMA))
}

/// NaN and negatives → 0; the rest as given (±Inf included).
fn sanitize(x: f64) -> f64 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

/// One operator on a linear triple (after exposure), clamped to [0, 1].
pub fn apply_rgb(op: Operator, rgb: Vec3, white: f64) -> Vec3 {
    let rgb = rgb.map(sanitize);
    let mapped = match op {
        Operator::None => rgb,
        Operator::Reinhard => rgb.map(reinhard),
        Operator::ReinhardExtended => rgb.map(|x| reinhard_extended(x, white)),
        Operator::Hable => rgb.map(hable),
        Operator::Aces => rgb.map(aces),
        // The inset matrix mixes channels: an infinite channel would give Inf − Inf.
        Operator::Agx => agx(rgb.map(|x| x.min(f64::MAX))),
    };
    mapped.map(|y| if y.is_nan() { 0.0 } else { y.clamp(0.0, 1.0) })
}

/// One channel of a grey input (r = g = b = x): what `apply_rgb` gives.
pub fn apply(op: Operator, x: f64) -> f64 {
    apply_rgb(op, [x; 3], DEFAULT_REINHARD_WHITE)[0]
}

/// What the tonemap pass computes for a triple: exposure (EV), curve, optional sRGB encode.
pub fn display_rgb(op: Operator, exposure_ev: f64, rgb: Vec3, white: f64, srgb: bool) -> Vec3 {
    let scale = exposure_ev.exp2();
    let y = apply_rgb(op, rgb.map(|x| x * scale), white);
    if srgb {
        y.map(super::srgb_encode)
    } else {
        y
    }
}

/// [`display_rgb`] for a grey input, one channel.
pub fn display(op: Operator, exposure_ev: f64, x: f64, srgb: bool) -> f64 {
    display_rgb(op, exposure_ev, [x; 3], DEFAULT_REINHARD_WHITE, srgb)[0]
}
