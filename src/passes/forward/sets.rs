//! The forward pass's descriptor sets and what they point at: each frame slot's pass set (its
//! uniforms, the lights, the shadow maps, the previous transforms, the AO), each material's set
//! (its textures and uv transform; the depth prepass, the shadow passes and the classic baseline
//! make theirs with [`material_set`] too), and the 1×1 fallbacks and the samplers.

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Result, VkResultExt};
use crate::gpu_scene::{sampler, GpuScene};
use crate::gpu_types::{binding, ForwardUniforms, MAX_SHADOW_CASTERS};
use crate::scene::{SamplerDesc, Scene, Wrap};
use crate::vk::buffer::Buffer;
use crate::vk::commands::Uploader;
use crate::vk::descriptor::{self, Binding};
use crate::vk::image::{Image, ImageDesc};
use crate::vk::sync::Access;
use crate::vk::Device;

/// The pass set's bindings, each with its descriptor count (the shadow maps: one per caster).
pub(super) fn pass_bindings() -> [(Binding, u32); 5] {
    let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
    [
        (
            (
                binding::FORWARD_BINDING_UNIFORMS,
                vk::DescriptorType::UNIFORM_BUFFER,
                stages,
            ),
            1,
        ),
        (
            (
                binding::FORWARD_BINDING_LIGHTS,
                vk::DescriptorType::UNIFORM_BUFFER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
            1,
        ),
        (
            (
                binding::FORWARD_BINDING_SHADOW_MAP,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
            MAX_SHADOW_CASTERS as u32,
        ),
        (
            (
                binding::FORWARD_BINDING_PREVIOUS_TRANSFORMS,
                vk::DescriptorType::STORAGE_BUFFER,
                vk::ShaderStageFlags::VERTEX,
            ),
            1,
        ),
        (
            (
                binding::FORWARD_BINDING_AO,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
            1,
        ),
    ]
}

/// One frame slot's buffers and set.
pub(super) struct SlotResources {
    pub(super) uniforms: Buffer,
    /// The previous frame's transform of every draw (read only with the velocity output).
    pub(super) previous_transforms: Buffer,
    pub(super) set: vk::DescriptorSet,
}

/// One frame slot's uniform buffer, previous-transform buffer and pass set.
pub(super) fn slot_resources(
    device: &Device,
    pool: vk::DescriptorPool,
    layout: vk::DescriptorSetLayout,
    gpu: &GpuScene,
    scene: &Scene,
    slot: usize,
) -> Result<SlotResources> {
    let name = format!("forward[{slot}]");
    let uniforms = Buffer::new(
        device,
        &format!("{name}.uniforms"),
        std::mem::size_of::<ForwardUniforms>() as u64,
        vk::BufferUsageFlags::UNIFORM_BUFFER,
        MemoryLocation::CpuToGpu,
    )?;
    let previous_transforms = Buffer::new(
        device,
        &format!("{name}.previous_transforms"),
        (scene.draws.len() * std::mem::size_of::<[[f32; 4]; 4]>()) as u64,
        vk::BufferUsageFlags::STORAGE_BUFFER,
        MemoryLocation::CpuToGpu,
    )?;
    let set = descriptor::allocate(device, pool, layout, &name)?;
    let buffers = [
        (
            binding::FORWARD_BINDING_UNIFORMS,
            vk::DescriptorType::UNIFORM_BUFFER,
            uniforms.raw,
        ),
        (
            binding::FORWARD_BINDING_LIGHTS,
            vk::DescriptorType::UNIFORM_BUFFER,
            gpu.light_buffer.raw,
        ),
        (
            binding::FORWARD_BINDING_PREVIOUS_TRANSFORMS,
            vk::DescriptorType::STORAGE_BUFFER,
            previous_transforms.raw,
        ),
    ];
    for (binding, kind, buffer) in buffers {
        descriptor::write_buffer(device, set, binding, kind, buffer);
    }
    Ok(SlotResources {
        uniforms,
        previous_transforms,
        set,
    })
}

/// The pool of every frame slot's pass set and every material's set.
pub(super) fn descriptor_pool(
    device: &Device,
    frames: usize,
    material_count: u32,
) -> Result<vk::DescriptorPool> {
    let mut pool_bindings: Vec<(Binding, u32)> = Vec::new();
    for _ in 0..frames {
        pool_bindings.extend(pass_bindings());
    }
    for _ in 0..material_count {
        pool_bindings.extend(material_bindings().map(|b| (b, 1)));
    }
    descriptor::pool_counted(
        device,
        "forward",
        material_count + frames as u32,
        &pool_bindings,
    )
}

/// 1×1 textures that stand in for absent material textures (never sampled: the variant without
/// the texture does not read it, but every descriptor of a set must be valid), and a 1×1 depth
/// image in the shadow-map slots no caster uses.
pub(crate) struct Fallbacks {
    pub(super) white: Image,
    flat_normal: Image,
    pub(super) shadow: Image,
    pub(super) sampler: vk::Sampler,
}

/// The material set's bindings: base colour, emissive and normal textures, the uv transform.
pub(crate) fn material_bindings() -> [Binding; 4] {
    let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
    let fragment = vk::ShaderStageFlags::FRAGMENT;
    [
        (binding::FORWARD_BINDING_BASE_COLOR, sampled, fragment),
        (binding::FORWARD_BINDING_EMISSIVE, sampled, fragment),
        (binding::FORWARD_BINDING_NORMAL, sampled, fragment),
        (
            binding::FORWARD_BINDING_UV,
            vk::DescriptorType::UNIFORM_BUFFER,
            fragment,
        ),
    ]
}

/// Material `index`'s set: its textures (the fallbacks where it has none) and its slice of the
/// scene's uv buffer.
pub(crate) fn material_set(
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
    let textures = [
        (
            binding::FORWARD_BINDING_BASE_COLOR,
            info(material.base_color_texture, &fallbacks.white),
        ),
        (
            binding::FORWARD_BINDING_EMISSIVE,
            info(material.emissive_texture, &fallbacks.white),
        ),
        (
            binding::FORWARD_BINDING_NORMAL,
            info(material.normal_texture, &fallbacks.flat_normal),
        ),
    ];
    for (binding, info) in textures {
        descriptor::write_image(
            device,
            set,
            binding,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            info,
        );
    }
    descriptor::write_buffer_range(
        device,
        set,
        binding::FORWARD_BINDING_UV,
        vk::DescriptorType::UNIFORM_BUFFER,
        gpu.material_uv_buffer.raw,
        (
            index as u64 * gpu.material_uv_stride,
            std::mem::size_of::<crate::gpu_types::MaterialUv>() as u64,
        ),
    );
    Ok(set)
}

/// The depth-comparison sampler of the shadow map: nearest taps (the filters are explicit in the
/// shader, so every tap is one texel's test), clamped.
pub(crate) fn shadow_sampler(device: &Device) -> Result<vk::Sampler> {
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
    pub(crate) fn new(device: &Device) -> Result<Fallbacks> {
        let mut uploader = Uploader::new(device)?;
        let one = vk::Extent2D {
            width: 1,
            height: 1,
        };
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let desc = |name, format| ImageDesc {
            name,
            format,
            extent: one,
            usage,
            mip_levels: 1,
            samples: vk::SampleCountFlags::TYPE_1,
        };
        let sampled = Access::FragmentSampledRead;
        let white = uploader.image(
            &desc("fallback_white", vk::Format::R8G8B8A8_SRGB),
            &[255; 4],
            sampled,
        )?;
        // (0.5, 0.5, 1) in [0, 1] encodes the tangent-space normal (0, 0, 1).
        let flat_normal = uploader.image(
            &desc("fallback_flat_normal", vk::Format::R8G8B8A8_UNORM),
            &[128, 128, 255, 255],
            sampled,
        )?;
        let shadow = uploader.image(
            &desc("fallback_shadow_map", vk::Format::D32_SFLOAT),
            &1.0f32.to_le_bytes(),
            sampled,
        )?;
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

    /// The 1×1 depth image that stands in for a shadow map no caster fills.
    pub(crate) fn shadow_view(&self) -> vk::ImageView {
        self.shadow.view
    }

    pub(crate) fn destroy(self, device: &Device) {
        // SAFETY: the device is idle.
        unsafe { device.raw.destroy_sampler(self.sampler, None) };
        self.white.destroy(device);
        self.flat_normal.destroy(device);
        self.shadow.destroy(device);
    }
}
