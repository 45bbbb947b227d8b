// The tonemap pass's fragment shader, included by tonemap.frag.glsl (exposure from the CPU) and
// tonemap_auto.frag.glsl (AUTO_EXPOSURE: the exposure pass's adapted EV, read from its buffer).
// Two modules rather than a specialization constant: a buffer the fixed-exposure pipeline never
// reads is then not in its layout at all.
#ifndef TONEMAP_PASS_GLSL
#define TONEMAP_PASS_GLSL

#include "include/bindings.glsl"
#include "include/tonemap.glsl"

layout(constant_id = TONEMAP_SPEC_OPERATOR) const uint OPERATOR = TONEMAP_HABLE;
layout(constant_id = TONEMAP_SPEC_ENCODE) const uint ENCODE = ENCODE_SRGB;
layout(constant_id = TONEMAP_SPEC_PATTERN) const bool PATTERN = false;

layout(set = TONEMAP_SET, binding = TONEMAP_BINDING_HDR) uniform sampler2D hdr_image;
layout(push_constant) uniform TonemapPush { TonemapConstants tonemap; };
#ifdef AUTO_EXPOSURE
layout(std430, set = TONEMAP_SET, binding = TONEMAP_BINDING_EXPOSURE) readonly buffer ExposureBlock {
    ExposureState exposure_state;
};
#endif

// 2^EV: the adapted exposure the exposure pass left (tonemap_auto), or the CPU's.
float exposure_scale() {
#ifdef AUTO_EXPOSURE
    return exp2(exposure_state.ev);
#else
    return tonemap.exposure_scale;
#endif
}

layout(location = 0) out vec4 display_color;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 display;
    if (PATTERN) {
        display = tearing_pattern(pixel, tonemap.pattern_offset);
    } else {
        vec3 hdr = texelFetch(hdr_image, pixel, 0).rgb;
        display = tonemap_rgb(hdr * exposure_scale(), OPERATOR, tonemap.white);
    }
    // The curve's output is in [0, 1]: the encoding for that range (include/color.glsl).
    display_color = vec4(ENCODE == ENCODE_SRGB ? srgb_encode_unit(display) : display, 1.0);
}

#endif
