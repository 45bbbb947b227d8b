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

layout(constant_id = DOF_SPEC_HALF) const bool HALF = false;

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
    if (!HALF) {
        result = vec4(finite_hdr(texelFetch(colour, pixel, 0).rgb), radius_at(pixel));
        return;
    }
    // Half resolution: the 2×2 pixels' colours and radii, weighted towards the most defocused of
    // them (each pixel by how close its |radius| comes to the largest, to within a pixel), so a
    // block that straddles a sharp object and the blurred background behind it holds the
    // background alone: the sharp object is the full-resolution pixels' (dof_composite keeps
    // them), and a plain mean spread its light into the background's blur as a blocky halo. A
    // block of one depth is the plain mean. Radii in half-resolution pixels.
    ivec2 last = textureSize(colour, 0) - 1;
    vec3 colours[4];
    float radii[4];
    float reach = 0.0;
    for (int k = 0; k < 4; k++) {
        ivec2 at = min(pixel * 2 + ivec2(k & 1, k >> 1), last);
        colours[k] = finite_hdr(texelFetch(colour, at, 0).rgb);
        radii[k] = radius_at(at);
        reach = max(reach, abs(radii[k]));
    }
    vec3 c = vec3(0.0);
    float r = 0.0;
    float total = 0.0;
    for (int k = 0; k < 4; k++) {
        float w = smoothstep(0.5, 1.5, abs(radii[k]));
        c += w * colours[k];
        r += w * radii[k];
        total += w;
    }
    if (total < 1e-3) {
        c = 0.25 * (colours[0] + colours[1] + colours[2] + colours[3]);
        r = 0.25 * (radii[0] + radii[1] + radii[2] + radii[3]);
        total = 1.0;
    }
    result = vec4(c / total, 0.5 * r / total);
}
