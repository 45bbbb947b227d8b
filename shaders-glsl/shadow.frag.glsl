#version 460
// Shadow pass, fragment stage of alpha-MASK casters: the forward pass's alpha test (base colour
// factor × texture alpha against the cutoff), so a cut-out casts the shadow of what is left.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(set = SHADOW_SET_MATERIAL, binding = FORWARD_BINDING_BASE_COLOR) uniform sampler2D base_color_texture;

layout(set = SHADOW_SET_MATERIAL, binding = FORWARD_BINDING_UV, std140) uniform MaterialUvBlock {
    MaterialUv material_uv;
};

layout(location = 0) in vec4 uvs; // TEXCOORD_0, TEXCOORD_1

layout(push_constant) uniform ShadowPush { ShadowDrawConstants shadow_draw; };

void main() {
    // A material without a base colour texture has the white 1×1 placeholder here.
    // The base colour texture's coordinates, as forward_surface.glsl's texture_uv.
    vec4 rows[2] = material_uv.base_color;
    vec3 uv = vec3(rows[0].w > 0.5 ? uvs.zw : uvs.xy, 1.0);
    vec2 at = vec2(dot(rows[0].xyz, uv), dot(rows[1].xyz, uv));
    float alpha = shadow_draw.alpha_factor * texture(base_color_texture, at).a;
    if (alpha < shadow_draw.alpha_cutoff) {
        discard;
    }
}
