#version 460
// Vignetting, a multiplicative falloff towards the frame's edges.
// - VIGNETTE_NATURAL: the cos⁴ law of a pinhole camera's irradiance at off-axis angle θ
//   (Ray, Applied Photographic Optics): for the pixel at NDC (x, y), tan θ = |(x tan_half_x,
//   y tan_half_y)|, so cos⁴θ = 1 / (1 + tan²θ)². From the rendered frame's real field of view.
// - VIGNETTE_ARTISTIC: (1 − intensity · r²)^smoothness clamped at 0, r the distance from the
//   centre in half-heights (roundness 1: circular) or in half-extents (roundness 0: the frame's
//   ellipse), blended by roundness.
// CPU twin: src/passes/vignette.rs (vignette::factor).

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(constant_id = VIGNETTE_SPEC_MODE) const uint MODE = VIGNETTE_NATURAL;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;
layout(push_constant) uniform VignettePush { VignetteConstants vignette; };

layout(location = 0) out vec4 result;

float factor(vec2 ndc, vec2 size) {
    if (MODE == VIGNETTE_NATURAL) {
        vec2 slope = ndc * vec2(vignette.tan_half_x, vignette.tan_half_y);
        float sec2 = 1.0 + dot(slope, slope);
        return 1.0 / (sec2 * sec2);
    }
    vec2 round_ndc = vec2(ndc.x * size.x / size.y, ndc.y);
    vec2 d = mix(ndc, round_ndc, vignette.roundness);
    float falloff = clamp(1.0 - vignette.intensity * dot(d, d), 0.0, 1.0);
    // pow(0, s) is undefined in GLSL for s ≤ 0 and 0 otherwise: 0 where the falloff ends.
    return falloff > 0.0 ? pow(falloff, vignette.smoothness) : 0.0;
}

void main() {
    vec2 size = vec2(textureSize(source, 0));
    vec2 ndc = gl_FragCoord.xy / size * 2.0 - 1.0;
    vec3 color = finite_hdr(texelFetch(source, ivec2(gl_FragCoord.xy), 0).rgb);
    result = vec4(finite_hdr(color * factor(ndc, size)), 1.0);
}
