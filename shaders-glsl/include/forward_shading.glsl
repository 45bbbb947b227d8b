// Forward shading: Lambert + normalised Blinn-Phong for every punctual light, or toon shading of
// the key light, the casters' shadow maps, and emission. Every branch on a setting is on a
// specialization constant (include/forward_interface.glsl), so a pipeline holds only the code its
// scene and settings use.
#ifndef FORWARD_SHADING_GLSL
#define FORWARD_SHADING_GLSL

#include "include/forward_surface.glsl"
#include "include/shadow_filter.glsl"

layout(location = FORWARD_LOCATION_SHADOW_CLIP) in vec4 key_shadow_clip;
layout(location = FORWARD_LOCATION_SHADOW_NORMAL) in vec3 key_shadow_normal;
// The geometric normal over the interpolated world normal: ±1 / its length (set by shade()).
float geometric_normal_scale;
#ifdef FORWARD_VELOCITY
layout(location = FORWARD_LOCATION_CURRENT_CLIP) in vec4 current_clip;
layout(location = FORWARD_LOCATION_PREVIOUS_CLIP) in vec4 previous_clip;
#endif

const float PI = 3.14159265358979;
// Specular reflectance at normal incidence of a dielectric (4 %, glTF's metallic-roughness model).
const vec3 DIELECTRIC_F0 = vec3(0.04);
// The half-resolution AO upsample's depth tolerance: a texel 1 % of the depth away weighs half
// as much as one at the same depth (weights 1 / (ε + |Δz| / z)).
const float AO_UPSAMPLE_EPSILON = 0.01;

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

// Direction towards the light and the light's radiance arriving at `p` (before the cosine).
void light_incidence(GpuLight light, vec3 p, out vec3 to_light, out vec3 incident) {
    if (!LOCAL_LIGHTS || light.kind == LIGHT_DIRECTIONAL) {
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
    if (SPOT_LIGHTS && light.kind == LIGHT_SPOT) {
        float cos_angle = dot(-to_light, light.direction);
        cone = smoothstep(light.outer_cone_cos, light.inner_cone_cos, cos_angle);
    }
    incident = light.radiance * (window * cone / distance_squared);
}

// The caster that serves light `i`, −1 when it casts none (a constant once the light loop is
// unrolled: CASTER_LIGHTS is one).
int caster_of_light(uint i) {
    for (uint c = 0u; c < uint(MAX_SHADOW_CASTERS); ++c) {
        if (caster_exists(c) && ((CASTER_LIGHTS >> (8u * c)) & 0xffu) == i) {
            return int(c);
        }
    }
    return -1;
}

// Where the fragment looks up one shadow map: (u, v, depth), whether that is outside the map, and
// the receiver plane's depth slope per unit of uv.
struct ShadowLookup {
    vec3 uvz;
    bool outside;
    vec2 depth_slope;
    // Point lights: the face's tile of the atlas (uv min, max, half a texel in), which the filter
    // taps stay in, and one texel in uv.
    vec4 tile;
    vec2 texel;
};

bool is_point_caster(int c) {
    return (POINT_CASTERS & (1u << uint(c))) != 0u;
}

// A point light's lookup: the cube face of the direction from the light (the major axis of
// d = p − light, faces and (s, t) as src/scene/shadow.rs CUBE_FACES), the face's standard depth
// far/(far − near) · (1 − near/w) for w = d's major component, and its tile of the 3 × 2 atlas.
ShadowLookup cube_lookup(int c, vec3 geometric_normal) {
    ShadowLookup lookup;
    ShadowCaster caster = forward.casters[c];
    GpuLight light = lights[(CASTER_LIGHTS >> (8u * uint(c))) & 0xffu];
    vec3 d = world_position - light.position;
    if (NORMAL_OFFSET) {
        // As for the other casters: K texels × sin θ, a texel 2w / face size wide at w.
        float n_dot_l = clamp(dot(geometric_normal, normalize(-d)), 0.0, 1.0);
        float w = max(max(abs(d.x), abs(d.y)), abs(d.z));
        float texels = forward.shadow_normal_offset * sqrt(1.0 - n_dot_l * n_dot_l);
        d += geometric_normal * (texels * caster.texel_scale * w);
    }
    vec3 a = abs(d);
    float w, face;
    vec2 st;
    if (a.x >= a.y && a.x >= a.z) {
        w = a.x;
        face = d.x > 0.0 ? 0.0 : 1.0;
        st = vec2(d.x > 0.0 ? -d.z : d.z, -d.y);
    } else if (a.y >= a.z) {
        w = a.y;
        face = d.y > 0.0 ? 2.0 : 3.0;
        st = vec2(d.x, d.y > 0.0 ? d.z : -d.z);
    } else {
        w = a.z;
        face = d.z > 0.0 ? 4.0 : 5.0;
        st = vec2(d.z > 0.0 ? d.x : -d.x, -d.y);
    }
    w = max(w, 1e-20);
    float n = caster.cube_near, f = caster.cube_far;
    vec2 tile = vec2(mod(face, 3.0), floor(face / 3.0));
    vec2 atlas = vec2(3.0, 2.0);
    lookup.texel = 1.0 / vec2(textureSize(shadow_maps[c], 0));
    lookup.uvz = vec3((tile + (st / w) * 0.5 + 0.5) / atlas, f / (f - n) * (1.0 - n / w));
    lookup.tile = vec4(tile / atlas + 0.5 * lookup.texel, (tile + 1.0) / atlas - 0.5 * lookup.texel);
    // Nearer than the near plane or past the far one: nothing was rendered there to cast.
    lookup.outside = w <= n || lookup.uvz.z > 1.0;
    lookup.depth_slope = vec2(0.0);
    return lookup;
}

// The change of (u, v, depth) for a world-space step `dp` from the point whose light clip
// position is `clip`: the derivative of the perspective divide (w is constant for orthographic
// lights, where this is the matrix itself).
vec3 uvz_step(mat4 shadow_from_world, vec4 clip, vec3 dp) {
    vec4 step_clip = shadow_from_world * vec4(dp, 0.0);
    vec3 ndc = (step_clip.xyz * clip.w - clip.xyz * step_clip.w) / (clip.w * clip.w);
    return vec3(ndc.xy * 0.5, ndc.z);
}

// The lookup of caster `c` for this fragment: its light clip position interpolated from the
// vertices (orthographic casters) or from the fragment's world position (spot lights).
ShadowLookup shadow_lookup(int c, vec3 geometric_normal, vec3 dpdx, vec3 dpdy) {
    if (is_point_caster(c)) {
        return cube_lookup(c, geometric_normal);
    }
    ShadowLookup lookup;
    lookup.tile = vec4(0.0, 0.0, 1.0, 1.0);
    lookup.texel = vec2(forward.shadow_texel);
    ShadowCaster caster = forward.casters[c];
    bool perspective = (PERSPECTIVE_CASTERS & (1u << uint(c))) != 0u;
    // Only the key light (caster 0) is orthographic: its clip position is interpolated.
    vec4 clip = perspective ? caster.shadow_from_world * vec4(world_position, 1.0) : key_shadow_clip;
    if (NORMAL_OFFSET) {
        // Normal offset: move the lookup point off the surface by K texels × sin θ (θ between
        // the geometric normal and the light), which fights acne without moving the depth
        // comparison. The error it answers, the map's texel footprint along the surface, grows
        // with sin θ: nothing on a face the light hits square on (where an offset only shifts
        // contact shadows and makes leaks), K texels at the terminator (where a low-poly mesh's
        // facets shadow its lit side). A spot light's texels grow with the distance (w).
        float texels_to_world = caster.texel_scale * (perspective ? max(clip.w, 0.0) : 1.0);
        GpuLight light = lights[(CASTER_LIGHTS >> (8u * uint(c))) & 0xffu];
        vec3 to_light = perspective ? normalize(light.position - world_position) : -light.direction;
        float n_dot_l = clamp(dot(geometric_normal, to_light), 0.0, 1.0);
        float scale = sqrt(1.0 - n_dot_l * n_dot_l);
        float offset_length = forward.shadow_normal_offset * texels_to_world * scale;
        if (perspective) {
            clip += caster.shadow_from_world * vec4(geometric_normal * offset_length, 0.0);
        } else {
            // The key light: its matrix times the normal came interpolated from the vertices.
            clip.xyz += key_shadow_normal * (geometric_normal_scale * offset_length);
        }
    }
    bool behind = perspective && clip.w <= 0.0;
    vec3 ndc = perspective ? clip.xyz / (behind ? 1.0 : clip.w) : clip.xyz;
    lookup.uvz = vec3(ndc.xy * 0.5 + 0.5, ndc.z);
    lookup.outside = behind || any(lessThan(lookup.uvz, vec3(0.0))) || any(greaterThan(lookup.uvz, vec3(1.0)));
    lookup.depth_slope = vec2(0.0);
    if (RECEIVER_PLANE) {
        // Receiver plane depth bias (Isidoro 2006): the plane's depth as a function of uv. The
        // screen-space steps of (u, v, z) follow from the position's (the chain rule), so no
        // derivative is taken here, after the alpha test; J⁻ᵀ (dz/dx, dz/dy) is dz per uv step.
        vec3 dx = uvz_step(caster.shadow_from_world, clip, dpdx);
        vec3 dy = uvz_step(caster.shadow_from_world, clip, dpdy);
        mat2 uv_jacobian = mat2(dx.xy, dy.xy);
        float det = determinant(uv_jacobian);
        lookup.depth_slope = abs(det) > 1e-20 ? inverse(transpose(uv_jacobian)) * vec2(dx.z, dy.z) : vec2(0.0);
    }
    return lookup;
}

float shadow_tap(int caster, ShadowLookup lookup, vec2 offset_texels) {
    vec2 offset = offset_texels * lookup.texel;
    float depth = lookup.uvz.z;
    if (RECEIVER_PLANE) {
        depth += dot(lookup.depth_slope, offset);
    }
    vec2 at = lookup.uvz.xy + offset;
    if (is_point_caster(caster)) {
        // A tap past the face's edge would read the neighbouring face of the atlas.
        at = clamp(at, lookup.tile.xy, lookup.tile.zw);
    }
    // The comparison sampler returns 1 where depth ≤ the stored occluder depth: lit.
    return texture(shadow_maps[caster], vec3(at, depth));
}

// Fraction of light reaching the fragment through caster `caster`'s map (1 outside the map:
// nothing was rendered there to cast).
float shadow_visibility(int caster, ShadowLookup lookup) {
    float visibility;
    if (SHADOW_FILTER == SHADOW_FILTER_PCF3X3 || SHADOW_FILTER == SHADOW_FILTER_PCF5X5) {
        const int radius = SHADOW_FILTER == SHADOW_FILTER_PCF3X3 ? 1 : 2;
        float sum = 0.0;
        for (int y = -radius; y <= radius; ++y) {
            for (int x = -radius; x <= radius; ++x) {
                sum += shadow_tap(caster, lookup, vec2(x, y));
            }
        }
        visibility = sum / float((2 * radius + 1) * (2 * radius + 1));
    } else if (SHADOW_FILTER == SHADOW_FILTER_POISSON16) {
        float angle = 6.28318530718 * interleaved_gradient_noise(gl_FragCoord.xy);
        mat2 rotation = mat2(cos(angle), sin(angle), -sin(angle), cos(angle));
        float sum = 0.0;
        for (int i = 0; i < 16; ++i) {
            sum += shadow_tap(caster, lookup, rotation * POISSON16[i] * POISSON_RADIUS_TEXELS);
        }
        visibility = sum / 16.0;
    } else {
        visibility = shadow_tap(caster, lookup, vec2(0.0));
    }
    return lookup.outside ? 1.0 : visibility;
}

// The ambient term's visibility at this fragment, from the SSAO passes (1 without them). Full
// resolution: this pixel's texel. Half resolution: the four half-resolution texels around the
// pixel's centre, bilinear weights times a depth similarity (a joint bilateral upsample, Kopf
// et al. 2007), so a foreground edge does not take the background's occlusion or the reverse.
float ambient_visibility() {
    // A blended surface is not in the prepass: the AO under it is what lies behind it.
    if (AO_SOURCE == AO_OFF || IS_BLENDED) {
        return 1.0;
    }
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    if (AO_SOURCE == AO_FULL) {
        // Clamped: without a blur the horizon estimator's per-pixel value can exceed 1.
        return clamp(texelFetch(ambient_occlusion_texture, pixel, 0).r, 0.0, 1.0);
    }
    float depth = -(frame.view_from_world * vec4(world_position, 1.0)).z;
    // Half-resolution texel i is full pixel 2i (ssao.frag.glsl): in texel units the pixel
    // centre p + ½ is at p / 2, on texel p / 2 for even p and halfway to the next for odd p.
    // CPU twin: ssao::AoImage::at_frame.
    vec2 at = (gl_FragCoord.xy - 0.5) * 0.5;
    ivec2 base = ivec2(floor(at));
    vec2 f = at - vec2(base);
    ivec2 last = textureSize(ambient_occlusion_texture, 0) - 1;
    float sum = 0.0, weights = 0.0;
    for (int i = 0; i < 4; ++i) {
        ivec2 offset = ivec2(i & 1, i >> 1);
        vec2 texel = texelFetch(ambient_occlusion_texture, clamp(base + offset, ivec2(0), last), 0).rg;
        vec2 axis = mix(1.0 - f, f, vec2(offset));
        float similarity = 1.0 / (AO_UPSAMPLE_EPSILON + abs(texel.g - depth) / max(depth, 1e-6));
        float w = axis.x * axis.y * similarity;
        sum += w * texel.r;
        weights += w;
    }
    return clamp(sum / weights, 0.0, 1.0);
}

// One fragment's shading: HDR radiance, the key light's shadow visibility, the shading normal,
// and the key light's contribution before visibility (radiance is linear in visibility, so an
// analysis can swap in another visibility: radiance + (v' − v) · key_direct).
struct Shaded {
    vec3 radiance;
    float alpha;            // the base colour's alpha (blended materials' coverage)
    float visibility;
    vec3 normal;
    vec3 key_direct;
};

Shaded shade() {
    Shaded result;
    geometric_normal_scale = inversesqrt(dot(world_normal, world_normal));
    if (IS_DOUBLE_SIDED && !gl_FrontFacing) {
        geometric_normal_scale = -geometric_normal_scale;
    }
    vec3 geometric_normal = world_normal * geometric_normal_scale;
    // Everything that takes derivatives (explicitly, or implicitly in texture()) comes first,
    // before the alpha test's discard.
    bool needs_steps = RECEIVER_PLANE || HAS_NORMAL_TEXTURE;
    vec3 dpdx = needs_steps ? dFdx(world_position) : vec3(0.0);
    vec3 dpdy = needs_steps ? dFdy(world_position) : vec3(0.0);
    vec3 n = shading_normal(geometric_normal, dpdx, dpdy);
    vec4 base = draw.base_color_factor;
    if (HAS_BASE_COLOR_TEXTURE) {
        base *= texture(base_color_texture, texture_uv(material_uv.base_color));
    }
    vec3 emission = draw.emissive.rgb;
    if (HAS_EMISSIVE_TEXTURE) {
        emission *= texture(emissive_texture, texture_uv(material_uv.emissive)).rgb;
    }
    if (HAS_ALPHA_MASK && base.a < draw.emissive.w) {
        discard;
    }
    result.normal = n;
    result.alpha = base.a;
    result.visibility = 1.0;
    result.key_direct = vec3(0.0);

    if (TOON != TOON_OFF) {
        vec3 to_light, incident;
        light_incidence(lights[0], world_position, to_light, incident);
        int c = caster_of_light(0u);
        if (c >= 0) {
            result.visibility = shadow_visibility(c, shadow_lookup(c, geometric_normal, dpdx, dpdy));
        }
        float intensity = dot(to_light, n) * result.visibility;
        if (TOON == TOON_COURSE) {
            result.radiance = course_toon_shade(intensity) * base.rgb + emission;
        } else {
            float shade = banded_toon_shade(intensity, TOON);
            vec3 lit = shade * base.rgb * lights[0].radiance / PI;
            result.radiance = lit + forward.ambient_radiance.rgb * base.rgb * ambient_visibility() + emission;
        }
        return result;
    }

    // Towards the eye: from the point to the camera, or the camera's one direction for an
    // orthographic view (camera_position.w = 0).
    // One normalize for both (w is 0 or 1): a select of two would compute both on every lane.
    vec3 v = normalize(frame.camera_position.xyz - world_position * frame.camera_position.w);
    vec3 diffuse_albedo = base.rgb * (1.0 - draw.metallic);
    vec3 f0 = mix(DIELECTRIC_F0, base.rgb, draw.metallic);
    // The exponent comes per draw (DrawConstants.shininess), not from a division per fragment.
    float shininess = draw.shininess;
    // (n + 8) / (8π): the Blinn-Phong lobe normalised so that it conserves energy.
    float specular_norm = (shininess + 8.0) / (8.0 * PI);

    vec3 radiance = forward.ambient_radiance.rgb * base.rgb * ambient_visibility() + emission;
    for (uint i = 0u; i < LIGHT_COUNT; ++i) {
        vec3 to_light, incident;
        light_incidence(lights[i], world_position, to_light, incident);
        // Lit sides only; max() instead of a branch, which lanes would take both ways anyway.
        float n_dot_l = max(dot(n, to_light), 0.0);
        vec3 h = normalize(to_light + v);
        vec3 specular = f0 * specular_norm * pow(max(dot(n, h), 0.0), shininess);
        vec3 contribution = n_dot_l > 0.0 ? (diffuse_albedo / PI + specular) * incident * n_dot_l : vec3(0.0);
        float visibility = 1.0;
        int c = caster_of_light(i);
        if (c >= 0) {
            visibility = shadow_visibility(c, shadow_lookup(c, geometric_normal, dpdx, dpdy));
        }
        if (i == 0u) {
            result.key_direct = contribution;
            result.visibility = visibility;
        }
        radiance += contribution * visibility;
    }
    result.radiance = radiance;
    return result;
}

#endif
