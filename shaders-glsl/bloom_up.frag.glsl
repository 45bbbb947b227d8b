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

// The 3×3 tent over `image` around uv, taps `step` apart (in uv).
vec3 tent(sampler2D image, vec2 uv, vec2 step) {
    vec3 sum = vec3(0.0);
    for (int y = -1; y <= 1; y++) {
        for (int x = -1; x <= 1; x++) {
            float weight = float((2 - abs(x)) * (2 - abs(y))) / 16.0;
            sum += weight * textureLod(image, uv + vec2(x, y) * step, 0.0).rgb;
        }
    }
    return sum;
}

void main() {
    vec2 size = vec2(textureSize(level, 0));
    vec2 uv = gl_FragCoord.xy / size;
    vec3 up = tent(coarser, uv, 1.0 / size);
    vec3 here = texelFetch(level, ivec2(gl_FragCoord.xy), 0).rgb;
    result = vec4(finite_hdr(mix(here, up, bloom.weight)), 1.0);
}
