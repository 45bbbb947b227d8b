// GPU structs shared by the passes. Their Rust twins (#[repr(C)]) are in src/gpu_types.rs;
// tests/layout.rs compares member offsets read from the SPIR-V with the Rust offsets.
#ifndef GPU_TYPES_GLSL
#define GPU_TYPES_GLSL

// FrameUniforms.toon_bands: 0 = smooth shading, TOON_COURSE = the course's four fixed bands,
// N >= 2 = N equal bands.
#define TOON_OFF 0
#define TOON_COURSE -1

// FrameUniforms.shadow_filter
#define SHADOW_FILTER_NONE 0u
#define SHADOW_FILTER_PCF3X3 1u
#define SHADOW_FILTER_PCF5X5 2u
#define SHADOW_FILTER_POISSON16 3u

// FrameUniforms.debug_view
#define DEBUG_VIEW_NONE 0u
#define DEBUG_VIEW_SHADOW_MASK 1u

// GpuLight.kind, as in KHR_lights_punctual.
#define LIGHT_DIRECTIONAL 0u
#define LIGHT_POINT 1u
#define LIGHT_SPOT 2u

// DrawConstants.flags
#define DRAW_NORMAL_TEXTURE 1u
#define DRAW_ALPHA_MASK 2u
#define DRAW_DOUBLE_SIDED 4u

// Shadow maps: the key directional light and up to MAX_SHADOW_CASTERS − 1 spot lights.
#define MAX_SHADOW_CASTERS 4

// One shadow map's lookup (std140 array element, 80 bytes).
struct ShadowCaster {
    mat4 shadow_from_world; // world → clip of the light; (u, v, depth) = xyz / w · ½ + ½ in x, y
    float texel_scale;      // world size of one texel: constant (orthographic) or per unit of
                            // light-space depth (perspective)
    uint perspective;       // 1: spot light (divide by w; texel size grows with depth)
    float pad0;
    float pad1;
};

// Per-frame values of the forward pass (std140 uniform block).
struct FrameUniforms {
    mat4 clip_from_world;   // reversed-Z projection × view
    vec4 camera_position;   // world space; w unused
    vec4 ambient_radiance;  // rgb: constant ambient term × base colour; w unused
    uint light_count;
    int toon_bands;
    uint shadow_casters;    // how many of `casters` are in use
    uint debug_view;        // DEBUG_VIEW_*
    float shadow_texel;     // 1 / shadow map size (uv units)
    float shadow_normal_offset; // texels the lookup moves along the normal
    uint shadow_filter;     // SHADOW_FILTER_*
    uint shadow_receiver_plane; // 1: per-tap depth from the receiver plane's slope
    ShadowCaster casters[MAX_SHADOW_CASTERS];
};

// One punctual light (std430 storage buffer). lights[0] is the key light that toon shading uses.
struct GpuLight {
    vec3 radiance;          // colour × intensity (lux for directional, candela otherwise)
    uint kind;
    vec3 position;          // world space (point, spot)
    float range;            // metres; 0 = infinite
    vec3 direction;         // world space, the direction the light travels (directional, spot)
    float inner_cone_cos;
    float outer_cone_cos;
    int shadow_caster;      // index into FrameUniforms.casters, −1 when the light casts none
    float pad1;
    float pad2;
};

// Per-draw values of the forward pass (push constants; 112 of the 128 bytes Vulkan guarantees).
struct DrawConstants {
    mat4 world_from_object;
    vec4 base_color_factor;
    vec4 emissive;          // rgb: emissive factor × KHR_materials_emissive_strength; w: alpha cutoff
    float metallic;
    float roughness;
    float normal_scale;
    uint flags;
};

// Push constants of the shadow pass.
struct ShadowDrawConstants {
    mat4 light_clip_from_object;
};

// Tonemap operators and output encodings (TonemapConstants.op / .encode).
#define TONEMAP_NONE 0u
#define TONEMAP_REINHARD 1u
#define TONEMAP_REINHARD_EXTENDED 2u
#define TONEMAP_HABLE 3u
#define TONEMAP_ACES 4u
#define TONEMAP_AGX 5u
#define ENCODE_LINEAR 0u
#define ENCODE_SRGB 1u

struct TonemapConstants {
    float exposure_scale;   // 2^EV, computed on the CPU
    uint op;
    uint encode;
    float white;            // white point of extended Reinhard
    uint pattern;           // 1: replace the image with the tearing test pattern
    float pattern_offset;   // pixels the pattern's bars have moved
    uint pad0;
    uint pad1;
};

// Push constants of color_convert.comp.glsl.
struct ColorConvertConstants {
    vec4 white;             // xyz: reference white on the XYZ values' scale; w: CIECAM02 scale factor
    vec4 viewing;           // CIECAM02: L_A (cd/m²), Y_b (white's scale), surround F, c
    float n_c;              // CIECAM02 surround N_c
    uint from_space;        // COLOR_SPACE_* (color.glsl)
    uint to_space;
    uint count;             // number of vec4 values
};

// Push constants of colorize.comp.glsl.
struct ColorizeConstants {
    float base_hue;         // degrees: the background's hue
    uint bands;             // grey bands of the face
    uint method;            // COLORIZE_METHOD_*
    uint pad0;
};

#endif
