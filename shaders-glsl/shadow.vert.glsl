#version 460
// Shadow pass, vertex stage: the light's clip position, and the uv an alpha-MASK caster's
// fragment stage (shadow.frag.glsl) cuts out with. Opaque casters have no fragment stage: the
// rasteriser's depth (with vkCmdSetDepthBias applied) is all the pass produces.

#include "include/gpu_types.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 2) in vec2 in_uv;

layout(location = 0) out vec2 out_uv;

layout(push_constant) uniform ShadowPush { ShadowDrawConstants shadow_draw; };

void main() {
    gl_Position = shadow_draw.light_clip_from_object * vec4(in_position, 1.0);
    out_uv = in_uv;
}
