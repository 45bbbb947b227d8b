// The surface of a forward draw as both the forward pass and the depth prepass see it: the
// material's textures, the interpolated position, normal, uv and tangent (locations 0–3 of
// forward.vert.glsl and prepass.vert.glsl), and the shading normal.
#ifndef FORWARD_SURFACE_GLSL
#define FORWARD_SURFACE_GLSL

#include "include/forward_interface.glsl"

layout(set = FORWARD_SET_MATERIAL, binding = FORWARD_BINDING_BASE_COLOR) uniform sampler2D base_color_texture;
layout(set = FORWARD_SET_MATERIAL, binding = FORWARD_BINDING_EMISSIVE) uniform sampler2D emissive_texture;
layout(set = FORWARD_SET_MATERIAL, binding = FORWARD_BINDING_NORMAL) uniform sampler2D normal_texture;

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec4 world_tangent;

// The shading normal: the geometric normal (flipped on back faces of double-sided materials),
// bent by the normal map where the material has one.
vec3 shading_normal(vec3 n, vec3 dpdx, vec3 dpdy) {
    if (!HAS_NORMAL_TEXTURE) {
        return n;
    }
    vec3 t, b;
    if (world_tangent.w != 0.0) {
        t = normalize(world_tangent.xyz - n * dot(n, world_tangent.xyz));
        b = cross(n, t) * world_tangent.w;
    } else {
        // No TANGENT attribute: a cotangent frame from screen-space derivatives of position and uv.
        vec2 duv1 = dFdx(uv), duv2 = dFdy(uv);
        vec3 dp2perp = cross(dpdy, n), dp1perp = cross(n, dpdx);
        t = dp2perp * duv1.x + dp1perp * duv2.x;
        b = dp2perp * duv1.y + dp1perp * duv2.y;
        float scale = inversesqrt(max(max(dot(t, t), dot(b, b)), 1e-20));
        t *= scale;
        b *= scale;
    }
    vec3 tangent_normal = texture(normal_texture, uv).xyz * 2.0 - 1.0;
    tangent_normal.xy *= draw.normal_scale;
    return normalize(mat3(t, b, n) * tangent_normal);
}

#endif
