#version 460
// Forward pass with analysis outputs, for the shadow ground truth and sweeps: besides the HDR
// radiance, the world position (w = 1 where something is drawn), the shading normal with the key
// light's shadow-map visibility, and the key light's unshadowed contribution. Only created when
// something consumes these.

#include "include/forward_shading.glsl"

layout(location = 0) out vec4 hdr_color;
layout(location = 1) out vec4 out_world_position;
layout(location = 2) out vec4 out_normal_visibility;
layout(location = 3) out vec4 out_key_direct;

void main() {
    Shaded s = shade();
    hdr_color = vec4(shaded_output(s), 1.0);
    out_world_position = vec4(world_position, 1.0);
    out_normal_visibility = vec4(s.normal, s.visibility);
    out_key_direct = vec4(s.key_direct, 0.0);
}
