//! A [`Scene`] uploaded to the GPU: one vertex and one index buffer for every mesh, the lights,
//! the textures (with mip chains) and their samplers. Everything is uploaded in one submission.

use std::collections::HashMap;

use ash::vk;
use glam::Vec3;

use crate::error::{Error, Result, VkResultExt};
use crate::gpu_types::{
    GpuLight, MaterialUv, LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_SPOT, MAX_LIGHTS,
};
use crate::scene::{LightKind, SamplerDesc, Scene, Wrap};
use crate::vk::buffer::{as_bytes, Buffer};
use crate::vk::commands::{mip_levels_for, Uploader};
use crate::vk::image::{Image, ImageDesc};
use crate::vk::sync::Access;
use crate::vk::Device;

/// Anisotropic filtering limit when the device supports it: 8 taps removes most of the blur of
/// grazing textures (the ground) at a small cost; clamped to the device limit.
const MAX_ANISOTROPY: f32 = 8.0;

/// Where one draw's geometry lies in the scene's buffers.
#[derive(Clone, Copy, Debug)]
pub struct DrawRange {
    pub first_index: u32,
    pub index_count: u32,
    pub vertex_offset: i32,
}

impl DrawRange {
    /// Records the draw (geometry bound with [`GpuScene::bind_geometry`]).
    pub fn record(&self, device: &Device, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is recording inside a rendering with the scene's buffers bound.
        unsafe {
            device.raw.cmd_draw_indexed(
                cmd,
                self.index_count,
                1,
                self.first_index,
                self.vertex_offset,
                0,
            )
        };
    }
}

pub struct GpuScene {
    /// The scene's draws, in its order.
    pub draws: Vec<DrawRange>,
    pub vertex_buffer: Buffer,
    pub index_buffer: Buffer,
    pub light_buffer: Buffer,
    pub light_count: u32,
    /// Every material's [`MaterialUv`] block, `material_uv_stride` bytes apart (the device's
    /// uniform-buffer offset alignment), bound per material set.
    pub material_uv_buffer: Buffer,
    pub material_uv_stride: u64,
    pub textures: Vec<Image>,
    /// `samplers[texture_samplers[i]]` samples `textures[i]`.
    pub samplers: Vec<vk::Sampler>,
    pub texture_samplers: Vec<usize>,
}

/// What an upload has made so far: destroyed as a whole when a later step fails.
#[derive(Default)]
struct Made {
    buffers: Vec<Buffer>,
    textures: Vec<Image>,
    samplers: Vec<vk::Sampler>,
    texture_samplers: Vec<usize>,
}

impl Made {
    fn destroy(self, device: &Device) {
        for sampler in self.samplers {
            // SAFETY: nothing was submitted that uses it.
            unsafe { device.raw.destroy_sampler(sampler, None) };
        }
        for texture in self.textures {
            texture.destroy(device);
        }
        for buffer in self.buffers {
            buffer.destroy(device);
        }
    }
}

/// Bytes between two materials' [`MaterialUv`] blocks: its size rounded up to the device's
/// minUniformBufferOffsetAlignment.
fn material_uv_stride(device: &Device) -> u64 {
    let size = std::mem::size_of::<MaterialUv>() as u64;
    let alignment = device
        .properties
        .limits
        .min_uniform_buffer_offset_alignment
        .max(1);
    size.div_ceil(alignment) * alignment
}

/// Every material's block at its stride (one block at least: a buffer cannot be empty).
fn material_uv_bytes(scene: &Scene, stride: u64) -> Vec<u8> {
    let rows = |map: &crate::scene::UvMap| {
        let [a, b] = map.rows();
        [[a[0], a[1], a[2], map.set as f32], [b[0], b[1], b[2], 0.0]]
    };
    let count = scene.materials.len().max(1);
    let mut bytes = vec![0u8; count * stride as usize];
    for (i, m) in scene.materials.iter().enumerate() {
        let block = MaterialUv {
            base_color: rows(&m.base_color_uv),
            emissive: rows(&m.emissive_uv),
            normal: rows(&m.normal_uv),
        };
        let at = i * stride as usize;
        bytes[at..at + std::mem::size_of::<MaterialUv>()]
            .copy_from_slice(as_bytes(std::slice::from_ref(&block)));
    }
    bytes
}

/// Refuses a texture larger than the device can hold, before anything is allocated.
fn check_textures(device: &Device, scene: &Scene) -> Result<()> {
    let max_dimension = device.properties.limits.max_image_dimension2_d;
    for texture in &scene.textures {
        if texture.width > max_dimension || texture.height > max_dimension {
            return Err(Error::Scene {
                path: scene.path.clone(),
                message: format!(
                    "texture {} is {}×{}, over the device limit of {max_dimension}",
                    texture.name, texture.width, texture.height
                ),
            });
        }
    }
    Ok(())
}

/// Records the scene's buffers and textures into `uploader`, keeping each in `made`.
fn record_uploads(
    device: &Device,
    scene: &Scene,
    uploader: &mut Uploader,
    made: &mut Made,
) -> Result<()> {
    record_buffer_uploads(device, scene, uploader, made)?;
    record_texture_uploads(device, scene, uploader, made)
}

/// The whole light block the shaders declare (MAX_LIGHTS), the scene's lights first.
fn gpu_lights(scene: &Scene) -> Vec<GpuLight> {
    if scene.lights.len() > MAX_LIGHTS {
        log::warn!(
            "{}: {} lights, of which the first {MAX_LIGHTS} are drawn (the light block's size)",
            scene.path.display(),
            scene.lights.len()
        );
    }
    let mut lights: Vec<GpuLight> = scene
        .lights
        .iter()
        .take(MAX_LIGHTS)
        .map(gpu_light)
        .collect();
    lights.resize(MAX_LIGHTS, GpuLight::default());
    lights
}

/// The vertex, index, light and material-UV buffers, in that order in `made.buffers`.
fn record_buffer_uploads(
    device: &Device,
    scene: &Scene,
    uploader: &mut Uploader,
    made: &mut Made,
) -> Result<()> {
    let lights = gpu_lights(scene);
    let uvs = material_uv_bytes(scene, material_uv_stride(device));
    let buffers: [(&str, vk::BufferUsageFlags, &[u8], Access); 4] = [
        (
            "vertex_buffer",
            vk::BufferUsageFlags::VERTEX_BUFFER,
            as_bytes(&scene.vertices),
            Access::VertexInputRead,
        ),
        (
            "index_buffer",
            vk::BufferUsageFlags::INDEX_BUFFER,
            as_bytes(&scene.indices),
            Access::VertexInputRead,
        ),
        (
            "light_buffer",
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            as_bytes(&lights),
            Access::ShaderBufferRead,
        ),
        (
            "material_uv_buffer",
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            &uvs,
            Access::ShaderBufferRead,
        ),
    ];
    for (name, usage, bytes, consumer) in buffers {
        made.buffers
            .push(uploader.buffer(name, usage, bytes, consumer)?);
    }
    Ok(())
}

/// Every texture (a mip chain where its sampler filters between mips), and one sampler per
/// distinct sampler description, shared by the textures that use it.
fn record_texture_uploads(
    device: &Device,
    scene: &Scene,
    uploader: &mut Uploader,
    made: &mut Made,
) -> Result<()> {
    let mut sampler_slots: HashMap<SamplerDesc, usize> = HashMap::new();
    for texture in &scene.textures {
        let format = if texture.srgb {
            vk::Format::R8G8B8A8_SRGB
        } else {
            vk::Format::R8G8B8A8_UNORM
        };
        let extent = vk::Extent2D {
            width: texture.width,
            height: texture.height,
        };
        let mip_levels = if texture.sampler.mipmap_linear.is_some() {
            mip_levels_for(device, format, extent)
        } else {
            1
        };
        let desc = ImageDesc {
            name: &texture.name,
            format,
            extent,
            usage: vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_DST
                | vk::ImageUsageFlags::TRANSFER_SRC,
            mip_levels,
            samples: vk::SampleCountFlags::TYPE_1,
        };
        made.textures
            .push(uploader.image(&desc, &texture.pixels, Access::FragmentSampledRead)?);
        let slot = match sampler_slots.get(&texture.sampler) {
            Some(&slot) => slot,
            None => {
                made.samplers.push(sampler(device, &texture.sampler)?);
                sampler_slots.insert(texture.sampler, made.samplers.len() - 1);
                made.samplers.len() - 1
            }
        };
        made.texture_samplers.push(slot);
    }
    Ok(())
}

impl GpuScene {
    /// Uploads the scene in one submission. On any error, what was made is destroyed.
    pub fn upload(device: &Device, scene: &Scene) -> Result<GpuScene> {
        check_textures(device, scene)?;
        let mut uploader = Uploader::new(device)?;
        let mut made = Made::default();
        if let Err(e) = record_uploads(device, scene, &mut uploader, &mut made) {
            uploader.abandon();
            made.destroy(device);
            return Err(e);
        }
        if let Err(e) = uploader.finish() {
            made.destroy(device);
            return Err(e);
        }
        let draws = scene
            .draws
            .iter()
            .map(|d| DrawRange {
                first_index: d.first_index,
                index_count: d.index_count,
                vertex_offset: d.vertex_offset,
            })
            .collect();
        let mut buffers = made.buffers.into_iter();
        let (vertex_buffer, index_buffer, light_buffer, material_uv_buffer) = (
            buffers.next().expect("four buffers"),
            buffers.next().expect("four buffers"),
            buffers.next().expect("four buffers"),
            buffers.next().expect("four buffers"),
        );
        Ok(GpuScene {
            draws,
            vertex_buffer,
            index_buffer,
            light_buffer,
            light_count: scene.lights.len().min(MAX_LIGHTS) as u32,
            material_uv_buffer,
            material_uv_stride: material_uv_stride(device),
            textures: made.textures,
            samplers: made.samplers,
            texture_samplers: made.texture_samplers,
        })
    }

    /// Binds the scene's vertex buffer (binding 0) and index buffer (u32).
    pub fn bind_geometry(&self, device: &Device, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is recording; both buffers live as long as the scene.
        unsafe {
            device
                .raw
                .cmd_bind_vertex_buffers(cmd, 0, &[self.vertex_buffer.raw], &[0]);
            device
                .raw
                .cmd_bind_index_buffer(cmd, self.index_buffer.raw, 0, vk::IndexType::UINT32);
        }
    }

    pub fn destroy(self, device: &Device) {
        for sampler in self.samplers {
            // SAFETY: the device is idle (Renderer::destroy waits).
            unsafe { device.raw.destroy_sampler(sampler, None) };
        }
        for texture in self.textures {
            texture.destroy(device);
        }
        self.light_buffer.destroy(device);
        self.material_uv_buffer.destroy(device);
        self.index_buffer.destroy(device);
        self.vertex_buffer.destroy(device);
    }
}

fn gpu_light(light: &crate::scene::Light) -> GpuLight {
    let (kind, inner, outer) = match light.kind {
        LightKind::Directional => (LIGHT_DIRECTIONAL, 1.0, 1.0),
        LightKind::Point => (LIGHT_POINT, 1.0, 1.0),
        LightKind::Spot { inner, outer } => (LIGHT_SPOT, inner.cos(), outer.cos()),
    };
    GpuLight {
        radiance: (light.color * light.intensity).to_array(),
        kind,
        position: light.position.to_array(),
        range: light.range.unwrap_or(0.0),
        direction: light.direction.normalize_or(Vec3::NEG_Y).to_array(),
        inner_cone_cos: inner,
        outer_cone_cos: outer,
        ..Default::default()
    }
}

pub fn sampler(device: &Device, desc: &SamplerDesc) -> Result<vk::Sampler> {
    let filter = |linear| {
        if linear {
            vk::Filter::LINEAR
        } else {
            vk::Filter::NEAREST
        }
    };
    let wrap = |w| match w {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
    };
    let anisotropy =
        device.features.sampler_anisotropy && desc.mipmap_linear.is_some() && desc.min_linear;
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(filter(desc.mag_linear))
        .min_filter(filter(desc.min_linear))
        .mipmap_mode(if desc.mipmap_linear == Some(true) {
            vk::SamplerMipmapMode::LINEAR
        } else {
            vk::SamplerMipmapMode::NEAREST
        })
        .address_mode_u(wrap(desc.wrap_u))
        .address_mode_v(wrap(desc.wrap_v))
        .address_mode_w(vk::SamplerAddressMode::REPEAT)
        .anisotropy_enable(anisotropy)
        .max_anisotropy(MAX_ANISOTROPY.min(device.properties.limits.max_sampler_anisotropy))
        // No mipmapping: clamp to level 0 (glTF NEAREST/LINEAR minification).
        .max_lod(if desc.mipmap_linear.is_some() {
            vk::LOD_CLAMP_NONE
        } else {
            0.0
        });
    // SAFETY: valid create info; anisotropy is enabled only when the feature was.
    let sampler = unsafe { device.raw.create_sampler(&info, None) }.call("vkCreateSampler")?;
    device.set_name(sampler, "texture_sampler");
    Ok(sampler)
}
