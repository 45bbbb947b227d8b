#version 460
// Bloom, the course's version, step 2: one direction of a separable Gaussian of σ texels,
// `radius` taps on each side (3σ, rounded up), weights normalised to sum 1; run horizontally,
// then vertically. Clamp-to-edge at the borders, like the CPU reference.

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;
layout(push_constant) uniform BloomPush { BloomConstants bloom; };

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(source, 0) - 1;
    ivec2 direction = bloom.horizontal != 0 ? ivec2(1, 0) : ivec2(0, 1);
    float inverse = -0.5 / max(bloom.sigma * bloom.sigma, 1e-8);
    vec3 sum = vec3(0.0);
    float total = 0.0;
    for (int k = -bloom.radius; k <= bloom.radius; k++) {
        float weight = exp(float(k * k) * inverse);
        ivec2 at = clamp(pixel + direction * k, ivec2(0), last);
        sum += weight * texelFetch(source, at, 0).rgb;
        total += weight;
    }
    result = vec4(finite_hdr(sum / total), 1.0);
}
