#version 460
// The god rays' upsample as a compute kernel (god_rays_upsample.frag.glsl says what it computes;
// both share include/god_rays_upsample.glsl). One workgroup covers a TILE_SIZE² tile of pixels,
// each invocation a column of them. Two rows of pixels (2k, 2k + 1) filter the same 4×4
// half-resolution texels, and the next two the same moved down one texel row: the column keeps
// the 4×4 window in registers (named variables, no array a loop might index) and fetches 4 texels
// for every two pixels, where the fragment kernel takes 8 gathers a pixel. Results are stored to
// the output (a storage image, rgba16f).

#include "include/god_rays_upsample.glsl"

const int ROWS = TILE_SIZE;
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE / ROWS) in;

layout(set = POST_SET, binding = POST_BINDING_OUTPUT, rgba16f) uniform writeonly image2D result;

// The window: texel (column c, row r) of the 4×4 around the current pair's half-resolution
// texel, as (in-scattering, view depth).
vec2 w00, w01, w02, w03, w10, w11, w12, w13, w20, w21, w22, w23, w30, w31, w32, w33;

vec2 texel(ivec2 at, ivec2 last) {
    return texelFetch(shafts, clamp(at, ivec2(0), last), 0).rg;
}

// Quad (a, b) of the window in a gather's component order: x (a, b + 1), y (a + 1, b + 1),
// z (a + 1, b), w (a, b); channel 0 the in-scattering, 1 the depth.
#define QUAD(T00, T10, T01, T11, CH) vec4(T01[CH], T11[CH], T10[CH], T00[CH])

void pixel_out(ivec2 pixel, ivec2 last) {
    if (any(greaterThan(pixel, last))) {
        return;
    }
    vec3 c = finite_hdr(texelFetch(hdr, pixel, 0).rgb);
    float z = view_depth(pixel, texelFetch(depth_texture, pixel, 0).r);
    // wRC: row R, column C. Quads: (0, 0), (2, 0), (0, 2), (2, 2) by (column, row).
    vec4 radiance[4] = vec4[](QUAD(w00, w01, w10, w11, 0), QUAD(w02, w03, w12, w13, 0),
                              QUAD(w20, w21, w30, w31, 0), QUAD(w22, w23, w32, w33, 0));
    vec4 texel_z[4] = vec4[](QUAD(w00, w01, w10, w11, 1), QUAD(w02, w03, w12, w13, 1),
                             QUAD(w20, w21, w30, w31, 1), QUAD(w22, w23, w32, w33, 1));
    imageStore(result, pixel, vec4(finite_hdr(c + upsampled_shafts(pixel, z, radiance, texel_z)), 1.0));
}

void main() {
    ivec2 last = textureSize(hdr, 0) - 1;
    ivec2 first = ivec2(gl_WorkGroupID.xy) * TILE_SIZE + ivec2(gl_LocalInvocationID.x, gl_LocalInvocationID.y * ROWS);
    if (march.fade <= 0.0) {
        for (int row = 0; row < ROWS; row++) {
            ivec2 pixel = first + ivec2(0, row);
            if (all(lessThanEqual(pixel, last))) {
                imageStore(result, pixel, vec4(finite_hdr(texelFetch(hdr, pixel, 0).rgb), 1.0));
            }
        }
        return;
    }
    ivec2 half_last = textureSize(shafts, 0) - 1;
    // The first pair's texel (first.y is even: a tile's first row).
    ivec2 base = first >> 1;
    int x = base.x;
    w00 = texel(ivec2(x - 1, base.y - 1), half_last); w01 = texel(ivec2(x, base.y - 1), half_last);
    w02 = texel(ivec2(x + 1, base.y - 1), half_last); w03 = texel(ivec2(x + 2, base.y - 1), half_last);
    w10 = texel(ivec2(x - 1, base.y), half_last); w11 = texel(ivec2(x, base.y), half_last);
    w12 = texel(ivec2(x + 1, base.y), half_last); w13 = texel(ivec2(x + 2, base.y), half_last);
    w20 = texel(ivec2(x - 1, base.y + 1), half_last); w21 = texel(ivec2(x, base.y + 1), half_last);
    w22 = texel(ivec2(x + 1, base.y + 1), half_last); w23 = texel(ivec2(x + 2, base.y + 1), half_last);
    w30 = texel(ivec2(x - 1, base.y + 2), half_last); w31 = texel(ivec2(x, base.y + 2), half_last);
    w32 = texel(ivec2(x + 1, base.y + 2), half_last); w33 = texel(ivec2(x + 2, base.y + 2), half_last);
    for (int pair = 0; pair < ROWS / 2; pair++) {
        ivec2 pixel = first + ivec2(0, 2 * pair);
        if (pair > 0) {
            // Down one texel row: the window's rows move up and its new bottom row is fetched.
            int y = base.y + pair + 2;
            w00 = w10; w01 = w11; w02 = w12; w03 = w13;
            w10 = w20; w11 = w21; w12 = w22; w13 = w23;
            w20 = w30; w21 = w31; w22 = w32; w23 = w33;
            w30 = texel(ivec2(x - 1, y), half_last); w31 = texel(ivec2(x, y), half_last);
            w32 = texel(ivec2(x + 1, y), half_last); w33 = texel(ivec2(x + 2, y), half_last);
        }
        pixel_out(pixel, last);
        pixel_out(pixel + ivec2(0, 1), last);
    }
}
