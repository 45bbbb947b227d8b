#version 460
// Depth prepass, vertex stage: object → world → clip by the very expression of forward.vert.glsl
// (both precise: the forward pass then tests EQUAL against this depth), and the surface inputs
// the shading normal needs, at the same locations.

#include "include/forward_interface.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 4) in vec2 in_uv1;
layout(location = 3) in vec4 in_tangent; // w = handedness; w = 0 when the mesh has no tangents

layout(location = 0) out vec3 out_world_position;
layout(location = 1) out vec3 out_world_normal;
layout(location = 2) out vec4 out_uv; // TEXCOORD_0, TEXCOORD_1
layout(location = 3) out vec4 out_world_tangent;
precise gl_Position;

void main() {
    vec4 world = draw.world_from_object * vec4(in_position, 1.0);
    mat3 m = mat3(draw.world_from_object);
    // The cofactor matrix: normals under non-uniform scale, as forward.vert.glsl.
    mat3 cofactor = mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
    out_world_position = world.xyz;
    out_world_normal = cofactor * in_normal;
    out_uv = vec4(in_uv, in_uv1);
    out_world_tangent = HAS_NORMAL_TEXTURE ? vec4(m * in_tangent.xyz, in_tangent.w) : vec4(0.0);
    gl_Position = frame.clip_from_world * world;
}
