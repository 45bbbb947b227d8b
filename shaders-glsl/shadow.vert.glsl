#version 460
// Shadow pass: depth only, from the key light. No fragment shader: the rasteriser's depth (with
// vkCmdSetDepthBias applied) is all the pass produces.

#include "include/gpu_types.glsl"

layout(location = 0) in vec3 in_position;

layout(push_constant) uniform ShadowPush { ShadowDrawConstants shadow_draw; };

void main() {
    gl_Position = shadow_draw.light_clip_from_object * vec4(in_position, 1.0);
}
