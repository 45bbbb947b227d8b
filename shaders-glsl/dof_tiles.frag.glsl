#version 460
// Depth of field, step 2: each tile's largest near-field radius (in front of the focus plane),
// so that a blurred foreground spreads over the sharp pixels around it (dof_neighbours then
// takes the 3 × 3 tile maximum). Stored as (radius, 0) for the vector-maximum pass.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D coc;
layout(push_constant) uniform DofPush { DofConstants dof; };

layout(location = 0) out vec4 result;

void main() {
    ivec2 tile = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(coc, 0);
    ivec2 first = tile * dof.tile;
    float near = 0.0;
    for (int y = 0; y < dof.tile; y++) {
        for (int x = 0; x < dof.tile; x++) {
            near = max(near, -texelFetch(coc, min(first + ivec2(x, y), size - 1), 0).a);
        }
    }
    result = vec4(near, 0.0, 0.0, 1.0);
}
