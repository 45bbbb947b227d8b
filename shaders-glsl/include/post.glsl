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

#endif
