#version 460
// TAA as a compute kernel (taa.frag.glsl says what the pass computes; both share
// include/taa.glsl). One workgroup covers a TILE_SIZE² tile of pixels, each invocation a column
// of ROWS of them. The invocations first load the tile and a one-pixel apron of the current
// frame into shared memory, (TILE_SIZE + 2)² texels each fetched once as its compressed YCoCg
// colour with the depth beside it; each column then slides its 3×3 window down the tile,
// 3 × (ROWS + 2) shared reads for ROWS pixels where the fragment kernel takes 9 fetches and 2
// gathers a pixel. The history (5 bilinear taps and a fetch), the velocity and the pixel's own
// colour are still read from their images. Results are stored to the two outputs (storage
// images, rgba16f): the resolved image and the next frame's history.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"

#include "include/taa.glsl"
#include "include/window3x3.glsl"

layout(set = POST_SET, binding = POST_BINDING_OUTPUT, rgba16f) uniform writeonly image2D resolved_image;
layout(set = POST_SET, binding = POST_BINDING_OUTPUT + 1, rgba16f) uniform writeonly image2D history_image;

// Loads the tile and its apron: xyz the compressed YCoCg colour, w the reversed-Z depth.
void load_tile(ivec2 origin, ivec2 last) {
    for (int i = int(gl_LocalInvocationIndex); i < SIDE * SIDE; i += GROUP) {
        ivec2 at = tile_texel(origin, i, last);
        vec3 c = to_ycocg(compress(finite_hdr(texelFetch(current, at, 0).rgb)));
        tile[i] = vec4(c, texelFetch(depth_texture, at, 0).r);
    }
}

// The pixel's neighbourhood from the window w (w[k] at (k % 3 − 1, k / 3 − 1)), in the
// fragment kernel's order so that the sums are the same to the bit.
Neighbourhood neighbourhood_of(vec4 w[9], ivec2 pixel) {
    Neighbourhood nb = empty_neighbourhood();
    nb.centre = finite_hdr(texelFetch(current, pixel, 0).rgb);
    for (int k = 0; k < 9; k++) {
        bool cross = k % 3 == 1 || k / 3 == 1;
        if (cross || NEIGHBOURHOOD == TAA_BOX) {
            add_tap(nb, w[k].xyz);
        }
    }
    nb.cross_depth = float[](w[1].w, w[3].w, w[4].w, w[5].w, w[7].w);
    return nb;
}

void main() {
    ivec2 last = textureSize(current, 0) - 1;
    // This column's first pixel, in the tile and in the image.
    ivec2 local = column_origin();
    ivec2 first = ivec2(gl_WorkGroupID.xy) * TILE_SIZE + local;
    // A still frame needs no neighbourhood (uniform: the whole group returns before the
    // barrier; lavapipe still runs the other side masked, unlike the fragment kernel's still
    // pipeline, so this keeps the kernels' texels the same rather than saving time).
    if (taa.still != 0u && taa.history_valid != 0u) {
        for (int row = 0; row < ROWS; row++) {
            ivec2 pixel = first + ivec2(0, row);
            if (all(lessThanEqual(pixel, last))) {
                vec4 resolved;
                vec4 next_history;
                taa_still(pixel, resolved, next_history);
                imageStore(resolved_image, pixel, resolved);
                imageStore(history_image, pixel, next_history);
            }
        }
        return;
    }
    load_tile(first - local - APRON, last);
    // The whole tile is in shared memory before any column's window reads it.
    barrier();
    vec4 w[9];
    for (int k = 0; k < 6; k++) {
        w[k] = tile[window_slot(local, 0, k % 3, k / 3)];
    }
    for (int row = 0; row < ROWS; row++) {
        for (int k = 0; k < 3; k++) {
            w[6 + k] = tile[window_slot(local, row, k, 2)];
        }
        ivec2 pixel = first + ivec2(0, row);
        if (all(lessThanEqual(pixel, last))) {
            vec4 resolved;
            vec4 next_history;
            taa_resolve(vec2(pixel) + 0.5, pixel, last, neighbourhood_of(w, pixel), resolved, next_history);
            imageStore(resolved_image, pixel, resolved);
            imageStore(history_image, pixel, next_history);
        }
        for (int k = 0; k < 6; k++) {
            w[k] = w[k + 3];
        }
    }
}
