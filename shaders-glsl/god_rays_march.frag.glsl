#version 460
// God rays by single scattering at full resolution (`--god-rays march
// --god-rays-resolution full`): each pixel's in-scattering (include/single_scattering.glsl)
// added to the HDR image as the light's colour × its value, in one pass.

#include "include/single_scattering.glsl"

layout(set = POST_SET, binding = POST_BINDING_SECOND + 1) uniform sampler2D hdr;

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 colour = finite_hdr(texelFetch(hdr, pixel, 0).rgb);
    if (march.fade <= 0.0) {
        // The sun behind the camera: nothing is added (the image unchanged, bit for bit).
        result = vec4(colour, 1.0);
        return;
    }
    result = vec4(finite_hdr(colour + march.color.rgb * in_scattering(pixel).r), 1.0);
}
