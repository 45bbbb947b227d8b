#version 460
// Tonemap pass (compute): HDR image → display image, one invocation per pixel. The sRGB encoding
// is done here in the shader (ENCODE_SRGB) so the result can be written to a UNORM storage image.

#include "include/bindings.glsl"
#include "include/tonemap.glsl"

// 8×8 = 64 invocations: a multiple of every common subgroup size (lavapipe 8, NVIDIA 32).
layout(local_size_x = 8, local_size_y = 8) in;

layout(set = TONEMAP_SET, binding = TONEMAP_BINDING_HDR) uniform sampler2D hdr_image;
// No format qualifier: writes without format (shaderStorageImageWriteWithoutFormat) let one shader
// fill RGBA8 display images and RGBA32F analysis images.
layout(set = TONEMAP_SET, binding = TONEMAP_BINDING_DISPLAY) uniform writeonly image2D display_image;

layout(push_constant) uniform TonemapPush { TonemapConstants tonemap; };

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, imageSize(display_image)))) {
        return;
    }
    vec3 hdr = texelFetch(hdr_image, pixel, 0).rgb;
    vec3 display = tonemap.pattern != 0u ? tearing_pattern(pixel, tonemap) : tonemap_display(hdr, tonemap);
    imageStore(display_image, pixel, vec4(display, 1.0));
}
