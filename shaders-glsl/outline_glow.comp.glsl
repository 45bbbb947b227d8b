#version 460
// One direction of the glow's blur as a compute kernel (outline_glow.frag.glsl says what it
// computes, with the same weights in the same order). One workgroup covers a TILE_SIZE² tile:
// its invocations first load the tile's rows (or columns) with an apron of the radius on either
// side along the blur into shared memory, (TILE_SIZE + 2 radius) × TILE_SIZE texels read once,
// where the fragment kernel fetches 2 radius + 1 texels a pixel; every tap then reads shared
// memory. Stored to the output (a storage image, r8).

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

// Pixels an invocation computes, down the tile: 64 invocations a group, within the 128 every
// Vulkan device runs.
const int ROWS = 4;
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE / ROWS) in;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;
layout(set = POST_SET, binding = POST_BINDING_OUTPUT, r8) uniform writeonly image2D result;
layout(push_constant) uniform GlowPush { OutlineGlowConstants glow; };

// The largest radius `--outline-glow` takes.
const int MAX_RADIUS = 64;
// Row b (across the blur) of the tile holds texels a = 0 … span − 1 along it.
shared float tile[(TILE_SIZE + 2 * MAX_RADIUS) * TILE_SIZE];

// This pixel's place in the tile along the blur and across it.
ivec2 along_across(ivec2 local, ivec2 step) {
    return ivec2(local.x * step.x + local.y * step.y, local.x * step.y + local.y * step.x);
}

void main() {
    ivec2 last = textureSize(source, 0) - 1;
    ivec2 step = ivec2(glow.direction);
    ivec2 across_step = ivec2(1) - step;
    int radius = min(glow.radius, MAX_RADIUS);
    int span = TILE_SIZE + 2 * radius;
    ivec2 origin = ivec2(gl_WorkGroupID.xy) * TILE_SIZE;
    // Each of the invocation's pixels loads every TILE_SIZE-th texel of its row of the tile (no
    // integer division: llvmpipe runs it lane by lane).
    for (int r = 0; r < ROWS; r++) {
        ivec2 local = ivec2(gl_LocalInvocationID.x, gl_LocalInvocationID.y * ROWS + r);
        ivec2 place = along_across(local, step);
        for (int a = place.x; a < span; a += TILE_SIZE) {
            ivec2 at = origin + step * (a - radius) + across_step * place.y;
            tile[place.y * span + a] = texelFetch(source, clamp(at, ivec2(0), last), 0).r;
        }
    }
    // Every row of the tile is in shared memory before any pixel's taps read it.
    barrier();
    // The weights by recurrence, as the fragment kernel has them.
    float inv = 1.0 / (glow.sigma * glow.sigma);
    float rf = float(radius);
    float first_w = exp(-0.5 * rf * rf * inv);
    float first_ratio = exp(-0.5 * (1.0 - 2.0 * rf) * inv);
    float ratio_step = exp(-inv);
    for (int r = 0; r < ROWS; r++) {
        ivec2 local = ivec2(gl_LocalInvocationID.x, gl_LocalInvocationID.y * ROWS + r);
        ivec2 pixel = origin + local;
        if (any(greaterThan(pixel, last))) {
            continue;
        }
        ivec2 place = along_across(local, step);
        // This pixel's row of the tile, at the tap −radius.
        int row = place.y * span + place.x;
        float w = first_w;
        float ratio = first_ratio;
        float sum = 0.0;
        float total = 0.0;
        for (int i = 0; i <= 2 * radius; i++) {
            sum += w * tile[row + i];
            total += w;
            w *= ratio;
            ratio *= ratio_step;
        }
        imageStore(result, pixel, vec4(sum / total, 0.0, 0.0, 1.0));
    }
}
