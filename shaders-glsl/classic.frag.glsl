#version 460
// Classic baseline, fragment stage (`bench --baseline classic`): Lambert from the key light
// times the base colour (its texture where the material has one), plus a constant ambient, the
// light's visibility from one comparison of the classic_shadow map or the same PCF footprint as
// the frame's --pcf. Nothing else: no specular, no other light, no normal offset, no emission.
// What a frame costs without avance's features.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"
#include "include/post.glsl"
#include "include/shadow_filter.glsl"

layout(constant_id = CLASSIC_SPEC_SHADOW_FILTER) const uint SHADOW_FILTER = SHADOW_FILTER_NONE;
layout(constant_id = CLASSIC_SPEC_TEXTURE) const bool HAS_TEXTURE = false;
layout(constant_id = CLASSIC_SPEC_SHADOW) const bool HAS_SHADOW = false;

layout(location = 0) in vec3 normal;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec4 shadow_clip;

layout(location = 0) out vec4 out_hdr;

layout(set = CLASSIC_SET_PASS, binding = CLASSIC_BINDING_UNIFORMS, std140) uniform ClassicBlock {
    ClassicUniforms classic;
};
layout(set = CLASSIC_SET_PASS, binding = CLASSIC_BINDING_SHADOW_MAP) uniform sampler2DShadow shadow_map;
layout(set = FORWARD_SET_MATERIAL, binding = FORWARD_BINDING_BASE_COLOR) uniform sampler2D base_color_texture;
layout(push_constant) uniform ClassicPush { ClassicDrawConstants draw; };

const float PI = 3.14159265358979;

// One comparison at `uvz` moved by `offset` texels: 1 lit, 0 shadowed.
float tap(vec3 uvz, vec2 offset) {
    return texture(shadow_map, vec3(uvz.xy + offset * classic.shadow_texel, uvz.z));
}

float visibility() {
    if (!HAS_SHADOW) {
        return 1.0;
    }
    vec3 uvz = shadow_clip.xyz / shadow_clip.w;
    uvz.xy = uvz.xy * 0.5 + 0.5;
    float sum;
    if (SHADOW_FILTER == SHADOW_FILTER_PCF3X3 || SHADOW_FILTER == SHADOW_FILTER_PCF5X5) {
        const int radius = SHADOW_FILTER == SHADOW_FILTER_PCF3X3 ? 1 : 2;
        sum = 0.0;
        for (int y = -radius; y <= radius; ++y) {
            for (int x = -radius; x <= radius; ++x) {
                sum += tap(uvz, vec2(x, y));
            }
        }
        sum /= float((2 * radius + 1) * (2 * radius + 1));
    } else if (SHADOW_FILTER == SHADOW_FILTER_POISSON16) {
        float angle = 6.28318530718 * interleaved_gradient_noise(gl_FragCoord.xy);
        mat2 rotation = mat2(cos(angle), sin(angle), -sin(angle), cos(angle));
        sum = 0.0;
        for (int i = 0; i < 16; ++i) {
            sum += tap(uvz, rotation * POISSON16[i] * POISSON_RADIUS_TEXELS);
        }
        sum /= 16.0;
    } else {
        sum = tap(uvz, vec2(0.0));
    }
    // Outside the map nothing was rendered to cast.
    bool outside = any(lessThan(uvz, vec3(0.0))) || any(greaterThan(uvz, vec3(1.0)));
    return outside ? 1.0 : sum;
}

void main() {
    vec4 base = draw.base_color_factor;
    if (HAS_TEXTURE) {
        base *= texture(base_color_texture, uv);
    }
    float n_dot_l = max(dot(normalize(normal), classic.to_light.xyz), 0.0);
    vec3 direct = classic.radiance.rgb * (n_dot_l * visibility() / PI);
    out_hdr = vec4(min(base.rgb * (direct + classic.ambient.rgb), vec3(HDR_LIMIT)), 1.0);
}
