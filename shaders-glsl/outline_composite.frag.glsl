#version 460
// The outlines into the HDR image, before TAA and the post chain (so that TAA and FXAA smooth
// them and the glow blooms like light):
// - HULL: the inverted hull's mask, 1 → the outline colour;
// - SOBEL: lines where the depth or the view-space normals change abruptly. Normals: the Sobel
//   gradient (x and y, each over the three components), scaled so that a step from one normal
//   to another gives |Δn| (a 90° crease: 1.41, 30°: 0.52), above normal_threshold. Depth: a plane's reversed-Z depth is
//   an affine function of the pixel position (it is ∝ 1 / view depth), so its Sobel gradient is
//   not zero on a tilted face; the line test uses the Sobel-weighted second difference instead
//   ([1 2 1] across, [1 −2 1] along, ÷ 4), zero on every flat face, relative to the pixel's own
//   depth, and only on the nearer side of a step (the centre in front of its neighbours' mean),
//   so a silhouette is one pixel wide;
// - GLOW: the blurred hull mask, added as the glow's radiance (a soft light around the outline).
// Where a pass is off its input is bound to the HDR image and never read. The compute twin,
// outline_composite.comp.glsl, reads the Sobel neighbourhood from a shared tile.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/outline.glsl"
#include "include/post.glsl"

layout(location = 0) out vec4 result;

float sobel_line(ivec2 pixel, ivec2 last) {
    vec3 n[9];
    for (int k = 0; k < 9; k++) {
        ivec2 at = clamp(pixel + ivec2(k % 3 - 1, k / 3 - 1), ivec2(0), last);
        n[k] = texelFetch(normal_texture, at, 0).xyz;
    }
    // The 3×3 depths (d[k] at (k % 3 − 1, k / 3 − 1)) from four gathers instead of nine fetches
    // (a texel read is lavapipe's unit cost): the 2×2 blocks around this pixel's four corners.
    // Gather order (x, y, z, w) is texels (i0, j1), (i1, j1), (i1, j0), (i0, j0); the sampler
    // clamps to the edge as the clamped coordinates do.
    vec2 texel_size = 1.0 / vec2(textureSize(depth_texture, 0));
    vec4 tl = textureGather(depth_texture, vec2(pixel) * texel_size, 0);
    vec4 tr = textureGather(depth_texture, vec2(pixel + ivec2(1, 0)) * texel_size, 0);
    vec4 bl = textureGather(depth_texture, vec2(pixel + ivec2(0, 1)) * texel_size, 0);
    vec4 br = textureGather(depth_texture, vec2(pixel + 1) * texel_size, 0);
    float d[9] = float[](tl.w, tl.z, tr.z, tl.x, tl.y, tr.y, bl.x, bl.y, br.y);
    return sobel_line_of(n, d, outline);
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(hdr, 0) - 1;
    vec3 c = finite_hdr(texelFetch(hdr, pixel, 0).rgb);
    float cover = 0.0;
    if (HULL) {
        cover = max(cover, texelFetch(hull_mask, pixel, 0).r);
    }
    if (SOBEL) {
        cover = max(cover, sobel_line(pixel, last));
    }
    float glow = GLOW ? texelFetch(glow_mask, pixel, 0).r : 0.0;
    c = outline_over(c, cover, glow, outline);
    result = vec4(finite_hdr(c), 1.0);
}
