#version 460
// Bloom, the course's version, step 1: the bright parts at half resolution. One bilinear tap on
// the corner of each 2×2 block (their mean), then the soft-knee threshold on brightness
// b = max(r, g, b) (the quadratic knee of Unity's post-processing stack):
//     soft = clamp(b − threshold + knee, 0, 2 knee)² / (4 knee),
//     colour × max(soft, b − threshold) / b.
// CPU twin: reference::bloom::bright_pass.

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D hdr_image;
layout(push_constant) uniform BloomPush { BloomConstants bloom; };

layout(location = 0) out vec4 result;

void main() {
    vec2 texel = 1.0 / vec2(textureSize(hdr_image, 0));
    vec2 corner = floor(gl_FragCoord.xy) * 2.0 + 1.0;
    vec3 color = finite_hdr(textureLod(hdr_image, corner * texel, 0.0).rgb);
    float brightness = max(color.r, max(color.g, color.b));
    float soft = clamp(brightness - bloom.threshold + bloom.knee, 0.0, 2.0 * bloom.knee);
    soft = soft * soft / (4.0 * bloom.knee + 1e-5);
    float contribution = max(soft, brightness - bloom.threshold) / max(brightness, 1e-5);
    result = vec4(finite_hdr(color * max(contribution, 0.0)), 1.0);
}
