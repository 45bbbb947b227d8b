#version 460
// Classic baseline, vertex stage (`bench --baseline classic`): the textbook shadow-mapping
// example's vertex shader. Object → world → clip, the normal by the model matrix's upper 3×3
// (right for the rotations and uniform scales of such scenes), TEXCOORD_0, and the key light's
// clip position, interpolated for the fragment's one lookup.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;

layout(location = 0) out vec3 out_normal;
layout(location = 1) out vec2 out_uv;
layout(location = 2) out vec4 out_shadow_clip;

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = CLASSIC_SET_PASS, binding = CLASSIC_BINDING_UNIFORMS, std140) uniform ClassicBlock {
    ClassicUniforms classic;
};
layout(push_constant) uniform ClassicPush { ClassicDrawConstants draw; };

void main() {
    vec4 world = draw.world_from_object * vec4(in_position, 1.0);
    out_normal = mat3(draw.world_from_object) * in_normal;
    out_uv = in_uv;
    out_shadow_clip = classic.shadow_from_world * world;
    gl_Position = frame.clip_from_world * world;
}
