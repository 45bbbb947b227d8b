// God rays by single scattering at half resolution, step 2, what the fragment and the compute
// kernel of god_rays_upsample share (god_rays_upsample.frag.glsl says what it computes): the
// inputs, the pixel's view depth, and the joint bilateral sum over the 4×4 half-resolution
// texels around it, given as four 2×2 quads in textureGather's component order.
#ifndef GOD_RAYS_UPSAMPLE_GLSL
#define GOD_RAYS_UPSAMPLE_GLSL

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D hdr;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D shafts;
layout(set = POST_SET, binding = POST_BINDING_SECOND + 1) uniform sampler2D depth_texture;
layout(push_constant) uniform MarchPush { GodRaysMarchConstants march; };

// Relative depth difference at which a texel's weight halves (5 %: neighbours on one surface
// differ by less at half resolution, across a silhouette by more).
const float DEPTH_TOLERANCE = 0.05;
// The blur's radius in half-resolution texels.
const float BLUR_SIGMA = 0.8;
const float K = -1.0 / (2.0 * BLUR_SIGMA * BLUR_SIGMA);
// The Gaussian is separable, and a pixel sits either on a texel (even coordinate: offsets
// -1, 0, 1, 2) or half way between two (odd: -1.5, -0.5, 0.5, 1.5), so its 4 + 4 weights are
// constants, chosen once per pixel and axis: no exp() per tap.
const vec4 ON_TEXEL = vec4(exp(K), 1.0, exp(K), exp(4.0 * K));
const vec4 BETWEEN = vec4(exp(2.25 * K), exp(0.25 * K), exp(0.25 * K), exp(2.25 * K));

// The pixel's view depth (far away where nothing was drawn).
float view_depth(ivec2 pixel, float depth) {
    vec2 ndc = vec2((float(pixel.x) + 0.5) / frame.extent.x * 2.0 - 1.0, 1.0 - (float(pixel.y) + 0.5) / frame.extent.y * 2.0);
    vec4 v = frame.view_from_clip * vec4(ndc, max(depth, 1e-7), 1.0);
    return depth > 0.0 ? -v.z / v.w : 1e4;
}

// A joint bilateral filter over the 4×4 texels around the pixel: a Gaussian of the distance in
// texels (σ = BLUR_SIGMA: blurs the march's per-pixel dither) times the depth closeness. Quad q
// (qx, qy ∈ {−1, 1}: q = (qy + 1) + (qx + 1) / 2) holds the texels of columns a, a + 1 and rows
// b, b + 1 (a = qx + 1, b = qy + 1) as a gather's components: x (a, b + 1), y (a + 1, b + 1),
// z (a + 1, b), w (a, b); radiance and view depth apart.
vec3 upsampled_shafts(ivec2 pixel, float z, vec4 radiance[4], vec4 texel_z[4]) {
    vec4 wx = (pixel.x & 1) == 0 ? ON_TEXEL : BETWEEN;
    vec4 wy = (pixel.y & 1) == 0 ? ON_TEXEL : BETWEEN;
    float inv_tolerance = 1.0 / (DEPTH_TOLERANCE * max(z, 1e-3));
    float sum = 0.0;
    float weights = 0.0;
    for (int qy = -1; qy <= 1; qy += 2) {
        for (int qx = -1; qx <= 1; qx += 2) {
            int a = qx + 1;
            int b = qy + 1;
            int q = b + a / 2;
            vec4 spatial = vec4(wx[a], wx[a + 1], wx[a + 1], wx[a])
                * vec4(wy[b + 1], wy[b + 1], wy[b], wy[b]);
            vec4 closeness = 1.0 / (1.0 + abs(texel_z[q] - z) * inv_tolerance);
            vec4 w = spatial * closeness + 1e-6;
            sum += dot(w, radiance[q]);
            weights += w.x + w.y + w.z + w.w;
        }
    }
    return march.color.rgb * (sum / weights);
}

#endif
