#version 460
// Bloom, last step: the bloom onto the HDR image at full resolution.
// - BLOOM_MIP: the accumulated chain's level 0 through the same 3×3 tent as the up steps,
//   mixed in: (1 − intensity) · hdr + intensity · bloom. The mix keeps the image's energy.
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
    vec2 size = vec2(textureSize(hdr_image, 0));
    vec2 uv = gl_FragCoord.xy / size;
    vec3 hdr = finite_hdr(texelFetch(hdr_image, ivec2(gl_FragCoord.xy), 0).rgb);
    vec3 color;
    if (COMPOSITE == BLOOM_MIP) {
        vec3 sum = vec3(0.0);
        for (int y = -1; y <= 1; y++) {
            for (int x = -1; x <= 1; x++) {
                float weight = float((2 - abs(x)) * (2 - abs(y))) / 16.0;
                sum += weight * textureLod(bloom_image, uv + vec2(x, y) / size, 0.0).rgb;
            }
        }
        color = mix(hdr, sum, bloom.weight);
    } else {
        color = hdr + bloom.weight * textureLod(bloom_image, uv, 0.0).rgb;
    }
    result = vec4(finite_hdr(color), 1.0);
}
