#version 460
// Screen-space ambient occlusion from the depth prepass's depth and view-space normals, one of
// three estimators per pipeline (METHOD), each with SAMPLES depth taps per pixel:
// - SSAO_CRYSIS (Mittring 2007, "Finding Next Gen: CryEngine 2"): points in a sphere of radius R
//   around the surface point, depth only; a point behind the stored depth is occluded. Half of
//   the sphere is under any surface, so an open flat wall comes out at ½: the method's grey.
// - SSAO_HEMISPHERE (the tutorial method): points in the hemisphere around the normal, their
//   distances growing quadratically from R/10 to R (more near the point), each occluded when
//   the stored surface is in front of it by more than `bias`, weighed by a range check that
//   fades occluders more than R in depth away.
// - SSAO_HORIZON (GTAO, Jimenez et al. 2016, "Practical Realtime Strategies for Accurate
//   Indirect Occlusion"): in a few slices through the view direction, the highest horizon on
//   each side within R, then the cosine-weighted visible arc between the two horizons,
//   integrated in closed form (their eq. 10) with the normal projected into the slice. Averaged
//   over slices this is the ray-traced AO's integral (1/π)∫V cos dω for a height field.
// Rotation noise (NOISE): a 4×4 Bayer ordering of 16 rotations (kernel rotation about the normal
// or the view axis, slice angle, step jitter), so a 4×4 blur sees every rotation once; without
// it every pixel uses the same kernel and the error bands.
// Output (RG16F): (ambient visibility 1 = open, unclamped above 1 for the horizon estimator; view depth), at full or half resolution (HALF:
// texel i is full pixel 2i). CPU truth: src/reference/ao.rs.

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

layout(constant_id = SSAO_SPEC_METHOD) const uint METHOD = SSAO_HORIZON;
layout(constant_id = SSAO_SPEC_SAMPLES) const uint SAMPLES = 16u;
layout(constant_id = SSAO_SPEC_NOISE) const bool NOISE = true;
layout(constant_id = SSAO_SPEC_HALF) const bool HALF = false;

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D depth_texture;
layout(set = POST_SET, binding = POST_BINDING_SECOND) uniform sampler2D normal_texture;
layout(push_constant) uniform SsaoPush { SsaoConstants ssao; };

layout(location = 0) out vec4 result;

const float PI = 3.14159265358979;
// The golden ratio's fractional part: (i + ½) φ mod 1 spreads any count of values evenly.
const float GOLDEN = 0.61803398875;
// The horizon method: depth taps per side of a slice (the rest of SAMPLES makes slices).
// (Ternaries: max() is not a specialization-constant operation.)
const uint HORIZON_STEPS = SAMPLES >= 8u ? 4u : (SAMPLES >= 2u ? SAMPLES / 2u : 1u);
const uint HORIZON_SLICES = SAMPLES >= 2u * HORIZON_STEPS ? SAMPLES / (2u * HORIZON_STEPS) : 1u;
// A horizon sample's weight falls from 1 to 0 over the last quarter of R (XeGTAO's falloff), so
// an occluder that crosses R does not pop.
const float HORIZON_FALLOFF = 0.25;

// View-space position of the surface at full-resolution `pixel` (its centre) from reversed-Z
// `depth`, through the inverse projection. Clip y is up, pixel rows go down.
vec3 view_position(vec2 pixel_centre, float depth) {
    vec2 ndc = vec2(pixel_centre.x / frame.extent.x * 2.0 - 1.0, 1.0 - pixel_centre.y / frame.extent.y * 2.0);
    vec4 v = frame.view_from_clip * vec4(ndc, depth, 1.0);
    return v.xyz / v.w;
}

// Full-resolution pixel coordinates of a view-space point.
vec2 pixel_of(vec3 view) {
    vec4 clip = frame.clip_from_view * vec4(view, 1.0);
    vec2 ndc = clip.xy / clip.w;
    return vec2(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * frame.extent;
}

bool inside(vec2 pixel) {
    return all(greaterThanEqual(pixel, vec2(0.0))) && all(lessThan(pixel, frame.extent));
}

// The stored surface under `pixel`: its view position, or false where nothing is drawn.
bool stored_surface(vec2 pixel, out vec3 position) {
    ivec2 texel = ivec2(pixel);
    float depth = texelFetch(depth_texture, texel, 0).r;
    position = view_position(vec2(texel) + 0.5, depth);
    return depth > 0.0;
}

// Van der Corput's radical inverse in base 2: the second coordinate of a Hammersley set.
float radical_inverse(uint i) {
    return float(bitfieldReverse(i)) * 2.3283064365386963e-10;
}

// The 4×4 Bayer matrix's entry at `pixel` (0…15): every 4×4 window holds each value once.
uint bayer4(uvec2 pixel) {
    uint x = pixel.x & 3u, y = pixel.y & 3u, v = x ^ y;
    return ((v & 1u) << 3u) | ((y & 1u) << 2u) | (v & 2u) | ((y & 2u) >> 1u);
}

// Kernel point i of SAMPLES in the unit sphere (crysis): a Fibonacci sphere direction at a
// distance from R/10 to R growing quadratically with a golden-ratio sequence.
vec3 sphere_point(uint i, float rotation) {
    float z = 1.0 - 2.0 * (float(i) + 0.5) / float(SAMPLES);
    float r = sqrt(max(1.0 - z * z, 0.0));
    float phi = 2.0 * PI * (float(i) * GOLDEN + rotation);
    float t = fract((float(i) + 0.5) * GOLDEN * GOLDEN);
    return vec3(r * cos(phi), r * sin(phi), z) * mix(0.1, 1.0, t * t);
}

// Kernel point i of SAMPLES in the unit hemisphere around +z (hemisphere): Hammersley points
// lifted cosine-distributed (Malley's method), distances as the sphere's.
vec3 hemisphere_point(uint i, float rotation) {
    float u = (float(i) + 0.5) / float(SAMPLES);
    float phi = 2.0 * PI * (radical_inverse(i) + rotation);
    float r = sqrt(u);
    float t = fract((float(i) + 0.5) * GOLDEN);
    return vec3(r * cos(phi), r * sin(phi), sqrt(max(1.0 - u, 0.0))) * mix(0.1, 1.0, t * t);
}

float crysis(vec3 p, float rotation) {
    float occluded = 0.0;
    for (uint i = 0u; i < SAMPLES; ++i) {
        vec3 s = p + sphere_point(i, rotation) * ssao.radius;
        vec2 q = pixel_of(s);
        vec3 stored;
        if (!inside(q) || !stored_surface(q, stored)) {
            continue;
        }
        float range = smoothstep(0.0, 1.0, ssao.radius / abs(p.z - stored.z));
        occluded += (stored.z >= s.z + ssao.bias ? 1.0 : 0.0) * range;
    }
    return 1.0 - occluded / float(SAMPLES);
}

// The view depth a surface can change by within half a pixel's diagonal around the centre
// where its depth was stored: a tap that projects into a pixel compares against the depth at
// that pixel's centre, and on a surface seen at angle θ from its normal that is up to
// 0.71 · (pixel footprint) · tan θ nearer than the surface under the tap. Added to the bias, it
// keeps a plane seen at a grazing angle from occluding itself (tan θ capped at MAX_SLOPE).
const float MAX_SLOPE = 16.0;
float texel_slack(vec3 p, vec3 n) {
    bool orthographic = frame.camera_position.w == 0.0;
    vec3 v = orthographic ? vec3(0.0, 0.0, 1.0) : normalize(-p);
    float footprint = (orthographic ? 1.0 : -p.z) / (frame.clip_from_view[1][1] * 0.5 * frame.extent.y);
    float c = clamp(abs(dot(n, v)), 1.0 / MAX_SLOPE, 1.0);
    float tangent = min(sqrt(1.0 - c * c) / c, MAX_SLOPE);
    return min(0.71 * footprint * tangent, 0.1 * ssao.radius);
}

float hemisphere(vec3 p, vec3 n, float rotation) {
    // A tangent frame around n (Duff et al. 2017); the kernel's rotation is in its points.
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 t = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 bt = vec3(b, s + n.y * n.y * a, -n.y);
    mat3 frame_of_n = mat3(t, bt, n);
    float bias = ssao.bias + texel_slack(p, n);
    float occluded = 0.0;
    for (uint i = 0u; i < SAMPLES; ++i) {
        vec3 sample_point = p + frame_of_n * hemisphere_point(i, rotation) * ssao.radius;
        vec2 q = pixel_of(sample_point);
        vec3 stored;
        if (!inside(q) || !stored_surface(q, stored)) {
            continue;
        }
        float range = smoothstep(0.0, 1.0, ssao.radius / abs(p.z - stored.z));
        occluded += (stored.z >= sample_point.z + bias ? 1.0 : 0.0) * range;
    }
    return 1.0 - occluded / float(SAMPLES);
}

float horizon(vec3 p, vec3 n, vec2 pixel, float rotation, float jitter) {
    bool orthographic = frame.camera_position.w == 0.0;
    vec3 v = orthographic ? vec3(0.0, 0.0, 1.0) : normalize(-p);
    // Pixels per view unit at the point's depth (square pixels: the vertical scale serves both).
    float pixels_per_unit = frame.clip_from_view[1][1] * 0.5 * frame.extent.y / (orthographic ? 1.0 : -p.z);
    float radius_px = ssao.radius * pixels_per_unit;
    if (radius_px < 1.0) {
        return 1.0; // R under a pixel: nothing to find
    }
    float visibility = 0.0;
    for (uint slice = 0u; slice < HORIZON_SLICES; ++slice) {
        float phi = PI * (float(slice) + rotation) / float(HORIZON_SLICES);
        vec2 direction = vec2(cos(phi), sin(phi));                 // screen, y down
        vec3 direction_view = vec3(direction.x, -direction.y, 0.0); // view, y up
        vec3 ortho = normalize(direction_view - dot(direction_view, v) * v);
        vec3 axis = cross(ortho, v);
        vec3 projected = n - axis * dot(n, axis);
        float projected_length = length(projected);
        if (projected_length < 1e-4) {
            visibility += 1.0; // the normal is the slice's axis: no arc to close
            continue;
        }
        float cos_n = clamp(dot(projected, v) / projected_length, -1.0, 1.0);
        float side_sign = dot(ortho, projected) >= 0.0 ? 1.0 : -1.0;
        float gamma = side_sign * acos(cos_n);
        float sin_n = side_sign * sqrt(1.0 - cos_n * cos_n);
        // Horizon cosines on the +direction and −direction sides, starting at the tangent plane:
        // cos(γ ± π/2) = ∓sin γ.
        float low_plus = -sin_n, low_minus = sin_n;
        float h_plus = low_plus, h_minus = low_minus;
        for (uint j = 0u; j < HORIZON_STEPS; ++j) {
            float t = (float(j) + jitter) / float(HORIZON_STEPS);
            float offset = mix(1.0, radius_px, t);
            for (int side = 0; side < 2; ++side) {
                vec2 q = pixel + (side == 0 ? direction : -direction) * offset;
                vec3 stored;
                if (!inside(q) || !stored_surface(q, stored)) {
                    continue;
                }
                vec3 d = stored - p;
                float distance = length(d);
                // Clamped: rounding can put the cosine a hair past ±1, where acos is undefined.
                float c = clamp(dot(d, v) / max(distance, 1e-6), -1.0, 1.0);
                float weight = clamp(((1.0 + HORIZON_FALLOFF) * ssao.radius - distance) / (HORIZON_FALLOFF * ssao.radius), 0.0, 1.0);
                if (side == 0) {
                    h_plus = max(h_plus, mix(low_plus, c, weight));
                } else {
                    h_minus = max(h_minus, mix(low_minus, c, weight));
                }
            }
        }
        // The horizons as angles from v (+direction side positive), kept within ±π/2 of the
        // normal, then the cosine-weighted arc between them (Jimenez et al., eq. 10).
        float h1 = gamma + clamp(acos(h_plus) - gamma, -0.5 * PI, 0.5 * PI);
        float h0 = gamma + clamp(-acos(h_minus) - gamma, -0.5 * PI, 0.5 * PI);
        float arc0 = cos_n + 2.0 * h0 * sin_n - cos(2.0 * h0 - gamma);
        float arc1 = cos_n + 2.0 * h1 * sin_n - cos(2.0 * h1 - gamma);
        visibility += projected_length * 0.25 * (arc0 + arc1);
    }
    // Not clamped at 1: one slice's value ranges over [0, 1.6] for an open tilted surface and
    // only the average over directions is 1 (Jimenez et al.'s integral), so a clamp here would
    // darken what the 4×4 blur's sixteen directions average. The blur (or, without one, the
    // forward pass) clamps.
    return max(visibility / float(HORIZON_SLICES), 0.0);
}

void main() {
    ivec2 out_pixel = ivec2(gl_FragCoord.xy);
    ivec2 texel = HALF ? out_pixel * 2 : out_pixel;
    vec2 pixel = vec2(texel) + 0.5;
    float depth = texelFetch(depth_texture, texel, 0).r;
    if (depth <= 0.0) {
        result = vec4(1.0, SSAO_BACKGROUND_DEPTH, 0.0, 1.0); // nothing drawn
        return;
    }
    vec3 p = view_position(pixel, depth);
    vec3 n = normalize(texelFetch(normal_texture, texel, 0).xyz * 2.0 - 1.0);
    float index = NOISE ? float(bayer4(uvec2(out_pixel))) : 0.0;
    float rotation = (index + 0.5) / 16.0;
    float jitter = fract((index + 0.5) * GOLDEN);
    float ao;
    if (METHOD == SSAO_CRYSIS) {
        ao = crysis(p, rotation);
    } else if (METHOD == SSAO_HEMISPHERE) {
        ao = hemisphere(p, n, rotation);
    } else {
        ao = horizon(p, n, pixel, rotation, jitter);
    }
    result = vec4(ao, -p.z, 0.0, 1.0);
}
