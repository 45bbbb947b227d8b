#version 460
// The depth of field's composite as a compute kernel (dof_composite.frag.glsl says what it
// computes; both share include/dof_composite.glsl). One workgroup covers a TILE_SIZE² tile of
// pixels, each invocation a column of ROWS of them, and each column slides the 5 × 5 window of
// colours and radii that the small discs gather from down its pixels: 5 fetches a row and 20 to
// start, about 6 a pixel where the fragment kernel fetches the 9 or 21 texels of each pixel's
// disc.
// The window lives in registers: every index into it is a constant (the taps are written out,
// not looped over, so that no index depends on a loop the compiler might keep).

#include "include/dof_composite.glsl"

const int ROWS = 16;
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE / ROWS) in;

layout(set = POST_SET, binding = POST_BINDING_OUTPUT, rgba16f) uniform writeonly image2D result;

vec4 w00, w01, w02, w03, w04, w10, w11, w12, w13, w14, w20, w21, w22, w23, w24;
vec4 w30, w31, w32, w33, w34, w40, w41, w42, w43, w44;

// One tap of the window at (x, y) ∈ [−2, 2]² (the texel wYX): `outer` taps stand for no area
// where the disc is the 3 × 3 block.
#define TAP(T, X, Y, OUTER) add_tap(layers, T, length(vec2(X, Y)), OUTER ? wide : 1.0, centre.a)

vec3 small_disc(vec4 centre, float radius) {
    Layers layers = no_layers();
    float wide = radius > 1.5 ? 1.0 : 0.0;
    // In gather_grid's order (rows top to bottom, each left to right), so that both kernels
    // sum the same terms in the same order: an outer tap of the 3 × 3 block adds exact zeros.
    TAP(w01, -1, -2, true); TAP(w02, 0, -2, true); TAP(w03, 1, -2, true);
    TAP(w10, -2, -1, true); TAP(w11, -1, -1, false); TAP(w12, 0, -1, false);
    TAP(w13, 1, -1, false); TAP(w14, 2, -1, true);
    TAP(w20, -2, 0, true); TAP(w21, -1, 0, false); TAP(w22, 0, 0, false);
    TAP(w23, 1, 0, false); TAP(w24, 2, 0, true);
    TAP(w30, -2, 1, true); TAP(w31, -1, 1, false); TAP(w32, 0, 1, false);
    TAP(w33, 1, 1, false); TAP(w34, 2, 1, true);
    TAP(w41, -1, 2, true); TAP(w42, 0, 2, true); TAP(w43, 1, 2, true);
    return composite_layers(layers, centre.rgb).rgb;
}

vec4 at(ivec2 pixel, int x, int y, ivec2 last) {
    return texelFetch(coc, clamp(pixel + ivec2(x, y), ivec2(0), last), 0);
}

void main() {
    ivec2 last = textureSize(coc, 0) - 1;
    ivec2 first = ivec2(gl_WorkGroupID.xy) * TILE_SIZE + ivec2(gl_LocalInvocationID.x, gl_LocalInvocationID.y * ROWS);
    w10 = at(first, -2, -1, last); w11 = at(first, -1, -1, last); w12 = at(first, 0, -1, last);
    w13 = at(first, 1, -1, last); w14 = at(first, 2, -1, last);
    w20 = at(first, -2, 0, last); w21 = at(first, -1, 0, last); w22 = at(first, 0, 0, last);
    w23 = at(first, 1, 0, last); w24 = at(first, 2, 0, last);
    w30 = at(first, -2, 1, last); w31 = at(first, -1, 1, last); w32 = at(first, 0, 1, last);
    w33 = at(first, 1, 1, last); w34 = at(first, 2, 1, last);
    w41 = at(first, -1, 2, last); w42 = at(first, 0, 2, last); w43 = at(first, 1, 2, last);
    w01 = at(first, -1, -2, last); w02 = at(first, 0, -2, last); w03 = at(first, 1, -2, last);
    for (int row = 0; row < ROWS; row++) {
        ivec2 pixel = first + ivec2(0, row);
        if (row > 0) {
            // Shift the window up a row and load its new bottom row (the corners are no taps).
            w01 = w11; w02 = w12; w03 = w13;
            w10 = w20; w11 = w21; w12 = w22; w13 = w23; w14 = w24;
            w20 = w30; w21 = w31; w22 = w32; w23 = w33; w24 = w34;
            w30 = w40; w31 = w41; w32 = w42; w33 = w43; w34 = w44;
            w41 = at(pixel, -1, 2, last); w42 = at(pixel, 0, 2, last); w43 = at(pixel, 1, 2, last);
        }
        // The new bottom row's outer texels, which the next pixel's ±1 rows need.
        w40 = at(pixel, -2, 2, last); w44 = at(pixel, 2, 2, last);
        if (all(lessThanEqual(pixel, last))) {
            vec4 centre = w22;
            float radius = composite_radius(pixel, centre);
            vec3 c = centre.rgb;
            if (radius <= DOF_GRID_RADIUS) {
                if (radius >= 0.5) {
                    c = small_disc(centre, radius);
                }
            } else {
                c = composite_wide(pixel, centre);
            }
            imageStore(result, pixel, vec4(finite_hdr(c), 1.0));
        }
    }
}
