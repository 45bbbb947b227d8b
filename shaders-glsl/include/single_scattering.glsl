// Single scattering along a view ray through the key light's shadow map (`--god-rays march`),
// shared by god_rays_march.frag.glsl (full resolution) and god_rays_march_half.frag.glsl. Each
// pixel's view ray is marched from the eye to its surface (the sky: to the far side of the
// scene's bounds) through a homogeneous medium without extinction, GOD_RAYS_SPEC_SAMPLES steps
// with a per-pixel dither (interleaved gradient noise), each step lit where the key light's
// shadow map sees it. In-scattered radiance:
//   L = σ_s · E · p(θ) · ∫ lit(t) dt,   E = π × march.color (the sun's illuminance, colour),
// p Henyey–Greenstein with g = 0.76 (src/sweep/god_rays.rs PHASE_G, the reference's phase).
// Outside the map, nearer the light than its near plane, or past its far plane where nothing was
// drawn, the air is lit: nothing there casts.
#ifndef SINGLE_SCATTERING_GLSL
#define SINGLE_SCATTERING_GLSL

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"
#include "include/shadow_filter.glsl"

layout(constant_id = GOD_RAYS_SPEC_SAMPLES) const uint SAMPLES = 32;

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D depth_texture;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D shadow_map;
layout(push_constant) uniform MarchPush { GodRaysMarchConstants march; };

const float PI = 3.14159265359;
const float G = 0.76;

float henyey_greenstein(float c) {
    return (1.0 - G * G) / (4.0 * PI * pow(1.0 + G * G - 2.0 * G * c, 1.5));
}

// The length of the view ray from the eye along `dir` to `t_end` that the sun lights.
float lit_length(vec3 eye, vec3 dir, float t_end, vec2 pixel) {
    if (march.has_map == 0u) {
        return t_end;
    }
    float dt = t_end / float(SAMPLES);
    float jitter = interleaved_gradient_noise(pixel);
    // The light's clip position is affine in t (orthographic): start and step once.
    vec3 start = (march.shadow_from_world * vec4(eye + dir * (jitter * dt), 1.0)).xyz;
    vec3 step_clip = (march.shadow_from_world * vec4(dir * dt, 0.0)).xyz;
    float lit = 0.0;
    for (uint k = 0u; k < SAMPLES; k++) {
        vec3 clip = start + float(k) * step_clip;
        vec2 uv = clip.xy * 0.5 + 0.5;
        bool outside = any(lessThan(vec3(uv, clip.z), vec3(0.0))) || any(greaterThan(uv, vec2(1.0)));
        // Standard depth in the map: lit where the point is no farther from the light than
        // the nearest occluder. Past the far plane (the eye behind the scene, looking at the
        // sun) a point is in shadow only behind something drawn: nothing (the clear, 1) is lit.
        float occluder = textureLod(shadow_map, uv, 0.0).r;
        lit += (outside || clip.z <= occluder || occluder >= 1.0) ? 1.0 : 0.0;
    }
    return lit * dt;
}

// The in-scattered radiance (per unit of march.color) along the view ray of full-resolution
// `pixel`, and that pixel's view depth (1e4 for the sky).
vec2 in_scattering(ivec2 pixel) {
    float depth = texelFetch(depth_texture, pixel, 0).r;
    vec2 centre = vec2(pixel) + 0.5;
    vec2 ndc = vec2(centre.x / frame.extent.x * 2.0 - 1.0, 1.0 - centre.y / frame.extent.y * 2.0);
    vec3 eye = frame.camera_position.xyz;
    // Reversed Z: depth 0 is the sky, marched to the far side of the scene's bounds.
    vec4 far_point = frame.world_from_clip * vec4(ndc, max(depth, 1e-7), 1.0);
    vec3 to_far = far_point.xyz / far_point.w - eye;
    vec3 dir = normalize(to_far);
    float t_end = depth > 0.0 ? length(to_far) : march.far;
    float radiance = march.scattering * PI * henyey_greenstein(dot(dir, march.to_sun.xyz))
        * lit_length(eye, dir, t_end, centre) * march.fade;
    vec4 view_point = frame.view_from_clip * vec4(ndc, max(depth, 1e-7), 1.0);
    return vec2(radiance, depth > 0.0 ? -view_point.z / view_point.w : 1e4);
}

#endif
