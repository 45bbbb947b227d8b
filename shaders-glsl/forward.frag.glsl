#version 460
// Forward pass, fragment stage: linear HDR radiance (RGBA16F). The shading is in
// include/forward_shading.glsl, shared with forward_analysis.frag.glsl.

#include "include/forward_shading.glsl"

layout(location = 0) out vec4 hdr_color;

void main() {
    hdr_color = vec4(shaded_output(shade()), 1.0);
}
