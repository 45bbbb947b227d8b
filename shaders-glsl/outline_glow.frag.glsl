#version 460
// One direction of the glow's separable Gaussian over the hull's mask (σ = radius / 2, the
// kernel cut at the radius and renormalised).

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;
layout(push_constant) uniform GlowPush { OutlineGlowConstants glow; };

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(source, 0) - 1;
    ivec2 step = ivec2(glow.direction);
    // The weights exp(−i²/2σ²) by recurrence (incremental Gaussian, GPU Gems 3 ch. 40): the
    // ratio of consecutive weights is exp(−(2i + 1)/2σ²), itself multiplied by exp(−1/σ²) per
    // step, so three exp() per pixel instead of one per tap.
    float inv = 1.0 / (glow.sigma * glow.sigma);
    float r = float(glow.radius);
    float w = exp(-0.5 * r * r * inv);
    float ratio = exp(-0.5 * (1.0 - 2.0 * r) * inv);
    float ratio_step = exp(-inv);
    float sum = 0.0;
    float total = 0.0;
    for (int i = -glow.radius; i <= glow.radius; i++) {
        sum += w * texelFetch(source, clamp(pixel + step * i, ivec2(0), last), 0).r;
        total += w;
        w *= ratio;
        ratio *= ratio_step;
    }
    result = vec4(sum / total, 0.0, 0.0, 1.0);
}
