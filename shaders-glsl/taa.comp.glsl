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

// Pixels a column (an invocation) computes.
const int ROWS = 4;
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE / ROWS) in;

#include "include/taa.glsl"

layout(set = POST_SET, binding = POST_BINDING_OUTPUT, rgba16f) uniform writeonly image2D resolved_image;
layout(set = POST_SET, binding = POST_BINDING_OUTPUT + 1, rgba16f) uniform writeonly image2D history_image;

// The 3×3 window reaches one pixel past the tile on every side.
const int APRON = 1;
const int SIDE = TILE_SIZE + 2 * APRON;
const int GROUP = TILE_SIZE * TILE_SIZE / ROWS;
// xyz: the compressed YCoCg colour; w: the reversed-Z depth.
shared vec4 tile[SIDE * SIDE];

// Loads the tile and its apron, clamped to the image as the fragment kernel's fetches are.
void load_tile(ivec2 origin, ivec2 last) {
    // (SIDE² = 324) texels over 64 invocations: six rounds, the last partly idle.
    for (int i = int(gl_LocalInvocationIndex); i < SIDE * SIDE; i += GROUP) {
        ivec2 at = clamp(origin + ivec2(i % SIDE, i / SIDE), ivec2(0), last);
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
    ivec2 local = ivec2(gl_LocalInvocationID.x, gl_LocalInvocationID.y * ROWS);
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
        w[k] = tile[(local.y + k / 3) * SIDE + local.x + k % 3];
    }
    for (int row = 0; row < ROWS; row++) {
        for (int k = 0; k < 3; k++) {
            w[6 + k] = tile[(local.y + row + 2) * SIDE + local.x + k];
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
