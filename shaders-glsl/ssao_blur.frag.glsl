#version 460
// The SSAO blur: the 4×4 window [−2, 1]² around each texel, the footprint of the 4×4 rotation
// noise (every rotation once), as one pass of 16 texel fetches.
// - SSAO_BLUR_BOX: the plain mean (the tutorial's): noise gone, edges bled across.
// - SSAO_BLUR_BILATERAL: each tap weighed by how far its surface point lies off the centre's
//   tangent plane (the plane through the centre's point with its normal), falling linearly to
//   0 at PLANE_TOLERANCE of the centre's depth, so AO does not leak across silhouettes (a depth
//   step) or creases (the other face leaves the plane). The plane distance, not the depth
//   difference: a surface seen at a grazing angle changes depth quickly from pixel to pixel but
//   stays in its plane, and the horizon estimator needs the whole window there (one direction
//   per pixel; only the 16 directions' mean is right).
// The taps' points come from an affine model of the view rays (one unprojection for the
// centre, two for the steps; a ray's point at view depth z is its near-plane point × z / near),
// and only the centre's normal is read: 16 fetches of the AO target and one of the normals.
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

// The near-plane point (view space) of the ray through full-resolution pixel position `pixel`.
vec3 near_point(vec2 pixel) {
    vec2 ndc = vec2(pixel.x / frame.extent.x * 2.0 - 1.0, 1.0 - pixel.y / frame.extent.y * 2.0);
    vec4 near = frame.view_from_clip * vec4(ndc, 1.0, 1.0);
    return near.xyz / near.w;
}

// The point at view depth `depth` on the ray whose near-plane point is `near`: along the ray
// through the eye (perspective), or straight down −z (orthographic).
vec3 at_depth(vec3 near, float depth) {
    return frame.camera_position.w == 0.0 ? vec3(near.xy, -depth) : near * (depth / -near.z);
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec2 centre = texelFetch(source, pixel, 0).rg;
    if (centre.g >= SSAO_BACKGROUND_DEPTH) {
        result = vec4(centre, 0.0, 1.0);
        return;
    }
    ivec2 last = textureSize(source, 0) - 1;
    // One texel of this pass is 2 full-resolution pixels at half resolution.
    float step = HALF ? 2.0 : 1.0;
    vec3 n = vec3(0.0), origin = vec3(0.0), along_x = vec3(0.0), along_y = vec3(0.0), centre_point = vec3(0.0);
    if (MODE == SSAO_BLUR_BILATERAL) {
        n = normalize(texelFetch(normal_texture, HALF ? pixel * 2 : pixel, 0).xyz * 2.0 - 1.0);
        vec2 full = vec2(HALF ? pixel * 2 : pixel) + 0.5;
        origin = near_point(full);
        along_x = near_point(full + vec2(step, 0.0)) - origin;
        along_y = near_point(full + vec2(0.0, step)) - origin;
        centre_point = at_depth(origin, centre.g);
    }
    float sum = 0.0, weights = 0.0;
    for (int y = -2; y <= 1; ++y) {
        for (int x = -2; x <= 1; ++x) {
            ivec2 q = clamp(pixel + ivec2(x, y), ivec2(0), last);
            vec2 tap = texelFetch(source, q, 0).rg;
            float w = 1.0;
            if (MODE == SSAO_BLUR_BILATERAL) {
                vec2 offset = vec2(q - pixel);
                vec3 point = at_depth(origin + offset.x * along_x + offset.y * along_y, tap.g);
                float off_plane = abs(dot(n, point - centre_point));
                w = max(1.0 - off_plane / (PLANE_TOLERANCE * centre.g), 0.0);
            }
            sum += w * tap.r;
            weights += w;
        }
    }
    // The centre tap weighs 1 (it is on its own plane): the sum of weights is never 0. Clamped
    // here, after the average: the horizon estimator's single directions exceed 1.
    result = vec4(clamp(sum / weights, 0.0, 1.0), centre.g, 0.0, 1.0);
}
