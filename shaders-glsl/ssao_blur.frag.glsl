#version 460
// The SSAO blur: the 4×4 window [−2, 1]² around each texel, the footprint of the 4×4 rotation
// noise (every rotation once), as one pass of 16 texel fetches.
// - SSAO_BLUR_BOX: the plain mean (the tutorial's): noise gone, edges bled across.
// - SSAO_BLUR_BILATERAL: each tap weighed by how far it lies off the centre's tangent plane
//   (within PLANE_TOLERANCE of the centre's depth) and by normal similarity (cosine to the power
//   NORMAL_POWER), so AO does not leak across silhouettes and creases. The plane distance, not
//   the depth difference: a surface seen at a grazing angle changes depth quickly from pixel to
//   pixel but stays in its plane, and the horizon estimator needs the whole window there (one
//   direction per pixel; only the 16 directions' mean is right).
// Input and output RG16F: (ambient visibility, view depth).

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(constant_id = SSAO_BLUR_SPEC_MODE) const uint MODE = SSAO_BLUR_BILATERAL;
layout(constant_id = SSAO_BLUR_SPEC_HALF) const bool HALF = false;

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D normal_texture;

layout(location = 0) out vec4 result;

// A tap 2 % of the centre's depth off its tangent plane weighs nothing (linear falloff).
const float PLANE_TOLERANCE = 0.02;
// cos⁸: a tap whose normal is 30° off weighs 0.32, 60° off 0.004.
const float NORMAL_POWER = 8.0;

vec3 normal_at(ivec2 texel) {
    return normalize(texelFetch(normal_texture, HALF ? texel * 2 : texel, 0).xyz * 2.0 - 1.0);
}

// The view-space point at view depth `depth` under the centre of this pass's texel `texel`.
vec3 view_point(ivec2 texel, float depth) {
    vec2 pixel = vec2(HALF ? texel * 2 : texel) + 0.5;
    vec2 ndc = vec2(pixel.x / frame.extent.x * 2.0 - 1.0, 1.0 - pixel.y / frame.extent.y * 2.0);
    vec4 near = frame.view_from_clip * vec4(ndc, 1.0, 1.0);
    near.xyz /= near.w;
    // Orthographic: every ray is parallel to −z; perspective: the ray through the eye.
    return frame.camera_position.w == 0.0 ? vec3(near.xy, -depth) : near.xyz * (depth / -near.z);
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec2 centre = texelFetch(source, pixel, 0).rg;
    if (centre.g >= SSAO_BACKGROUND_DEPTH) {
        result = vec4(centre, 0.0, 1.0);
        return;
    }
    ivec2 last = textureSize(source, 0) - 1;
    vec3 n = MODE == SSAO_BLUR_BILATERAL ? normal_at(pixel) : vec3(0.0);
    vec3 centre_point = MODE == SSAO_BLUR_BILATERAL ? view_point(pixel, centre.g) : vec3(0.0);
    float sum = 0.0, weights = 0.0;
    for (int y = -2; y <= 1; ++y) {
        for (int x = -2; x <= 1; ++x) {
            ivec2 q = clamp(pixel + ivec2(x, y), ivec2(0), last);
            vec2 tap = texelFetch(source, q, 0).rg;
            float w = 1.0;
            if (MODE == SSAO_BLUR_BILATERAL) {
                float off_plane = abs(dot(n, view_point(q, tap.g) - centre_point));
                float depth_w = max(1.0 - off_plane / (PLANE_TOLERANCE * centre.g), 0.0);
                float normal_w = pow(max(dot(n, normal_at(q)), 0.0), NORMAL_POWER);
                w = depth_w * normal_w;
            }
            sum += w * tap.r;
            weights += w;
        }
    }
    // The centre tap weighs 1 (same depth, same normal): the sum of weights is never 0.
    // Clamped here, after the average: the horizon estimator's single directions exceed 1.
    result = vec4(clamp(sum / weights, 0.0, 1.0), centre.g, 0.0, 1.0);
}
