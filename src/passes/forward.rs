//! Forward pass (`forward.vert.glsl`, `forward.frag.glsl`): every draw of the scene into the HDR
//! colour target (RGBA16F) with a reversed-Z D32 depth buffer.

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Result, VkResultExt};
use crate::gpu_scene::{sampler, GpuScene};
use crate::gpu_types::{
    binding, DrawConstants, FrameUniforms, Vertex, DRAW_ALPHA_MASK, DRAW_DOUBLE_SIDED,
    DRAW_NORMAL_TEXTURE, MAX_SHADOW_CASTERS,
};
use crate::scene::{Draw, Material, SamplerDesc, Scene, Wrap};
use crate::shaders;
use crate::vk::buffer::{as_bytes, Buffer};
use crate::vk::commands::Uploader;
use crate::vk::descriptor::{self, Binding};
use crate::vk::image::{Image, ImageDesc};
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

pub const HDR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Analysis outputs (world position; normal + shadow visibility): full f32 for exact positions.
pub const ANALYSIS_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Radiance where nothing is drawn: a dim blue, linear. Tests check background pixels hold it.
pub const BACKGROUND_RADIANCE: [f32; 4] = [0.02, 0.03, 0.05, 1.0];
/// Reversed-Z clears depth to the far plane, which is 0.
const DEPTH_CLEAR: f32 = 0.0;

/// One recorded draw: what differs between draws, prepared once at creation.
struct DrawRecord {
    constants: DrawConstants,
    material_set: vk::DescriptorSet,
    double_sided: bool,
    first_index: u32,
    index_count: u32,
    vertex_offset: i32,
}

/// 1×1 textures that stand in for absent material textures: white colour, flat normal; and a
/// 1×1 depth image bound in the shadow-map slots no light uses (never sampled: no light's
/// `shadow_caster` points there).
struct Fallbacks {
    white: Image,
    flat_normal: Image,
    shadow: Option<Image>,
    sampler: vk::Sampler,
}

/// What the pass is created for.
pub struct ForwardOptions<'a> {
    pub frames_in_flight: usize,
    /// The shadow maps of the lights that cast, in caster order (at most MAX_SHADOW_CASTERS).
    pub shadow_maps: Vec<&'a Image>,
    /// Also write world positions and normal + visibility (`forward_analysis.frag.glsl`).
    pub analysis: bool,
}

/// The analysis outputs of `forward_analysis.frag.glsl`, each ANALYSIS_FORMAT.
pub struct AnalysisImages {
    /// World position, w = 1 where something is drawn (0 = background).
    pub position: Image,
    /// Shading normal, w = the key light's shadow-map visibility.
    pub normal_visibility: Image,
    /// The key light's contribution before visibility (rgb).
    pub key_direct: Image,
}

impl AnalysisImages {
    pub fn new(device: &Device, extent: vk::Extent2D) -> Result<AnalysisImages> {
        let make = |name| {
            Image::new(
                device,
                &ImageDesc {
                    name,
                    format: ANALYSIS_FORMAT,
                    extent,
                    usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                        | vk::ImageUsageFlags::TRANSFER_SRC,
                    mip_levels: 1,
                },
            )
        };
        Ok(AnalysisImages {
            position: make("world_position")?,
            normal_visibility: make("normal_visibility")?,
            key_direct: make("key_direct")?,
        })
    }

    pub fn images_mut(&mut self) -> [&mut Image; 3] {
        [
            &mut self.position,
            &mut self.normal_visibility,
            &mut self.key_direct,
        ]
    }

    pub fn destroy(self, device: &Device) {
        self.key_direct.destroy(device);
        self.normal_visibility.destroy(device);
        self.position.destroy(device);
    }
}

/// The images one recording draws into; `analysis` is present exactly when the pass was
/// created with `analysis`.
pub struct ForwardTargets<'a> {
    pub hdr: &'a Image,
    pub depth: &'a Image,
    pub analysis: Option<&'a AnalysisImages>,
}

pub struct ForwardPass {
    frame_set_layout: vk::DescriptorSetLayout,
    material_set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    /// Back-face culled, for single-sided materials; `None` when no draw needs it.
    culled: Option<vk::Pipeline>,
    /// No culling, for double-sided materials; `None` when no draw needs it.
    double_sided: Option<vk::Pipeline>,
    pool: vk::DescriptorPool,
    /// One uniform buffer and frame set per frame in flight.
    frame_uniforms: Vec<Buffer>,
    frame_sets: Vec<vk::DescriptorSet>,
    draws: Vec<DrawRecord>,
    fallbacks: Fallbacks,
    /// Depth comparison (LESS_OR_EQUAL: lit where the receiver is not behind the occluder).
    shadow_sampler: vk::Sampler,
}

/// Descriptors per frame binding: the shadow maps are an array.
fn frame_binding_counts() -> Vec<(Binding, u32)> {
    frame_bindings()
        .into_iter()
        .map(|b| {
            (
                b,
                if b.0 == binding::FORWARD_BINDING_SHADOW_MAP {
                    MAX_SHADOW_CASTERS as u32
                } else {
                    1
                },
            )
        })
        .collect()
}

fn frame_bindings() -> [Binding; 3] {
    let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
    [
        (
            binding::FORWARD_BINDING_FRAME_UNIFORMS,
            vk::DescriptorType::UNIFORM_BUFFER,
            stages,
        ),
        (
            binding::FORWARD_BINDING_LIGHTS,
            vk::DescriptorType::STORAGE_BUFFER,
            vk::ShaderStageFlags::FRAGMENT,
        ),
        (
            binding::FORWARD_BINDING_SHADOW_MAP,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::ShaderStageFlags::FRAGMENT,
        ),
    ]
}

fn material_bindings() -> [Binding; 3] {
    let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
    let fragment = vk::ShaderStageFlags::FRAGMENT;
    [
        (binding::FORWARD_BINDING_BASE_COLOR, sampled, fragment),
        (binding::FORWARD_BINDING_EMISSIVE, sampled, fragment),
        (binding::FORWARD_BINDING_NORMAL, sampled, fragment),
    ]
}

/// Locations 0–3 of `forward.vert.glsl`, interleaved in one [`Vertex`] buffer.
fn vertex_attributes() -> [vk::VertexInputAttributeDescription; 4] {
    let attribute = |location, format, offset: usize| vk::VertexInputAttributeDescription {
        location,
        binding: 0,
        format,
        offset: offset as u32,
    };
    [
        attribute(
            0,
            vk::Format::R32G32B32_SFLOAT,
            std::mem::offset_of!(Vertex, position),
        ),
        attribute(
            1,
            vk::Format::R32G32B32_SFLOAT,
            std::mem::offset_of!(Vertex, normal),
        ),
        attribute(
            2,
            vk::Format::R32G32_SFLOAT,
            std::mem::offset_of!(Vertex, uv),
        ),
        attribute(
            3,
            vk::Format::R32G32B32A32_SFLOAT,
            std::mem::offset_of!(Vertex, tangent),
        ),
    ]
}

impl ForwardPass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        scene: &Scene,
        gpu: &GpuScene,
        options: &ForwardOptions,
    ) -> Result<ForwardPass> {
        let frames_in_flight = options.frames_in_flight;
        let frame_set_layout =
            descriptor::set_layout_counted(device, "forward.frame", &frame_binding_counts())?;
        let material_set_layout =
            descriptor::set_layout(device, "forward.material", &material_bindings())?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
            .size(std::mem::size_of::<DrawConstants>() as u32)];
        let layout = pipeline::layout(
            device,
            "forward",
            &[frame_set_layout, material_set_layout],
            &push,
        )?;
        let (culled, double_sided) =
            create_pipelines(device, cache, layout, scene, options.analysis)?;

        let material_count = scene.materials.len() as u32;
        let mut pool_bindings: Vec<(Binding, u32)> = Vec::new();
        for _ in 0..frames_in_flight {
            pool_bindings.extend(frame_binding_counts());
        }
        for _ in 0..material_count {
            pool_bindings.extend(material_bindings().map(|b| (b, 1)));
        }
        let pool = descriptor::pool_counted(
            device,
            "forward",
            material_count + frames_in_flight as u32,
            &pool_bindings,
        )?;
        let fallbacks = Fallbacks::new(device, options.shadow_maps.len() < MAX_SHADOW_CASTERS)?;
        let shadow_sampler = shadow_sampler(device)?;
        // Unused slots of the array hold the 1×1 placeholder: every descriptor must be valid.
        let shadow_info: Vec<vk::DescriptorImageInfo> = (0..MAX_SHADOW_CASTERS)
            .map(|i| {
                let image = options
                    .shadow_maps
                    .get(i)
                    .copied()
                    .or(fallbacks.shadow.as_ref())
                    .expect("a shadow map or its placeholder");
                vk::DescriptorImageInfo {
                    sampler: shadow_sampler,
                    image_view: image.view,
                    image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                }
            })
            .collect();
        let (frame_uniforms, frame_sets) = frame_resources(
            device,
            pool,
            frame_set_layout,
            gpu,
            &shadow_info,
            frames_in_flight,
        )?;
        let material_sets = (0..scene.materials.len())
            .map(|m| material_set(device, pool, material_set_layout, scene, gpu, &fallbacks, m))
            .collect::<Result<Vec<_>>>()?;
        let draws = scene
            .draws
            .iter()
            .map(|draw| {
                draw_record(
                    draw,
                    &scene.materials[draw.material],
                    material_sets[draw.material],
                )
            })
            .collect();
        Ok(ForwardPass {
            frame_set_layout,
            material_set_layout,
            layout,
            culled,
            double_sided,
            pool,
            frame_uniforms,
            frame_sets,
            draws,
            fallbacks,
            shadow_sampler,
        })
    }

    /// Writes this frame's uniforms into the slot's buffer (its fence has been waited on).
    pub fn update(&mut self, slot: usize, uniforms: &FrameUniforms) {
        self.frame_uniforms[slot].write(0, as_bytes(std::slice::from_ref(uniforms)));
    }

    /// Records the pass. Colour targets must be in ColorAttachmentWrite, `depth` in
    /// DepthAttachmentReadWrite and the shadow map in FragmentSampledRead (the frame's barriers).
    pub fn record(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        slot: usize,
        gpu: &GpuScene,
        targets: &ForwardTargets,
    ) {
        let (hdr, depth) = (targets.hdr, targets.depth);
        let attachment = |image: &Image, clear: [f32; 4]| {
            vk::RenderingAttachmentInfo::default()
                .image_view(image.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue {
                    color: vk::ClearColorValue { float32: clear },
                })
        };
        let mut color = vec![attachment(hdr, BACKGROUND_RADIANCE)];
        if let Some(analysis) = targets.analysis {
            // w = 0 marks "nothing drawn".
            for image in [
                &analysis.position,
                &analysis.normal_visibility,
                &analysis.key_direct,
            ] {
                color.push(attachment(image, [0.0; 4]));
            }
        }
        // Nothing reads depth after this pass yet: DONT_CARE lets tilers skip the store.
        let depth_attachment = vk::RenderingAttachmentInfo::default()
            .image_view(depth.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: DEPTH_CLEAR,
                    stencil: 0,
                },
            });
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: hdr.extent,
        };
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&color)
            .depth_attachment(&depth_attachment);
        let raw = &device.raw;
        // SAFETY (whole block): `cmd` is recording; every handle belongs to this device and stays
        // alive until the frame's fence signals; the push-constant range matches the layout.
        unsafe {
            pipeline::begin_rendering(device, cmd, &rendering, hdr.extent, ClipY::Up);
            gpu.bind_geometry(device, cmd);
            for (pipeline, double_sided) in [(self.culled, false), (self.double_sided, true)] {
                let Some(pipeline) = pipeline else { continue };
                raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
                raw.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.layout,
                    binding::FORWARD_SET_FRAME,
                    &[self.frame_sets[slot]],
                    &[],
                );
                for draw in self.draws.iter().filter(|d| d.double_sided == double_sided) {
                    raw.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        self.layout,
                        binding::FORWARD_SET_MATERIAL,
                        &[draw.material_set],
                        &[],
                    );
                    raw.cmd_push_constants(
                        cmd,
                        self.layout,
                        vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                        0,
                        as_bytes(std::slice::from_ref(&draw.constants)),
                    );
                    raw.cmd_draw_indexed(
                        cmd,
                        draw.index_count,
                        1,
                        draw.first_index,
                        draw.vertex_offset,
                        0,
                    );
                }
            }
            raw.cmd_end_rendering(cmd);
        }
    }

    pub fn destroy(self, device: &Device) {
        self.fallbacks.destroy(device);
        // SAFETY: the device is idle.
        unsafe { device.raw.destroy_sampler(self.shadow_sampler, None) };
        for buffer in self.frame_uniforms {
            buffer.destroy(device);
        }
        // SAFETY: the device is idle; sets are freed with their pool.
        unsafe {
            device.raw.destroy_descriptor_pool(self.pool, None);
            for pipeline in [self.culled, self.double_sided].into_iter().flatten() {
                device.raw.destroy_pipeline(pipeline, None);
            }
            device.raw.destroy_pipeline_layout(self.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(self.material_set_layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(self.frame_set_layout, None);
        }
    }
}

/// The culled and double-sided pipelines, each only when some draw needs it.
fn create_pipelines(
    device: &Device,
    cache: &PipelineCache,
    layout: vk::PipelineLayout,
    scene: &Scene,
    analysis: bool,
) -> Result<(Option<vk::Pipeline>, Option<vk::Pipeline>)> {
    let uses_double_sided = scene
        .draws
        .iter()
        .any(|d| scene.materials[d.material].double_sided);
    let uses_culled = scene
        .draws
        .iter()
        .any(|d| !scene.materials[d.material].double_sided);
    let vertex = shader::module(device, &shaders::FORWARD_VERT)?;
    let fragment_spirv = if analysis {
        &shaders::FORWARD_ANALYSIS_FRAG
    } else {
        &shaders::FORWARD_FRAG
    };
    let fragment = shader::module(device, fragment_spirv)?;
    let color_formats: &[vk::Format] = if analysis {
        &[
            HDR_FORMAT,
            ANALYSIS_FORMAT,
            ANALYSIS_FORMAT,
            ANALYSIS_FORMAT,
        ]
    } else {
        &[HDR_FORMAT]
    };
    let bindings = [vk::VertexInputBindingDescription {
        binding: 0,
        stride: std::mem::size_of::<Vertex>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }];
    let attributes = vertex_attributes();
    let make = |cull_mode, name| {
        pipeline::graphics(
            device,
            cache,
            &GraphicsDesc {
                name,
                layout,
                vertex,
                fragment: Some(fragment),
                vertex_bindings: &bindings,
                vertex_attributes: &attributes,
                cull_mode,
                color_formats,
                depth_format: Some(DEPTH_FORMAT),
                depth_compare: pipeline::REVERSED_Z_COMPARE,
                depth_bias: false,
            },
        )
    };
    let culled = uses_culled
        .then(|| make(vk::CullModeFlags::BACK, "forward.culled"))
        .transpose();
    let double_sided = uses_double_sided
        .then(|| make(vk::CullModeFlags::NONE, "forward.double_sided"))
        .transpose();
    // SAFETY: modules are no longer needed once the pipelines exist (or failed).
    unsafe {
        device.raw.destroy_shader_module(vertex, None);
        device.raw.destroy_shader_module(fragment, None);
    }
    Ok((culled?, double_sided?))
}

/// One host-visible uniform buffer and one frame descriptor set per frame in flight.
fn frame_resources(
    device: &Device,
    pool: vk::DescriptorPool,
    layout: vk::DescriptorSetLayout,
    gpu: &GpuScene,
    shadow: &[vk::DescriptorImageInfo],
    frames_in_flight: usize,
) -> Result<(Vec<Buffer>, Vec<vk::DescriptorSet>)> {
    let mut buffers = Vec::new();
    let mut sets = Vec::new();
    for slot in 0..frames_in_flight {
        let name = format!("frame_uniforms[{slot}]");
        let size = std::mem::size_of::<FrameUniforms>() as u64;
        let buffer = Buffer::new(
            device,
            &name,
            size,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let set = descriptor::allocate(device, pool, layout, &name)?;
        descriptor::write_buffer(
            device,
            set,
            binding::FORWARD_BINDING_FRAME_UNIFORMS,
            vk::DescriptorType::UNIFORM_BUFFER,
            buffer.raw,
        );
        descriptor::write_buffer(
            device,
            set,
            binding::FORWARD_BINDING_LIGHTS,
            vk::DescriptorType::STORAGE_BUFFER,
            gpu.light_buffer.raw,
        );
        descriptor::write_images(
            device,
            set,
            binding::FORWARD_BINDING_SHADOW_MAP,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            shadow,
        );
        buffers.push(buffer);
        sets.push(set);
    }
    Ok((buffers, sets))
}

fn draw_record(draw: &Draw, material: &Material, material_set: vk::DescriptorSet) -> DrawRecord {
    let mut flags = 0;
    if material.normal_texture.is_some() {
        flags |= DRAW_NORMAL_TEXTURE;
    }
    if material.alpha_cutoff.is_some() {
        flags |= DRAW_ALPHA_MASK;
    }
    if material.double_sided {
        flags |= DRAW_DOUBLE_SIDED;
    }
    DrawRecord {
        constants: DrawConstants {
            world_from_object: draw.world_from_object.to_cols_array_2d(),
            base_color_factor: material.base_color_factor.to_array(),
            emissive: material
                .emissive
                .extend(material.alpha_cutoff.unwrap_or(0.0))
                .to_array(),
            metallic: material.metallic,
            roughness: material.roughness,
            normal_scale: material.normal_scale,
            flags,
        },
        material_set,
        double_sided: material.double_sided,
        first_index: draw.first_index,
        index_count: draw.index_count,
        vertex_offset: draw.vertex_offset,
    }
}

fn material_set(
    device: &Device,
    pool: vk::DescriptorPool,
    layout: vk::DescriptorSetLayout,
    scene: &Scene,
    gpu: &GpuScene,
    fallbacks: &Fallbacks,
    index: usize,
) -> Result<vk::DescriptorSet> {
    let material = &scene.materials[index];
    let set = descriptor::allocate(device, pool, layout, &format!("material {}", material.name))?;
    let info = |texture: Option<usize>, fallback: &Image| match texture {
        Some(t) => vk::DescriptorImageInfo {
            sampler: gpu.samplers[gpu.texture_samplers[t]],
            image_view: gpu.textures[t].view,
            image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        },
        None => vk::DescriptorImageInfo {
            sampler: fallbacks.sampler,
            image_view: fallback.view,
            image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        },
    };
    let kind = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
    descriptor::write_image(
        device,
        set,
        binding::FORWARD_BINDING_BASE_COLOR,
        kind,
        info(material.base_color_texture, &fallbacks.white),
    );
    descriptor::write_image(
        device,
        set,
        binding::FORWARD_BINDING_EMISSIVE,
        kind,
        info(material.emissive_texture, &fallbacks.white),
    );
    descriptor::write_image(
        device,
        set,
        binding::FORWARD_BINDING_NORMAL,
        kind,
        info(material.normal_texture, &fallbacks.flat_normal),
    );
    Ok(set)
}

/// The depth-comparison sampler of the shadow map: nearest taps (the filters are explicit in the
/// shader, so every tap is one texel's test), clamped.
fn shadow_sampler(device: &Device) -> Result<vk::Sampler> {
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(vk::Filter::NEAREST)
        .min_filter(vk::Filter::NEAREST)
        .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
        .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
        .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
        .compare_enable(true)
        .compare_op(vk::CompareOp::LESS_OR_EQUAL)
        .max_lod(0.0);
    // SAFETY: valid create info on a live device.
    let sampler = unsafe { device.raw.create_sampler(&info, None) }.call("vkCreateSampler")?;
    device.set_name(sampler, "shadow_sampler");
    Ok(sampler)
}

impl Fallbacks {
    fn new(device: &Device, shadow: bool) -> Result<Fallbacks> {
        let mut uploader = Uploader::new(device)?;
        let one = vk::Extent2D {
            width: 1,
            height: 1,
        };
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let white = uploader.image(
            &ImageDesc {
                name: "fallback_white",
                format: vk::Format::R8G8B8A8_SRGB,
                extent: one,
                usage,
                mip_levels: 1,
            },
            &[255; 4],
            Access::FragmentSampledRead,
        )?;
        // (0.5, 0.5, 1) in [0, 1] encodes the tangent-space normal (0, 0, 1).
        let flat_normal = uploader.image(
            &ImageDesc {
                name: "fallback_flat_normal",
                format: vk::Format::R8G8B8A8_UNORM,
                extent: one,
                usage,
                mip_levels: 1,
            },
            &[128, 128, 255, 255],
            Access::FragmentSampledRead,
        )?;
        let shadow = match shadow {
            true => Some(uploader.image(
                &ImageDesc {
                    name: "fallback_shadow_map",
                    format: vk::Format::D32_SFLOAT,
                    extent: one,
                    usage,
                    mip_levels: 1,
                },
                &1.0f32.to_le_bytes(),
                Access::FragmentSampledRead,
            )?),
            false => None,
        };
        uploader.finish()?;
        let sampler = sampler(
            device,
            &SamplerDesc {
                mag_linear: false,
                min_linear: false,
                mipmap_linear: None,
                wrap_u: Wrap::Repeat,
                wrap_v: Wrap::Repeat,
            },
        )?;
        Ok(Fallbacks {
            white,
            flat_normal,
            shadow,
            sampler,
        })
    }

    fn destroy(self, device: &Device) {
        // SAFETY: the device is idle.
        unsafe { device.raw.destroy_sampler(self.sampler, None) };
        self.white.destroy(device);
        self.flat_normal.destroy(device);
        if let Some(shadow) = self.shadow {
            shadow.destroy(device);
        }
    }
}
