// What the outline composite's two kernels share (outline_composite.frag.glsl reads each texel
// from its textures, outline_composite.comp.glsl from a shared-memory tile): the Sobel line test
// on a pixel's 3×3 neighbourhood and the composite of the lines and the glow over the HDR colour;
// and the inputs both read, the same bindings. Included after bindings.glsl.
#ifndef OUTLINE_GLSL
#define OUTLINE_GLSL

#include "include/gpu_types.glsl"

layout(constant_id = OUTLINE_SPEC_HULL) const bool HULL = true;
layout(constant_id = OUTLINE_SPEC_SOBEL) const bool SOBEL = false;
layout(constant_id = OUTLINE_SPEC_GLOW) const bool GLOW = false;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D hdr;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D hull_mask;
layout(set = POST_SET, binding = 2) uniform sampler2D glow_mask;
layout(set = POST_SET, binding = 3) uniform sampler2D depth_texture;
layout(set = POST_SET, binding = 4) uniform sampler2D normal_texture;
layout(push_constant) uniform CompositePush { OutlineCompositeConstants outline; };

// n[k], d[k]: the stored normal (½ normal + ½) and the reversed-Z depth at (k % 3 − 1, k / 3 − 1)
// from the pixel. 1 where a line is, else 0.
float sobel_line_of(vec3 n[9], float d[9], OutlineCompositeConstants outline) {
    // normals: Sobel gradient per component
    vec3 gx = (n[2] + 2.0 * n[5] + n[8]) - (n[0] + 2.0 * n[3] + n[6]);
    vec3 gy = (n[6] + 2.0 * n[7] + n[8]) - (n[0] + 2.0 * n[1] + n[2]);
    // The target holds ½ normal + ½: a step of Δ in the normal is Δ/2 there, and the kernel's
    // weights (1 2 1 on each side) make it 4 × Δ/2: × ½ gives |Δ| for a step along x or y.
    float normal_edge = (length(gx) + length(gy)) * 0.5;
    // depth: Sobel-weighted second differences, 0 on planes
    float lx = ((d[0] + d[2] - 2.0 * d[1]) + 2.0 * (d[3] + d[5] - 2.0 * d[4]) + (d[6] + d[8] - 2.0 * d[7])) * 0.25;
    float ly = ((d[0] + d[6] - 2.0 * d[3]) + 2.0 * (d[1] + d[7] - 2.0 * d[4]) + (d[2] + d[8] - 2.0 * d[5])) * 0.25;
    float centre = d[4];
    // In front of its neighbours' mean (reversed Z: larger is nearer): the second difference is
    // negative. Background (depth 0) takes no line of its own.
    float depth_edge = centre > 0.0 ? max(-lx, 0.0) + max(-ly, 0.0) : 0.0;
    bool line = centre > 0.0 && (depth_edge > outline.depth_threshold * centre || normal_edge > outline.normal_threshold);
    return line ? 1.0 : 0.0;
}

// The HDR colour `c` with the lines (`cover`: 0 to 1) in the outline colour and the glow's
// radiance (`glow`: the blurred hull mask) added outside them.
vec3 outline_over(vec3 c, float cover, float glow, OutlineCompositeConstants outline) {
    c = mix(c, outline.color.rgb, cover);
    c += outline.glow.rgb * glow * (1.0 - cover);
    return c;
}

#endif
