#version 460
// Depth of field at half resolution, step 4: the full-resolution result from the sharp frame and
// the half-resolution gather: the gather where the pixel's own circle of confusion is over a
// pixel (a smooth step from ½ to 1½ px of radius) or where the near field covers it (the
// gather's alpha), the sharp pixel elsewhere, so in-focus detail keeps its full resolution. The
// gather is upsampled joint-bilaterally: its 2×2 nearest texels weighted bilinearly and by
// exp(−Δr²), Δr the difference between each one's radius and this pixel's in pixels (a plain
// bilinear tap bled the blurred sky over the silhouettes of sharp objects in front of it, and a
// gentler 1 / (¼ + |Δr|) still gave a bright sharp texel enough weight for a ring).

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D colour;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D depth_texture;
layout(set = POST_SET, binding = 2) uniform sampler2D gathered;
layout(set = POST_SET, binding = 3) uniform sampler2D half_coc;
layout(push_constant) uniform DofPush { DofConstants dof; };

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 sharp = finite_hdr(texelFetch(colour, pixel, 0).rgb);
    float d = texelFetch(depth_texture, pixel, 0).r;
    float inverse_depth = 0.0;
    if (d > 0.0) {
        vec4 v = frame.view_from_clip * vec4(0.0, 0.0, d, 1.0);
        inverse_depth = 1.0 / max(-v.z / v.w, 1e-6);
    }
    float signed_r = clamp(dof.aperture * (1.0 / dof.focus - inverse_depth) * dof.pixels_per_tan, -dof.max_radius, dof.max_radius);
    float r = abs(signed_r);
    // The 2×2 half-resolution texels around this pixel's centre and their bilinear weights.
    vec2 at = gl_FragCoord.xy * 0.5 - 0.5;
    ivec2 base = ivec2(floor(at));
    vec2 f = at - vec2(base);
    ivec2 last = textureSize(gathered, 0) - 1;
    vec4 sum = vec4(0.0);
    float total = 0.0;
    for (int k = 0; k < 4; k++) {
        ivec2 o = ivec2(k & 1, k >> 1);
        ivec2 t = clamp(base + o, ivec2(0), last);
        float bilinear = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        // Half-resolution radii are in half pixels: × 2 to compare.
        float delta = 2.0 * texelFetch(half_coc, t, 0).a - signed_r;
        float similar = exp(-delta * delta);
        float w = bilinear * similar + 1e-5;
        sum += w * texelFetch(gathered, t, 0);
        total += w;
    }
    vec4 blurred = sum / total;
    float blend = max(smoothstep(0.5, 1.5, r), blurred.a);
    result = vec4(finite_hdr(mix(sharp, blurred.rgb, blend)), 1.0);
}
