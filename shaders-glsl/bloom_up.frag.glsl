#version 460
// Bloom, mip chain, up step: level m of the accumulation from level m + 1 (coarser) and the down
// chain's level m. The coarser level is read with a 3×3 tent (taps one output texel apart,
// weights [1 2 1] ⊗ [1 2 1] / 16, each a bilinear sample) and mixed with level m so that every
// level ends with the same weight 1/N:  up_m = w · tent(up_{m+1}) + (1 − w) · down_m,
// w = (N − 1 − m) / (N − m). A running average instead of a sum: the chain's total stays the
// input's (the bloom redistributes energy) and no value exceeds the largest input.

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D coarser;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D level;
layout(push_constant) uniform BloomPush { BloomConstants bloom; };

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 up = tent_upsample(coarser, pixel);
    vec3 here = texelFetch(level, pixel, 0).rgb;
    // Both inputs are the chain's own, already finite and clamped; a mix cannot exceed them.
    result = vec4(mix(here, up, bloom.weight), 1.0);
}
