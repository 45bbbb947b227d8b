// Vertex → fragment interface and resources of the forward pass.
#ifndef FORWARD_INTERFACE_GLSL
#define FORWARD_INTERFACE_GLSL

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(set = FORWARD_SET_FRAME, binding = FORWARD_BINDING_FRAME_UNIFORMS, std140) uniform FrameBlock {
    FrameUniforms frame;
};
layout(set = FORWARD_SET_FRAME, binding = FORWARD_BINDING_LIGHTS, std430) readonly buffer LightBlock {
    GpuLight lights[];
};
layout(set = FORWARD_SET_FRAME, binding = FORWARD_BINDING_SHADOW_MAP) uniform sampler2DShadow shadow_maps[MAX_SHADOW_CASTERS];
layout(push_constant) uniform DrawPush { DrawConstants draw; };

#endif
