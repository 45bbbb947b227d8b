#version 460
// FXAA, Lottes's fast approximate anti-aliasing (NVIDIA white paper 2009, the 3.11 "quality"
// algorithm), on the tonemapped, sRGB-encoded image: luma from the encoded colour (perceptual, as
// the algorithm expects), so the tonemap writes an encoded UNORM `ldr` target and this pass
// writes the display image.
// 1. Local contrast: the luma range of the pixel and its four neighbours; below
//    max(EDGE_MIN, EDGE_THRESHOLD × brightest) the pixel is not on an edge and passes unchanged.
// 2. Orientation: the second differences of luma across rows and across columns (3×3, the
//    centre column or row weighted twice); the larger says the edge runs horizontally
//    (luma changes along y) or vertically.
// 3. Side: the neighbour across the edge with the larger luma step; the search runs on the line
//    half a pixel towards it, where a bilinear tap averages the two sides of the edge.
// 4. Search along the edge in both directions, with growing steps (SEARCH_STEPS), until the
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

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;
layout(push_constant) uniform FxaaPush { FxaaConstants fxaa; };

layout(location = 0) out vec4 result;

// The quality preset's search: 12 steps, in pixels along the edge (1 px steps first, then longer
// ones: an edge up to 1 + 1 + 1 + 1 + 1 + 1.5 + 2 + 2 + 2 + 2 + 4 + 8 = 26.5 px long each way).
const int SEARCH_STEPS = 12;
const float STEP[SEARCH_STEPS] = float[](1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0);

float luma(vec3 encoded) {
    return dot(encoded, vec3(0.299, 0.587, 0.114));
}

float luma_at(vec2 uv) {
    return luma(textureLod(source, uv, 0.0).rgb);
}

float luma_off(vec2 uv, vec2 texel, int x, int y) {
    return luma_at(uv + vec2(x, y) * texel);
}

vec4 finish(vec3 encoded) {
    vec3 c = clamp(encoded, 0.0, 1.0);
    return vec4(OUTPUT == FXAA_OUTPUT_ENCODED ? c : srgb_decode(c), 1.0);
}

void main() {
    vec2 size = vec2(textureSize(source, 0));
    vec2 texel = 1.0 / size;
    vec2 uv = gl_FragCoord.xy * texel;
    vec3 centre = textureLod(source, uv, 0.0).rgb;

    // 1. local contrast (y down: "north" is the row above, −y)
    float m = luma(centre);
    float n = luma_off(uv, texel, 0, -1);
    float s = luma_off(uv, texel, 0, 1);
    float e = luma_off(uv, texel, 1, 0);
    float w = luma_off(uv, texel, -1, 0);
    float lo = min(m, min(min(n, s), min(e, w)));
    float hi = max(m, max(max(n, s), max(e, w)));
    float range = hi - lo;
    if (range < max(fxaa.edge_min, hi * fxaa.edge_threshold)) {
        result = finish(centre);
        return;
    }

    // 2. orientation
    float nw = luma_off(uv, texel, -1, -1);
    float ne = luma_off(uv, texel, 1, -1);
    float sw = luma_off(uv, texel, -1, 1);
    float se = luma_off(uv, texel, 1, 1);
    float across_rows = abs(nw - 2.0 * w + sw) + 2.0 * abs(n - 2.0 * m + s) + abs(ne - 2.0 * e + se);
    float across_cols = abs(nw - 2.0 * n + ne) + 2.0 * abs(w - 2.0 * m + e) + abs(sw - 2.0 * s + se);
    // Luma changes along y more than along x: the edge runs along x.
    bool horizontal = across_cols >= across_rows;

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
    vec2 uv_neg = line - along * STEP[0];
    vec2 uv_pos = line + along * STEP[0];
    float end_neg = luma_at(uv_neg) - edge_luma;
    float end_pos = luma_at(uv_pos) - edge_luma;
    bool done_neg = abs(end_neg) >= threshold;
    bool done_pos = abs(end_pos) >= threshold;
    for (int i = 1; i < SEARCH_STEPS && !(done_neg && done_pos); i++) {
        if (!done_neg) {
            uv_neg -= along * STEP[i];
            end_neg = luma_at(uv_neg) - edge_luma;
            done_neg = abs(end_neg) >= threshold;
        }
        if (!done_pos) {
            uv_pos += along * STEP[i];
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
