#version 460
// Shadow pass, vertex stage: the light's clip position, and the uv an alpha-MASK caster's
// fragment stage (shadow.frag.glsl) cuts out with. Opaque casters have no fragment stage: the
// rasteriser's depth (with vkCmdSetDepthBias applied) is all the pass produces.

#include "include/gpu_types.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 2) in vec2 in_uv;
layout(location = 4) in vec2 in_uv1;

layout(location = 0) out vec4 out_uv; // TEXCOORD_0, TEXCOORD_1

layout(push_constant) uniform ShadowPush { ShadowDrawConstants shadow_draw; };

void main() {
    gl_Position = shadow_draw.light_clip_from_object * vec4(in_position, 1.0);
    out_uv = vec4(in_uv, in_uv1);
}
