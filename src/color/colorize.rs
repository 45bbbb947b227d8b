//! The course's face colouring, in f64: the reference for `colorize.comp.glsl`.
//!
//! A grey photocopy of a face becomes colour: the paper (grey ≥ [`BACKGROUND_GREY`]) takes a
//! random hue at saturation 1 and value 0.4; the face is cut into N grey bands, band k taking the
//! complementary hue + (k − (N−1)/2) · 170°/N, and inside a band the hue follows the grey level a
//! little more ([`DEPTH_CUE`] of a band's step), so the shading keeps the volume instead of flat
//! stripes. Plain HSV value is not perceived brightness, so each method then solves, per pixel,
//! for the colour whose luminance Y is [`TARGET_LUMINANCE`]:
//!
//! - `v`: V in [0, 1] at S = 1. Blue cannot reach Y = 0.5 (Y of pure blue is 0.072): it stops at V = 1.
//! - `v-s20`: V in [0, 1], then S in [0.8, 1] (S ± 0.2 around the start value 1).
//! - `v-s`: V and S in [0, 1]: always reachable (white is Y = 1).
//! - `lab`: constant CIELAB L* of Y = 0.5, the hue as the LCh(ab) hue, the largest in-gamut chroma.
//!
//! Every solve is a bisection on a monotonic function over a bounded interval (Y rises with V
//! and falls with S at V = 1; sRGB gamut membership is an interval in chroma).

use super::{
    from_lch, hsv_to_srgb, lab_to_xyz, luminance, srgb_decode, white_from_xy, xyz_to_linear_srgb,
    D65_XY,
};

/// Grey level (display-encoded, [0, 1]) at and above which a pixel is paper, not face.
pub const BACKGROUND_GREY: f64 = 0.9;
/// HSV value of the background (the course's 0.4).
pub const BACKGROUND_VALUE: f64 = 0.4;
/// Hue spread of the face bands, degrees: band hues cover ±85° around the complement.
pub const BAND_SPREAD_DEGREES: f64 = 170.0;
/// Fraction of a band's hue step that the grey level adds inside the band (the depth cue).
pub const DEPTH_CUE: f64 = 0.5;
/// Luminance every face pixel aims for.
pub const TARGET_LUMINANCE: f64 = 0.5;
/// Saturation window of `v-s20` around the starting saturation 1.
pub const SATURATION_WINDOW: f64 = 0.2;
/// Bisection steps: 2⁻³² of the interval, below f32 resolution on the GPU and plenty in f64.
pub const BISECTION_STEPS: u32 = 32;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum Method {
    V,
    #[value(name = "v-s20")]
    VS20,
    #[value(name = "v-s")]
    VS,
    Lab,
}

impl Method {
    pub const ALL: [Method; 4] = [Method::V, Method::VS20, Method::VS, Method::Lab];

    /// `COLORIZE_METHOD_*` in `colorize.comp.glsl`.
    pub fn gpu_code(self) -> u32 {
        self as u32
    }

    pub fn name(self) -> &'static str {
        match self {
            Method::V => "v",
            Method::VS20 => "v-s20",
            Method::VS => "v-s",
            Method::Lab => "lab",
        }
    }
}

/// Luminance of HSV (on display-encoded sRGB).
pub fn hsv_luminance(h: f64, s: f64, v: f64) -> f64 {
    luminance(hsv_to_srgb([h, s, v]).map(srgb_decode))
}

/// The x in [lo, hi] where the monotonic `f` crosses `target` (increasing: `rising`), or the end
/// where it comes closest.
pub fn bisect(f: impl Fn(f64) -> f64, target: f64, lo: f64, hi: f64, rising: bool) -> f64 {
    let (mut lo, mut hi) = (lo, hi);
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if (f(mid) < target) == rising {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The face hue of a grey level below [`BACKGROUND_GREY`], degrees in [0, 360).
pub fn face_hue(grey: f64, base_hue: f64, bands: u32) -> f64 {
    let n = f64::from(bands);
    let t = (grey / BACKGROUND_GREY).clamp(0.0, 1.0) * n;
    let band = t.floor().min(n - 1.0);
    let fraction = t - band;
    let step = BAND_SPREAD_DEGREES / n;
    (base_hue + 180.0 + (band - (n - 1.0) / 2.0) * step + (fraction - 0.5) * step * DEPTH_CUE)
        .rem_euclid(360.0)
}

/// Linear sRGB of one pixel.
pub fn colorize_pixel(grey: f64, base_hue: f64, bands: u32, method: Method) -> [f64; 3] {
    if grey >= BACKGROUND_GREY {
        return hsv_to_srgb([base_hue, 1.0, BACKGROUND_VALUE]).map(srgb_decode);
    }
    let h = face_hue(grey, base_hue, bands);
    if method == Method::Lab {
        return lab_pixel(h);
    }
    let (s, v) = solve_hsv(h, method);
    hsv_to_srgb([h, s, v]).map(srgb_decode)
}

/// (S, V) for one hue under an HSV method.
pub fn solve_hsv(h: f64, method: Method) -> (f64, f64) {
    let target = TARGET_LUMINANCE;
    if hsv_luminance(h, 1.0, 1.0) >= target {
        return (
            1.0,
            bisect(|v| hsv_luminance(h, 1.0, v), target, 0.0, 1.0, true),
        );
    }
    let lowest_s = match method {
        Method::V => return (1.0, 1.0),
        Method::VS20 => 1.0 - SATURATION_WINDOW,
        _ => 0.0,
    };
    (
        bisect(|s| hsv_luminance(h, s, 1.0), target, lowest_s, 1.0, false),
        1.0,
    )
}

/// L* of [`TARGET_LUMINANCE`] (white Y = 1).
pub fn target_lightness() -> f64 {
    116.0 * TARGET_LUMINANCE.cbrt() - 16.0
}

/// Largest LCh(ab) chroma whose colour is inside the sRGB gamut, at the target lightness.
/// 200 bounds the chroma of every sRGB colour (the largest, blue's, is ~134).
pub fn lab_pixel(h: f64) -> [f64; 3] {
    let white = white_from_xy(D65_XY, 1.0);
    let rgb_of =
        |c: f64| xyz_to_linear_srgb(lab_to_xyz(from_lch([target_lightness(), c, h]), white), 1.0);
    let inside = |c: f64| {
        if rgb_of(c).iter().all(|&x| (0.0..=1.0).contains(&x)) {
            0.0
        } else {
            1.0
        }
    };
    let chroma = bisect(inside, 0.5, 0.0, 200.0, true);
    // The bisection's midpoint may sit a hair outside: clamp what rounding left.
    rgb_of(chroma).map(|x| x.clamp(0.0, 1.0))
}

/// Luminance statistics over the face pixels (grey below [`BACKGROUND_GREY`]).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Spread {
    pub min: f64,
    pub max: f64,
    pub mean: f64,
    pub std: f64,
    pub pixels: usize,
}

/// `luminance[i]` belongs to the pixel of grey level `grey[i]` (0–255, display-encoded).
pub fn spread(luminance: &[f32], grey: &[u8]) -> Spread {
    let face: Vec<f64> = luminance
        .iter()
        .zip(grey)
        .filter(|(_, &g)| f64::from(g) / 255.0 < BACKGROUND_GREY)
        .map(|(&y, _)| f64::from(y))
        .collect();
    if face.is_empty() {
        return Spread::default();
    }
    let n = face.len() as f64;
    let mean = face.iter().sum::<f64>() / n;
    let variance = face.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n;
    Spread {
        min: face.iter().copied().fold(f64::INFINITY, f64::min),
        max: face.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        mean,
        std: variance.sqrt(),
        pixels: face.len(),
    }
}

/// A hue in [0, 360) from a seed (SplitMix64, so every seed gives a well-mixed hue).
pub fn hue_from_seed(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64 * 360.0
}
