#version 460
// God rays by single scattering at half resolution, step 1: each texel's in-scattering
// (include/single_scattering.glsl) along the view ray of the first pixel of its 2×2 block, with
// that pixel's view depth, for god_rays_upsample.frag.glsl's depth-aware upsample.

#include "include/single_scattering.glsl"

layout(location = 0) out vec4 result;

void main() {
    if (march.fade <= 0.0) {
        // The sun behind the camera: the composite reads nothing of this image.
        result = vec4(0.0);
        return;
    }
    ivec2 pixel = min(ivec2(gl_FragCoord.xy) * 2, textureSize(depth_texture, 0) - 1);
    result = vec4(in_scattering(pixel), 0.0, 1.0);
}
