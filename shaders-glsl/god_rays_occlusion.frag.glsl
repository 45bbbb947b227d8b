#version 460
// God rays, step 1 (GPU Gems 3, ch. 13, Mitchell): the occlusion image at half resolution, the
// light source and the sky bright, occluders black. Each texel averages its 2×2 full-resolution
// pixels: sky (nothing drawn, reversed-Z depth 0) counts 1, plus sun_brightness inside the sun's
// disc (its view-space direction within the cone of cos = sun_view.w); geometry counts 0.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D depth_texture;
layout(push_constant) uniform GodRaysPush { GodRaysConstants rays; };

layout(location = 0) out vec4 result;

void main() {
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
        float sun = smoothstep(rays.sun_view.w - 2e-5, rays.sun_view.w + 2e-5, dot(ray, rays.sun_view.xyz));
        sum += 1.0 + rays.sun_brightness * sun;
    }
    result = vec4(0.25 * sum, 0.0, 0.0, 1.0);
}
