#version 460
// Bloom, last step: the bloom onto the HDR image at full resolution.
// - BLOOM_MIP: the accumulated chain's level 0, upsampled bilinearly (the up steps' tent at half
//   resolution has smoothed it already; a tent here would cost nine fetches a pixel at full
//   resolution for a blur 0.5 px² wider), mixed in: (1 − intensity) · hdr + intensity · bloom. The mix keeps the image's energy.
// - BLOOM_COURSE: the course's additive composite of the blurred bright pass, read bilinearly:
//   hdr + intensity · bloom (adds energy, as the course's version does).

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(constant_id = BLOOM_SPEC_COMPOSITE) const uint COMPOSITE = BLOOM_MIP;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D hdr_image;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D bloom_image;
layout(push_constant) uniform BloomPush { BloomConstants bloom; };

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 hdr = finite_hdr(texelFetch(hdr_image, pixel, 0).rgb);
    vec3 color;
    if (COMPOSITE == BLOOM_MIP) {
        // A mix of finite values within [0, HDR_LIMIT] stays within it for weights in [0, 1]; the
        // clamp keeps other weights (a library caller's) from storing Inf or negatives.
        color = clamp(mix(hdr, bilinear_upsample(bloom_image, pixel), bloom.weight), 0.0, HDR_LIMIT);
    } else {
        vec2 uv = gl_FragCoord.xy / vec2(textureSize(hdr_image, 0));
        color = clamp(hdr + bloom.weight * textureLod(bloom_image, uv, 0.0).rgb, 0.0, HDR_LIMIT);
    }
    result = vec4(color, 1.0);
}
