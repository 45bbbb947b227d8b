#version 460
// Bloom, mip chain, down step: one level of the chain from the level above (the HDR image for
// the first), half its size, with the 13-tap filter of Jimenez (Call of Duty: Advanced Warfare,
// SIGGRAPH 2014 "Next Generation Post Processing"). The output texel's centre is the corner of a
// 2×2 block of source texels; 13 taps at offsets of 0, ±1 and ±2 source texels each average the
// 2×2 texels around their corner, one bilinear sample there (at a corner both weights are ½),
// and five overlapping 4×4 boxes (the centre one weighted ½, the four corner ones ⅛ each) make
// the kernel. 13 filtered samples, where fetching the 6×6 texels they cover once each took 36
// fetches (lavapipe pays per sample, filtered or not). KARIS (the first level only): each box
// is weighted by 1 / (1 + luma) before the five are averaged (Karis 2013), so that one firefly
// cannot make a blinking square: a box holding a 65504 texel weighs ~1e-4. The first level also
// sanitises what it reads (the HDR image may hold anything an upload put there): a tap whose
// 2×2 texels hold a NaN counts 0, one holding +Inf the largest half float, and a negative
// texel is averaged in before the tap is clamped at 0 (the scene writes none). Reference:
// src/reference/bloom.rs derives this kernel's variance from the same taps.

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(constant_id = BLOOM_SPEC_KARIS) const bool KARIS = false;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;

layout(location = 0) out vec4 result;

// The edge of one source texel in uv, and the output texel's centre in uv (source texel
// corner 2p + 1).
vec2 texel_uv;
vec2 centre_uv;

// The mean of the 2×2 texels around corner 2p + 1 + (ox, oy): one bilinear sample.
vec3 corner(int ox, int oy) {
    vec3 c = textureLod(source, centre_uv + vec2(ox, oy) * texel_uv, 0.0).rgb;
    return KARIS ? finite_hdr(c) : c;
}

// Weight of a box in the Karis average.
float karis(vec3 box) {
    return 1.0 / (1.0 + luminance(box));
}

void main() {
    texel_uv = 1.0 / vec2(textureSize(source, 0));
    centre_uv = gl_FragCoord.xy * 2.0 * texel_uv;
    vec3 a = corner(-2, -2), b = corner(0, -2), c = corner(2, -2);
    vec3 d = corner(-1, -1), e = corner(1, -1);
    vec3 f = corner(-2, 0), g = corner(0, 0), h = corner(2, 0);
    vec3 i = corner(-1, 1), j = corner(1, 1);
    vec3 k = corner(-2, 2), l = corner(0, 2), m = corner(2, 2);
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
    // Weighted means of finite values no larger than HDR_LIMIT stay within it.
    result = vec4(sum, 1.0);
}
