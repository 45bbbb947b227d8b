//! CPU references in f64 that the GPU results are checked against. The GLSL twins live in
//! `shaders-glsl/include/color.glsl` and `tonemap.glsl`.

pub mod tonemap;

/// IEC 61966-2-1 sRGB encoding (linear → non-linear) for c in [0, 1]; linear below 0.0031308.
pub fn srgb_encode(c: f64) -> f64 {
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// IEC 61966-2-1 sRGB decoding (non-linear → linear) for v in [0, 1].
pub fn srgb_decode(v: f64) -> f64 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Quantises a [0, 1] value to 8 bits with round-to-nearest, as UNORM stores do.
pub fn to_unorm8(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}
