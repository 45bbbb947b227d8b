#version 460
// The outline composite as a compute kernel (the fragment kernel, outline_composite.frag.glsl,
// says what it computes; both share include/outline.glsl). One workgroup covers a TILE_SIZE²
// tile of pixels, each invocation a column of ROWS of them: with SOBEL, the invocations first
// load the tile and a one-pixel apron of normals and depths into shared memory, (TILE_SIZE + 2)²
// texels read once, and each column then slides its 3×3 window down the tile, reading
// 3 × (ROWS + 2) texels from shared memory for ROWS pixels where the fragment kernel takes 9
// fetches and 4 gathers a pixel. Results are stored to the output (a storage image, rgba16f).

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/outline.glsl"
#include "include/post.glsl"
#include "include/window3x3.glsl"

layout(set = POST_SET, binding = POST_BINDING_OUTPUT, rgba16f) uniform writeonly image2D result;

// Loads the tile and its apron: xyz the stored normal, w the depth.
void load_tile(ivec2 origin, ivec2 last) {
    for (int i = int(gl_LocalInvocationIndex); i < SIDE * SIDE; i += GROUP) {
        ivec2 at = tile_texel(origin, i, last);
        tile[i] = vec4(texelFetch(normal_texture, at, 0).xyz, texelFetch(depth_texture, at, 0).r);
    }
}

// The composite of one pixel, `sobel` its line (0 without SOBEL).
void composite(ivec2 pixel, float sobel) {
    vec3 c = finite_hdr(texelFetch(hdr, pixel, 0).rgb);
    float cover = sobel;
    if (HULL) {
        cover = max(cover, texelFetch(hull_mask, pixel, 0).r);
    }
    float glow = GLOW ? texelFetch(glow_mask, pixel, 0).r : 0.0;
    c = outline_over(c, cover, glow, outline);
    imageStore(result, pixel, vec4(finite_hdr(c), 1.0));
}

void main() {
    ivec2 last = textureSize(hdr, 0) - 1;
    // This column's first pixel, in the tile and in the image.
    ivec2 local = column_origin();
    ivec2 first = ivec2(gl_WorkGroupID.xy) * TILE_SIZE + local;
    if (!SOBEL) {
        for (int row = 0; row < ROWS; row++) {
            ivec2 pixel = first + ivec2(0, row);
            if (all(lessThanEqual(pixel, last))) {
                composite(pixel, 0.0);
            }
        }
        return;
    }
    load_tile(first - local - APRON, last);
    // The whole tile is in shared memory before any column's window reads it (SOBEL is a
    // specialization constant: every invocation of the group reaches this).
    barrier();
    // The window: rows k / 3 of the 3×3 neighbourhood, shifted up by one row per pixel.
    vec3 n[9];
    float d[9];
    for (int k = 0; k < 6; k++) {
        vec4 t = tile[window_slot(local, 0, k % 3, k / 3)];
        n[k] = t.xyz;
        d[k] = t.w;
    }
    for (int row = 0; row < ROWS; row++) {
        for (int k = 0; k < 3; k++) {
            vec4 t = tile[window_slot(local, row, k, 2)];
            n[6 + k] = t.xyz;
            d[6 + k] = t.w;
        }
        ivec2 pixel = first + ivec2(0, row);
        if (all(lessThanEqual(pixel, last))) {
            composite(pixel, sobel_line_of(n, d, outline));
        }
        for (int k = 0; k < 6; k++) {
            n[k] = n[k + 3];
            d[k] = d[k + 3];
        }
    }
}
