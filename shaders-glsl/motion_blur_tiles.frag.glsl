#version 460
// Motion blur, step 1 (McGuire et al. 2012, "A Reconstruction Filter for Plausible Motion
// Blur"): each K×K tile's dominant motion, the largest of its pixels' blur vectors (velocity ×
// shutter, pixels over the exposure), clamped to K so that a tile's neighbourhood holds every
// blur that can reach it.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D velocity;
layout(push_constant) uniform MotionBlurPush { MotionBlurConstants blur; };

// The still pipeline (a motionless frame): every tile without motion, no fetch.
layout(constant_id = MOTION_BLUR_SPEC_STILL) const bool STILL = false;

layout(location = 0) out vec4 result;

void main() {
    if (STILL) {
        result = vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    ivec2 tile = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(velocity, 0);
    ivec2 first = tile * blur.tile;
    vec2 largest = vec2(0.0);
    float largest2 = 0.0;
    for (int y = 0; y < blur.tile; y++) {
        for (int x = 0; x < blur.tile; x++) {
            ivec2 at = min(first + ivec2(x, y), size - 1);
            vec2 v = texelFetch(velocity, at, 0).rg * blur.shutter;
            float v2 = dot(v, v);
            if (v2 > largest2) {
                largest = v;
                largest2 = v2;
            }
        }
    }
    float len = sqrt(largest2);
    float limit = 2.0 * float(blur.tile);
    result = vec4(len > limit ? largest * (limit / len) : largest, 0.0, 1.0);
}
