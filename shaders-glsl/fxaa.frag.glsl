#version 460
// FXAA, Lottes's fast approximate anti-aliasing (NVIDIA white paper 2009, the 3.11 "quality"
// algorithm), on the tonemapped, sRGB-encoded image: the tonemap writes an encoded UNORM `ldr`
// target with the luma of the encoded colour in alpha (perceptual, as the algorithm expects;
// FXAA's "luma in alpha" form, so that gathers fetch four lumas at once), and this pass writes
// the display image.
// 1. Local contrast: the luma range of the pixel and its four neighbours; below
//    max(EDGE_MIN, EDGE_THRESHOLD × brightest) the pixel is not on an edge and passes unchanged.
// 2. Orientation: the second differences of luma across rows and across columns (3×3, the
//    centre column or row weighted twice); the larger says the edge runs horizontally
//    (luma changes along y) or vertically.
// 3. Side: the neighbour across the edge with the larger luma step; the search runs on the line
//    half a pixel towards it, where a bilinear tap averages the two sides of the edge.
// 4. Search along the edge in both directions, with growing steps (PRESET), until the
//    average luma departs from the edge's by a quarter of its step: the edge's two ends.
// 5. The nearer end decides: if its luma is on the other side of the local average from the
//    centre's, the pixel is blended towards the edge by 0.5 − distance / edge length (a pixel
//    at the end of a staircase step moves most); else not at all.
// 6. Sub-pixel aliasing: the 3×3 low-pass luma against the centre, smoothed, squared, scaled by
//    SUBPIX, gives a second offset for single-pixel features; the larger offset is taken.
// The final colour is one bilinear tap at the offset across the edge.
// CPU twin of the settings: src/passes/fxaa.rs.

#include "include/bindings.glsl"
#include "include/color.glsl"
#include "include/gpu_types.glsl"

// FXAA_OUTPUT_ENCODED: write the encoded colour (a UNORM display); FXAA_OUTPUT_LINEAR: decode it
// (an _SRGB display encodes on store; the analysis display is linear).
layout(constant_id = FXAA_SPEC_OUTPUT) const uint OUTPUT = FXAA_OUTPUT_ENCODED;
// The search's steps, FXAA 3.11's quality presets: FXAA_PRESET_10 (3 steps), FXAA_PRESET_12
// (5, FXAA's default), FXAA_PRESET_39 (12, the longest edges).
layout(constant_id = FXAA_SPEC_PRESET) const uint PRESET = FXAA_PRESET_12;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;
layout(push_constant) uniform FxaaPush { FxaaConstants fxaa; };

layout(location = 0) out vec4 result;

// The presets' steps along the edge, pixels: 10: 1.5, 3, 12 (16.5 px each way); 12: 1, 1.5, 2,
// 4, 12 (20.5 px); 39: 1 ×5, 1.5, 2 ×4, 4, 8 (26.5 px, one pixel at a time near the centre).
const int SEARCH_STEPS = PRESET == FXAA_PRESET_10 ? 3 : (PRESET == FXAA_PRESET_12 ? 5 : 12);
const float STEP_10[3] = float[](1.5, 3.0, 12.0);
const float STEP_12[5] = float[](1.0, 1.5, 2.0, 4.0, 12.0);
const float STEP_39[12] = float[](1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0);

float step_length(int i) {
    if (PRESET == FXAA_PRESET_10) {
        return STEP_10[min(i, 2)];
    }
    if (PRESET == FXAA_PRESET_12) {
        return STEP_12[min(i, 4)];
    }
    return STEP_39[i];
}

// The tonemap wrote each pixel's luma into alpha (Rec. 601 weights on the encoded colour), so
// a bilinear tap gives the luma between pixels, and a gather four lumas at once.
float luma_at(vec2 uv) {
    return textureLod(source, uv, 0.0).a;
}

vec4 finish(vec3 encoded) {
    vec3 c = clamp(encoded, 0.0, 1.0);
    return vec4(OUTPUT == FXAA_OUTPUT_ENCODED ? c : srgb_decode(c), 1.0);
}

void main() {
    vec2 size = vec2(textureSize(source, 0));
    vec2 texel = 1.0 / size;
    vec2 uv = gl_FragCoord.xy * texel;
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(source, 0) - 1;
    vec4 centre_texel = texelFetch(source, pixel, 0);
    vec3 centre = centre_texel.rgb;

    // 1. local contrast (y down: "north" is the row above, −y). Two gathers of alpha at the
    // pixel's upper-left and lower-right corners give the 2×2 blocks {x−1, x} × {y−1, y} and
    // {x, x+1} × {y, y+1} (components: x = (i0, j1), y = (i1, j1), z = (i1, j0), w = (i0, j0)).
    vec4 upper_left = textureGather(source, (vec2(pixel)) * texel, 3);
    vec4 lower_right = textureGather(source, (vec2(pixel) + 1.0) * texel, 3);
    float m = centre_texel.a;
    float n = upper_left.z;
    float w = upper_left.x;
    float e = lower_right.z;
    float s = lower_right.x;
    float lo = min(m, min(min(n, s), min(e, w)));
    float hi = max(m, max(max(n, s), max(e, w)));
    float range = hi - lo;
    if (range < max(fxaa.edge_min, hi * fxaa.edge_threshold)) {
        result = finish(centre);
        return;
    }

    // 2. orientation
    float nw = upper_left.w;
    float se = lower_right.y;
    float ne = texelFetch(source, clamp(pixel + ivec2(1, -1), ivec2(0), last), 0).a;
    float sw = texelFetch(source, clamp(pixel + ivec2(-1, 1), ivec2(0), last), 0).a;
    float across_rows = abs(nw - 2.0 * w + sw) + 2.0 * abs(n - 2.0 * m + s) + abs(ne - 2.0 * e + se);
    float across_cols = abs(nw - 2.0 * n + ne) + 2.0 * abs(w - 2.0 * m + e) + abs(sw - 2.0 * s + se);
    // Luma changes along y (across the rows) more than along x: the edge runs along x.
    bool horizontal = across_rows >= across_cols;

    // 3. side: the neighbour across the edge with the steeper step
    float before = horizontal ? n : w;
    float after = horizontal ? s : e;
    float step_before = abs(before - m);
    float step_after = abs(after - m);
    bool towards_after = step_after >= step_before;
    float side_luma = towards_after ? after : before;
    float gradient = max(step_before, step_after);
    float edge_luma = 0.5 * (m + side_luma);
    vec2 across = horizontal ? vec2(0.0, texel.y) : vec2(texel.x, 0.0);
    vec2 along = horizontal ? vec2(texel.x, 0.0) : vec2(0.0, texel.y);
    if (!towards_after) {
        across = -across;
    }
    vec2 line = uv + 0.5 * across;

    // 4. search both ways for where the line's luma leaves the edge's by a quarter step
    float threshold = 0.25 * gradient;
    vec2 uv_neg = line - along * step_length(0);
    vec2 uv_pos = line + along * step_length(0);
    float end_neg = luma_at(uv_neg) - edge_luma;
    float end_pos = luma_at(uv_pos) - edge_luma;
    bool done_neg = abs(end_neg) >= threshold;
    bool done_pos = abs(end_pos) >= threshold;
    for (int i = 1; i < SEARCH_STEPS && !(done_neg && done_pos); i++) {
        if (!done_neg) {
            uv_neg -= along * step_length(i);
            end_neg = luma_at(uv_neg) - edge_luma;
            done_neg = abs(end_neg) >= threshold;
        }
        if (!done_pos) {
            uv_pos += along * step_length(i);
            end_pos = luma_at(uv_pos) - edge_luma;
            done_pos = abs(end_pos) >= threshold;
        }
    }

    // 5. blend by the distance to the nearer end, if that end turns the right way
    float dist_neg = horizontal ? uv.x - uv_neg.x : uv.y - uv_neg.y;
    float dist_pos = horizontal ? uv_pos.x - uv.x : uv_pos.y - uv.y;
    bool neg_nearer = dist_neg < dist_pos;
    float nearest = min(dist_neg, dist_pos);
    float end_luma = neg_nearer ? end_neg : end_pos;
    bool centre_below = m < edge_luma;
    bool turns = (end_luma < 0.0) != centre_below;
    float edge_offset = turns ? 0.5 - nearest / (dist_neg + dist_pos) : 0.0;

    // 6. sub-pixel aliasing
    float low_pass = (2.0 * (n + s + e + w) + nw + ne + sw + se) / 12.0;
    float sub = clamp(abs(low_pass - m) / range, 0.0, 1.0);
    sub = smoothstep(0.0, 1.0, sub);
    float sub_offset = sub * sub * fxaa.subpix;

    float offset = max(edge_offset, sub_offset);
    // `across` is one texel towards the chosen side.
    result = finish(textureLod(source, uv + offset * across, 0.0).rgb);
}
