#version 460
// Temporal anti-aliasing: each frame is rendered with a Halton (2, 3) sub-pixel jitter of the
// projection, and this pass accumulates the frames into a history (Karis 2014, "High Quality
// Temporal Supersampling"; Salvi 2016, "An Excursion in Temporal Supersampling").
// 1. Reprojection: the pixel's velocity (screen pixels moved since the previous frame, from the
//    unjittered projections) is taken from the nearest surface of the pixel and its 4
//    neighbours (reversed-Z: the largest depth), so an edge's pixels move with the object in
//    front; the history is sampled there with a 9-tap Catmull-Rom (as 5 bilinear taps), which
//    keeps it sharp under sub-pixel motion where a bilinear tap blurs it a little every frame,
//    or with one bilinear tap (HISTORY).
// 2. Disocclusion: the history's alpha holds the linear depth (view depth; an orthographic
//    view's clip z) of the nearest surface of each pixel and its 4 neighbours. Where the
//    surface seen now was elsewhere than the history's at its reprojected place (relative
//    difference above depth_tolerance), or the place is off screen, or the history is not
//    valid, the history is dropped and the frame starts over.
// 3. Neighbourhood: the history is held to the current neighbourhood's colours (3×3, or the
//    cross of 5: NEIGHBOURHOOD) in YCoCg, by a clamp to their min/max box (TAA_CLAMP) or a clip
//    towards the centre of the box min/max ∩ mean ± gamma σ (TAA_VARIANCE), so a colour the
//    pixel can no longer be does not linger as a ghost. A surface that moved itself skips the
//    depth test of 2 (where it was is unknown here) and relies on this alone.
// 4. Accumulation: history · (1 − blend) + current · blend, in a tonemapped space
//    (c / (1 + max(c))) so one bright sample does not dominate, then back to HDR. The CPU
//    sets blend (taa.rs, next_samples): 1/n over the first frames after a reset, then the
//    moving average's weight; while the frame is still (camera, draws and settings unchanged)
//    it goes on falling as 1/n, and 2 and 3 are skipped, so the history becomes the plain mean
//    of the jittered frames: a supersampled image that no longer moves with each jitter.
// Outputs: location 0 the resolved HDR image the post chain reads; location 1 the same colour
// with the linear depth, the next frame's history.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"

#include "include/taa.glsl"

layout(constant_id = TAA_SPEC_STILL) const bool STILL = false;

layout(location = 0) out vec4 resolved;
layout(location = 1) out vec4 next_history;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    // The still pipeline, recorded for a still frame with a valid history: a branch on
    // taa.still alone would not spare lavapipe the other side, which it runs masked.
    if (STILL) {
        taa_still(pixel, resolved, next_history);
        return;
    }
    ivec2 last = textureSize(current, 0) - 1;
    Neighbourhood nb = empty_neighbourhood();
    // Neighbourhood: colour moments (3×3 or the cross).
    for (int y = -1; y <= 1; y++) {
        for (int x = -1; x <= 1; x++) {
            bool cross = x == 0 || y == 0;
            if (cross || NEIGHBOURHOOD == TAA_BOX) {
                ivec2 at = clamp(pixel + ivec2(x, y), ivec2(0), last);
                vec3 hdr = finite_hdr(texelFetch(current, at, 0).rgb);
                if (x == 0 && y == 0) {
                    nb.centre = hdr;
                }
                add_tap(nb, to_ycocg(compress(hdr)));
            }
        }
    }
    // The nearest surface of the cross (the corners add little to the dilation), from two
    // gathers instead of five fetches (a texel read is lavapipe's unit cost): the 2×2 blocks
    // whose shared corners are this pixel's top-left and bottom-right. Gather order (x, y, z, w)
    // is texels (i0, j1), (i1, j1), (i1, j0), (i0, j0); the sampler clamps to the edge as the
    // clamped coordinates do. Taken in the order up, left, centre, right, down, the first of
    // equal depths winning.
    vec2 texel_size = 1.0 / vec2(textureSize(depth_texture, 0));
    vec4 up_left = textureGather(depth_texture, vec2(pixel) * texel_size, 0);
    vec4 down_right = textureGather(depth_texture, vec2(pixel + 1) * texel_size, 0);
    nb.cross_depth = float[](up_left.z, up_left.x, up_left.y, down_right.z, down_right.x);
    taa_resolve(gl_FragCoord.xy, pixel, last, nb, resolved, next_history);
}
