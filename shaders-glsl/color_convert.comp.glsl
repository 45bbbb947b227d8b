#version 460
// Colour conversion (compute): one triple per invocation, `from` → XYZ → `to`, with the same
// direct shortcuts as `color::convert` on the CPU. Used by `avance color convert --gpu`, the
// GPU-vs-CPU tests and the colour report.

#include "include/bindings.glsl"
#include "include/cam02.glsl"
#include "include/gpu_types.glsl"

// 64 invocations: a multiple of common subgroup sizes (lavapipe 8, NVIDIA 32, AMD 64).
layout(local_size_x = 64) in;

layout(set = COLOR_SET, binding = COLOR_BINDING_INPUT, std430) readonly buffer InputBlock { vec4 values_in[]; };
layout(set = COLOR_SET, binding = COLOR_BINDING_OUTPUT, std430) writeonly buffer OutputBlock { vec4 values_out[]; };
layout(push_constant) uniform ColorPush { ColorConvertConstants params; };

Cam02Viewing viewing() {
    Cam02Viewing v;
    v.white = params.white.xyz * params.white.w;
    v.adapting_luminance = params.viewing.x;
    v.background = params.viewing.y;
    v.f = params.viewing.z;
    v.c = params.viewing.w;
    v.n_c = params.n_c;
    return v;
}

vec3 to_xyz(uint space, vec3 v) {
    vec3 white = params.white.xyz;
    switch (space) {
    case COLOR_SPACE_LINEAR_SRGB: return linear_srgb_to_xyz(v, white.y);
    case COLOR_SPACE_SRGB: return linear_srgb_to_xyz(srgb_decode(v), white.y);
    case COLOR_SPACE_HSV: return linear_srgb_to_xyz(srgb_decode(hsv_to_srgb(v)), white.y);
    case COLOR_SPACE_XYY: return xyy_to_xyz(v);
    case COLOR_SPACE_LAB: return lab_to_xyz(v, white);
    case COLOR_SPACE_LUV: return luv_to_xyz(v, white);
    case COLOR_SPACE_LCHAB: return lab_to_xyz(from_lch(v), white);
    case COLOR_SPACE_LCHUV: return luv_to_xyz(from_lch(v), white);
    case COLOR_SPACE_CAM02_JCH: return cam02_inverse_jch(v, viewing()) / params.white.w;
    default: return v; // COLOR_SPACE_XYZ
    }
}

vec3 from_xyz(uint space, vec3 xyz) {
    vec3 white = params.white.xyz;
    switch (space) {
    case COLOR_SPACE_LINEAR_SRGB: return xyz_to_linear_srgb(xyz, white.y);
    case COLOR_SPACE_SRGB: return srgb_encode(xyz_to_linear_srgb(xyz, white.y));
    case COLOR_SPACE_HSV: return srgb_to_hsv(srgb_encode(xyz_to_linear_srgb(xyz, white.y)));
    case COLOR_SPACE_XYY: return xyz_to_xyy(xyz, white);
    case COLOR_SPACE_LAB: return xyz_to_lab(xyz, white);
    case COLOR_SPACE_LUV: return xyz_to_luv(xyz, white);
    case COLOR_SPACE_LCHAB: return to_lch(xyz_to_lab(xyz, white));
    case COLOR_SPACE_LCHUV: return to_lch(xyz_to_luv(xyz, white));
    case COLOR_SPACE_CAM02_JCH: return cam02_forward_jch(xyz * params.white.w, viewing());
    default: return xyz;
    }
}

vec3 convert(uint from_space, uint to_space, vec3 v) {
    if (from_space == to_space) return v;
    if (from_space == COLOR_SPACE_SRGB && to_space == COLOR_SPACE_HSV) return srgb_to_hsv(v);
    if (from_space == COLOR_SPACE_HSV && to_space == COLOR_SPACE_SRGB) return hsv_to_srgb(v);
    if (from_space == COLOR_SPACE_LINEAR_SRGB && to_space == COLOR_SPACE_SRGB) return srgb_encode(v);
    if (from_space == COLOR_SPACE_SRGB && to_space == COLOR_SPACE_LINEAR_SRGB) return srgb_decode(v);
    if ((from_space == COLOR_SPACE_LAB && to_space == COLOR_SPACE_LCHAB) ||
        (from_space == COLOR_SPACE_LUV && to_space == COLOR_SPACE_LCHUV)) return to_lch(v);
    if ((from_space == COLOR_SPACE_LCHAB && to_space == COLOR_SPACE_LAB) ||
        (from_space == COLOR_SPACE_LCHUV && to_space == COLOR_SPACE_LUV)) return from_lch(v);
    return from_xyz(to_space, to_xyz(from_space, v));
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= params.count) {
        return;
    }
    values_out[i] = vec4(convert(params.from_space, params.to_space, values_in[i].xyz), 0.0);
}
