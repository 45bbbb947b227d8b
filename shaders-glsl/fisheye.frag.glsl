#version 460
// Fisheye: a post warp of a wider pinhole frame. For each output pixel, r = its distance from
// the centre in pixels; the mapping's inverse gives the off-axis angle θ (equidistant r = fθ,
// equisolid r = 2f sin(θ/2), stereographic r = 2f tan(θ/2), orthographic r = f sin θ) and the
// azimuth φ is the pixel's; the direction's pinhole coordinates (tan θ cos φ, tan θ sin φ) over
// the source's half-field tangents are where the source is sampled (bilinear). Directions the
// source cannot hold (θ ≥ 90°, or outside the source frame, which the pass caps at 80° off axis)
// are black. CPU twin: src/reference/fisheye.rs (f64).

#include "include/bindings.glsl"
#include "include/post.glsl"

layout(constant_id = FISHEYE_SPEC_MODEL) const uint MODEL = FISHEYE_EQUIDISTANT;

layout(set = POST_SET, binding = POST_BINDING_SOURCE) uniform sampler2D source;
layout(push_constant) uniform FisheyePush { FisheyeConstants fisheye; };

layout(location = 0) out vec4 result;

const float HALF_PI = 1.5707963267948966;

// θ for r/f, or −1 where the model maps no direction.
float angle(float q) {
    if (MODEL == FISHEYE_EQUIDISTANT) {
        return q;
    } else if (MODEL == FISHEYE_EQUISOLID) {
        return q <= 2.0 ? 2.0 * asin(q * 0.5) : -1.0;
    } else if (MODEL == FISHEYE_STEREOGRAPHIC) {
        return 2.0 * atan(q * 0.5);
    }
    return q <= 1.0 ? asin(q) : -1.0;
}

void main() {
    vec2 size = vec2(textureSize(source, 0));
    vec2 d = gl_FragCoord.xy - size * 0.5;
    float r = length(d);
    float theta = angle(r / fisheye.focal_px);
    vec3 color = vec3(0.0);
    if (theta >= 0.0 && theta < HALF_PI) {
        // tan θ · (cos φ, sin φ) = tan θ · d / r (the centre: the axis itself).
        vec2 slope = r > 0.0 ? tan(theta) * d / r : vec2(0.0);
        vec2 ndc = slope / vec2(fisheye.tan_x, fisheye.tan_y);
        if (all(lessThanEqual(abs(ndc), vec2(1.0)))) {
            color = finite_hdr(textureLod(source, ndc * 0.5 + 0.5, 0.0).rgb);
        }
    }
    result = vec4(color, 1.0);
}
