// The vignetting falloff, shared by vignette.frag.glsl and the tonemap that folds it in
// (include/tonemap_pass.glsl). CPU twin: src/passes/vignette.rs (vignette::factor).
// - VIGNETTE_NATURAL: the cos⁴ law of a pinhole camera's irradiance at off-axis angle θ
//   (Ray, Applied Photographic Optics): for the pixel at NDC (x, y), tan θ = |(x tan_half_x,
//   y tan_half_y)|, so cos⁴θ = 1 / (1 + tan²θ)². From the rendered frame's real field of view.
// - VIGNETTE_ARTISTIC: (1 − intensity · r²)^smoothness clamped at 0, r the distance from the
//   centre in half-heights (roundness 1: circular) or in half-extents (roundness 0: the frame's
//   ellipse), blended by roundness.
#ifndef VIGNETTE_GLSL
#define VIGNETTE_GLSL

float vignette_factor(uint mode, VignetteConstants vignette, vec2 ndc, vec2 size) {
    if (mode == VIGNETTE_NATURAL) {
        vec2 slope = ndc * vec2(vignette.tan_half_x, vignette.tan_half_y);
        float sec2 = 1.0 + dot(slope, slope);
        return 1.0 / (sec2 * sec2);
    }
    vec2 round_ndc = vec2(ndc.x * size.x / size.y, ndc.y);
    vec2 d = mix(ndc, round_ndc, vignette.roundness);
    float falloff = clamp(1.0 - vignette.intensity * dot(d, d), 0.0, 1.0);
    // pow(0, s) is undefined in GLSL for s ≤ 0 and 0 otherwise: 0 where the falloff ends.
    return falloff > 0.0 ? pow(falloff, vignette.smoothness) : 0.0;
}

#endif
