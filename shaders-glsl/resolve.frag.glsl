#version 460
// Weighted MSAA resolve (`--msaa-resolve weighted`): the samples averaged in tonemapped space,
// T(c) = c / (1 + luma(c)), then mapped back with T⁻¹(c) = c / (1 − luma(c)) (Karis 2014, "High
// Quality Temporal Supersampling"), so one very bright sample no longer whitens the whole edge
// pixel. Written as the equal Σ wᵢcᵢ / Σ wᵢ with wᵢ = 1 / (1 + luma(cᵢ)): the same value without
// dividing by 1 − luma, which cancels when every sample is bright.

#include "include/bindings.glsl"
#include "include/color.glsl"
#include "include/gpu_types.glsl"

layout(constant_id = RESOLVE_SPEC_SAMPLES) const int SAMPLES = 4;

layout(set = RESOLVE_SET, binding = RESOLVE_BINDING_HDR) uniform sampler2DMS hdr_msaa;

layout(location = 0) out vec4 hdr;

// RGBA16F's largest finite value: an infinite sample is clamped to it so that its weight stays
// positive and its product with the weight finite.
const float HALF_MAX = 65504.0;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 sum = vec3(0.0);
    float weights = 0.0;
    for (int i = 0; i < SAMPLES; ++i) {
        vec3 c = texelFetch(hdr_msaa, pixel, i).rgb;
        // NaN and negatives → 0 (x > 0 is false for NaN); +Inf → HALF_MAX.
        c = min(vec3(c.r > 0.0 ? c.r : 0.0, c.g > 0.0 ? c.g : 0.0, c.b > 0.0 ? c.b : 0.0), vec3(HALF_MAX));
        float w = 1.0 / (1.0 + luminance(c));
        sum += c * w;
        weights += w;
    }
    hdr = vec4(sum / weights, 1.0);
}
