#version 460
// Bloom, mip chain, down step: one level of the chain from the level above (the HDR image for
// the first), half its size, with the 13-tap filter of Jimenez (Call of Duty: Advanced Warfare,
// SIGGRAPH 2014 "Next Generation Post Processing"). The output texel's centre is the corner of a
// 2×2 block of source texels; 13 taps at offsets of 0, ±1 and ±2 source texels each average the
// 2×2 texels around their corner (what a bilinear sample there returns), and five overlapping
// 4×4 boxes (the centre one weighted ½, the four corner ones ⅛ each) make the kernel. The taps
// are built from the 6×6 source texels they cover, fetched once each (36 texel fetches instead of
// 13 filtered samples reading 52). KARIS (the first level only): each box is weighted by
// 1 / (1 + luma) before the five are averaged (Karis 2013), so that one firefly cannot make a
// blinking square: a box holding a 65504 texel weighs ~1e-4. The first level also sanitises what
// it reads (the HDR image may hold anything an upload put there). Reference:
// src/reference/bloom.rs derives this kernel's variance from the same taps.

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(constant_id = BLOOM_SPEC_KARIS) const bool KARIS = false;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;

layout(location = 0) out vec4 result;

// The 6×6 source texels around the output texel: block[j][i] is texel (2p − 2 + i, 2p − 2 + j).
vec3 block[6][6];

// The mean of the 2×2 texels around corner 2p + 1 + (ox, oy).
vec3 corner(int ox, int oy) {
    return 0.25 * (block[oy + 2][ox + 2] + block[oy + 2][ox + 3] + block[oy + 3][ox + 2]
        + block[oy + 3][ox + 3]);
}

// Weight of a box in the Karis average.
float karis(vec3 box) {
    return 1.0 / (1.0 + luminance(box));
}

void main() {
    ivec2 origin = ivec2(gl_FragCoord.xy) * 2 - 2;
    ivec2 last = textureSize(source, 0) - 1;
    for (int j = 0; j < 6; j++) {
        for (int i = 0; i < 6; i++) {
            vec3 c = texelFetch(source, clamp(origin + ivec2(i, j), ivec2(0), last), 0).rgb;
            block[j][i] = KARIS ? finite_hdr(c) : c;
        }
    }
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
