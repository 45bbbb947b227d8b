// GPU structs shared by the passes. Their Rust twins (#[repr(C)]) are in src/gpu_types.rs;
// tests/layout.rs compares member offsets read from the SPIR-V with the Rust offsets.
#ifndef GPU_TYPES_GLSL
#define GPU_TYPES_GLSL

// Toon shading (FORWARD_SPEC_TOON): 0 = smooth shading, TOON_COURSE = the course's four fixed
// bands, N >= 2 = N equal bands.
#define TOON_OFF 0
#define TOON_COURSE -1

// FORWARD_SPEC_SHADOW_FILTER
#define SHADOW_FILTER_NONE 0u
#define SHADOW_FILTER_PCF3X3 1u
#define SHADOW_FILTER_PCF5X5 2u
#define SHADOW_FILTER_POISSON16 3u

// FORWARD_SPEC_DEBUG_VIEW
#define DEBUG_VIEW_NONE 0u
#define DEBUG_VIEW_SHADOW_MASK 1u

// GpuLight.kind, as in KHR_lights_punctual.
#define LIGHT_DIRECTIONAL 0u
#define LIGHT_POINT 1u
#define LIGHT_SPOT 2u

// FORWARD_SPEC_MATERIAL: what a draw's material uses (one pipeline variant per combination the
// scene has).
#define MATERIAL_BASE_COLOR_TEXTURE 1u
#define MATERIAL_EMISSIVE_TEXTURE 2u
#define MATERIAL_NORMAL_TEXTURE 4u
#define MATERIAL_ALPHA_MASK 8u
#define MATERIAL_DOUBLE_SIDED 16u
#define MATERIAL_BLEND 32u          // alpha mode BLEND: blended over the opaque draws, no depth write

// FORWARD_SPEC_OUTPUTS: what the forward pass writes besides HDR colour (what later passes or the
// host read).
#define OUTPUT_NORMALS 1u
#define OUTPUT_VELOCITY 2u
#define OUTPUT_ANALYSIS 4u

// Specialization constant ids of the forward pass (both stages).
#define FORWARD_SPEC_LIGHT_COUNT 0
#define FORWARD_SPEC_LOCAL_LIGHTS 1
#define FORWARD_SPEC_SPOT_LIGHTS 2
#define FORWARD_SPEC_CASTER_LIGHTS 3
#define FORWARD_SPEC_SHADOW_FILTER 4
#define FORWARD_SPEC_RECEIVER_PLANE 5
#define FORWARD_SPEC_TOON 6
#define FORWARD_SPEC_DEBUG_VIEW 7
#define FORWARD_SPEC_OUTPUTS 8
#define FORWARD_SPEC_MATERIAL 9
#define FORWARD_SPEC_PERSPECTIVE_CASTERS 10
#define FORWARD_SPEC_NORMAL_OFFSET 11
#define FORWARD_SPEC_AO 12
#define FORWARD_SPEC_POINT_CASTERS 13

// Specialization constant ids of the classic baseline (classic.frag.glsl).
#define CLASSIC_SPEC_SHADOW_FILTER 0  // SHADOW_FILTER_*: the frame's --pcf footprint
#define CLASSIC_SPEC_TEXTURE 1        // the draw's material has a base colour texture
#define CLASSIC_SPEC_SHADOW 2         // the key light casts (the classic_shadow map exists)

// FORWARD_SPEC_AO: where the ambient term's occlusion comes from (the SSAO passes' output).
#define AO_OFF 0u   // no SSAO: the ambient term is unoccluded
#define AO_FULL 1u  // one AO texel per pixel
#define AO_HALF 2u  // half resolution: a depth-aware upsample of the 2×2 nearest texels

// Shadow maps: the key directional light and up to MAX_SHADOW_CASTERS − 1 spot lights.
#define MAX_SHADOW_CASTERS 4

// The frame slot's shared data (std140 uniform block, FRAME_SET): every pass may read it.
struct FrameData {
    mat4 clip_from_world;           // projection × view, with this frame's sub-pixel jitter
    mat4 world_from_clip;           // its inverse: world positions from depth
    mat4 view_from_world;
    mat4 clip_from_view;            // reversed-Z projection, with jitter
    mat4 view_from_clip;            // its inverse: view positions from depth
    mat4 unjittered_clip_from_world; // this frame without jitter (velocity)
    mat4 previous_clip_from_world;  // the previous frame's, without jitter (velocity)
    vec4 camera_position;           // world space, w = 1; orthographic: towards the camera, w = 0
    vec2 extent;                    // pixels
    vec2 jitter;                    // this frame's sub-pixel offset, pixels (0 without TAA)
    float near;                     // view-space depth of the near and far planes
    float far;
    float time;                     // seconds since the renderer started
    float dt;                       // seconds since the previous frame (0 on the first)
    uint frame_index;
    uint pad0;
    uint pad1;
    uint pad2;
};

// One shadow map's lookup (std140 array element, 80 bytes).
struct ShadowCaster {
    mat4 shadow_from_world; // world → clip of the light; (u, v, depth) = xyz / w · ½ + ½ in x, y
    float texel_scale;      // world size of one texel: constant (orthographic) or per unit of
                            // light-space depth (perspective)
    uint perspective;       // 1: spot light (divide by w; texel size grows with depth), 2: point
                            // light; the shader reads PERSPECTIVE_CASTERS and POINT_CASTERS, this
                            // is for the CPU side and debuggers
    float cube_near;        // point lights: the cube's near and far planes (its faces' depth)
    float cube_far;
};

// One material's texture coordinates (std140 uniform block of its material set): per texture
// the two rows of its KHR_texture_transform matrix (uv' = T · R · S · uv) in xyz, and in row 0's
// w the TEXCOORD set it reads (0 or 1).
struct MaterialUv {
    vec4 base_color[2];
    vec4 emissive[2];
    vec4 normal[2];
};

// Per-frame values of the forward pass (std140 uniform block, FORWARD_SET_PASS).
struct ForwardUniforms {
    vec4 ambient_radiance;  // rgb: constant ambient term × base colour; w unused
    float shadow_texel;     // 1 / shadow map size (uv units)
    float shadow_normal_offset; // texels the lookup moves along the normal
    float pad0;
    float pad1;
    ShadowCaster casters[MAX_SHADOW_CASTERS];
};

// The most lights a scene's light block holds: 256 × 64 bytes = 16384, the maxUniformBufferRange
// every Vulkan device guarantees (lights past it are dropped with a warning, src/gpu_scene.rs).
#define MAX_LIGHTS 256

// One punctual light (std140 uniform block array: its std140 and std430 layouts are the same). lights[0] is the key light that toon shading uses.
struct GpuLight {
    vec3 radiance;          // colour × intensity (lux for directional, candela otherwise)
    uint kind;
    vec3 position;          // world space (point, spot)
    float range;            // metres; 0 = infinite
    vec3 direction;         // world space, the direction the light travels (directional, spot)
    float inner_cone_cos;
    float outer_cone_cos;
    float pad0;             // which lights cast is a specialization constant (CASTER_LIGHTS)
    float pad1;
    float pad2;
};

// Per-draw values of the forward pass (push constants; 112 of the 128 bytes Vulkan guarantees).
struct DrawConstants {
    mat4 world_from_object;
    vec4 base_color_factor;
    vec4 emissive;          // rgb: emissive factor × KHR_materials_emissive_strength; w: alpha cutoff
    float metallic;
    float shininess;        // the Blinn-Phong exponent of the material's roughness (CPU: passes/forward/draws.rs)
    float normal_scale;
    uint draw_index;        // index into the previous frame's transforms (velocity)
};

// Push constants of the shadow pass.
struct ShadowDrawConstants {
    mat4 light_clip_from_object;
    float alpha_factor;     // alpha-MASK casters: the base colour factor's alpha
    float alpha_cutoff;     // alpha-MASK casters: coverage below this is cut out
    float pad0;
    float pad1;
};

// The classic baseline (`bench --baseline classic`, classic.vert.glsl / classic.frag.glsl): the
// pass-wide block (std140) and the per-draw push constants.
struct ClassicUniforms {
    mat4 shadow_from_world; // the key light's clip space; (u, v, depth) = xyz / w · ½ + ½ in x, y
    vec4 to_light;          // xyz: unit vector towards the key (directional) light
    vec4 radiance;          // rgb: its irradiance at normal incidence (colour × intensity)
    vec4 ambient;           // rgb: the constant ambient radiance, the forward pass's
    float shadow_texel;     // 1 / map edge: one texel in uv
    float pad0;
    float pad1;
    float pad2;
};

struct ClassicDrawConstants {
    mat4 world_from_object;
    vec4 base_color_factor;
};

// Tonemap operators and output encodings (specialization constants of tonemap.frag.glsl).
#define TONEMAP_NONE 0u
#define TONEMAP_REINHARD 1u
#define TONEMAP_REINHARD_EXTENDED 2u
#define TONEMAP_HABLE 3u
#define TONEMAP_ACES 4u
#define TONEMAP_AGX 5u
#define ENCODE_LINEAR 0u
#define ENCODE_SRGB 1u
#define TONEMAP_SPEC_OPERATOR 0
#define TONEMAP_SPEC_ENCODE 1
#define TONEMAP_SPEC_PATTERN 2
#define TONEMAP_SPEC_BLOOM 3       // the folded bloom composite: BLOOM_MIP or BLOOM_COURSE
#define TONEMAP_SPEC_LUMA 4        // alpha = luma of the encoded colour (FXAA reads it)
#define TONEMAP_SPEC_VIGNETTE 5    // the folded vignetting: 0 none, else VIGNETTE_NATURAL + 1 or VIGNETTE_ARTISTIC + 1

// Push constants of vignette.frag.glsl, and the tonemap's when it folds the vignetting in.
struct VignetteConstants {
    float intensity;        // artistic: darkening at the edge midpoints
    float smoothness;       // artistic: exponent of the falloff
    float roundness;        // artistic: 1 circular, 0 follows the frame's aspect
    float tan_half_x;       // natural: tangent of the rendered frame's half field, horizontal
    float tan_half_y;       // and vertical
    float pad0;
    float pad1;
    float pad2;
};

// Push constants of the tonemap pass: what changes from frame to frame.
struct TonemapConstants {
    float exposure_scale;   // 2^EV, computed on the CPU
    float white;            // white point of extended Reinhard
    float pattern_offset;   // pixels the tearing pattern's bars have moved
    float bloom_weight;     // the folded bloom composite's intensity (tonemap_*bloom variants)
    VignetteConstants vignette; // the folded vignetting's parameters (TONEMAP_SPEC_VIGNETTE)
};

// ---- the post chain (exposure, bloom, vignette, fisheye) --------------------------------------

// Bins of the log-luminance histogram (exposure_histogram.comp.glsl): one invocation of the
// exposure pass per bin. 128 bins over the default 32-EV range are 1/4 EV each.
#define EXPOSURE_BINS 128
// Workgroup edge of the histogram pass (16×16 invocations, one texel each).
#define EXPOSURE_GROUP 16

// The histogram, in a persistent storage buffer: the histogram pass adds to it, the exposure
// pass reads it and clears it for the next frame.
struct ExposureHistogram {
    uint bins[EXPOSURE_BINS];
    uint non_finite;        // NaN or ±Inf texels: excluded from the bins, counted here
    uint pad0;
    uint pad1;
    uint pad2;
};

// The exposure state, persistent from frame to frame; the tonemap reads `ev`.
struct ExposureState {
    float ev;               // the adapted exposure, stops
    float target_ev;        // what this frame's histogram asks for, stops
    float scene_ev;         // mean log2 luminance of the percentile window
    uint initialised;       // 0 until a frame has set ev (the first frame applies its target)
    uint finite;            // texels in the bins this frame
    uint non_finite;        // texels excluded this frame
    uint pad0;
    uint pad1;
    uint histogram[EXPOSURE_BINS]; // this frame's bins (the histogram buffer is cleared)
};

// Push constants of exposure_histogram.comp.glsl.
struct HistogramConstants {
    float min_log2;         // log2 luminance of bin 0's lower edge (darker texels go to bin 0)
    float max_log2;         // upper edge of the last bin (brighter texels go to the last bin)
    uint width;
    uint height;
    uint stride;            // one texel metered per stride × stride cell (its centre)
    uint pad0;
    uint pad1;
    uint pad2;
};

// Push constants of exposure.comp.glsl.
struct ExposureConstants {
    float min_log2;         // the histogram's range, as above
    float max_log2;
    float low;              // the percentile window, fractions of the finite texels
    float high;
    float compensation;     // stops added to the metered exposure
    float min_ev;           // the exposure's clamp
    float max_ev;
    float dt;               // seconds since the previous frame
    float tau_brighter;     // adaptation time constant towards a brighter scene, seconds
    float tau_darker;       // towards a darker scene
    uint instant;           // 1: apply the target at once (a still)
    uint pad0;
};

// Push constants of the bloom passes (bloom_*.frag.glsl).
struct BloomConstants {
    float weight;           // bloom_up: weight of the coarser level; composite: intensity
    float threshold;        // course bright pass: brightness threshold (linear HDR)
    float knee;             // course bright pass: soft knee half-width
    float sigma;            // course blur: σ in texels of the half-resolution image
    int radius;             // course blur: taps on each side
    int horizontal;         // course blur: 1 horizontal, 0 vertical
    float pad0;
    float pad1;
};

// Specialization constants of the bloom shaders.
#define BLOOM_SPEC_KARIS 0          // bloom_down: the firefly-safe first level
#define BLOOM_SPEC_COMPOSITE 1      // bloom_composite: BLOOM_MIP or BLOOM_COURSE
#define BLOOM_MIP 0u
#define BLOOM_COURSE 1u

// Specialization constant of vignette.frag.glsl: VIGNETTE_NATURAL or VIGNETTE_ARTISTIC (one
// falloff per pipeline: llvmpipe pays for a runtime branch's both sides).
#define VIGNETTE_SPEC_MODE 0
#define VIGNETTE_NATURAL 0u
#define VIGNETTE_ARTISTIC 1u

// Push constants of fisheye.frag.glsl.
struct FisheyeConstants {
    float focal_px;         // f of the mapping, output pixels
    float tan_x;            // the pinhole source's half-field tangents
    float tan_y;
    float pad0;
};
// Specialization constant of fisheye.frag.glsl: the mapping (one per pipeline).
#define FISHEYE_SPEC_MODEL 0
#define FISHEYE_EQUIDISTANT 0u
#define FISHEYE_EQUISOLID 1u
#define FISHEYE_STEREOGRAPHIC 2u
#define FISHEYE_ORTHOGRAPHIC 3u

// Push constants of ssao.frag.glsl.
struct SsaoConstants {
    float radius;           // the occlusion radius R, view (= world) units
    float bias;             // crysis, hemisphere: depth a sample must be behind the surface, units
    float pad0;
    float pad1;
};
// Specialization constants of ssao.frag.glsl (the estimator, its sample count, the rotation
// noise, half resolution) and ssao_blur.frag.glsl (the filter, half resolution).
#define SSAO_SPEC_METHOD 0
#define SSAO_SPEC_SAMPLES 1
#define SSAO_SPEC_NOISE 2
#define SSAO_SPEC_HALF 3
#define SSAO_BLUR_SPEC_MODE 0
#define SSAO_BLUR_SPEC_HALF 1
#define SSAO_CRYSIS 0u
#define SSAO_HEMISPHERE 1u
#define SSAO_HORIZON 2u
#define SSAO_BLUR_BOX 0u
#define SSAO_BLUR_BILATERAL 1u
// View depth stored where nothing is drawn (the largest half float: "infinitely far").
#define SSAO_BACKGROUND_DEPTH 65504.0

// Specialization constant of resolve.frag.glsl: samples per pixel of the multisampled image.
#define RESOLVE_SPEC_SAMPLES 0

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

// Push constants of fxaa.frag.glsl (FXAA 3.11's quality settings).
struct FxaaConstants {
    float edge_threshold;   // local contrast below this × the brightest luma is not an edge
    float edge_min;         // nor below this absolute luma range (dark areas)
    float subpix;           // strength of the sub-pixel term, 0 off to 1
    float pad0;
};
// Specialization constant of fxaa.frag.glsl: the display's encoding.
#define FXAA_SPEC_OUTPUT 0
#define FXAA_OUTPUT_ENCODED 0u
#define FXAA_OUTPUT_LINEAR 1u
#define FXAA_SPEC_PRESET 1
#define FXAA_PRESET_10 10u
#define FXAA_PRESET_12 12u
#define FXAA_PRESET_39 39u

// Push constants of taa.frag.glsl.
struct TaaConstants {
    float blend;            // the current frame's weight in the accumulation (exponential)
    float clip_gamma;       // variance clip: the box is mean ± gamma · σ of the 3×3 neighbourhood
    float depth_tolerance;  // disocclusion: history rejected past this relative depth change
    uint history_valid;     // 0 after a resize, a camera cut or the first frame
    uint still;             // 1: camera, draws and settings as in the last frame (taa_still)
};
// Specialization constant of taa.frag.glsl: how the history is held to the neighbourhood.
#define TAA_SPEC_CLIP 0
#define TAA_CLAMP 0u        // clamp to the 3×3 neighbourhood's min/max box (YCoCg)
#define TAA_VARIANCE 1u     // clip towards the mean, box mean ± gamma σ (Salvi 2016)
#define TAA_SPEC_HISTORY 1
#define TAA_BILINEAR 0u
#define TAA_CATMULL_ROM 1u
#define TAA_SPEC_NEIGHBOURHOOD 2
#define TAA_CROSS 0u
#define TAA_BOX 1u
// The fragment kernel's still-frame pipeline (taa_still alone).
#define TAA_SPEC_STILL 3

// Push constants of outline_hull.vert.glsl (one per draw).
struct OutlineHullConstants {
    mat4 world_from_object;
    float width;            // pixels (OUTLINE_SPEC_PIXELS) or world units
    float pad0;
    float pad1;
    float pad2;
    vec4 previous_rows[3];  // the previous frame's world_from_object, rows 0-2 (affine)
};
// Specialization constant of outline_hull.vert.glsl: the width in pixels (true) or world units.
#define OUTLINE_SPEC_PIXELS 0

// Push constants of outline_glow.frag.glsl (one direction of a separable Gaussian).
struct OutlineGlowConstants {
    vec2 direction;         // (1, 0) or (0, 1)
    float sigma;            // pixels
    int radius;             // taps each side
};

// Push constants of outline_composite.frag.glsl.
struct OutlineCompositeConstants {
    vec4 color;             // rgb: the outline's linear radiance (a unused)
    vec4 glow;              // rgb: the glow's linear radiance at full mask (a unused)
    float depth_threshold;  // Sobel: relative depth discontinuity that is a line
    float normal_threshold; // Sobel: normal change that is a line
    float pad0;
    float pad1;
};
// Specialization constants of outline_composite.frag.glsl: which lines it draws.
#define OUTLINE_SPEC_HULL 0
#define OUTLINE_SPEC_SOBEL 1
#define OUTLINE_SPEC_GLOW 2

// Push constants of the motion blur passes (motion_blur_tiles, _neighbours, motion_blur).
struct MotionBlurConstants {
    float shutter;          // the exposure as a fraction of the frame interval
    int tile;               // the tile edge K, pixels: also the largest blur radius
    float soft_depth;       // depth extent over which foreground/background weights fade, units
    float pad0;
};
// Specialization constant of motion_blur.frag.glsl: samples along the dominant motion.
#define MOTION_BLUR_SPEC_SAMPLES 0
// Of motion_blur.frag.glsl and motion_blur_tiles.frag.glsl: the still pipeline, recorded on a
// motionless frame (no velocity anywhere): the pixel as it is, tiles of no motion.
#define MOTION_BLUR_SPEC_STILL 1

// Push constants of the depth-of-field passes (dof_coc, dof_tiles, dof_gather).
struct DofConstants {
    float aperture;         // the lens's radius, world units (sized from f and N, see dof.rs)
    float focus;            // focus distance, view depth
    float pixels_per_tan;   // (H / 2) / tan(yfov / 2): NDC-to-pixel scale of a unit slope
    float max_radius;       // the largest circle of confusion, pixels
    int tile;               // near-field dilation tile edge, pixels
    float pad0;
    float pad1;
    float pad2;
};
// Specialization constants: dof_gather.frag.glsl's taps over the disc (the spiral beyond 2½ px), and
// whether it runs at half resolution (alpha then carries the near field's coverage to dof_composite).
#define DOF_SPEC_SAMPLES 0
#define DOF_SPEC_HALF 1

// Push constants of the god-ray passes (god_rays_occlusion, god_rays, god_rays_composite).
struct GodRaysConstants {
    vec4 sun_view;          // xyz: the direction to the sun, view space; w: cos of its disc's radius
    vec4 color;             // rgb: the shafts' radiance per unit of intensity (the light's colour)
    vec2 light_uv;          // the sun's position on screen, 0…1 (may lie off screen)
    float density;          // GPU Gems 3 ch. 13: the march's reach, a fraction of pixel → light
    float weight;           // each sample's weight
    float decay;            // the weight's decay per sample
    float exposure;         // the result's scale
    float fade;             // 0 with the sun behind the camera … 1 within 60° of the view axis
    float sun_brightness;   // the sun disc's value in the occlusion image (the sky's is 1)
};
// Specialization constant: god_rays.frag.glsl's samples along each ray (the radial blur), or
// the march's steps along each view ray (include/single_scattering.glsl).
#define GOD_RAYS_SPEC_SAMPLES 0

// Push constants of the single-scattering march (god_rays_march, god_rays_upsample).
struct GodRaysMarchConstants {
    mat4 shadow_from_world; // the key light's clip from world (orthographic, standard depth)
    vec4 to_sun;            // xyz: the direction to the sun, world space
    vec4 color;             // rgb: the sun's illuminance / π (the radiance of a white surface it lights)
    float far;              // metres: the sky's rays end at the far side of the scene's bounds
    float scattering;       // σ_s, per metre: the medium's scattering coefficient
    float fade;             // 0 with the sun behind the camera … 1 within 60° of the view axis
    uint has_map;           // 0: the key light casts no map this frame (all the air is lit)
};

#endif
