// Depth of field at half resolution, step 4, what the fragment and the compute kernel of
// dof_composite share (dof_composite.frag.glsl says what it computes): the inputs, the
// joint-bilateral upsample, the disc a pixel gathers at full resolution, and the wide discs'
// blend.
#ifndef DOF_COMPOSITE_GLSL
#define DOF_COMPOSITE_GLSL

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"
#include "include/dof_gather.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D coc;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D gathered;
layout(set = POST_SET, binding = 2) uniform sampler2D half_coc;
layout(set = POST_SET, binding = 3) uniform sampler2D near_tiles;
layout(push_constant) uniform DofPush { DofConstants dof; };

vec4 upsampled(ivec2 pixel, float signed_r) {
    // The 2×2 half-resolution texels around this pixel's centre and their bilinear weights.
    vec2 at = (vec2(pixel) + 0.5) * 0.5 - 0.5;
    ivec2 base = ivec2(floor(at));
    vec2 f = at - vec2(base);
    ivec2 last = textureSize(gathered, 0) - 1;
    vec4 sum = vec4(0.0);
    float total = 0.0;
    for (int k = 0; k < 4; k++) {
        ivec2 o = ivec2(k & 1, k >> 1);
        ivec2 t = clamp(base + o, ivec2(0), last);
        float bilinear = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        // Half-resolution radii are in half pixels: × 2 to compare (both as the half-resolution
        // path draws them).
        float delta = 2.0 * texelFetch(half_coc, t, 0).a - half_resolution_radius(signed_r);
        float w = bilinear * exp(-delta * delta) + 1e-5;
        sum += w * texelFetch(gathered, t, 0);
        total += w;
    }
    return sum / total;
}

// The disc the pixel gathers: its own radius or the near field's reach over it, the largest
// radius at most. The near field's tiles count half-resolution pixels (and dof.tile is their
// edge there), as the half-resolution path draws them (half_resolution_radius): a near field
// of 2 px or less does not reach past its own pixels here.
float composite_radius(ivec2 pixel, vec4 centre) {
    float near_reach = 2.0 * texelFetch(near_tiles, pixel / 2 / dof.tile, 0).r;
    return min(max(abs(centre.a), near_reach), dof.max_radius);
}

// A disc wider than DOF_GRID_RADIUS: the half-resolution gather where the pixel's own circle is
// over a pixel (a smooth step from ½ to 1½ px) or where the near field covers it (the gather's
// alpha), the sharp pixel elsewhere.
vec3 composite_wide(ivec2 pixel, vec4 centre) {
    vec4 blurred = upsampled(pixel, centre.a);
    return mix(centre.rgb, blurred.rgb, max(smoothstep(0.5, 1.5, abs(centre.a)), blurred.a));
}

#endif
