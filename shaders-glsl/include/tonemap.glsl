// Tone curves, finite for every f32 input (0, denormals, 65504, 1e30, +Inf; NaN and negatives
// map to 0). Each rational curve is evaluated in powers of 1/x above x = 1 (Hable: clamped where
// it has reached its limit), so huge inputs reach the limit instead of Inf/Inf. CPU reference:
// src/color/tonemap.rs (f64), same constants.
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

// Narkowicz 2015, "ACES Filmic Tone Mapping Curve", applied to x × 0.6 as in his post.
const float ACES_A = 2.51, ACES_B = 0.03, ACES_C = 2.43, ACES_D = 0.59, ACES_E = 0.14;
const float ACES_EXPOSURE = 0.6;

// AgX (Sobotka) in Wrensch's compact form: log2 window in EV, sigmoid polynomial, matrices.
const float AGX_MIN_EV = -12.47393;
const float AGX_MAX_EV = 4.026069;
const float AGX_DISPLAY_GAMMA = 2.2;
// Column-major: columns are the images of the input channels.
const mat3 AGX_INSET = mat3(0.842479062253094, 0.0423282422610123, 0.0423756549057051,
                            0.0784335999999992, 0.878468636469772, 0.0784336,
                            0.0792237451477643, 0.0791661274605434, 0.879142973793104);

float reinhard(float x) {
    return x > 1.0 ? 1.0 / (1.0 / x + 1.0) : x / (1.0 + x);
}

float reinhard_extended(float x, float white) {
    float w2 = white * white;
    return x > 1.0 ? (1.0 + x / w2) / (1.0 / x + 1.0) : x * (1.0 + x / w2) / (1.0 + x);
}

// Above this input Hable's curve is within B(1 − C)/(A x) ≈ 1.2e-6 of its limit (its relative
// slope), under the tests' 1e-5: inputs are clamped here and one form serves every x, without
// the branch that llvmpipe would run both sides of. x² ≤ 1e12 stays far from f32's overflow.
const float HABLE_MAX_INPUT = 1e6;

// F(x) = (x(Ax + CB) + DE) / (x(Ax + B) + DF) − E/F, with the − E/F folded into the numerator:
// F(x) = x (A(1 − E/F) x + B(C − E/F)) / (x(Ax + B) + DF). The same function, exact at 0 where
// the first form cancels two equal terms, and two operations shorter.
vec3 hable_partial(vec3 x) {
    const float A = HABLE_A, B = HABLE_B, C = HABLE_C, D = HABLE_D, E = HABLE_E, F = HABLE_F;
    x = min(x, vec3(HABLE_MAX_INPUT));
    return x * (A * (1.0 - E / F) * x + B * (C - E / F)) / (x * (A * x + B) + D * F);
}

// F(x) / F(W): the curve normalised so that the white point maps to 1.
vec3 hable(vec3 x) {
    return hable_partial(x) * (1.0 / hable_partial(vec3(HABLE_W)).x);
}

float aces(float x) {
    x *= ACES_EXPOSURE;
    if (x <= 1.0) {
        return x * (ACES_A * x + ACES_B) / (x * (ACES_C * x + ACES_D) + ACES_E);
    }
    float r = 1.0 / x;
    return (ACES_A + r * ACES_B) / (ACES_C + r * (ACES_D + r * ACES_E));
}

// Degree-6 fit of AgX's default sigmoid on [0, 1], Horner form.
float agx_sigmoid(float x) {
    return (((((15.5 * x - 40.14) * x + 31.96) * x - 6.868) * x + 0.4298) * x + 0.1191) * x - 0.00232;
}

vec3 agx(vec3 rgb) {
    vec3 inset = AGX_INSET * rgb;
    vec3 curved;
    for (int i = 0; i < 3; ++i) {
        // log2(0) = −Inf, which the clamp takes to 0 like anything under the window.
        float encoded = clamp((log2(max(inset[i], 0.0)) - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV), 0.0, 1.0);
        curved[i] = agx_sigmoid(encoded);
    }
    vec3 outset = inverse(AGX_INSET) * curved;
    return pow(max(outset, vec3(0.0)), vec3(AGX_DISPLAY_GAMMA));
}

// NaN and negatives → 0.
float sanitize(float x) {
    return x > 0.0 ? x : 0.0;
}

vec3 tonemap_rgb(vec3 rgb, uint op, float white) {
    rgb = vec3(sanitize(rgb.r), sanitize(rgb.g), sanitize(rgb.b));
    vec3 y = rgb;
    if (op == TONEMAP_REINHARD) {
        y = vec3(reinhard(rgb.r), reinhard(rgb.g), reinhard(rgb.b));
    } else if (op == TONEMAP_REINHARD_EXTENDED) {
        y = vec3(reinhard_extended(rgb.r, white), reinhard_extended(rgb.g, white), reinhard_extended(rgb.b, white));
    } else if (op == TONEMAP_HABLE) {
        y = hable(rgb);
    } else if (op == TONEMAP_ACES) {
        y = vec3(aces(rgb.r), aces(rgb.g), aces(rgb.b));
    } else if (op == TONEMAP_AGX) {
        // The inset mixes channels: keep infinities out of it (Inf − Inf).
        const float F32_MAX = 3.402823466e38;
        y = agx(min(rgb, vec3(F32_MAX)));
    }
    // Hable's curve of a sanitized input is finite and non-negative (its denominator is at
    // least DF > 0): it only needs the upper clamp.
    if (op == TONEMAP_HABLE) {
        return min(y, vec3(1.0));
    }
    y = vec3(sanitize(y.r), sanitize(y.g), sanitize(y.b));
    return clamp(y, 0.0, 1.0);
}

// Vertical bars 64 pixels wide, moved by `pattern_offset`: with IMMEDIATE presentation a tear
// shows as a horizontal break in the bars.
const float TEARING_BAR_PIXELS = 64.0;

vec3 tearing_pattern(ivec2 pixel, float offset) {
    float phase = fract((float(pixel.x) + offset) / (2.0 * TEARING_BAR_PIXELS));
    return vec3(phase < 0.5 ? 1.0 : 0.05);
}

#endif
