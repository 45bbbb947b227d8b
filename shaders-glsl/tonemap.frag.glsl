#version 460
// Tonemap pass (fragment), for an _SRGB colour attachment: the shader writes display-linear values
// and the hardware applies the sRGB encoding when it stores them (ENCODE_LINEAR here).

#include "include/bindings.glsl"
#include "include/tonemap.glsl"

layout(set = TONEMAP_SET, binding = TONEMAP_BINDING_HDR) uniform sampler2D hdr_image;
layout(push_constant) uniform TonemapPush { TonemapConstants tonemap; };

layout(location = 0) out vec4 display_color;

void main() {
    vec3 hdr = texelFetch(hdr_image, ivec2(gl_FragCoord.xy), 0).rgb;
    display_color = vec4(tonemap.pattern != 0u ? tearing_pattern(ivec2(gl_FragCoord.xy), tonemap) : tonemap_display(hdr, tonemap), 1.0);
}
