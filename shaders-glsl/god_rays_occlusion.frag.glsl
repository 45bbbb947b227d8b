#version 460
// God rays, step 1 (GPU Gems 3, ch. 13, Mitchell): the occlusion image at half resolution, the
// light source and the sky bright, occluders black. Each texel averages its 2×2 full-resolution
// pixels: sky (nothing drawn, reversed-Z depth 0) counts the forward-scattering glow of the air
// towards the sun, Henyey–Greenstein with g = 0.76 relative to isotropic (0.21 at 90°, 30.6
// facing it: the chapter renders the sky's own brightness here; this is the brightness single
// scattering gives it, the reference's phase function), plus sun_brightness inside the sun's
// disc (its view-space direction within the cone of cos = sun_view.w); geometry counts 0.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D depth_texture;
layout(push_constant) uniform GodRaysPush { GodRaysConstants rays; };

layout(location = 0) out vec4 result;

// Henyey–Greenstein over isotropic (× 4π): the air's in-scattering towards the eye for a ray at
// cos c from the sun (src/sweep/god_rays.rs PHASE_G).
const float G = 0.76;
float glow(float c) {
    return (1.0 - G * G) / pow(1.0 + G * G - 2.0 * G * c, 1.5);
}

void main() {
    // The sun behind the camera: god_rays.frag.glsl reads nothing of this image.
    if (rays.fade <= 0.0) {
        result = vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    ivec2 texel = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(depth_texture, 0) - 1;
    float sum = 0.0;
    for (int k = 0; k < 4; k++) {
        ivec2 pixel = min(texel * 2 + ivec2(k & 1, k >> 1), last);
        if (texelFetch(depth_texture, pixel, 0).r > 0.0) {
            continue;
        }
        vec2 centre = vec2(pixel) + 0.5;
        vec2 ndc = vec2(centre.x / frame.extent.x * 2.0 - 1.0, 1.0 - centre.y / frame.extent.y * 2.0);
        vec4 far = frame.view_from_clip * vec4(ndc, 1e-6, 1.0);
        vec3 ray = normalize(far.xyz / far.w);
        float c = dot(ray, rays.sun_view.xyz);
        float sun = smoothstep(rays.sun_view.w - 2e-5, rays.sun_view.w + 2e-5, c);
        sum += glow(c) + rays.sun_brightness * sun;
    }
    result = vec4(0.25 * sum, 0.0, 0.0, 1.0);
}
