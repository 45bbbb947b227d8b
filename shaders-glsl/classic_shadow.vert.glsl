#version 460
// Classic baseline, shadow stage (`bench --baseline classic`): the textbook depth pass, object →
// light clip space and nothing else. No fragment stage: the rasteriser's depth, with the
// pipeline's constant + slope bias, is the map.

#include "include/gpu_types.glsl"

layout(location = 0) in vec3 in_position;

layout(push_constant) uniform ShadowPush { ShadowDrawConstants shadow_draw; };

void main() {
    gl_Position = shadow_draw.light_clip_from_object * vec4(in_position, 1.0);
}
