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
    vec2 position = vec2(pixel) * 0.5;
    ivec2 base = ivec2(floor(position));
    float sum = 0.0;
    float weights = 0.0;
    // A joint bilateral filter over the 4×4 texels around the pixel: a Gaussian of the distance
    // in texels (σ = BLUR_SIGMA: blurs the march's per-pixel dither) times the depth closeness.
    for (int j = -1; j <= 2; j++) {
        for (int i = -1; i <= 2; i++) {
            ivec2 t = base + ivec2(i, j);
            vec2 s = texelFetch(shafts, clamp(t, ivec2(0), size - 1), 0).rg;
            vec2 d = vec2(t) - position;
            float spatial = exp(-dot(d, d) / (2.0 * BLUR_SIGMA * BLUR_SIGMA));
            float closeness = 1.0 / (1.0 + abs(s.g - z) / (DEPTH_TOLERANCE * max(z, 1e-3)));
            float w = spatial * closeness + 1e-6;
            sum += w * s.r;
            weights += w;
        }
    }
    result = vec4(finite_hdr(c + march.color.rgb * (sum / weights)), 1.0);
}
