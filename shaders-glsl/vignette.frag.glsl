#version 460
// Vignetting, a multiplicative falloff towards the frame's edges (include/vignette.glsl), as its
// own pass where a fisheye follows it (or the post image is kept); else the tonemap folds it in.
// CPU twin: src/passes/vignette.rs (vignette::factor).

#include "include/bindings.glsl"
#include "include/post.glsl"
#include "include/vignette.glsl"

layout(constant_id = VIGNETTE_SPEC_MODE) const uint MODE = VIGNETTE_NATURAL;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;
layout(push_constant) uniform VignettePush { VignetteConstants vignette; };

layout(location = 0) out vec4 result;

void main() {
    vec2 size = vec2(textureSize(source, 0));
    vec2 ndc = gl_FragCoord.xy / size * 2.0 - 1.0;
    vec3 color = finite_hdr(texelFetch(source, ivec2(gl_FragCoord.xy), 0).rgb);
    result = vec4(finite_hdr(color * vignette_factor(MODE, vignette, ndc, size)), 1.0);
}
