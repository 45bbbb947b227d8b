// What every pass of the post chain shares: the HDR ceiling and the sanitiser that keeps
// non-finite values out of every HDR target, and the luminance bin of the exposure histogram.
// CPU twins: src/passes/exposure.rs (HDR_LIMIT), src/reference/exposure.rs (the bins).
#ifndef POST_GLSL
#define POST_GLSL

#include "include/color.glsl"
#include "include/gpu_types.glsl"

// The largest finite half float. Every HDR value stored in an RGBA16F target is clamped here:
// above it the conversion to half gives +Inf, and a blur of Inf next to 0 gives NaN (Inf − Inf
// in the weights' sums). The forward pass clamps what it writes; each post pass clamps again what
// it reads and writes, so that an input made elsewhere (an upload, a future pass) cannot leak a
// non-finite value through.
const float HDR_LIMIT = 65504.0;

// NaN → 0, −Inf and negatives → 0, +Inf and anything above HDR_LIMIT → HDR_LIMIT.
vec3 finite_hdr(vec3 c) {
    c = mix(c, vec3(0.0), isnan(c));
    return clamp(c, vec3(0.0), vec3(HDR_LIMIT));
}

bool is_finite(vec3 c) {
    return !any(isnan(c)) && !any(isinf(c));
}

// The histogram bin of a luminance: log2 over [min_log2, max_log2) in EXPOSURE_BINS equal bins;
// zero, negative and darker luminances in bin 0 (no log of 0 is taken), brighter in the last.
uint exposure_bin(float lum, float min_log2, float max_log2) {
    if (!(lum > exp2(min_log2))) {
        return 0u;
    }
    float t = (log2(lum) - min_log2) / (max_log2 - min_log2);
    return uint(clamp(t * float(EXPOSURE_BINS), 0.0, float(EXPOSURE_BINS - 1)));
}

// The bloom's 3×3 tent from a level of half the size, as the up steps and the composite use it:
// taps one output texel apart, weights [1 2 1] ⊗ [1 2 1] / 16, each tap a bilinear sample of the
// coarser image. The output texel's centre sits a quarter of a source texel off a source centre
// (before it for even p, after it for odd p), so the nine bilinear taps fold into 3×3 source texels
// with fixed weights: [5, 10, 1] / 16 per axis for even p, [1, 10, 5] / 16 for odd p. Nine texel
// fetches instead of nine filtered samples (36 texel reads): the same filter, exactly.
vec3 tent_upsample(sampler2D source, ivec2 pixel) {
    ivec2 centre = pixel >> 1;
    ivec2 last = textureSize(source, 0) - 1;
    ivec2 odd = pixel & 1;
    vec3 even_weights = vec3(5.0, 10.0, 1.0) / 16.0;
    vec3 wx = odd.x == 0 ? even_weights : even_weights.zyx;
    vec3 wy = odd.y == 0 ? even_weights : even_weights.zyx;
    vec3 sum = vec3(0.0);
    for (int y = -1; y <= 1; y++) {
        int row = clamp(centre.y + y, 0, last.y);
        vec3 line = vec3(0.0);
        for (int x = -1; x <= 1; x++) {
            ivec2 at = ivec2(clamp(centre.x + x, 0, last.x), row);
            line += wx[x + 1] * texelFetch(source, at, 0).rgb;
        }
        sum += wy[y + 1] * line;
    }
    return sum;
}

// The composite's plain bilinear upsample from half the size: the output centre is a quarter
// of a source texel before (even p) or after (odd p) a source centre, so the weights are ¾ on
// that texel and ¼ on its neighbour on the other side, per axis. That is exactly one bilinear
// sample at the output centre (`source` bound with the linear, clamp-to-edge sampler: the edges
// clamp as before), where four texel fetches with those weights cost 1.7× as much on lavapipe
// (notebook, 2026-12-25).
vec3 bilinear_upsample(sampler2D source, ivec2 pixel) {
    vec2 uv = (vec2(pixel) + 0.5) * 0.5 / vec2(textureSize(source, 0));
    return textureLod(source, uv, 0.0).rgb;
}

#endif
