#version 460
// God rays by single scattering at half resolution, step 2: the half-resolution in-scattering
// blurred and upsampled with its depth (the 4×4 texels around the pixel, each weighted by a
// Gaussian of its distance and by how close its view depth is to the pixel's, so the march's
// dither is smoothed and shafts do not bleed across silhouettes) and added to the HDR image as
// the light's colour × its value.

#include "include/god_rays_upsample.glsl"

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 c = finite_hdr(texelFetch(hdr, pixel, 0).rgb);
    if (march.fade <= 0.0) {
        result = vec4(c, 1.0);
        return;
    }
    float z = view_depth(pixel, texelFetch(depth_texture, pixel, 0).r);
    // Half-resolution texel k holds the march of pixel 2k: pixel p sits at texel p / 2.
    ivec2 base = pixel >> 1;
    vec2 inv_size = 1.0 / vec2(textureSize(shafts, 0));
    // Read as four 2×2 quads, each two gathers (in-scattering, depth) at the quad's centre
    // corner: 8 reads for 16 texels (the clamp-to-edge sampler clamps as texelFetch was).
    vec4 radiance[4];
    vec4 texel_z[4];
    for (int q = 0; q < 4; q++) {
        ivec2 quad = ivec2((q & 1) * 2 - 1, (q >> 1) * 2 - 1);
        vec2 corner = (vec2(base + quad) + 1.0) * inv_size;
        radiance[q] = textureGather(shafts, corner, 0);
        texel_z[q] = textureGather(shafts, corner, 1);
    }
    result = vec4(finite_hdr(c + upsampled_shafts(pixel, z, radiance, texel_z)), 1.0);
}
