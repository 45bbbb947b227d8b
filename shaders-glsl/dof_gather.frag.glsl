#version 460
// Depth of field, step 3: a gather that scatters (include/dof_gather.glsl) over a disc of radius
// R = the larger of the pixel's own |radius| and the neighbourhood's largest near-field radius:
// every pixel of the disc up to 2½ px, SAMPLES taps on a golden-angle spiral beyond. Where R is
// under half a pixel the pixel is returned as it is.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"
#include "include/dof_gather.glsl"

layout(constant_id = DOF_SPEC_SAMPLES) const int SAMPLES = 32;
// At half resolution alpha carries the near field's coverage to dof_composite; at full
// resolution this is the result, alpha 1 like every HDR target's.
layout(constant_id = DOF_SPEC_HALF) const bool HALF = false;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D coc;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D near_tiles;
layout(push_constant) uniform DofPush { DofConstants dof; };

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec4 centre = texelFetch(coc, pixel, 0);
    float near_reach = texelFetch(near_tiles, pixel / dof.tile, 0).r;
    float radius = min(max(abs(centre.a), near_reach), dof.max_radius);
    if (radius < 0.5) {
        result = vec4(centre.rgb, HALF ? 0.0 : 1.0);
        return;
    }
    vec4 c = composite_layers(gather_disc(coc, SAMPLES, radius, pixel, centre.a), centre.rgb);
    result = vec4(finite_hdr(c.rgb), HALF ? c.a : 1.0);
}
