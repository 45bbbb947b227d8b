// The workgroup of the compute kernels that slide a 3×3 window down columns of a tile
// (outline_composite.comp.glsl, taa.comp.glsl): TILE_SIZE² pixels a group, each invocation a
// column of ROWS of them, and the tile with a one-pixel apron in shared memory (what each texel
// holds is the kernel's). Included after bindings.glsl.
#ifndef WINDOW3X3_GLSL
#define WINDOW3X3_GLSL

// Pixels a column (an invocation) computes.
const int ROWS = 4;
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE / ROWS) in;

// The 3×3 window reaches one pixel past the tile on every side.
const int APRON = 1;
const int SIDE = TILE_SIZE + 2 * APRON;
const int GROUP = TILE_SIZE * TILE_SIZE / ROWS;
shared vec4 tile[SIDE * SIDE];

// This invocation's column: its first pixel in the tile.
ivec2 column_origin() {
    return ivec2(gl_LocalInvocationID.x, gl_LocalInvocationID.y * ROWS);
}

// The image texel that slot i of the tile holds, the apron's first texel at `origin`, clamped
// to the image as the fragment kernels' fetches are. The slots, (SIDE² = 324) over 64
// invocations: six rounds of a loop from gl_LocalInvocationIndex in steps of GROUP.
ivec2 tile_texel(ivec2 origin, int i, ivec2 last) {
    return clamp(origin + ivec2(i % SIDE, i / SIDE), ivec2(0), last);
}

// The slot of window tap (x, y) ∈ [0, 2]² for the pixel `row` rows down the column at `local`.
int window_slot(ivec2 local, int row, int x, int y) {
    return (local.y + row + y) * SIDE + local.x + x;
}

#endif
