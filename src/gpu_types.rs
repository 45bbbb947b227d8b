//! Rust twins of `shaders-glsl/include/gpu_types.glsl` and `bindings.glsl`. Field names match the
//! GLSL member names; `tests/layout.rs` compares their offsets with the ones in the SPIR-V.

/// Descriptor sets and bindings (`bindings.glsl`).
pub mod binding {
    pub const FRAME_SET: u32 = 0;
    pub const FRAME_BINDING_DATA: u32 = 0;
    pub const FORWARD_SET_PASS: u32 = 1;
    pub const FORWARD_BINDING_UNIFORMS: u32 = 0;
    pub const FORWARD_BINDING_LIGHTS: u32 = 1;
    pub const FORWARD_BINDING_SHADOW_MAP: u32 = 2;
    pub const FORWARD_BINDING_PREVIOUS_TRANSFORMS: u32 = 3;
    pub const FORWARD_BINDING_AO: u32 = 4;
    pub const SHADOW_SET_MATERIAL: u32 = 1;
    pub const FORWARD_SET_MATERIAL: u32 = 2;
    pub const FORWARD_BINDING_BASE_COLOR: u32 = 0;
    pub const FORWARD_BINDING_EMISSIVE: u32 = 1;
    pub const FORWARD_BINDING_NORMAL: u32 = 2;
    pub const FORWARD_BINDING_UV: u32 = 3;
    pub const TONEMAP_SET: u32 = 1;
    pub const TONEMAP_BINDING_HDR: u32 = 0;
    pub const TONEMAP_BINDING_EXPOSURE: u32 = 1;
    pub const TONEMAP_BINDING_BLOOM: u32 = 2;
    pub const EXPOSURE_SET: u32 = 0;
    pub const EXPOSURE_BINDING_HDR: u32 = 0;
    pub const EXPOSURE_BINDING_HISTOGRAM: u32 = 1;
    pub const EXPOSURE_BINDING_STATE: u32 = 2;
    pub const POST_SET: u32 = 1;
    pub const POST_BINDING_SOURCE: u32 = 0;
    pub const POST_BINDING_SECOND: u32 = 1;
    pub const POST_BINDING_OUTPUT: u32 = 8;
    pub const TILE_SIZE: u32 = 16;
    pub const RESOLVE_SET: u32 = 1;
    pub const RESOLVE_BINDING_HDR: u32 = 0;
    pub const CLASSIC_SET_PASS: u32 = 1;
    pub const CLASSIC_BINDING_UNIFORMS: u32 = 0;
    pub const CLASSIC_BINDING_SHADOW_MAP: u32 = 1;
    pub const COPY_SET: u32 = 1;
    pub const COPY_BINDING_SOURCE: u32 = 0;
    pub const COLOR_SET: u32 = 0;
    pub const COLOR_BINDING_INPUT: u32 = 0;
    pub const COLOR_BINDING_OUTPUT: u32 = 1;
    pub const COLORIZE_SET: u32 = 0;
    pub const COLORIZE_BINDING_GREY: u32 = 0;
    pub const COLORIZE_BINDING_COLOR: u32 = 1;
    pub const COLORIZE_BINDING_LUMINANCE: u32 = 2;
}

pub const TOON_OFF: i32 = 0;
pub const TOON_COURSE: i32 = -1;

pub const SHADOW_FILTER_NONE: u32 = 0;
pub const SHADOW_FILTER_PCF3X3: u32 = 1;
pub const SHADOW_FILTER_PCF5X5: u32 = 2;
pub const SHADOW_FILTER_POISSON16: u32 = 3;

pub const DEBUG_VIEW_NONE: u32 = 0;
pub const DEBUG_VIEW_SHADOW_MASK: u32 = 1;

pub const LIGHT_DIRECTIONAL: u32 = 0;
pub const LIGHT_POINT: u32 = 1;
pub const LIGHT_SPOT: u32 = 2;

pub const MATERIAL_BASE_COLOR_TEXTURE: u32 = 1;
pub const MATERIAL_EMISSIVE_TEXTURE: u32 = 2;
pub const MATERIAL_NORMAL_TEXTURE: u32 = 4;
pub const MATERIAL_ALPHA_MASK: u32 = 8;
pub const MATERIAL_DOUBLE_SIDED: u32 = 16;
pub const MATERIAL_BLEND: u32 = 32;

pub const OUTPUT_NORMALS: u32 = 1;
pub const OUTPUT_VELOCITY: u32 = 2;
pub const OUTPUT_ANALYSIS: u32 = 4;

/// Specialization constant ids (`layout(constant_id = …)`), `gpu_types.glsl`.
pub mod spec {
    pub const FORWARD_SPEC_LIGHT_COUNT: u32 = 0;
    pub const FORWARD_SPEC_LOCAL_LIGHTS: u32 = 1;
    pub const FORWARD_SPEC_SPOT_LIGHTS: u32 = 2;
    pub const FORWARD_SPEC_CASTER_LIGHTS: u32 = 3;
    pub const FORWARD_SPEC_SHADOW_FILTER: u32 = 4;
    pub const FORWARD_SPEC_RECEIVER_PLANE: u32 = 5;
    pub const FORWARD_SPEC_TOON: u32 = 6;
    pub const FORWARD_SPEC_DEBUG_VIEW: u32 = 7;
    pub const FORWARD_SPEC_OUTPUTS: u32 = 8;
    pub const FORWARD_SPEC_MATERIAL: u32 = 9;
    pub const FORWARD_SPEC_PERSPECTIVE_CASTERS: u32 = 10;
    pub const FORWARD_SPEC_NORMAL_OFFSET: u32 = 11;
    pub const TONEMAP_SPEC_OPERATOR: u32 = 0;
    pub const TONEMAP_SPEC_ENCODE: u32 = 1;
    pub const TONEMAP_SPEC_PATTERN: u32 = 2;
    pub const TONEMAP_SPEC_BLOOM: u32 = 3;
    pub const TONEMAP_SPEC_LUMA: u32 = 4;
    pub const TONEMAP_SPEC_VIGNETTE: u32 = 5;
    pub const RESOLVE_SPEC_SAMPLES: u32 = 0;
    pub const BLOOM_SPEC_KARIS: u32 = 0;
    pub const BLOOM_SPEC_COMPOSITE: u32 = 1;
    pub const VIGNETTE_SPEC_MODE: u32 = 0;
    pub const FISHEYE_SPEC_MODEL: u32 = 0;
    pub const FORWARD_SPEC_AO: u32 = 12;
    pub const FORWARD_SPEC_POINT_CASTERS: u32 = 13;
    pub const CLASSIC_SPEC_SHADOW_FILTER: u32 = 0;
    pub const CLASSIC_SPEC_TEXTURE: u32 = 1;
    pub const CLASSIC_SPEC_SHADOW: u32 = 2;
    pub const SSAO_SPEC_METHOD: u32 = 0;
    pub const SSAO_SPEC_SAMPLES: u32 = 1;
    pub const SSAO_SPEC_NOISE: u32 = 2;
    pub const SSAO_SPEC_HALF: u32 = 3;
    pub const SSAO_BLUR_SPEC_MODE: u32 = 0;
    pub const SSAO_BLUR_SPEC_HALF: u32 = 1;
    pub const FXAA_SPEC_OUTPUT: u32 = 0;
    pub const FXAA_SPEC_PRESET: u32 = 1;
    pub const OUTLINE_SPEC_PIXELS: u32 = 0;
    pub const OUTLINE_SPEC_HULL: u32 = 0;
    pub const OUTLINE_SPEC_SOBEL: u32 = 1;
    pub const OUTLINE_SPEC_GLOW: u32 = 2;
    pub const MOTION_BLUR_SPEC_SAMPLES: u32 = 0;
    pub const MOTION_BLUR_SPEC_STILL: u32 = 1;
    pub const DOF_SPEC_SAMPLES: u32 = 0;
    pub const DOF_SPEC_HALF: u32 = 1;
    pub const GOD_RAYS_SPEC_SAMPLES: u32 = 0;
    pub const TAA_SPEC_CLIP: u32 = 0;
    pub const TAA_SPEC_HISTORY: u32 = 1;
    pub const TAA_SPEC_NEIGHBOURHOOD: u32 = 2;
    pub const TAA_SPEC_STILL: u32 = 3;
}

pub const FXAA_OUTPUT_ENCODED: u32 = 0;
pub const FXAA_OUTPUT_LINEAR: u32 = 1;
pub const FXAA_PRESET_10: u32 = 10;
pub const FXAA_PRESET_12: u32 = 12;
pub const FXAA_PRESET_39: u32 = 39;
pub const TAA_CLAMP: u32 = 0;
pub const TAA_VARIANCE: u32 = 1;
pub const TAA_BILINEAR: u32 = 0;
pub const TAA_CATMULL_ROM: u32 = 1;
pub const TAA_CROSS: u32 = 0;
pub const TAA_BOX: u32 = 1;

pub const AO_OFF: u32 = 0;
pub const AO_FULL: u32 = 1;
pub const AO_HALF: u32 = 2;
pub const SSAO_CRYSIS: u32 = 0;
pub const SSAO_HEMISPHERE: u32 = 1;
pub const SSAO_HORIZON: u32 = 2;
pub const SSAO_BLUR_BOX: u32 = 0;
pub const SSAO_BLUR_BILATERAL: u32 = 1;
/// View depth the SSAO passes store where nothing is drawn (`SSAO_BACKGROUND_DEPTH`).
pub const SSAO_BACKGROUND_DEPTH: f32 = 65504.0;

/// Bins of the exposure histogram (`EXPOSURE_BINS`).
pub const EXPOSURE_BINS: usize = 128;
/// Workgroup edge of the histogram pass (`EXPOSURE_GROUP`).
pub const EXPOSURE_GROUP: u32 = 16;
pub const BLOOM_MIP: u32 = 0;
pub const BLOOM_COURSE: u32 = 1;
pub const VIGNETTE_NATURAL: u32 = 0;
pub const VIGNETTE_ARTISTIC: u32 = 1;
pub const FISHEYE_EQUIDISTANT: u32 = 0;
pub const FISHEYE_EQUISOLID: u32 = 1;
pub const FISHEYE_STEREOGRAPHIC: u32 = 2;
pub const FISHEYE_ORTHOGRAPHIC: u32 = 3;

/// std430 histogram buffer of the exposure passes.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ExposureHistogram {
    pub bins: [u32; EXPOSURE_BINS],
    pub non_finite: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub pad2: u32,
}

/// std430 exposure state, persistent across frames.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ExposureState {
    pub ev: f32,
    pub target_ev: f32,
    pub scene_ev: f32,
    pub initialised: u32,
    pub finite: u32,
    pub non_finite: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub histogram: [u32; EXPOSURE_BINS],
}

/// Push constants of `exposure_histogram.comp.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct HistogramConstants {
    pub min_log2: f32,
    pub max_log2: f32,
    pub width: u32,
    pub height: u32,
    pub stride: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub pad2: u32,
}

/// Push constants of `exposure.comp.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ExposureConstants {
    pub min_log2: f32,
    pub max_log2: f32,
    pub low: f32,
    pub high: f32,
    pub compensation: f32,
    pub min_ev: f32,
    pub max_ev: f32,
    pub dt: f32,
    pub tau_brighter: f32,
    pub tau_darker: f32,
    pub instant: u32,
    pub pad0: u32,
}

/// Push constants of the bloom passes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct BloomConstants {
    pub weight: f32,
    pub threshold: f32,
    pub knee: f32,
    pub sigma: f32,
    pub radius: i32,
    pub horizontal: i32,
    pub pad0: f32,
    pub pad1: f32,
}

/// Push constants of `vignette.frag.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct VignetteConstants {
    pub intensity: f32,
    pub smoothness: f32,
    pub roundness: f32,
    pub tan_half_x: f32,
    pub tan_half_y: f32,
    pub pad0: f32,
    pub pad1: f32,
    pub pad2: f32,
}

/// Push constants of `fxaa.frag.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct FxaaConstants {
    pub edge_threshold: f32,
    pub edge_min: f32,
    pub subpix: f32,
    pub pad0: f32,
}

/// Push constants of `taa.frag.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct TaaConstants {
    pub blend: f32,
    pub clip_gamma: f32,
    pub depth_tolerance: f32,
    pub history_valid: u32,
    pub still: u32,
}

/// Push constants of `outline_hull.vert.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct OutlineHullConstants {
    pub world_from_object: [[f32; 4]; 4],
    pub width: f32,
    pub pad0: f32,
    pub pad1: f32,
    pub pad2: f32,
    /// The previous frame's world_from_object, its three rows (the affine part): the hull's
    /// velocity, within the 128 bytes every device gives push constants.
    pub previous_rows: [[f32; 4]; 3],
}

/// Push constants of `outline_glow.frag.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct OutlineGlowConstants {
    pub direction: [f32; 2],
    pub sigma: f32,
    pub radius: i32,
}

/// Push constants of `outline_composite.frag.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct OutlineCompositeConstants {
    pub color: [f32; 4],
    pub glow: [f32; 4],
    pub depth_threshold: f32,
    pub normal_threshold: f32,
    pub pad0: f32,
    pub pad1: f32,
}

/// Push constants of the god-ray passes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct GodRaysConstants {
    pub sun_view: [f32; 4],
    pub color: [f32; 4],
    pub light_uv: [f32; 2],
    pub density: f32,
    pub weight: f32,
    pub decay: f32,
    pub exposure: f32,
    pub fade: f32,
    pub sun_brightness: f32,
}

/// Push constants of the single-scattering march (`--god-rays march`), 112 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct GodRaysMarchConstants {
    pub shadow_from_world: [[f32; 4]; 4],
    pub to_sun: [f32; 4],
    pub color: [f32; 4],
    pub far: f32,
    pub scattering: f32,
    pub fade: f32,
    pub has_map: u32,
}

/// Push constants of the depth-of-field passes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct DofConstants {
    pub aperture: f32,
    pub focus: f32,
    pub pixels_per_tan: f32,
    pub max_radius: f32,
    pub tile: i32,
    pub pad0: f32,
    pub pad1: f32,
    pub pad2: f32,
}

/// Push constants of the motion blur passes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct MotionBlurConstants {
    pub shutter: f32,
    pub tile: i32,
    pub soft_depth: f32,
    pub pad0: f32,
}

/// Push constants of `ssao.frag.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct SsaoConstants {
    pub radius: f32,
    pub bias: f32,
    pub pad0: f32,
    pub pad1: f32,
}

/// Push constants of `fisheye.frag.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct FisheyeConstants {
    pub focal_px: f32,
    pub tan_x: f32,
    pub tan_y: f32,
    pub pad0: f32,
}

pub const ENCODE_LINEAR: u32 = 0;
pub const ENCODE_SRGB: u32 = 1;

/// The frame slot's shared std140 block (`FRAME_SET`), visible to every pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameData {
    pub clip_from_world: [[f32; 4]; 4],
    pub world_from_clip: [[f32; 4]; 4],
    pub view_from_world: [[f32; 4]; 4],
    pub clip_from_view: [[f32; 4]; 4],
    pub view_from_clip: [[f32; 4]; 4],
    pub unjittered_clip_from_world: [[f32; 4]; 4],
    pub previous_clip_from_world: [[f32; 4]; 4],
    pub camera_position: [f32; 4],
    pub extent: [f32; 2],
    pub jitter: [f32; 2],
    pub near: f32,
    pub far: f32,
    pub time: f32,
    pub dt: f32,
    pub frame_index: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub pad2: u32,
}

/// std140 uniform block of the forward pass (`FORWARD_SET_PASS`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ForwardUniforms {
    pub ambient_radiance: [f32; 4],
    pub shadow_texel: f32,
    pub shadow_normal_offset: f32,
    pub pad0: f32,
    pub pad1: f32,
    pub casters: [ShadowCaster; MAX_SHADOW_CASTERS],
}

/// Shadow maps a frame can sample: the key directional light and up to three spot lights.
pub const MAX_SHADOW_CASTERS: usize = 4;
/// The light block's size in lights (`gpu_types.glsl`): 256 × 64 bytes, the 16384 bytes of
/// uniform range every Vulkan device guarantees.
pub const MAX_LIGHTS: usize = 256;

/// One shadow map's lookup (std140 array element of ForwardUniforms, 80 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ShadowCaster {
    pub shadow_from_world: [[f32; 4]; 4],
    pub texel_scale: f32,
    pub perspective: u32,
    pub cube_near: f32,
    pub cube_far: f32,
}

/// Push constants of one shadow-pass draw.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ShadowDrawConstants {
    pub light_clip_from_object: [[f32; 4]; 4],
    pub alpha_factor: f32,
    pub alpha_cutoff: f32,
    pub pad0: f32,
    pub pad1: f32,
}

/// std140 block of the classic baseline (`ClassicUniforms`, `classic.vert.glsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ClassicUniforms {
    pub shadow_from_world: [[f32; 4]; 4],
    pub to_light: [f32; 4],
    pub radiance: [f32; 4],
    pub ambient: [f32; 4],
    pub shadow_texel: f32,
    pub pad0: f32,
    pub pad1: f32,
    pub pad2: f32,
}

/// Push constants of one classic-baseline draw.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ClassicDrawConstants {
    pub world_from_object: [[f32; 4]; 4],
    pub base_color_factor: [f32; 4],
}

/// std140 block of one material's texture coordinates (`MaterialUv`, `forward_surface.glsl`):
/// per texture the two rows of its KHR_texture_transform matrix, row 0's w its TEXCOORD set.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct MaterialUv {
    pub base_color: [[f32; 4]; 2],
    pub emissive: [[f32; 4]; 2],
    pub normal: [[f32; 4]; 2],
}

/// std430 element of the light buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct GpuLight {
    pub radiance: [f32; 3],
    pub kind: u32,
    pub position: [f32; 3],
    pub range: f32,
    pub direction: [f32; 3],
    pub inner_cone_cos: f32,
    pub outer_cone_cos: f32,
    pub pad0: f32,
    pub pad1: f32,
    pub pad2: f32,
}

/// Push constants of one forward draw.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct DrawConstants {
    pub world_from_object: [[f32; 4]; 4],
    pub base_color_factor: [f32; 4],
    pub emissive: [f32; 4],
    pub metallic: f32,
    /// The Blinn-Phong exponent of the material's roughness ([`crate::passes::forward::shininess`]).
    pub shininess: f32,
    pub normal_scale: f32,
    pub draw_index: u32,
}

/// Push constants of the tonemap pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct TonemapConstants {
    pub exposure_scale: f32,
    pub white: f32,
    pub pattern_offset: f32,
    pub bloom_weight: f32,
    /// The folded vignetting's parameters (`TONEMAP_SPEC_VIGNETTE`).
    pub vignette: VignetteConstants,
}

/// Push constants of `color_convert.comp.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ColorConvertConstants {
    pub white: [f32; 4],
    pub viewing: [f32; 4],
    pub n_c: f32,
    pub from_space: u32,
    pub to_space: u32,
    pub count: u32,
}

/// Push constants of `colorize.comp.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ColorizeConstants {
    pub base_hue: f32,
    pub bands: u32,
    pub method: u32,
    pub pad0: u32,
}

/// One vertex of the forward pass's vertex buffer (locations 0–3 of `forward.vert.glsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    /// xyz tangent, w handedness (±1); w = 0 when the mesh has no tangents.
    pub tangent: [f32; 4],
    /// TEXCOORD_1 (0 when the mesh has none).
    pub uv1: [f32; 2],
}

/// `(field, offset)` pairs of each twin, for `tests/layout.rs`.
#[macro_export]
macro_rules! field_offsets {
    ($type:ty { $($field:ident),* $(,)? }) => {
        vec![$((stringify!($field).to_string(), std::mem::offset_of!($type, $field) as u32)),*]
    };
}
