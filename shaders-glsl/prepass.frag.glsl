#version 460
// Depth prepass, fragment stage: the view-space shading normal (the forward pass's, normal map
// included) into `normals`, after the alpha test, so the SSAO passes have depth and normals
// before the forward pass shades. Depth is written by the fixed-function tests.

#include "include/forward_surface.glsl"

layout(location = 0) out vec4 out_normal;

void main() {
    vec3 geometric_normal = normalize(world_normal);
    if (IS_DOUBLE_SIDED && !gl_FrontFacing) {
        geometric_normal = -geometric_normal;
    }
    // Derivatives (explicit, or implicit in texture()) before the alpha test's discard.
    vec3 dpdx = HAS_NORMAL_TEXTURE ? dFdx(world_position) : vec3(0.0);
    vec3 dpdy = HAS_NORMAL_TEXTURE ? dFdy(world_position) : vec3(0.0);
    vec3 n = shading_normal(geometric_normal, dpdx, dpdy);
    if (HAS_ALPHA_MASK) {
        float alpha = draw.base_color_factor.a;
        if (HAS_BASE_COLOR_TEXTURE) {
            alpha *= texture(base_color_texture, texture_uv(material_uv.base_color)).a;
        }
        if (alpha < draw.emissive.w) {
            discard;
        }
    }
    // n · ½ + ½ in A2B10G10R10_UNORM, as forward.frag.glsl writes it.
    out_normal = vec4(normalize(mat3(frame.view_from_world) * n) * 0.5 + 0.5, 1.0);
}
