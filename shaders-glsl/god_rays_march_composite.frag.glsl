#version 460
// God rays by single scattering at half resolution, step 2: the half-resolution in-scattering
// upsampled with its depth (each of the 4 nearest texels weighted bilinearly and by how close
// its view depth is to the pixel's, so shafts do not bleed across silhouettes) and added to the
// HDR image as the light's colour × its value.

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
    // Half-resolution texel k covers pixels 2k and 2k + 1; its centre is at pixel 2k + 0.5.
    vec2 position = (vec2(pixel) + 0.5) * 0.5 - 0.5;
    ivec2 base = ivec2(floor(position));
    vec2 f = position - vec2(base);
    float sum = 0.0;
    float weights = 0.0;
    for (int k = 0; k < 4; k++) {
        ivec2 o = ivec2(k & 1, k >> 1);
        vec2 s = texelFetch(shafts, clamp(base + o, ivec2(0), size - 1), 0).rg;
        float bilinear = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        float closeness = 1.0 / (1.0 + abs(s.g - z) / (DEPTH_TOLERANCE * max(z, 1e-3)));
        float w = bilinear * closeness + 1e-6;
        sum += w * s.r;
        weights += w;
    }
    result = vec4(finite_hdr(c + march.color.rgb * (sum / weights)), 1.0);
}
