#version 460
// Depth of field at half resolution, step 1½: the 2×2 pixels' colours and radii from dof_coc,
// weighted towards the defocused ones (each pixel by the composite's ramp of its own |radius|,
// a smooth step from ½ to 1½ px), so a block that straddles a sharp object and the blurred
// background behind it holds the background alone: the sharp object is the full-resolution
// pixels' (dof_composite keeps them), and a plain mean spread its light into the background's
// blur as a blocky halo. A block of sharp pixels is their plain mean. The radius is the one the
// half-resolution path draws (half_resolution_radius: less what the downsample and the upsample
// blur by themselves), in half-resolution pixels.

#include "include/bindings.glsl"
#include "include/post.glsl"
#include "include/dof_gather.glsl"

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D coc;

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(coc, 0) - 1;
    vec4 weighted = vec4(0.0);
    vec4 plain = vec4(0.0);
    float total = 0.0;
    for (int k = 0; k < 4; k++) {
        vec4 c = texelFetch(coc, min(pixel * 2 + ivec2(k & 1, k >> 1), last), 0);
        float w = smoothstep(0.5, 1.5, abs(c.a));
        weighted += w * c;
        plain += c;
        total += w;
    }
    vec4 block = total < 1e-3 ? 0.25 * plain : weighted / total;
    result = vec4(block.rgb, 0.5 * half_resolution_radius(block.a));
}
