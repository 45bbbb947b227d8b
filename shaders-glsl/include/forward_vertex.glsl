// Forward pass, vertex stage: object → world → clip, normals by the cofactor matrix; with the
// velocity output, also this frame's and the previous frame's unjittered clip positions.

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
layout(location = FORWARD_LOCATION_SHADOW_CLIP) out vec4 out_key_shadow_clip;
layout(location = FORWARD_LOCATION_SHADOW_NORMAL) out vec3 out_key_shadow_normal;
#ifdef FORWARD_VELOCITY
layout(location = FORWARD_LOCATION_CURRENT_CLIP) out vec4 out_current_clip;
layout(location = FORWARD_LOCATION_PREVIOUS_CLIP) out vec4 out_previous_clip;
#endif
// The depth prepass computes gl_Position by the same expression, also precise (no fused or
// reordered operation in what feeds it), so both give the same bits and the forward pass's EQUAL
// depth test over the prepass's depth passes exactly where it drew. (`invariant gl_Position`
// says the same, but glslang puts it on a block member, which Mesa's SPIR-V reader warns of.)
precise gl_Position;

void main() {
    vec4 world = draw.world_from_object * vec4(in_position, 1.0);
    mat3 m = mat3(draw.world_from_object);
    // The cofactor matrix transforms normals like the inverse transpose, up to a positive scale
    // (the determinant's magnitude), and needs no division: fine for non-uniform scale.
    mat3 cofactor = mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
    out_world_position = world.xyz;
    out_world_normal = cofactor * in_normal;
    out_uv = vec4(in_uv, in_uv1);
    out_world_tangent = HAS_NORMAL_TEXTURE ? vec4(m * in_tangent.xyz, in_tangent.w) : vec4(0.0);
    gl_Position = frame.clip_from_world * world;
    bool interpolated = caster_exists(0u) && (PERSPECTIVE_CASTERS & 1u) == 0u;
    out_key_shadow_clip = interpolated ? forward.casters[0].shadow_from_world * world : vec4(0.0);
    out_key_shadow_normal = interpolated && NORMAL_OFFSET
        ? mat3(forward.casters[0].shadow_from_world) * out_world_normal : vec3(0.0);
#ifdef FORWARD_VELOCITY
    vec4 previous_world = previous_world_from_object[draw.draw_index] * vec4(in_position, 1.0);
    out_current_clip = frame.unjittered_clip_from_world * world;
    out_previous_clip = frame.previous_clip_from_world * previous_world;
#endif
}
