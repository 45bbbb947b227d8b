//! Tone curves in f64: the references for `shaders-glsl/include/tonemap.glsl`. Every curve is
//! finite for every input; NaN and negative inputs map to 0 (the GLSL does the same).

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

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Operator {
    /// Clamp to [0, 1].
    None,
    /// x / (1 + x).
    Reinhard,
    /// Hable's filmic curve, normalised by its value at the white point W = 11.2.
    Hable,
}

impl Operator {
    pub fn gpu_code(self) -> u32 {
        match self {
            Operator::None => crate::gpu_types::TONEMAP_NONE,
            Operator::Reinhard => crate::gpu_types::TONEMAP_REINHARD,
            Operator::Hable => crate::gpu_types::TONEMAP_HABLE,
        }
    }
}

pub fn reinhard(x: f64) -> f64 {
    if x.is_infinite() {
        1.0
    } else {
        x / (1.0 + x)
    }
}

/// F(x) = (x(Ax + CB) + DE) / (x(Ax + B) + DF) − E/F; above 1 in powers of 1/x so that +Inf
/// gives the limit 1 − E/F.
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

/// One channel: exposure already applied; clamps to [0, 1] like the display store would.
pub fn apply(op: Operator, x: f64) -> f64 {
    let x = if x > 0.0 { x } else { 0.0 };
    let y = match op {
        Operator::None => x,
        Operator::Reinhard => reinhard(x),
        Operator::Hable => hable(x),
    };
    y.clamp(0.0, 1.0)
}

/// What the tonemap pass computes for one channel: exposure (EV), curve, optional sRGB encode.
pub fn display(op: Operator, exposure_ev: f64, x: f64, srgb: bool) -> f64 {
    let y = apply(op, x * exposure_ev.exp2());
    if srgb {
        super::srgb_encode(y)
    } else {
        y
    }
}
