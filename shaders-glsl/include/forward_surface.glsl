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
layout(location = 2) in vec4 uvs; // TEXCOORD_0 in xy, TEXCOORD_1 in zw

layout(set = FORWARD_SET_MATERIAL, binding = FORWARD_BINDING_UV, std140) uniform MaterialUvBlock {
    MaterialUv material_uv;
};

// A texture's coordinates: its TEXCOORD set (row 0's w), through its KHR_texture_transform rows.
vec2 texture_uv(vec4 rows[2]) {
    vec3 uv = vec3(rows[0].w > 0.5 ? uvs.zw : uvs.xy, 1.0);
    return vec2(dot(rows[0].xyz, uv), dot(rows[1].xyz, uv));
}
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
        vec2 normal_uv = texture_uv(material_uv.normal);
        vec2 duv1 = dFdx(normal_uv), duv2 = dFdy(normal_uv);
        vec3 dp2perp = cross(dpdy, n), dp1perp = cross(n, dpdx);
        t = dp2perp * duv1.x + dp1perp * duv2.x;
        b = dp2perp * duv1.y + dp1perp * duv2.y;
        float scale = inversesqrt(max(max(dot(t, t), dot(b, b)), 1e-20));
        t *= scale;
        b *= scale;
    }
    vec3 tangent_normal = texture(normal_texture, texture_uv(material_uv.normal)).xyz * 2.0 - 1.0;
    tangent_normal.xy *= draw.normal_scale;
    return normalize(mat3(t, b, n) * tangent_normal);
}

#endif
