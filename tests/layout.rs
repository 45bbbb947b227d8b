//! Every shader compiles to SPIR-V that the device accepts, and the Rust `#[repr(C)]` twins and
//! binding numbers match what glslang laid out (read back from the SPIR-V).

mod common;

use avance::field_offsets;
use avance::gpu_types::{
    binding, ColorConvertConstants, ColorizeConstants, DrawConstants, FrameUniforms, GpuLight,
    ShadowCaster, ShadowDrawConstants, TonemapConstants,
};
use avance::shaders;
use avance::vk::shader::{module, reflect, words, Reflection};

#[test]
fn every_glsl_file_has_an_embedded_module() {
    fn walk(dir: &std::path::Path, root: &std::path::Path, out: &mut Vec<String>) {
        for entry in std::fs::read_dir(dir).unwrap().map(Result::unwrap) {
            let path = entry.path();
            if path.is_dir() {
                if path.file_name().unwrap() != "include" {
                    walk(&path, root, out);
                }
            } else if let Some(name) = path
                .strip_prefix(root)
                .unwrap()
                .to_str()
                .and_then(|n| n.strip_suffix(".glsl"))
            {
                out.push(name.to_string());
            }
        }
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders-glsl");
    let mut files = Vec::new();
    walk(&root, &root, &mut files);
    files.sort();
    let mut embedded: Vec<String> = shaders::ALL.iter().map(|s| s.name.to_string()).collect();
    embedded.sort();
    assert_eq!(files, embedded);
}

#[test]
fn every_shader_module_is_accepted_under_validation() {
    let context = common::context();
    for spirv in shaders::ALL {
        let m = module(&context.device, spirv).unwrap_or_else(|e| panic!("{}: {e}", spirv.name));
        // SAFETY: unused module created just above.
        unsafe { context.device.raw.destroy_shader_module(m, None) };
    }
    common::finish(context);
}

fn reflection(spirv: &shaders::Spirv) -> Reflection {
    reflect(&words(spirv).unwrap())
}

fn assert_layout(reflection: &Reflection, glsl_name: &str, rust: Vec<(String, u32)>) {
    let glsl = reflection
        .struct_offsets(glsl_name)
        .unwrap_or_else(|| panic!("{glsl_name} not found with offsets in the SPIR-V"));
    assert_eq!(
        glsl, rust,
        "{glsl_name}: GLSL (left) and Rust (right) offsets differ"
    );
}

#[test]
fn rust_structs_match_the_glsl_layouts() {
    let fragment = reflection(&shaders::FORWARD_FRAG);
    assert_layout(
        &fragment,
        "FrameUniforms",
        field_offsets!(FrameUniforms {
            clip_from_world,
            camera_position,
            ambient_radiance,
            light_count,
            toon_bands,
            shadow_casters,
            debug_view,
            shadow_texel,
            shadow_normal_offset,
            shadow_filter,
            shadow_receiver_plane,
            casters
        }),
    );
    assert_layout(
        &fragment,
        "GpuLight",
        field_offsets!(GpuLight {
            radiance,
            kind,
            position,
            range,
            direction,
            inner_cone_cos,
            outer_cone_cos,
            shadow_caster,
            pad1,
            pad2
        }),
    );
    assert_layout(
        &fragment,
        "DrawConstants",
        field_offsets!(DrawConstants {
            world_from_object,
            base_color_factor,
            emissive,
            metallic,
            roughness,
            normal_scale,
            flags
        }),
    );
    assert_layout(
        &fragment,
        "ShadowCaster",
        field_offsets!(ShadowCaster {
            shadow_from_world,
            texel_scale,
            perspective,
            pad0,
            pad1
        }),
    );
    // std140 array stride of ShadowCaster: its size rounded up to 16.
    assert_eq!(std::mem::size_of::<ShadowCaster>(), 80);
    assert_layout(
        &reflection(&shaders::SHADOW_VERT),
        "ShadowDrawConstants",
        field_offsets!(ShadowDrawConstants {
            light_clip_from_object
        }),
    );
    assert_layout(
        &reflection(&shaders::TONEMAP_COMP),
        "TonemapConstants",
        field_offsets!(TonemapConstants {
            exposure_scale,
            op,
            encode,
            white,
            pattern,
            pattern_offset,
            pad0,
            pad1
        }),
    );
    assert_layout(
        &reflection(&shaders::COLOR_CONVERT_COMP),
        "ColorConvertConstants",
        field_offsets!(ColorConvertConstants {
            white,
            viewing,
            n_c,
            from_space,
            to_space,
            count
        }),
    );
    assert_layout(
        &reflection(&shaders::COLORIZE_COMP),
        "ColorizeConstants",
        field_offsets!(ColorizeConstants {
            base_hue,
            bands,
            method,
            pad0
        }),
    );
    // The GPU strides: std430 arrays of GpuLight and the push-constant block sizes.
    assert_eq!(std::mem::size_of::<GpuLight>(), 64);
    assert_eq!(std::mem::size_of::<DrawConstants>(), 112);
    assert!(
        std::mem::size_of::<DrawConstants>() <= 128,
        "Vulkan guarantees only 128 bytes of push constants"
    );
}

#[test]
fn rust_binding_numbers_match_the_glsl() {
    let fragment = reflection(&shaders::FORWARD_FRAG);
    assert_eq!(
        fragment.binding("FrameBlock"),
        Some((
            binding::FORWARD_SET_FRAME,
            binding::FORWARD_BINDING_FRAME_UNIFORMS
        ))
    );
    assert_eq!(
        fragment.binding("LightBlock"),
        Some((binding::FORWARD_SET_FRAME, binding::FORWARD_BINDING_LIGHTS))
    );
    assert_eq!(
        fragment.binding("base_color_texture"),
        Some((
            binding::FORWARD_SET_MATERIAL,
            binding::FORWARD_BINDING_BASE_COLOR
        ))
    );
    assert_eq!(
        fragment.binding("emissive_texture"),
        Some((
            binding::FORWARD_SET_MATERIAL,
            binding::FORWARD_BINDING_EMISSIVE
        ))
    );
    assert_eq!(
        fragment.binding("normal_texture"),
        Some((
            binding::FORWARD_SET_MATERIAL,
            binding::FORWARD_BINDING_NORMAL
        ))
    );
    let vertex = reflection(&shaders::FORWARD_VERT);
    assert_eq!(
        vertex.binding("FrameBlock"),
        Some((
            binding::FORWARD_SET_FRAME,
            binding::FORWARD_BINDING_FRAME_UNIFORMS
        ))
    );
    assert_eq!(
        fragment.binding("shadow_maps"),
        Some((
            binding::FORWARD_SET_FRAME,
            binding::FORWARD_BINDING_SHADOW_MAP
        ))
    );
    let analysis = reflection(&shaders::FORWARD_ANALYSIS_FRAG);
    assert_eq!(
        analysis.binding("shadow_maps"),
        Some((
            binding::FORWARD_SET_FRAME,
            binding::FORWARD_BINDING_SHADOW_MAP
        ))
    );
    let compute = reflection(&shaders::TONEMAP_COMP);
    assert_eq!(
        compute.binding("hdr_image"),
        Some((binding::TONEMAP_SET, binding::TONEMAP_BINDING_HDR))
    );
    assert_eq!(
        compute.binding("display_image"),
        Some((binding::TONEMAP_SET, binding::TONEMAP_BINDING_DISPLAY))
    );
    let convert = reflection(&shaders::COLOR_CONVERT_COMP);
    assert_eq!(
        convert.binding("InputBlock"),
        Some((binding::COLOR_SET, binding::COLOR_BINDING_INPUT))
    );
    assert_eq!(
        convert.binding("OutputBlock"),
        Some((binding::COLOR_SET, binding::COLOR_BINDING_OUTPUT))
    );
    let colorize = reflection(&shaders::COLORIZE_COMP);
    assert_eq!(
        colorize.binding("grey_image"),
        Some((binding::COLORIZE_SET, binding::COLORIZE_BINDING_GREY))
    );
    assert_eq!(
        colorize.binding("color_image"),
        Some((binding::COLORIZE_SET, binding::COLORIZE_BINDING_COLOR))
    );
    assert_eq!(
        colorize.binding("luminance_image"),
        Some((binding::COLORIZE_SET, binding::COLORIZE_BINDING_LUMINANCE))
    );
    let fragment_tonemap = reflection(&shaders::TONEMAP_FRAG);
    assert_eq!(
        fragment_tonemap.binding("hdr_image"),
        Some((binding::TONEMAP_SET, binding::TONEMAP_BINDING_HDR))
    );
}
