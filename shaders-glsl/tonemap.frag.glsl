#version 460
// Tonemap pass: HDR image → display image, one fragment per pixel of a fullscreen triangle.
// Exposure, the tone curve, and the display encoding: the sRGB curve here (ENCODE_SRGB, for a
// UNORM target; within 6e-7 of IEC 61966-2-1), or none (ENCODE_LINEAR: an _SRGB target encodes in hardware, or an
// analysis target keeps display-linear values). The operator, the encoding and the tearing
// pattern are specialization constants: one pipeline holds one curve, without a runtime branch
// over the others.

#include "include/bindings.glsl"
#include "include/tonemap.glsl"

layout(constant_id = TONEMAP_SPEC_OPERATOR) const uint OPERATOR = TONEMAP_HABLE;
layout(constant_id = TONEMAP_SPEC_ENCODE) const uint ENCODE = ENCODE_SRGB;
layout(constant_id = TONEMAP_SPEC_PATTERN) const bool PATTERN = false;

layout(set = TONEMAP_SET, binding = TONEMAP_BINDING_HDR) uniform sampler2D hdr_image;
layout(push_constant) uniform TonemapPush { TonemapConstants tonemap; };

layout(location = 0) out vec4 display_color;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 display;
    if (PATTERN) {
        display = tearing_pattern(pixel, tonemap.pattern_offset);
    } else {
        vec3 hdr = texelFetch(hdr_image, pixel, 0).rgb;
        display = tonemap_rgb(hdr * tonemap.exposure_scale, OPERATOR, tonemap.white);
    }
    // The curve's output is in [0, 1]: the encoding for that range (include/color.glsl).
    display_color = vec4(ENCODE == ENCODE_SRGB ? srgb_encode_unit(display) : display, 1.0);
}
