#version 460
// Forward pass, fragment stage: Lambert + normalised Blinn-Phong for every punctual light, or toon
// shading of the key light, plus emission. Output: linear HDR radiance (RGBA16F).

#include "include/forward_interface.glsl"

layout(set = FORWARD_SET_MATERIAL, binding = FORWARD_BINDING_BASE_COLOR) uniform sampler2D base_color_texture;
layout(set = FORWARD_SET_MATERIAL, binding = FORWARD_BINDING_EMISSIVE) uniform sampler2D emissive_texture;
layout(set = FORWARD_SET_MATERIAL, binding = FORWARD_BINDING_NORMAL) uniform sampler2D normal_texture;

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec4 world_tangent;

layout(location = 0) out vec4 hdr_color;

const float PI = 3.14159265358979;
// Specular reflectance at normal incidence of a dielectric (4 %, glTF's metallic-roughness model).
const vec3 DIELECTRIC_F0 = vec3(0.04);
// Roughness is clamped so that the Blinn-Phong exponent stays finite (2/α² − 2 ≤ ~1.6e5).
const float MIN_ROUGHNESS = 0.05;

// The course's toon shader: thresholds on dot(lightDir, normal) and its four shades,
// (1, 0.6, 0.4, 0.2) × the base colour.
float course_toon_shade(float intensity) {
    if (intensity > 0.95) return 1.0;
    if (intensity > 0.5) return 0.6;
    if (intensity > 0.25) return 0.4;
    return 0.2;
}

// N equal bands over [0, 1]: the shades 1/N, 2/N … 1; unlit sides take the darkest band.
float banded_toon_shade(float intensity, int bands) {
    float band = clamp(floor(max(intensity, 0.0) * float(bands)), 0.0, float(bands - 1));
    return (band + 1.0) / float(bands);
}

vec3 shading_normal() {
    vec3 n = normalize(world_normal);
    if ((draw.flags & DRAW_DOUBLE_SIDED) != 0u && !gl_FrontFacing) {
        n = -n;
    }
    if ((draw.flags & DRAW_NORMAL_TEXTURE) == 0u) {
        return n;
    }
    vec3 t, b;
    if (world_tangent.w != 0.0) {
        t = normalize(world_tangent.xyz - n * dot(n, world_tangent.xyz));
        b = cross(n, t) * world_tangent.w;
    } else {
        // No TANGENT attribute: a cotangent frame from screen-space derivatives of position and uv.
        vec3 dp1 = dFdx(world_position), dp2 = dFdy(world_position);
        vec2 duv1 = dFdx(uv), duv2 = dFdy(uv);
        vec3 dp2perp = cross(dp2, n), dp1perp = cross(n, dp1);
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

// Direction towards the light and the light's radiance arriving at `p` (before the cosine).
void light_incidence(GpuLight light, vec3 p, out vec3 to_light, out vec3 incident) {
    if (light.kind == LIGHT_DIRECTIONAL) {
        to_light = -light.direction;
        incident = light.radiance;
        return;
    }
    vec3 d = light.position - p;
    float distance_squared = max(dot(d, d), 1e-8);
    to_light = d * inversesqrt(distance_squared);
    // glTF's recommended range window: smooth to zero at `range`, inverse-square inside it.
    float window = 1.0;
    if (light.range > 0.0) {
        float ratio = distance_squared / (light.range * light.range);
        window = clamp(1.0 - ratio * ratio, 0.0, 1.0);
        window *= window;
    }
    float cone = 1.0;
    if (light.kind == LIGHT_SPOT) {
        float cos_angle = dot(-to_light, light.direction);
        cone = smoothstep(light.outer_cone_cos, light.inner_cone_cos, cos_angle);
    }
    incident = light.radiance * (window * cone / distance_squared);
}

void main() {
    vec4 base = draw.base_color_factor * texture(base_color_texture, uv);
    if ((draw.flags & DRAW_ALPHA_MASK) != 0u && base.a < draw.emissive.w) {
        discard;
    }
    vec3 emission = draw.emissive.rgb * texture(emissive_texture, uv).rgb;
    vec3 n = shading_normal();

    if (frame.toon_bands != TOON_OFF && frame.light_count > 0u) {
        vec3 to_light, incident;
        light_incidence(lights[0], world_position, to_light, incident);
        float intensity = dot(to_light, n);
        if (frame.toon_bands == TOON_COURSE) {
            hdr_color = vec4(course_toon_shade(intensity) * base.rgb + emission, 1.0);
        } else {
            float shade = banded_toon_shade(intensity, frame.toon_bands);
            vec3 lit = shade * base.rgb * lights[0].radiance / PI;
            hdr_color = vec4(lit + frame.ambient_radiance.rgb * base.rgb + emission, 1.0);
        }
        return;
    }

    vec3 v = normalize(frame.camera_position.xyz - world_position);
    vec3 diffuse_albedo = base.rgb * (1.0 - draw.metallic);
    vec3 f0 = mix(DIELECTRIC_F0, base.rgb, draw.metallic);
    float alpha = max(draw.roughness, MIN_ROUGHNESS);
    alpha *= alpha;
    float shininess = 2.0 / (alpha * alpha) - 2.0;
    // (n + 8) / (8π): the Blinn-Phong lobe normalised so that it conserves energy.
    float specular_norm = (shininess + 8.0) / (8.0 * PI);

    vec3 radiance = frame.ambient_radiance.rgb * base.rgb + emission;
    for (uint i = 0u; i < frame.light_count; ++i) {
        vec3 to_light, incident;
        light_incidence(lights[i], world_position, to_light, incident);
        float n_dot_l = dot(n, to_light);
        if (n_dot_l <= 0.0) {
            continue;
        }
        vec3 h = normalize(to_light + v);
        vec3 specular = f0 * specular_norm * pow(max(dot(n, h), 0.0), shininess);
        radiance += (diffuse_albedo / PI + specular) * incident * n_dot_l;
    }
    hdr_color = vec4(radiance, 1.0);
}
