#version 460
// Depth of field, step 3: a gather that scatters. SAMPLES taps on a disc (a golden-angle
// spiral, uniform in area) of radius R = the larger of the pixel's own |radius| and the
// neighbourhood's largest near-field radius; each tap is a point of the scene whose own circle
// of confusion covers this pixel or not (its radius larger than its distance: the disc bokeh).
// A covering tap spreads its light over π r² pixels, so it covers π R² / SAMPLES (the area a tap
// stands for) over that of this pixel. Taps fall into three layers by signed radius (which
// grows with depth): in front of the pixel's surface, at it (within a pixel of its radius), and
// behind it. Each layer has its coverage α (clamped to 1) and its mean colour, and the layers
// composite front to back: near over the pixel's own layer over what is behind,
//   C = α_n N + (1 − α_n) (α_s S + (1 − α_s) B).
// So a blurred foreground spreads over a sharp background (near taps cover the pixel), a sharp
// surface hides the blurred background behind it (its own layer covers fully), and a defocused
// surface lets the background show through near its edges (its own layer covers only part of
// the pixel), as a lens does. Where R is under half a pixel the pixel is returned as it is.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"

layout(constant_id = DOF_SPEC_SAMPLES) const int SAMPLES = 32;
// At half resolution alpha carries the near field's coverage to dof_composite; at full
// resolution this is the result, alpha 1 like every HDR target's.
layout(constant_id = DOF_SPEC_HALF) const bool HALF = false;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D coc;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D near_tiles;
layout(push_constant) uniform DofPush { DofConstants dof; };

layout(location = 0) out vec4 result;

const float GOLDEN_ANGLE = 2.39996323;
const float PI = 3.14159265358979;

float within(float distance, float radius) {
    return clamp(radius - distance + 0.5, 0.0, 1.0);
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(coc, 0) - 1;
    vec4 centre = texelFetch(coc, pixel, 0);
    float near_reach = texelFetch(near_tiles, pixel / dof.tile, 0).r;
    float radius = min(max(abs(centre.a), near_reach), dof.max_radius);
    if (radius < 0.5) {
        result = vec4(centre.rgb, HALF ? 0.0 : 1.0);
        return;
    }
    float tap_area = PI * radius * radius / float(SAMPLES);
    // Per layer (near, same, behind): weighted colour and coverage.
    vec3 sum[3] = vec3[](vec3(0.0), vec3(0.0), vec3(0.0));
    float cover[3] = float[](0.0, 0.0, 0.0);
    // The spiral's direction turns by the golden angle a tap: one rotation instead of a cosine
    // and a sine per tap.
    const mat2 TURN = mat2(cos(GOLDEN_ANGLE), sin(GOLDEN_ANGLE), -sin(GOLDEN_ANGLE), cos(GOLDEN_ANGLE));
    vec2 direction = vec2(1.0, 0.0);
    for (int i = 0; i < SAMPLES; i++) {
        float t = (float(i) + 0.5) / float(SAMPLES);
        float r = radius * sqrt(t);
        vec2 offset = r * direction;
        direction = TURN * direction;
        ivec2 texel = clamp(ivec2(floor(gl_FragCoord.xy + offset)), ivec2(0), last);
        vec4 tap = texelFetch(coc, texel, 0);
        float tap_radius = max(abs(tap.a), 0.5);
        // Covers when its own radius (not the half-pixel floor of the area) reaches this pixel:
        // an in-focus neighbour does not bleed into it. For a tap of a small circle the distance
        // is its texel's centre's, not its point's: the first taps of a wide disc, under a pixel
        // or two out, land on a neighbour a whole pixel away, and a bright sharp object beside a
        // blurred background bled into it as a halo. For a large circle the point's distance
        // (within a pixel of the texel's) keeps the disc's edge smooth; between them, a ramp.
        float d = mix(length(vec2(texel - pixel)), r, clamp(abs(tap.a) - 0.5, 0.0, 1.0));
        float w = within(d, abs(tap.a)) * tap_area / (PI * tap_radius * tap_radius);
        int layer = tap.a < centre.a - 1.0 ? 0 : (tap.a <= centre.a + 1.0 ? 1 : 2);
        // (constant-index writes: a runtime-indexed local array goes through scratch memory)
        vec3 lit = w * tap.rgb;
        sum[0] += layer == 0 ? lit : vec3(0.0);
        sum[1] += layer == 1 ? lit : vec3(0.0);
        sum[2] += layer == 2 ? lit : vec3(0.0);
        cover[0] += layer == 0 ? w : 0.0;
        cover[1] += layer == 1 ? w : 0.0;
        cover[2] += layer == 2 ? w : 0.0;
    }
    vec3 same = cover[1] > 0.0 ? sum[1] / cover[1] : centre.rgb;
    vec3 behind = cover[2] > 0.0 ? sum[2] / cover[2] : same;
    vec3 near = cover[0] > 0.0 ? sum[0] / cover[0] : same;
    // Nothing of the pixel's own layer reached it (taps all missed): its own colour.
    float own = cover[1] > 0.0 ? clamp(cover[1], 0.0, 1.0) : (cover[2] > 0.0 ? 0.0 : 1.0);
    vec3 back = mix(behind, same, own);
    // Alpha: the near field's coverage (the half-resolution composite blends by it).
    float near_alpha = clamp(cover[0], 0.0, 1.0);
    result = vec4(finite_hdr(mix(back, near, near_alpha)), HALF ? near_alpha : 1.0);
}
