//! Rust twins of `shaders-glsl/include/gpu_types.glsl` and `bindings.glsl`. Field names match the
//! GLSL member names; `tests/layout.rs` compares their offsets with the ones in the SPIR-V.

/// Descriptor sets and bindings (`bindings.glsl`).
pub mod binding {
    pub const FORWARD_SET_FRAME: u32 = 0;
    pub const FORWARD_BINDING_FRAME_UNIFORMS: u32 = 0;
    pub const FORWARD_BINDING_LIGHTS: u32 = 1;
    pub const FORWARD_BINDING_SHADOW_MAP: u32 = 2;
    pub const FORWARD_SET_MATERIAL: u32 = 1;
    pub const FORWARD_BINDING_BASE_COLOR: u32 = 0;
    pub const FORWARD_BINDING_EMISSIVE: u32 = 1;
    pub const FORWARD_BINDING_NORMAL: u32 = 2;
    pub const TONEMAP_SET: u32 = 0;
    pub const TONEMAP_BINDING_HDR: u32 = 0;
    pub const TONEMAP_BINDING_DISPLAY: u32 = 1;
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

pub const DRAW_NORMAL_TEXTURE: u32 = 1;
pub const DRAW_ALPHA_MASK: u32 = 2;
pub const DRAW_DOUBLE_SIDED: u32 = 4;

pub const ENCODE_LINEAR: u32 = 0;
pub const ENCODE_SRGB: u32 = 1;

/// std140 uniform block of the forward pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameUniforms {
    pub clip_from_world: [[f32; 4]; 4],
    pub camera_position: [f32; 4],
    pub ambient_radiance: [f32; 4],
    pub light_count: u32,
    pub toon_bands: i32,
    pub shadow_casters: u32,
    pub debug_view: u32,
    pub shadow_texel: f32,
    pub shadow_normal_offset: f32,
    pub shadow_filter: u32,
    pub shadow_receiver_plane: u32,
    pub casters: [ShadowCaster; MAX_SHADOW_CASTERS],
}

/// Shadow maps a frame can sample: the key directional light and up to three spot lights.
pub const MAX_SHADOW_CASTERS: usize = 4;

/// One shadow map's lookup (std140 array element of FrameUniforms, 80 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ShadowCaster {
    pub shadow_from_world: [[f32; 4]; 4],
    pub texel_scale: f32,
    pub perspective: u32,
    pub pad0: f32,
    pub pad1: f32,
}

/// Push constants of one shadow-pass draw.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct ShadowDrawConstants {
    pub light_clip_from_object: [[f32; 4]; 4],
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
    /// Index into FrameUniforms::casters, −1 when the light casts no shadow.
    pub shadow_caster: i32,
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
    pub roughness: f32,
    pub normal_scale: f32,
    pub flags: u32,
}

/// Push constants of the tonemap pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct TonemapConstants {
    pub exposure_scale: f32,
    pub op: u32,
    pub encode: u32,
    pub white: f32,
    pub pattern: u32,
    pub pattern_offset: f32,
    pub pad0: u32,
    pub pad1: u32,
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
}

/// `(field, offset)` pairs of each twin, for `tests/layout.rs`.
#[macro_export]
macro_rules! field_offsets {
    ($type:ty { $($field:ident),* $(,)? }) => {
        vec![$((stringify!($field).to_string(), std::mem::offset_of!($type, $field) as u32)),*]
    };
}
