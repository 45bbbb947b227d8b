// Resources, specialization constants and the vertex → fragment interface of the forward pass.
//
// What is fixed for a pipeline is a specialization constant, not a uniform: the scene's lights,
// which of them cast, the shadow filter, receiver-plane bias, toon mode, debug view, the outputs
// later passes read, and per draw variant what its material uses. The driver folds them, so code
// behind a disabled feature is compiled out; on llvmpipe a runtime branch costs both sides.
#ifndef FORWARD_INTERFACE_GLSL
#define FORWARD_INTERFACE_GLSL

#include "include/bindings.glsl"
#include "include/gpu_types.glsl"

// The scene's lights: how many, whether any is a point or spot light, whether any is a spot.
layout(constant_id = FORWARD_SPEC_LIGHT_COUNT) const uint LIGHT_COUNT = 1u;
layout(constant_id = FORWARD_SPEC_LOCAL_LIGHTS) const bool LOCAL_LIGHTS = false;
layout(constant_id = FORWARD_SPEC_SPOT_LIGHTS) const bool SPOT_LIGHTS = false;
// Byte c: the index of the light that shadow caster c serves (0xff: caster c does not exist).
layout(constant_id = FORWARD_SPEC_CASTER_LIGHTS) const uint CASTER_LIGHTS = 0xffffffffu;
layout(constant_id = FORWARD_SPEC_SHADOW_FILTER) const uint SHADOW_FILTER = SHADOW_FILTER_NONE;
layout(constant_id = FORWARD_SPEC_RECEIVER_PLANE) const bool RECEIVER_PLANE = false;
layout(constant_id = FORWARD_SPEC_TOON) const int TOON = TOON_OFF;
layout(constant_id = FORWARD_SPEC_DEBUG_VIEW) const uint DEBUG_VIEW = DEBUG_VIEW_NONE;
layout(constant_id = FORWARD_SPEC_OUTPUTS) const uint OUTPUTS = 0u;
layout(constant_id = FORWARD_SPEC_MATERIAL) const uint MATERIAL = 0u;
// Bit c: caster c is a spot light (perspective: divide by w). Orthographic casters skip it.
layout(constant_id = FORWARD_SPEC_PERSPECTIVE_CASTERS) const uint PERSPECTIVE_CASTERS = 0u;
// Bit c: caster c is a point light, its cube map a 3 × 2 atlas of faces (its PERSPECTIVE bit is
// set too: no interpolated light clip position).
layout(constant_id = FORWARD_SPEC_POINT_CASTERS) const uint POINT_CASTERS = 0u;
// The shadow lookup moves along the normal (ForwardUniforms.shadow_normal_offset is not 0).
layout(constant_id = FORWARD_SPEC_NORMAL_OFFSET) const bool NORMAL_OFFSET = false;
// The ambient term's occlusion: AO_OFF, AO_FULL or AO_HALF (the SSAO passes ran before).
layout(constant_id = FORWARD_SPEC_AO) const uint AO_SOURCE = AO_OFF;

// Whether shadow caster `c` exists (a constant where `c` is).
bool caster_exists(uint c) {
    return ((CASTER_LIGHTS >> (8u * c)) & 0xffu) != 0xffu;
}

const bool WRITES_NORMALS = (OUTPUTS & OUTPUT_NORMALS) != 0u;
// The velocity output needs the velocity variant's interpolants (FORWARD_LOCATION_CURRENT_CLIP);
// src/passes/forward/mod.rs pairs OUTPUT_VELOCITY with that variant.
#ifdef FORWARD_VELOCITY
const bool WRITES_VELOCITY = (OUTPUTS & OUTPUT_VELOCITY) != 0u;
#else
const bool WRITES_VELOCITY = false;
#endif
const bool WRITES_ANALYSIS = (OUTPUTS & OUTPUT_ANALYSIS) != 0u;
const bool HAS_BASE_COLOR_TEXTURE = (MATERIAL & MATERIAL_BASE_COLOR_TEXTURE) != 0u;
const bool HAS_EMISSIVE_TEXTURE = (MATERIAL & MATERIAL_EMISSIVE_TEXTURE) != 0u;
const bool HAS_NORMAL_TEXTURE = (MATERIAL & MATERIAL_NORMAL_TEXTURE) != 0u;
const bool HAS_ALPHA_MASK = (MATERIAL & MATERIAL_ALPHA_MASK) != 0u;
const bool IS_DOUBLE_SIDED = (MATERIAL & MATERIAL_DOUBLE_SIDED) != 0u;
const bool IS_BLENDED = (MATERIAL & MATERIAL_BLEND) != 0u;

layout(set = FRAME_SET, binding = FRAME_BINDING_DATA, std140) uniform FrameBlock {
    FrameData frame;
};
layout(set = FORWARD_SET_PASS, binding = FORWARD_BINDING_UNIFORMS, std140) uniform ForwardBlock {
    ForwardUniforms forward;
};
// A uniform block, not a storage buffer: llvmpipe (Mesa 22.3) loads a storage buffer lane by
// lane, while a uniform block read at a uniform index is one load for all lanes. With the lights
// in a storage buffer the default frame's forward pass took 2.0–2.2× the classic baseline's, with
// them out of it 1.4× (docs/frame-cost.md).
layout(set = FORWARD_SET_PASS, binding = FORWARD_BINDING_LIGHTS, std140) uniform LightBlock {
    GpuLight lights[MAX_LIGHTS];
};
layout(set = FORWARD_SET_PASS, binding = FORWARD_BINDING_SHADOW_MAP) uniform sampler2DShadow shadow_maps[MAX_SHADOW_CASTERS];
// The previous frame's world_from_object of every draw, by DrawConstants.draw_index (velocity).
layout(set = FORWARD_SET_PASS, binding = FORWARD_BINDING_PREVIOUS_TRANSFORMS, std430) readonly buffer PreviousTransformBlock {
    mat4 previous_world_from_object[];
};
// The SSAO passes' output: (ambient visibility, view-space depth) per texel (RG16F).
layout(set = FORWARD_SET_PASS, binding = FORWARD_BINDING_AO) uniform sampler2D ambient_occlusion_texture;
layout(push_constant) uniform DrawPush { DrawConstants draw; };

// Vertex → fragment: after the surface's world position, normal, uv and tangent (locations 0–3),
// the key light's clip position, then, in the velocity variant only (FORWARD_VELOCITY: the
// pipelines whose OUTPUTS has OUTPUT_VELOCITY, forward_velocity.*.glsl), this and the previous
// frame's unjittered clip positions. Every interpolant costs llvmpipe per vertex (the vertex
// stage writes it) and per triangle (its plane equation), whether or not the fragment stage reads
// it: a specialization constant cannot remove an output, a variant can. On the dense scene the
// forward pass took 1.81–1.89× the classic baseline with 38 floats a vertex, 1.55–1.68× with 14.
//
// Only the key light can have an orthographic (directional) map, so one clip position is
// interpolated: it is linear in the world position, so the rasterizer's perspective-correct
// interpolation gives each fragment shadow_from_world × its position, one matrix product per
// vertex instead of one per fragment. Not for spot lights: their depth z/w is 1 − a small
// difference of two nearly equal terms, and interpolating z and w apart loses the few ULP that
// tell a receiver from itself (the floor under a spot light shadowed itself); the fragment shader
// multiplies its interpolated position instead.
#define FORWARD_LOCATION_SHADOW_CLIP 4
#define FORWARD_LOCATION_CURRENT_CLIP 5
#define FORWARD_LOCATION_PREVIOUS_CLIP 6
// With the normal offset, the key light's map also takes the direction of its offset in light
// clip space: mat3(shadow_from_world) × the world normal is linear in the normal too, so it is
// interpolated exactly like the normal itself, and the fragment scales it by its sin θ instead of
// multiplying a matrix (the caster's map is orthographic: the offset moves no w).
#define FORWARD_LOCATION_SHADOW_NORMAL 7

#endif
