//! Every shader compiles to SPIR-V that the device accepts, and the Rust `#[repr(C)]` twins and
//! binding numbers match what glslang laid out (read back from the SPIR-V).

mod common;

use avance::field_offsets;
use avance::gpu_types::{
    binding, spec, BloomConstants, ColorConvertConstants, ColorizeConstants, DofConstants,
    DrawConstants, ExposureConstants, ExposureHistogram, ExposureState, FisheyeConstants,
    ForwardUniforms, FrameData, FxaaConstants, GodRaysConstants, GodRaysMarchConstants, GpuLight,
    HistogramConstants, MaterialUv, MotionBlurConstants, OutlineCompositeConstants,
    OutlineGlowConstants, OutlineHullConstants, ShadowCaster, ShadowDrawConstants, SsaoConstants,
    TaaConstants, TonemapConstants, VignetteConstants,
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
        "FrameData",
        field_offsets!(FrameData {
            clip_from_world,
            world_from_clip,
            view_from_world,
            clip_from_view,
            view_from_clip,
            unjittered_clip_from_world,
            previous_clip_from_world,
            camera_position,
            extent,
            jitter,
            near,
            far,
            time,
            dt,
            frame_index,
            pad0,
            pad1,
            pad2
        }),
    );
    assert_layout(
        &fragment,
        "ForwardUniforms",
        field_offsets!(ForwardUniforms {
            ambient_radiance,
            shadow_texel,
            shadow_normal_offset,
            pad0,
            pad1,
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
            pad0,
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
            shininess,
            normal_scale,
            draw_index
        }),
    );
    assert_layout(
        &fragment,
        "ShadowCaster",
        field_offsets!(ShadowCaster {
            shadow_from_world,
            texel_scale,
            perspective,
            cube_near,
            cube_far
        }),
    );
    // std140 array stride of ShadowCaster: its size rounded up to 16.
    assert_eq!(std::mem::size_of::<ShadowCaster>(), 80);
    assert_layout(
        &reflection(&shaders::SHADOW_VERT),
        "ShadowDrawConstants",
        field_offsets!(ShadowDrawConstants {
            light_clip_from_object,
            alpha_factor,
            alpha_cutoff,
            pad0,
            pad1
        }),
    );
    assert_layout(
        &reflection(&shaders::TONEMAP_FRAG),
        "TonemapConstants",
        field_offsets!(TonemapConstants {
            exposure_scale,
            white,
            pattern_offset,
            bloom_weight,
            vignette
        }),
    );
    let exposure = reflection(&shaders::EXPOSURE_COMP);
    assert_layout(
        &reflection(&shaders::EXPOSURE_HISTOGRAM_COMP),
        "ExposureHistogram",
        field_offsets!(ExposureHistogram {
            bins,
            non_finite,
            pad0,
            pad1,
            pad2
        }),
    );
    assert_layout(
        &reflection(&shaders::EXPOSURE_HISTOGRAM_COMP),
        "HistogramConstants",
        field_offsets!(HistogramConstants {
            min_log2,
            max_log2,
            width,
            height,
            stride,
            pad0,
            pad1,
            pad2
        }),
    );
    assert_layout(
        &exposure,
        "ExposureState",
        field_offsets!(ExposureState {
            ev,
            target_ev,
            scene_ev,
            initialised,
            finite,
            non_finite,
            pad0,
            pad1,
            histogram
        }),
    );
    assert_layout(
        &exposure,
        "ExposureConstants",
        field_offsets!(ExposureConstants {
            min_log2,
            max_log2,
            low,
            high,
            compensation,
            min_ev,
            max_ev,
            dt,
            tau_brighter,
            tau_darker,
            instant,
            pad0
        }),
    );
    assert_layout(
        &reflection(&shaders::BLOOM_BLUR_FRAG),
        "BloomConstants",
        field_offsets!(BloomConstants {
            weight,
            threshold,
            knee,
            sigma,
            radius,
            horizontal,
            pad0,
            pad1
        }),
    );
    assert_layout(
        &reflection(&shaders::VIGNETTE_FRAG),
        "VignetteConstants",
        field_offsets!(VignetteConstants {
            intensity,
            smoothness,
            roundness,
            tan_half_x,
            tan_half_y,
            pad0,
            pad1,
            pad2
        }),
    );
    assert_layout(
        &reflection(&shaders::FISHEYE_FRAG),
        "FisheyeConstants",
        field_offsets!(FisheyeConstants {
            focal_px,
            tan_x,
            tan_y,
            pad0
        }),
    );
    assert_layout(
        &reflection(&shaders::FORWARD_FRAG),
        "MaterialUv",
        field_offsets!(MaterialUv {
            base_color,
            emissive,
            normal
        }),
    );
    assert_layout(
        &reflection(&shaders::FXAA_FRAG),
        "FxaaConstants",
        field_offsets!(FxaaConstants {
            edge_threshold,
            edge_min,
            subpix,
            pad0
        }),
    );
    assert_layout(
        &reflection(&shaders::TAA_FRAG),
        "TaaConstants",
        field_offsets!(TaaConstants {
            blend,
            clip_gamma,
            depth_tolerance,
            history_valid,
            still
        }),
    );
    assert_layout(
        &reflection(&shaders::OUTLINE_HULL_VERT),
        "OutlineHullConstants",
        field_offsets!(OutlineHullConstants {
            world_from_object,
            width,
            pad0,
            pad1,
            pad2,
            previous_rows
        }),
    );
    assert_layout(
        &reflection(&shaders::OUTLINE_GLOW_FRAG),
        "OutlineGlowConstants",
        field_offsets!(OutlineGlowConstants {
            direction,
            sigma,
            radius
        }),
    );
    assert_layout(
        &reflection(&shaders::OUTLINE_COMPOSITE_FRAG),
        "OutlineCompositeConstants",
        field_offsets!(OutlineCompositeConstants {
            color,
            glow,
            depth_threshold,
            normal_threshold,
            pad0,
            pad1
        }),
    );
    assert_layout(
        &reflection(&shaders::DOF_GATHER_FRAG),
        "DofConstants",
        field_offsets!(DofConstants {
            aperture,
            focus,
            pixels_per_tan,
            max_radius,
            tile,
            pad0,
            pad1,
            pad2
        }),
    );
    assert_layout(
        &reflection(&shaders::MOTION_BLUR_FRAG),
        "MotionBlurConstants",
        field_offsets!(MotionBlurConstants {
            shutter,
            tile,
            soft_depth,
            pad0
        }),
    );
    assert_layout(
        &reflection(&shaders::GOD_RAYS_FRAG),
        "GodRaysConstants",
        field_offsets!(GodRaysConstants {
            sun_view,
            color,
            light_uv,
            density,
            weight,
            decay,
            exposure,
            fade,
            sun_brightness
        }),
    );
    for shader in [
        &shaders::GOD_RAYS_MARCH_FRAG,
        &shaders::GOD_RAYS_MARCH_HALF_FRAG,
        &shaders::GOD_RAYS_UPSAMPLE_FRAG,
    ] {
        assert_layout(
            &reflection(shader),
            "GodRaysMarchConstants",
            field_offsets!(GodRaysMarchConstants {
                shadow_from_world,
                to_sun,
                color,
                far,
                scattering,
                fade,
                has_map
            }),
        );
    }
    assert_layout(
        &reflection(&shaders::SSAO_FRAG),
        "SsaoConstants",
        field_offsets!(SsaoConstants {
            radius,
            bias,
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
    let vertex = reflection(&shaders::FORWARD_VERT);
    let frame = Some((binding::FRAME_SET, binding::FRAME_BINDING_DATA));
    assert_eq!(fragment.binding("FrameBlock"), frame);
    assert_eq!(vertex.binding("FrameBlock"), frame);
    let pass = |b| Some((binding::FORWARD_SET_PASS, b));
    assert_eq!(
        fragment.binding("ForwardBlock"),
        pass(binding::FORWARD_BINDING_UNIFORMS)
    );
    assert_eq!(
        fragment.binding("LightBlock"),
        pass(binding::FORWARD_BINDING_LIGHTS)
    );
    assert_eq!(
        fragment.binding("shadow_maps"),
        pass(binding::FORWARD_BINDING_SHADOW_MAP)
    );
    assert_eq!(
        reflection(&shaders::FORWARD_VELOCITY_VERT).binding("PreviousTransformBlock"),
        pass(binding::FORWARD_BINDING_PREVIOUS_TRANSFORMS)
    );
    let material = |b| Some((binding::FORWARD_SET_MATERIAL, b));
    assert_eq!(
        fragment.binding("base_color_texture"),
        material(binding::FORWARD_BINDING_BASE_COLOR)
    );
    assert_eq!(
        fragment.binding("emissive_texture"),
        material(binding::FORWARD_BINDING_EMISSIVE)
    );
    assert_eq!(
        fragment.binding("normal_texture"),
        material(binding::FORWARD_BINDING_NORMAL)
    );
    assert_eq!(
        fragment.binding("MaterialUvBlock"),
        material(binding::FORWARD_BINDING_UV)
    );
    assert_eq!(
        reflection(&shaders::SHADOW_FRAG).binding("MaterialUvBlock"),
        Some((binding::SHADOW_SET_MATERIAL, binding::FORWARD_BINDING_UV))
    );
    assert_eq!(
        reflection(&shaders::RESOLVE_FRAG).binding("hdr_msaa"),
        Some((binding::RESOLVE_SET, binding::RESOLVE_BINDING_HDR))
    );
    assert_eq!(
        reflection(&shaders::COPY_FRAG).binding("source"),
        Some((binding::COPY_SET, binding::COPY_BINDING_SOURCE))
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
    let auto = reflection(&shaders::TONEMAP_AUTO_FRAG);
    assert_eq!(
        auto.binding("ExposureBlock"),
        Some((binding::TONEMAP_SET, binding::TONEMAP_BINDING_EXPOSURE))
    );
    let histogram = reflection(&shaders::EXPOSURE_HISTOGRAM_COMP);
    assert_eq!(
        histogram.binding("hdr_image"),
        Some((binding::EXPOSURE_SET, binding::EXPOSURE_BINDING_HDR))
    );
    assert_eq!(
        histogram.binding("HistogramBlock"),
        Some((binding::EXPOSURE_SET, binding::EXPOSURE_BINDING_HISTOGRAM))
    );
    assert_eq!(
        reflection(&shaders::EXPOSURE_COMP).binding("StateBlock"),
        Some((binding::EXPOSURE_SET, binding::EXPOSURE_BINDING_STATE))
    );
    assert_eq!(
        fragment.binding("ambient_occlusion_texture"),
        pass(binding::FORWARD_BINDING_AO)
    );
    let prepass = reflection(&shaders::PREPASS_FRAG);
    assert_eq!(prepass.binding("FrameBlock"), frame);
    assert_eq!(
        prepass.binding("normal_texture"),
        material(binding::FORWARD_BINDING_NORMAL)
    );
    assert_eq!(
        prepass.binding("base_color_texture"),
        material(binding::FORWARD_BINDING_BASE_COLOR)
    );
    let ssao = reflection(&shaders::SSAO_FRAG);
    assert_eq!(ssao.binding("FrameBlock"), frame);
    assert_eq!(
        ssao.binding("depth_texture"),
        Some((binding::POST_SET, binding::POST_BINDING_SOURCE))
    );
    assert_eq!(
        ssao.binding("normal_texture"),
        Some((binding::POST_SET, binding::POST_BINDING_SECOND))
    );
    let up = reflection(&shaders::BLOOM_UP_FRAG);
    assert_eq!(
        up.binding("coarser"),
        Some((binding::POST_SET, binding::POST_BINDING_SOURCE))
    );
    assert_eq!(
        up.binding("level"),
        Some((binding::POST_SET, binding::POST_BINDING_SECOND))
    );
}

/// The Rust ids of the specialization constants are the GLSL `constant_id`s.
#[test]
fn specialization_constant_ids_match_the_glsl() {
    let fragment = reflection(&shaders::FORWARD_FRAG);
    let vertex = reflection(&shaders::FORWARD_VERT);
    for (name, id) in [
        ("LIGHT_COUNT", spec::FORWARD_SPEC_LIGHT_COUNT),
        ("LOCAL_LIGHTS", spec::FORWARD_SPEC_LOCAL_LIGHTS),
        ("SPOT_LIGHTS", spec::FORWARD_SPEC_SPOT_LIGHTS),
        ("CASTER_LIGHTS", spec::FORWARD_SPEC_CASTER_LIGHTS),
        ("SHADOW_FILTER", spec::FORWARD_SPEC_SHADOW_FILTER),
        ("RECEIVER_PLANE", spec::FORWARD_SPEC_RECEIVER_PLANE),
        ("TOON", spec::FORWARD_SPEC_TOON),
        ("DEBUG_VIEW", spec::FORWARD_SPEC_DEBUG_VIEW),
        ("OUTPUTS", spec::FORWARD_SPEC_OUTPUTS),
        ("MATERIAL", spec::FORWARD_SPEC_MATERIAL),
        (
            "PERSPECTIVE_CASTERS",
            spec::FORWARD_SPEC_PERSPECTIVE_CASTERS,
        ),
        ("NORMAL_OFFSET", spec::FORWARD_SPEC_NORMAL_OFFSET),
        ("AO_SOURCE", spec::FORWARD_SPEC_AO),
        ("POINT_CASTERS", spec::FORWARD_SPEC_POINT_CASTERS),
    ] {
        assert_eq!(fragment.spec_id(name), Some(id), "forward.frag {name}");
    }
    assert_eq!(vertex.spec_id("OUTPUTS"), Some(spec::FORWARD_SPEC_OUTPUTS));
    assert_eq!(
        vertex.spec_id("MATERIAL"),
        Some(spec::FORWARD_SPEC_MATERIAL)
    );
    let tonemap = reflection(&shaders::TONEMAP_FRAG);
    assert_eq!(
        tonemap.spec_id("OPERATOR"),
        Some(spec::TONEMAP_SPEC_OPERATOR)
    );
    assert_eq!(tonemap.spec_id("ENCODE"), Some(spec::TONEMAP_SPEC_ENCODE));
    assert_eq!(tonemap.spec_id("PATTERN"), Some(spec::TONEMAP_SPEC_PATTERN));
    assert_eq!(
        reflection(&shaders::RESOLVE_FRAG).spec_id("SAMPLES"),
        Some(spec::RESOLVE_SPEC_SAMPLES)
    );
    assert_eq!(
        reflection(&shaders::BLOOM_DOWN_FRAG).spec_id("KARIS"),
        Some(spec::BLOOM_SPEC_KARIS)
    );
    assert_eq!(
        reflection(&shaders::BLOOM_COMPOSITE_FRAG).spec_id("COMPOSITE"),
        Some(spec::BLOOM_SPEC_COMPOSITE)
    );
    assert_eq!(
        reflection(&shaders::VIGNETTE_FRAG).spec_id("MODE"),
        Some(spec::VIGNETTE_SPEC_MODE)
    );
    assert_eq!(
        reflection(&shaders::FISHEYE_FRAG).spec_id("MODEL"),
        Some(spec::FISHEYE_SPEC_MODEL)
    );
    let ssao = reflection(&shaders::SSAO_FRAG);
    for (name, id) in [
        ("METHOD", spec::SSAO_SPEC_METHOD),
        ("SAMPLES", spec::SSAO_SPEC_SAMPLES),
        ("NOISE", spec::SSAO_SPEC_NOISE),
        ("HALF", spec::SSAO_SPEC_HALF),
    ] {
        assert_eq!(ssao.spec_id(name), Some(id), "ssao.frag {name}");
    }
    assert_eq!(
        reflection(&shaders::FXAA_FRAG).spec_id("OUTPUT"),
        Some(spec::FXAA_SPEC_OUTPUT)
    );
    assert_eq!(
        reflection(&shaders::FXAA_FRAG).spec_id("PRESET"),
        Some(spec::FXAA_SPEC_PRESET)
    );
    let taa = reflection(&shaders::TAA_FRAG);
    for (name, id) in [
        ("CLIP", spec::TAA_SPEC_CLIP),
        ("HISTORY", spec::TAA_SPEC_HISTORY),
        ("NEIGHBOURHOOD", spec::TAA_SPEC_NEIGHBOURHOOD),
        ("STILL", spec::TAA_SPEC_STILL),
    ] {
        assert_eq!(taa.spec_id(name), Some(id), "taa.frag {name}");
    }
    assert_eq!(tonemap.spec_id("LUMA_ALPHA"), Some(spec::TONEMAP_SPEC_LUMA));
    assert_eq!(
        tonemap.spec_id("VIGNETTE"),
        Some(spec::TONEMAP_SPEC_VIGNETTE)
    );
    assert_eq!(
        reflection(&shaders::OUTLINE_HULL_VERT).spec_id("PIXELS"),
        Some(spec::OUTLINE_SPEC_PIXELS)
    );
    assert_eq!(
        reflection(&shaders::DOF_GATHER_FRAG).spec_id("SAMPLES"),
        Some(spec::DOF_SPEC_SAMPLES)
    );
    assert_eq!(
        reflection(&shaders::DOF_GATHER_FRAG).spec_id("HALF"),
        Some(spec::DOF_SPEC_HALF)
    );
    assert_eq!(
        reflection(&shaders::DOF_GATHER_FRAG).spec_id("HALF"),
        Some(spec::DOF_SPEC_HALF)
    );
    assert_eq!(
        reflection(&shaders::MOTION_BLUR_FRAG).spec_id("SAMPLES"),
        Some(spec::MOTION_BLUR_SPEC_SAMPLES)
    );
    for shader in [&shaders::MOTION_BLUR_FRAG, &shaders::MOTION_BLUR_TILES_FRAG] {
        assert_eq!(
            reflection(shader).spec_id("STILL"),
            Some(spec::MOTION_BLUR_SPEC_STILL)
        );
    }
    assert_eq!(
        reflection(&shaders::GOD_RAYS_FRAG).spec_id("SAMPLES"),
        Some(spec::GOD_RAYS_SPEC_SAMPLES)
    );
    let composite = reflection(&shaders::OUTLINE_COMPOSITE_FRAG);
    for (name, id) in [
        ("HULL", spec::OUTLINE_SPEC_HULL),
        ("SOBEL", spec::OUTLINE_SPEC_SOBEL),
        ("GLOW", spec::OUTLINE_SPEC_GLOW),
    ] {
        assert_eq!(
            composite.spec_id(name),
            Some(id),
            "outline_composite.frag {name}"
        );
    }
    let blur = reflection(&shaders::SSAO_BLUR_FRAG);
    assert_eq!(blur.spec_id("MODE"), Some(spec::SSAO_BLUR_SPEC_MODE));
    assert_eq!(blur.spec_id("HALF"), Some(spec::SSAO_BLUR_SPEC_HALF));
    assert_eq!(
        reflection(&shaders::PREPASS_FRAG).spec_id("MATERIAL"),
        Some(spec::FORWARD_SPEC_MATERIAL)
    );
}
