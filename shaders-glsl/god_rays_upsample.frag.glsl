#version 460
// God rays by single scattering at half resolution, step 2: the half-resolution in-scattering
// blurred and upsampled with its depth (the 4×4 texels around the pixel, each weighted by a
// Gaussian of its distance and by how close its view depth is to the pixel's, so the march's
// dither is smoothed and shafts do not bleed across silhouettes) and added to the HDR image as
// the light's colour × its value.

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

layout(location = 0) out vec4 result;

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

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 c = finite_hdr(texelFetch(hdr, pixel, 0).rgb);
    if (march.fade <= 0.0) {
        result = vec4(c, 1.0);
        return;
    }
    float depth = texelFetch(depth_texture, pixel, 0).r;
    vec2 ndc = vec2((float(pixel.x) + 0.5) / frame.extent.x * 2.0 - 1.0, 1.0 - (float(pixel.y) + 0.5) / frame.extent.y * 2.0);
    vec4 v = frame.view_from_clip * vec4(ndc, max(depth, 1e-7), 1.0);
    float z = depth > 0.0 ? -v.z / v.w : 1e4;
    ivec2 size = textureSize(shafts, 0);
    // Half-resolution texel k holds the march of pixel 2k: pixel p sits at texel p / 2.
    ivec2 base = pixel >> 1;
    vec4 wx = (pixel.x & 1) == 0 ? ON_TEXEL : BETWEEN;
    vec4 wy = (pixel.y & 1) == 0 ? ON_TEXEL : BETWEEN;
    float inv_tolerance = 1.0 / (DEPTH_TOLERANCE * max(z, 1e-3));
    vec2 inv_size = 1.0 / vec2(size);
    float sum = 0.0;
    float weights = 0.0;
    // A joint bilateral filter over the 4×4 texels around the pixel: a Gaussian of the distance
    // in texels (σ = BLUR_SIGMA: blurs the march's per-pixel dither) times the depth closeness.
    // Read as four 2×2 quads, each two gathers (in-scattering, depth) at the quad's centre
    // corner: 8 reads for 16 texels (the clamp-to-edge sampler clamps as texelFetch was).
    for (int qy = -1; qy <= 1; qy += 2) {
        for (int qx = -1; qx <= 1; qx += 2) {
            vec2 corner = (vec2(base + ivec2(qx, qy)) + 1.0) * inv_size;
            vec4 radiance = textureGather(shafts, corner, 0);
            vec4 texel_z = textureGather(shafts, corner, 1);
            // A gather's components: x (i0, j1), y (i1, j1), z (i1, j0), w (i0, j0).
            int a = qx + 1;
            int b = qy + 1;
            vec4 spatial = vec4(wx[a], wx[a + 1], wx[a + 1], wx[a])
                * vec4(wy[b + 1], wy[b + 1], wy[b], wy[b]);
            vec4 closeness = 1.0 / (1.0 + abs(texel_z - z) * inv_tolerance);
            vec4 w = spatial * closeness + 1e-6;
            sum += dot(w, radiance);
            weights += w.x + w.y + w.z + w.w;
        }
    }
    result = vec4(finite_hdr(c + march.color.rgb * (sum / weights)), 1.0);
}
