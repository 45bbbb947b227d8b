#version 460
// God rays, step 3: the shafts (bilinear from half resolution) added to the HDR image as the
// light's colour × their intensity.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D hdr;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D shafts;
layout(push_constant) uniform GodRaysPush { GodRaysConstants rays; };

layout(location = 0) out vec4 result;

void main() {
    vec3 c = finite_hdr(texelFetch(hdr, ivec2(gl_FragCoord.xy), 0).rgb);
    // The sun behind the camera: no shafts to add (the image unchanged, bit for bit).
    if (rays.fade <= 0.0) {
        result = vec4(c, 1.0);
        return;
    }
    vec2 uv = gl_FragCoord.xy / vec2(textureSize(hdr, 0));
    float s = textureLod(shafts, uv, 0.0).r;
    result = vec4(finite_hdr(c + rays.color.rgb * s), 1.0);
}
