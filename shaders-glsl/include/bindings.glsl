// Descriptor set and binding numbers: the one GLSL definition. Their Rust twins are in
// src/gpu_types.rs, and tests/layout.rs checks the two agree through SPIR-V reflection.
#ifndef BINDINGS_GLSL
#define BINDINGS_GLSL

// Every pass of the frame: set 0 is the frame slot's shared data (FrameData); a pass's own sets
// start at 1.
#define FRAME_SET 0
#define FRAME_BINDING_DATA 0

// forward pass
#define FORWARD_SET_PASS 1
#define FORWARD_BINDING_UNIFORMS 0
#define FORWARD_BINDING_LIGHTS 1
#define FORWARD_BINDING_SHADOW_MAP 2
#define FORWARD_BINDING_PREVIOUS_TRANSFORMS 3
#define FORWARD_BINDING_AO 4
#define FORWARD_SET_MATERIAL 2
#define FORWARD_BINDING_BASE_COLOR 0
#define FORWARD_BINDING_EMISSIVE 1
#define FORWARD_BINDING_NORMAL 2
#define FORWARD_BINDING_UV 3

// shadow pass: the frame's set, then (alpha-MASK casters) the forward pass's material set layout
#define SHADOW_SET_MATERIAL 1

// depth prepass (with SSAO): the frame's set and the forward pass's material set at
// FORWARD_SET_MATERIAL; its set FORWARD_SET_PASS is empty.

// tonemap pass (tonemap.frag.glsl; tonemap_auto.frag.glsl also reads the exposure state)
#define TONEMAP_SET 1
#define TONEMAP_BINDING_HDR 0
#define TONEMAP_BINDING_EXPOSURE 1
#define TONEMAP_BINDING_BLOOM 2

// exposure passes (compute, their own set 0)
#define EXPOSURE_SET 0
#define EXPOSURE_BINDING_HDR 0
#define EXPOSURE_BINDING_HISTOGRAM 1
#define EXPOSURE_BINDING_STATE 2

// the fragment passes of the post chain (bloom, vignette, fisheye): their set after the frame's
#define POST_SET 1
#define POST_BINDING_SOURCE 0
#define POST_BINDING_SECOND 1
// a compute post pass's output (a storage image), after every input's binding
#define POST_BINDING_OUTPUT 8
// a compute post pass's workgroup: TILE_SIZE × TILE_SIZE pixels (src/passes/tile.rs)
#define TILE_SIZE 16

// weighted MSAA resolve pass
#define RESOLVE_SET 1
#define RESOLVE_BINDING_HDR 0

// copy baseline pass
#define COPY_SET 1
#define COPY_BINDING_SOURCE 0

// classic baseline pass (classic.frag.glsl): its own set after the frame's, then the forward
// pass's material set layout at FORWARD_SET_MATERIAL (the base colour texture only is read)
#define CLASSIC_SET_PASS 1
#define CLASSIC_BINDING_UNIFORMS 0
#define CLASSIC_BINDING_SHADOW_MAP 1

// colour conversion pass (color_convert.comp.glsl) and colorize pass
#define COLOR_SET 0
#define COLOR_BINDING_INPUT 0
#define COLOR_BINDING_OUTPUT 1

// colorize pass
#define COLORIZE_SET 0
#define COLORIZE_BINDING_GREY 0
#define COLORIZE_BINDING_COLOR 1
#define COLORIZE_BINDING_LUMINANCE 2

#endif
