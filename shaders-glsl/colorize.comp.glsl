#version 460
// Colorize pass (compute): the course's face colouring, one pixel per invocation, with a
// per-pixel bisection for the luminance target. CPU reference: src/color/colorize.rs (same
// constants, same method codes). Writes the sRGB-encoded colour and the achieved luminance Y.

#include "include/bindings.glsl"
#include "include/color.glsl"
#include "include/gpu_types.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(set = COLORIZE_SET, binding = COLORIZE_BINDING_GREY) uniform sampler2D grey_image;
layout(set = COLORIZE_SET, binding = COLORIZE_BINDING_COLOR) uniform writeonly image2D color_image;
layout(set = COLORIZE_SET, binding = COLORIZE_BINDING_LUMINANCE) uniform writeonly image2D luminance_image;
layout(push_constant) uniform ColorizePush { ColorizeConstants params; };

#define COLORIZE_METHOD_V 0u
#define COLORIZE_METHOD_V_S20 1u
#define COLORIZE_METHOD_V_S 2u
#define COLORIZE_METHOD_LAB 3u

const float BACKGROUND_GREY = 0.9;    // grey at and above which a pixel is paper
const float BACKGROUND_VALUE = 0.4;   // the course's background value
const float BAND_SPREAD = 170.0;      // degrees of hue over all bands
const float DEPTH_CUE = 0.5;          // share of a band's hue step that follows the grey level
const float TARGET_LUMINANCE = 0.5;
const float SATURATION_WINDOW = 0.2;  // v-s20: S in [1 − 0.2, 1]
const int BISECTION_STEPS = 32;
const float MAX_LAB_CHROMA = 200.0;   // above every sRGB colour's chroma (blue's is ~134)

float hsv_luminance(float h, float s, float v) {
    return luminance(srgb_decode(hsv_to_srgb(vec3(h, s, v))));
}

float face_hue(float grey) {
    float n = float(params.bands);
    float t = clamp(grey / BACKGROUND_GREY, 0.0, 1.0) * n;
    float band = min(floor(t), n - 1.0);
    float fraction = t - band;
    float step = BAND_SPREAD / n;
    return mod(params.base_hue + 180.0 + (band - (n - 1.0) / 2.0) * step + (fraction - 0.5) * step * DEPTH_CUE, 360.0);
}

// Y rises with V: the V in [0, 1] where Y(h, 1, V) = target.
float solve_value(float h) {
    float lo = 0.0, hi = 1.0;
    for (int i = 0; i < BISECTION_STEPS; ++i) {
        float mid = 0.5 * (lo + hi);
        if (hsv_luminance(h, 1.0, mid) < TARGET_LUMINANCE) lo = mid; else hi = mid;
    }
    return 0.5 * (lo + hi);
}

// At V = 1, Y falls with S: the S in [lowest, 1] where Y(h, S, 1) = target, or `lowest`.
float solve_saturation(float h, float lowest) {
    float lo = lowest, hi = 1.0;
    for (int i = 0; i < BISECTION_STEPS; ++i) {
        float mid = 0.5 * (lo + hi);
        if (hsv_luminance(h, mid, 1.0) < TARGET_LUMINANCE) hi = mid; else lo = mid;
    }
    return 0.5 * (lo + hi);
}

vec3 lab_rgb(float h, float chroma) {
    const vec3 D65 = vec3(0.3127 / 0.3290, 1.0, (1.0 - 0.3127 - 0.3290) / 0.3290);
    float lightness = 116.0 * pow(TARGET_LUMINANCE, 1.0 / 3.0) - 16.0;
    return xyz_to_linear_srgb(lab_to_xyz(from_lch(vec3(lightness, chroma, h)), D65), 1.0);
}

bool in_gamut(vec3 rgb) {
    return all(greaterThanEqual(rgb, vec3(0.0))) && all(lessThanEqual(rgb, vec3(1.0)));
}

vec3 lab_pixel(float h) {
    float lo = 0.0, hi = MAX_LAB_CHROMA;
    for (int i = 0; i < BISECTION_STEPS; ++i) {
        float mid = 0.5 * (lo + hi);
        if (in_gamut(lab_rgb(h, mid))) lo = mid; else hi = mid;
    }
    return clamp(lab_rgb(h, 0.5 * (lo + hi)), 0.0, 1.0);
}

// Linear sRGB of one pixel.
vec3 colorize(float grey) {
    if (grey >= BACKGROUND_GREY) {
        return srgb_decode(hsv_to_srgb(vec3(params.base_hue, 1.0, BACKGROUND_VALUE)));
    }
    float h = face_hue(grey);
    if (params.method == COLORIZE_METHOD_LAB) {
        return lab_pixel(h);
    }
    float s = 1.0, v = 1.0;
    if (hsv_luminance(h, 1.0, 1.0) >= TARGET_LUMINANCE) {
        v = solve_value(h);
    } else if (params.method == COLORIZE_METHOD_V_S20) {
        s = solve_saturation(h, 1.0 - SATURATION_WINDOW);
    } else if (params.method == COLORIZE_METHOD_V_S) {
        s = solve_saturation(h, 0.0);
    }
    return srgb_decode(hsv_to_srgb(vec3(h, s, v)));
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, imageSize(color_image)))) {
        return;
    }
    vec3 rgb = colorize(texelFetch(grey_image, pixel, 0).r);
    imageStore(color_image, pixel, vec4(srgb_encode(rgb), 1.0));
    imageStore(luminance_image, pixel, vec4(luminance(rgb), 0.0, 0.0, 0.0));
}
