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

#include "include/dof_composite.glsl"

layout(location = 0) out vec4 result;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec4 centre = texelFetch(coc, pixel, 0);
    float radius = composite_radius(pixel, centre);
    vec3 c = centre.rgb;
    if (radius <= DOF_GRID_RADIUS) {
        if (radius >= 0.5) {
            c = composite_layers(gather_small(coc, radius, pixel, centre.a), centre.rgb).rgb;
        }
    } else {
        c = composite_wide(pixel, centre);
    }
    result = vec4(finite_hdr(c), 1.0);
}
