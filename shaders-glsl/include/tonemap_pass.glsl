// The tonemap pass's fragment shader, included by tonemap.frag.glsl (exposure from the CPU),
// tonemap_auto.frag.glsl (AUTO_EXPOSURE: the exposure pass's adapted EV, read from its buffer)
// and their _bloom twins (BLOOM: the bloom's composite folded in, when nothing but the tonemap
// reads it: one full-resolution pass and image fewer). Modules rather than specialization
// constants: a binding a pipeline never reads is then not in its layout at all.
#ifndef TONEMAP_PASS_GLSL
#define TONEMAP_PASS_GLSL

#include "include/bindings.glsl"
#include "include/tonemap.glsl"
#include "include/post.glsl"
#include "include/vignette.glsl"

layout(constant_id = TONEMAP_SPEC_OPERATOR) const uint OPERATOR = TONEMAP_HABLE;
layout(constant_id = TONEMAP_SPEC_ENCODE) const uint ENCODE = ENCODE_SRGB;
layout(constant_id = TONEMAP_SPEC_PATTERN) const bool PATTERN = false;
// Alpha = the Rec. 601 luma of the sRGB-encoded colour, for FXAA's gathers (else 1).
layout(constant_id = TONEMAP_SPEC_LUMA) const bool LUMA_ALPHA = false;
// The vignetting folded in (vignette.frag.glsl's arithmetic, after the bloom): 0 none, else its
// mode + 1.
layout(constant_id = TONEMAP_SPEC_VIGNETTE) const uint VIGNETTE = 0u;
#ifdef BLOOM
layout(constant_id = TONEMAP_SPEC_BLOOM) const uint BLOOM_COMPOSITE = BLOOM_MIP;
layout(set = TONEMAP_SET, binding = TONEMAP_BINDING_BLOOM) uniform sampler2D bloom_image;
#endif

layout(set = TONEMAP_SET, binding = TONEMAP_BINDING_HDR) uniform sampler2D hdr_image;
layout(push_constant) uniform TonemapPush { TonemapConstants tonemap; };
#ifdef AUTO_EXPOSURE
layout(std430, set = TONEMAP_SET, binding = TONEMAP_BINDING_EXPOSURE) readonly buffer ExposureBlock {
    ExposureState exposure_state;
};
#endif

// 2^EV: the adapted exposure the exposure pass left (tonemap_auto), or the CPU's.
float exposure_scale() {
#ifdef AUTO_EXPOSURE
    return exp2(exposure_state.ev);
#else
    return tonemap.exposure_scale;
#endif
}

layout(location = 0) out vec4 display_color;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 display;
    if (PATTERN) {
        display = tearing_pattern(pixel, tonemap.pattern_offset);
    } else {
        vec3 hdr = texelFetch(hdr_image, pixel, 0).rgb;
#ifdef BLOOM
        // bloom_composite.frag.glsl's arithmetic, in place (same sanitising, same clamps).
        hdr = finite_hdr(hdr);
        if (BLOOM_COMPOSITE == BLOOM_MIP) {
            hdr = clamp(mix(hdr, bilinear_upsample(bloom_image, pixel), tonemap.bloom_weight), 0.0, HDR_LIMIT);
        } else {
            vec2 uv = gl_FragCoord.xy / vec2(textureSize(hdr_image, 0));
            hdr = clamp(hdr + tonemap.bloom_weight * textureLod(bloom_image, uv, 0.0).rgb, 0.0, HDR_LIMIT);
        }
#endif
        if (VIGNETTE != 0u) {
            vec2 size = vec2(textureSize(hdr_image, 0));
            vec2 ndc = gl_FragCoord.xy / size * 2.0 - 1.0;
            hdr = finite_hdr(finite_hdr(hdr) * vignette_factor(VIGNETTE - 1u, tonemap.vignette, ndc, size));
        }
        display = tonemap_rgb(hdr * exposure_scale(), OPERATOR, tonemap.white);
    }
    // The curve's output is in [0, 1]: the encoding for that range (include/color.glsl).
    vec3 out_rgb = ENCODE == ENCODE_SRGB ? srgb_encode_unit(display) : display;
    display_color = vec4(out_rgb, LUMA_ALPHA ? dot(clamp(out_rgb, 0.0, 1.0), vec3(0.299, 0.587, 0.114)) : 1.0);
}

#endif
