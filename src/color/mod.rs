//! Colour science in f64: the references that the GLSL twins (`shaders-glsl/include/color.glsl`,
//! `cam02.glsl`, `tonemap.glsl`) are checked against.
//!
//! **NaN policy.** Every function here is total on finite inputs: negatives, −0, denormals, 1e30
//! and out-of-gamut colours give finite outputs (tests check it). A NaN or infinite input
//! component may give NaN in the outputs that depend on it, never a panic; code that writes
//! images (the tone curves, colorize) maps NaN to 0 first, so no NaN reaches an image.
//!
//! **Angles** are degrees in [0, 360); an undefined hue (grey, black) is 0.
//!
//! **Scale.** XYZ is on the scale of the white: with the default D65 white (Y = 1), sRGB white
//! (1, 1, 1) is XYZ (0.9505, 1, 1.089); with a white of Y = 100, sRGB values map to XYZ × 100.
//! The sRGB ↔ XYZ matrix is always sRGB's own (D65); no chromatic adaptation is applied for
//! another white (CIECAM02 does its own adaptation, CAT02).

pub mod cam02;
pub mod colorize;
pub mod tonemap;

use std::fmt;

pub type Vec3 = [f64; 3];
pub type Mat3 = [[f64; 3]; 3];

/// IEC 61966-2-1 sRGB encoding (linear → non-linear); linear below 0.0031308. Extended to
/// negatives by odd symmetry, and valid above 1 (the power segment continues).
pub fn srgb_encode(c: f64) -> f64 {
    let a = c.abs();
    let encoded = if a <= 0.0031308 {
        12.92 * a
    } else {
        1.055 * a.powf(1.0 / 2.4) - 0.055
    };
    encoded.copysign(c)
}

/// The rational that `srgb_encode_unit` in `color.glsl` evaluates for x^(1/2.4): numerator and
/// denominator coefficients in t = √x, lowest power first, a [4/4] minimax fit on
/// [√0.0031308, 1] (Sanathanan–Koerner iterations with Lawson reweighting in f64).
pub const SRGB_RATIONAL_NUMERATOR: [f64; 5] = [
    3.677241453e-03,
    2.074887653e+00,
    4.379572249e+01,
    1.439134510e+02,
    6.950683368e+01,
];
pub const SRGB_RATIONAL_DENOMINATOR: [f64; 5] = [
    1.0,
    3.023034823e+01,
    1.334802203e+02,
    9.217001216e+01,
    2.414015484e+00,
];

/// The sRGB encoding of `c` in [0, 1] as the shaders' tonemap output evaluates it: the exact
/// toe, and the power segment through [`SRGB_RATIONAL_NUMERATOR`] / [`SRGB_RATIONAL_DENOMINATOR`]
/// (a square root and nine multiply-adds instead of a pow's log2 and exp2). The twin of
/// `srgb_encode_unit` in `color.glsl`; its distance to [`srgb_encode`] is tested.
pub fn srgb_encode_unit(c: f64) -> f64 {
    if c <= 0.0031308 {
        return 12.92 * c.max(0.0);
    }
    let t = c.min(1.0).sqrt();
    let horner = |k: &[f64; 5]| k.iter().rev().fold(0.0, |acc, &k| acc * t + k);
    1.055 * horner(&SRGB_RATIONAL_NUMERATOR) / horner(&SRGB_RATIONAL_DENOMINATOR) - 0.055
}

/// IEC 61966-2-1 sRGB decoding (non-linear → linear), odd-symmetric like [`srgb_encode`].
pub fn srgb_decode(v: f64) -> f64 {
    let a = v.abs();
    let linear = if a <= 0.04045 {
        a / 12.92
    } else {
        ((a + 0.055) / 1.055).powf(2.4)
    };
    linear.copysign(v)
}

/// The course's approximation: `pow(c, 1/2.2)` (odd-symmetric).
pub fn gamma22_encode(c: f64) -> f64 {
    c.abs().powf(1.0 / 2.2).copysign(c)
}

pub fn gamma22_decode(v: f64) -> f64 {
    v.abs().powf(2.2).copysign(v)
}

/// Quantises a [0, 1] value to 8 bits with round-to-nearest, as UNORM stores do.
pub fn to_unorm8(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Relative luminance of linear sRGB (Rec. 709 primaries, D65): the Y row of the matrix.
pub fn luminance(rgb: Vec3) -> f64 {
    let m = srgb_to_xyz_matrix();
    m[1][0] * rgb[0] + m[1][1] * rgb[1] + m[1][2] * rgb[2]
}

// sRGB primaries and white (IEC 61966-2-1 / ITU-R BT.709), CIE 1931 xy.
const SRGB_RED: [f64; 2] = [0.64, 0.33];
const SRGB_GREEN: [f64; 2] = [0.30, 0.60];
const SRGB_BLUE: [f64; 2] = [0.15, 0.06];
/// D65 as sRGB specifies it (4 decimals), which is what the matrix is derived from.
pub const D65_XY: [f64; 2] = [0.3127, 0.3290];
/// D50 (ICC's connection-space white), CIE 15 xy.
pub const D50_XY: [f64; 2] = [0.3457, 0.3585];

fn xy_to_xyz(xy: [f64; 2], luminance: f64) -> Vec3 {
    [
        xy[0] * luminance / xy[1],
        luminance,
        (1.0 - xy[0] - xy[1]) * luminance / xy[1],
    ]
}

/// The white of chromaticity `xy` with Y = `y`.
pub fn white_from_xy(xy: [f64; 2], y: f64) -> Vec3 {
    xy_to_xyz(xy, y)
}

pub fn mul(m: &Mat3, v: Vec3) -> Vec3 {
    [0, 1, 2].map(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
}

pub fn invert(m: &Mat3) -> Mat3 {
    let [a, b, c] = m[0];
    let [d, e, f] = m[1];
    let [g, h, i] = m[2];
    let det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    let inv = 1.0 / det;
    [
        [
            (e * i - f * h) * inv,
            (c * h - b * i) * inv,
            (b * f - c * e) * inv,
        ],
        [
            (f * g - d * i) * inv,
            (a * i - c * g) * inv,
            (c * d - a * f) * inv,
        ],
        [
            (d * h - e * g) * inv,
            (b * g - a * h) * inv,
            (a * e - b * d) * inv,
        ],
    ]
}

/// Linear sRGB → XYZ (white Y = 1), derived from the primaries and the white: the columns are
/// the primaries' XYZ (Y = 1), each scaled so that R + G + B = (1, 1, 1) lands on the white.
pub fn srgb_to_xyz_matrix() -> Mat3 {
    let primaries = [SRGB_RED, SRGB_GREEN, SRGB_BLUE].map(|p| xy_to_xyz(p, 1.0));
    let p: Mat3 = [0, 1, 2].map(|r| [primaries[0][r], primaries[1][r], primaries[2][r]]);
    let scale = mul(&invert(&p), xy_to_xyz(D65_XY, 1.0));
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| p[r][c] * scale[c]))
}

pub fn xyz_to_srgb_matrix() -> Mat3 {
    invert(&srgb_to_xyz_matrix())
}

/// Linear sRGB → XYZ on the scale of `white_y`.
pub fn linear_srgb_to_xyz(rgb: Vec3, white_y: f64) -> Vec3 {
    mul(&srgb_to_xyz_matrix(), rgb).map(|v| v * white_y)
}

pub fn xyz_to_linear_srgb(xyz: Vec3, white_y: f64) -> Vec3 {
    mul(&xyz_to_srgb_matrix(), xyz.map(|v| v / white_y))
}

/// XYZ → xyY. Black has no chromaticity; it is given the white's, so that a ramp to black keeps
/// its hue and xyY → XYZ returns black.
pub fn xyz_to_xyy(xyz: Vec3, white: Vec3) -> Vec3 {
    let sum = xyz[0] + xyz[1] + xyz[2];
    if sum == 0.0 {
        let white_sum = white[0] + white[1] + white[2];
        return [white[0] / white_sum, white[1] / white_sum, 0.0];
    }
    [xyz[0] / sum, xyz[1] / sum, xyz[1]]
}

/// xyY → XYZ; y = 0 (the line of purples at infinity) gives black.
pub fn xyy_to_xyz(xyy: Vec3) -> Vec3 {
    let [x, y, big_y] = xyy;
    if y == 0.0 {
        return [0.0; 3];
    }
    // Y/y first: x·Y would overflow for large values before the division brings them back.
    let k = big_y / y;
    [x * k, big_y, (1.0 - x - y) * k]
}

/// CIE constants (CIE 15:2004, exact rationals): ε = (6/29)³ and κ = (29/3)³.
pub const CIE_EPSILON: f64 = 216.0 / 24389.0;
pub const CIE_KAPPA: f64 = 24389.0 / 27.0;

fn lab_f(t: f64) -> f64 {
    if t > CIE_EPSILON {
        t.cbrt()
    } else {
        (CIE_KAPPA * t + 16.0) / 116.0
    }
}

fn lab_f_inverse(f: f64) -> f64 {
    let cube = f * f * f;
    if cube > CIE_EPSILON {
        cube
    } else {
        (116.0 * f - 16.0) / CIE_KAPPA
    }
}

pub fn xyz_to_lab(xyz: Vec3, white: Vec3) -> Vec3 {
    let [fx, fy, fz] = [0, 1, 2].map(|i| lab_f(xyz[i] / white[i]));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

pub fn lab_to_xyz(lab: Vec3, white: Vec3) -> Vec3 {
    let fy = (lab[0] + 16.0) / 116.0;
    let fx = fy + lab[1] / 500.0;
    let fz = fy - lab[2] / 200.0;
    // Y from L directly (not via fy³): exact on both sides of L = κε = 8.
    let yr = if lab[0] > CIE_KAPPA * CIE_EPSILON {
        fy * fy * fy
    } else {
        lab[0] / CIE_KAPPA
    };
    [
        lab_f_inverse(fx) * white[0],
        yr * white[1],
        lab_f_inverse(fz) * white[2],
    ]
}

/// CIE 1976 u′v′ of XYZ; None for black (X + 15Y + 3Z = 0).
fn uv_prime(xyz: Vec3) -> Option<(f64, f64)> {
    let d = xyz[0] + 15.0 * xyz[1] + 3.0 * xyz[2];
    (d != 0.0).then(|| (4.0 * xyz[0] / d, 9.0 * xyz[1] / d))
}

fn lightness(yr: f64) -> f64 {
    if yr > CIE_EPSILON {
        116.0 * yr.cbrt() - 16.0
    } else {
        CIE_KAPPA * yr
    }
}

pub fn xyz_to_luv(xyz: Vec3, white: Vec3) -> Vec3 {
    let l = lightness(xyz[1] / white[1]);
    let (un, vn) = uv_prime(white).unwrap_or((0.0, 0.0));
    match uv_prime(xyz) {
        // Black: u′v′ undefined, but u* = v* = 0 is the limit (L → 0).
        None => [l, 0.0, 0.0],
        Some((u, v)) => [l, 13.0 * l * (u - un), 13.0 * l * (v - vn)],
    }
}

pub fn luv_to_xyz(luv: Vec3, white: Vec3) -> Vec3 {
    let [l, u_star, v_star] = luv;
    if l == 0.0 {
        return [0.0; 3];
    }
    let (un, vn) = uv_prime(white).unwrap_or((0.0, 0.0));
    let u = u_star / (13.0 * l) + un;
    let v = v_star / (13.0 * l) + vn;
    let y = if l > CIE_KAPPA * CIE_EPSILON {
        ((l + 16.0) / 116.0).powi(3)
    } else {
        l / CIE_KAPPA
    } * white[1];
    if v == 0.0 {
        return [0.0, y, 0.0];
    }
    [
        y * 9.0 * u / (4.0 * v),
        y,
        y * (12.0 - 3.0 * u - 20.0 * v) / (4.0 * v),
    ]
}

/// Degrees in [0, 360). `atan2(0, 0)` is 0, so greys get hue 0.
pub fn hue_degrees(b: f64, a: f64) -> f64 {
    let h = b.atan2(a).to_degrees();
    let h = if h < 0.0 { h + 360.0 } else { h };
    if h >= 360.0 {
        0.0
    } else {
        h
    }
}

/// (L, a, b) → (L, C, h) for Lab and Luv alike.
pub fn to_lch(lab: Vec3) -> Vec3 {
    [lab[0], lab[1].hypot(lab[2]), hue_degrees(lab[2], lab[1])]
}

pub fn from_lch(lch: Vec3) -> Vec3 {
    let h = lch[2].to_radians();
    [lch[0], lch[1] * h.cos(), lch[1] * h.sin()]
}

/// Non-linear sRGB → HSV (H degrees, S and V in [0, 1] for in-gamut input). Grey: H = S = 0.
pub fn srgb_to_hsv(rgb: Vec3) -> Vec3 {
    let [r, g, b] = rgb;
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let delta = max - min;
    let s = if max > 0.0 { delta / max } else { 0.0 };
    if delta <= 0.0 {
        return [0.0, s.max(0.0), max];
    }
    let sector = if max == r {
        (g - b) / delta
    } else if max == g {
        (b - r) / delta + 2.0
    } else {
        (r - g) / delta + 4.0
    };
    let h = (sector * 60.0).rem_euclid(360.0);
    [if h >= 360.0 { 0.0 } else { h }, s, max]
}

pub fn hsv_to_srgb(hsv: Vec3) -> Vec3 {
    let [h, s, v] = hsv;
    let h = h.rem_euclid(360.0) / 60.0;
    // k = (n + h) mod 6 per channel; value = v − v s max(0, min(k, 4 − k, 1)).
    let channel = |n: f64| {
        let k = (n + h).rem_euclid(6.0);
        v - v * s * k.min(4.0 - k).clamp(0.0, 1.0)
    };
    [channel(5.0), channel(3.0), channel(1.0)]
}

/// The spaces `avance color convert` speaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum Space {
    LinearSrgb,
    Srgb,
    Xyz,
    Xyy,
    Lab,
    Luv,
    Lchab,
    Lchuv,
    /// HSV of non-linear (display-encoded) sRGB, as the course uses it.
    Hsv,
    /// CIECAM02 lightness J, chroma C, hue angle h.
    #[value(name = "cam02-jch")]
    Cam02Jch,
}

impl Space {
    pub const ALL: [Space; 10] = [
        Space::LinearSrgb,
        Space::Srgb,
        Space::Xyz,
        Space::Xyy,
        Space::Lab,
        Space::Luv,
        Space::Lchab,
        Space::Lchuv,
        Space::Hsv,
        Space::Cam02Jch,
    ];

    /// The code the GLSL twin uses (`COLOR_SPACE_*` in `color.glsl`).
    pub fn gpu_code(self) -> u32 {
        self as u32
    }
}

impl fmt::Display for Space {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        use clap::ValueEnum;
        write!(f, "{}", self.to_possible_value().unwrap().get_name())
    }
}

/// Reference white and, for CIECAM02, the viewing conditions.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Conditions {
    /// XYZ of the white, on the scale XYZ values use.
    pub white: Vec3,
    pub cam02: cam02::ViewingConditions,
    /// Factor from this XYZ scale to CIECAM02's (perfect diffuser at Y = 100): 100 for the
    /// relative named whites (d65, d50: Y = 1), 1 for an explicit X,Y,Z white, which is taken
    /// as given (CIE 159's worked example has Y_w = 90).
    pub cam02_scale: f64,
}

impl Conditions {
    /// A named, relative white (Y = 1).
    pub fn relative(white_xy: [f64; 2]) -> Conditions {
        Conditions {
            white: white_from_xy(white_xy, 1.0),
            cam02: cam02::ViewingConditions::default(),
            cam02_scale: 100.0,
        }
    }

    /// An explicit white on the scale of the XYZ values.
    pub fn absolute(white: Vec3, cam02: cam02::ViewingConditions) -> Conditions {
        Conditions {
            white,
            cam02,
            cam02_scale: 1.0,
        }
    }
}

impl Default for Conditions {
    fn default() -> Conditions {
        Conditions::relative(D65_XY)
    }
}

/// Any space → XYZ.
pub fn to_xyz(space: Space, v: Vec3, conditions: &Conditions) -> Vec3 {
    let white = conditions.white;
    match space {
        Space::Xyz => v,
        Space::LinearSrgb => linear_srgb_to_xyz(v, white[1]),
        Space::Srgb => linear_srgb_to_xyz(v.map(srgb_decode), white[1]),
        Space::Hsv => linear_srgb_to_xyz(hsv_to_srgb(v).map(srgb_decode), white[1]),
        Space::Xyy => xyy_to_xyz(v),
        Space::Lab => lab_to_xyz(v, white),
        Space::Luv => luv_to_xyz(v, white),
        Space::Lchab => lab_to_xyz(from_lch(v), white),
        Space::Lchuv => luv_to_xyz(from_lch(v), white),
        Space::Cam02Jch => {
            let k = conditions.cam02_scale;
            cam02::jch_to_xyz(v, white.map(|w| w * k), &conditions.cam02).map(|x| x / k)
        }
    }
}

/// XYZ → any space.
pub fn from_xyz(space: Space, xyz: Vec3, conditions: &Conditions) -> Vec3 {
    let white = conditions.white;
    match space {
        Space::Xyz => xyz,
        Space::LinearSrgb => xyz_to_linear_srgb(xyz, white[1]),
        Space::Srgb => xyz_to_linear_srgb(xyz, white[1]).map(srgb_encode),
        Space::Hsv => srgb_to_hsv(xyz_to_linear_srgb(xyz, white[1]).map(srgb_encode)),
        Space::Xyy => xyz_to_xyy(xyz, white),
        Space::Lab => xyz_to_lab(xyz, white),
        Space::Luv => xyz_to_luv(xyz, white),
        Space::Lchab => to_lch(xyz_to_lab(xyz, white)),
        Space::Lchuv => to_lch(xyz_to_luv(xyz, white)),
        Space::Cam02Jch => {
            let k = conditions.cam02_scale;
            let c = cam02::forward(xyz.map(|x| x * k), white.map(|w| w * k), &conditions.cam02);
            [c.j, c.c, c.h]
        }
    }
}

/// `from` → `to` through XYZ (direct where the spaces are neighbours, so that e.g. sRGB ↔ HSV
/// does not take a detour through the matrix).
pub fn convert(from: Space, to: Space, v: Vec3, conditions: &Conditions) -> Vec3 {
    match (from, to) {
        _ if from == to => v,
        (Space::Srgb, Space::Hsv) => srgb_to_hsv(v),
        (Space::Hsv, Space::Srgb) => hsv_to_srgb(v),
        (Space::LinearSrgb, Space::Srgb) => v.map(srgb_encode),
        (Space::Srgb, Space::LinearSrgb) => v.map(srgb_decode),
        (Space::Lab, Space::Lchab) | (Space::Luv, Space::Lchuv) => to_lch(v),
        (Space::Lchab, Space::Lab) | (Space::Lchuv, Space::Luv) => from_lch(v),
        _ => from_xyz(to, to_xyz(from, v, conditions), conditions),
    }
}
