#version 460
// God rays, step 2 (GPU Gems 3, ch. 13): from each texel, SAMPLES steps towards the sun's screen
// position over `density` of the way (which may lie off screen), summing the occlusion image
// (clamped at its edges) with a weight that decays
// geometrically (illumination decay), times `exposure` and the fade (0 when the sun is behind
// the camera, rising continuously as it comes round: no pop). Half resolution, one channel.
// With the fade at 0 every step of the chain returns at once, and the composite is a copy.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(constant_id = GOD_RAYS_SPEC_SAMPLES) const int SAMPLES = 64;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D occlusion;
layout(push_constant) uniform GodRaysPush { GodRaysConstants rays; };

layout(location = 0) out vec4 result;

void main() {
    // The sun behind the camera (fade 0): no shafts, and no march (a uniform branch: every
    // lane takes it or none does).
    if (rays.fade <= 0.0) {
        result = vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    vec2 size = vec2(textureSize(occlusion, 0));
    vec2 uv = gl_FragCoord.xy / size;
    vec2 step_uv = (uv - rays.light_uv) * (rays.density / float(SAMPLES));
    float illumination = 1.0;
    float sum = 0.0;
    for (int i = 0; i < SAMPLES; i++) {
        uv -= step_uv;
        // Beyond the screen the occlusion image's edge repeats (the clamped sampler, as the
        // chapter's texture reads): a sun just off screen still lights the rays towards it.
        float s = textureLod(occlusion, uv, 0.0).r;
        sum += s * illumination * rays.weight;
        illumination *= rays.decay;
    }
    result = vec4(sum * rays.exposure * rays.fade, 0.0, 0.0, 1.0);
}
