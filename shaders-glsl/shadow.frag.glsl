#version 460
// Shadow pass, fragment stage of alpha-MASK casters: the forward pass's alpha test (base colour
// factor × texture alpha against the cutoff), so a cut-out casts the shadow of what is left.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(set = SHADOW_SET_MATERIAL, binding = FORWARD_BINDING_BASE_COLOR) uniform sampler2D base_color_texture;

layout(location = 0) in vec2 uv;

layout(push_constant) uniform ShadowPush { ShadowDrawConstants shadow_draw; };

void main() {
    // A material without a base colour texture has the white 1×1 placeholder here.
    float alpha = shadow_draw.alpha_factor * texture(base_color_texture, uv).a;
    if (alpha < shadow_draw.alpha_cutoff) {
        discard;
    }
}
