#version 460
// Bloom, mip chain, down step: one level of the chain from the level above (the HDR image for
// the first), half its size, with the 13-tap filter of Jimenez (Call of Duty: Advanced Warfare,
// SIGGRAPH 2014 "Next Generation Post Processing"). The output texel's centre is the corner of a
// 2×2 block of source texels; 13 bilinear taps at offsets of 0, ±1 and ±2 source texels each
// average the 2×2 texels around their corner, and five overlapping 4×4 boxes (the centre one
// weighted ½, the four corner ones ⅛ each) make the kernel. KARIS (the first level only): each box
// is weighted by 1 / (1 + luma) before the five are averaged (Karis 2013), so that one firefly
// cannot make a blinking square: a box holding a 1e6 texel weighs ~1e-6. Reference:
// src/reference/bloom.rs derives this kernel's variance from the same taps.

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(constant_id = BLOOM_SPEC_KARIS) const bool KARIS = false;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;

layout(location = 0) out vec4 result;

vec3 tap(vec2 corner, vec2 offset, vec2 texel) {
    return finite_hdr(textureLod(source, (corner + offset) * texel, 0.0).rgb);
}

// Weight of a box in the Karis average.
float karis(vec3 box) {
    return 1.0 / (1.0 + luminance(box));
}

void main() {
    vec2 texel = 1.0 / vec2(textureSize(source, 0));
    // Output texel p covers source texels 2p and 2p + 1: its centre is their shared corner.
    vec2 corner = floor(gl_FragCoord.xy) * 2.0 + 1.0;
    vec3 a = tap(corner, vec2(-2, -2), texel), b = tap(corner, vec2(0, -2), texel);
    vec3 c = tap(corner, vec2(2, -2), texel), d = tap(corner, vec2(-1, -1), texel);
    vec3 e = tap(corner, vec2(1, -1), texel), f = tap(corner, vec2(-2, 0), texel);
    vec3 g = tap(corner, vec2(0, 0), texel), h = tap(corner, vec2(2, 0), texel);
    vec3 i = tap(corner, vec2(-1, 1), texel), j = tap(corner, vec2(1, 1), texel);
    vec3 k = tap(corner, vec2(-2, 2), texel), l = tap(corner, vec2(0, 2), texel);
    vec3 m = tap(corner, vec2(2, 2), texel);
    vec3 centre = (d + e + i + j) * 0.25;
    vec3 top_left = (a + b + f + g) * 0.25, top_right = (b + c + g + h) * 0.25;
    vec3 bottom_left = (f + g + k + l) * 0.25, bottom_right = (g + h + l + m) * 0.25;
    vec3 sum;
    if (KARIS) {
        float wc = 0.5 * karis(centre), w1 = 0.125 * karis(top_left);
        float w2 = 0.125 * karis(top_right), w3 = 0.125 * karis(bottom_left);
        float w4 = 0.125 * karis(bottom_right);
        sum = (centre * wc + top_left * w1 + top_right * w2 + bottom_left * w3 + bottom_right * w4)
            / (wc + w1 + w2 + w3 + w4);
    } else {
        sum = centre * 0.5 + (top_left + top_right + bottom_left + bottom_right) * 0.125;
    }
    result = vec4(finite_hdr(sum), 1.0);
}
