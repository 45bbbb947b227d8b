#version 460
// Depth of field, step 1: each pixel's signed circle of confusion, the radius in pixels of the
// disc a point at its depth spreads over through a thin lens focused at `focus`:
//   r = aperture · (1 / focus − 1 / z) · (H / 2) / tan(yfov / 2)
// (the disc of lens offsets an eye over the aperture sees the point move by), positive behind
// the focus plane, negative in front, clamped to ±max_radius. Written with the colour: rgb the
// HDR colour, a the radius, so the gather reads both in one fetch. Nothing drawn: the far limit.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D colour;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D depth_texture;
layout(push_constant) uniform DofPush { DofConstants dof; };

layout(location = 0) out vec4 result;

float radius_at(ivec2 pixel) {
    float d = texelFetch(depth_texture, pixel, 0).r;
    float inverse_depth = 0.0;
    if (d > 0.0) {
        vec4 v = frame.view_from_clip * vec4(0.0, 0.0, d, 1.0);
        inverse_depth = 1.0 / max(-v.z / v.w, 1e-6);
    }
    float r = dof.aperture * (1.0 / dof.focus - inverse_depth) * dof.pixels_per_tan;
    return clamp(r, -dof.max_radius, dof.max_radius);
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    result = vec4(finite_hdr(texelFetch(colour, pixel, 0).rgb), radius_at(pixel));
}
