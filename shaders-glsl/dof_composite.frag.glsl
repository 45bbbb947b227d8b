#version 460
// Depth of field at half resolution, step 4: the full-resolution result. A pixel whose disc
// (its own |radius| and the near field's reach around it) is at most 2½ px is gathered here at
// full resolution, every pixel of the disc a tap (include/dof_gather.glsl): the half-resolution
// image cannot draw a circle of one or two pixels. A wider one takes the half-resolution gather
// where its own radius is over a pixel (a smooth step from ½ to 1½ px) or where the near field
// covers it (the gather's alpha), and its sharp pixel elsewhere, so in-focus detail keeps its
// full resolution. The gather is upsampled joint-bilaterally: its 2×2 nearest texels weighted
// bilinearly and by exp(−Δr²), Δr the difference between each one's radius and this pixel's in
// pixels (a plain bilinear tap bled the blurred sky over the silhouettes of sharp objects in
// front of it, and a gentler 1 / (¼ + |Δr|) still gave a bright sharp texel enough weight for a
// ring).

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"
#include "include/dof_gather.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D coc;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D gathered;
layout(set = POST_SET, binding = 2) uniform sampler2D half_coc;
layout(set = POST_SET, binding = 3) uniform sampler2D near_tiles;
layout(push_constant) uniform DofPush { DofConstants dof; };

layout(location = 0) out vec4 result;

vec4 upsampled(float signed_r) {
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
        // Half-resolution radii are in half pixels: × 2 to compare (both as the half-resolution
        // path draws them).
        float delta = 2.0 * texelFetch(half_coc, t, 0).a - half_resolution_radius(signed_r);
        float w = bilinear * exp(-delta * delta) + 1e-5;
        sum += w * texelFetch(gathered, t, 0);
        total += w;
    }
    return sum / total;
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec4 centre = texelFetch(coc, pixel, 0);
    // The near field's tiles count half-resolution pixels (and dof.tile is their edge there),
    // as the half-resolution path draws them (half_resolution_radius): a near field of 2 px or
    // less does not reach past its own pixels here.
    float near_reach = 2.0 * texelFetch(near_tiles, pixel / 2 / dof.tile, 0).r;
    float radius = min(max(abs(centre.a), near_reach), dof.max_radius);
    vec3 c = centre.rgb;
    if (radius <= DOF_GRID_RADIUS) {
        if (radius >= 0.5) {
            c = composite_layers(gather_small(coc, radius, pixel, centre.a), centre.rgb).rgb;
        }
    } else {
        vec4 blurred = upsampled(centre.a);
        c = mix(centre.rgb, blurred.rgb, max(smoothstep(0.5, 1.5, abs(centre.a)), blurred.a));
    }
    result = vec4(finite_hdr(c), 1.0);
}
