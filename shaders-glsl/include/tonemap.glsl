// Tone curves, written to stay finite for every f32 input (0, denormals, 65504, 1e30, +Inf).
// CPU reference: src/tonemap.rs (f64). NaN and negative inputs map to 0.
#ifndef TONEMAP_GLSL
#define TONEMAP_GLSL

#include "include/color.glsl"
#include "include/gpu_types.glsl"

// Hable's filmic curve (GDC 2010, Uncharted 2), with the course's constants.
const float HABLE_A = 0.22; // shoulder strength
const float HABLE_B = 0.30; // linear strength
const float HABLE_C = 0.10; // linear angle
const float HABLE_D = 0.20; // toe strength
const float HABLE_E = 0.01; // toe numerator
const float HABLE_F = 0.30; // toe denominator
const float HABLE_W = 11.2; // linear white point

// x / (1 + x) overflows to Inf/Inf = NaN at x = +Inf; the limit there is 1.
float reinhard(float x) {
    return isinf(x) ? 1.0 : x / (1.0 + x);
}

// F(x) = (x(Ax + CB) + DE) / (x(Ax + B) + DF) − E/F. Above x = 1 the same rational is evaluated
// divided through by x², in powers of r = 1/x, so that 1e30 and +Inf give the limit A/A = 1
// instead of Inf/Inf.
float hable_partial(float x) {
    const float A = HABLE_A, B = HABLE_B, C = HABLE_C, D = HABLE_D, E = HABLE_E, F = HABLE_F;
    if (x <= 1.0) {
        return (x * (A * x + C * B) + D * E) / (x * (A * x + B) + D * F) - E / F;
    }
    float r = 1.0 / x;
    return (A + r * (C * B + r * (D * E))) / (A + r * (B + r * (D * F))) - E / F;
}

float hable(float x) {
    return hable_partial(x) / hable_partial(HABLE_W);
}

float tonemap_channel(float x, uint op) {
    x = x > 0.0 ? x : 0.0; // NaN and negatives → 0
    float y = x;
    if (op == TONEMAP_REINHARD) {
        y = reinhard(x);
    } else if (op == TONEMAP_HABLE) {
        y = hable(x);
    }
    return clamp(y, 0.0, 1.0);
}

// Exposure, tone curve, then (optionally) the exact sRGB encoding. Per channel.
vec3 tonemap_display(vec3 hdr, TonemapConstants t) {
    vec3 exposed = hdr * t.exposure_scale;
    vec3 display = vec3(tonemap_channel(exposed.r, t.op), tonemap_channel(exposed.g, t.op),
                        tonemap_channel(exposed.b, t.op));
    return t.encode == ENCODE_SRGB ? srgb_encode(display) : display;
}

#endif
