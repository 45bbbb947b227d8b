//! Colorize pass (`colorize.comp.glsl`): the course's face colouring of a grey image, one
//! bisection per pixel. Used standalone by `avance colorize` and the colour report.

use ash::vk;

use crate::color::colorize::Method;
use crate::error::Result;
use crate::gpu_scene::sampler;
use crate::gpu_types::{binding, ColorizeConstants};
use crate::scene::SamplerDesc;
use crate::shaders;
use crate::vk::buffer::as_bytes;
use crate::vk::commands::{Commands, Uploader};
use crate::vk::descriptor::{self, Binding};
use crate::vk::image::{Image, ImageDesc};
use crate::vk::pipeline::ComputeKernel;
use crate::vk::readback::read_image;
use crate::vk::sync::{image_barrier, Access, Contents};
use crate::vk::timing::GpuTimer;
use crate::vk::Context;

/// Workgroup edge (local_size_x = local_size_y = 8).
const WORKGROUP: u32 = 8;

pub struct ColorizeOutput {
    /// sRGB-encoded colour.
    pub image: image::RgbaImage,
    /// Luminance Y of each pixel's linear colour, before 8-bit quantisation.
    pub luminance: Vec<f32>,
    pub gpu_ms: Option<f64>,
}

pub struct ColorizePass {
    kernel: ComputeKernel,
    /// Nearest: the shader reads texels with texelFetch.
    sampler: vk::Sampler,
}

fn bindings() -> [Binding; 3] {
    let compute = vk::ShaderStageFlags::COMPUTE;
    [
        (
            binding::COLORIZE_BINDING_GREY,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            compute,
        ),
        (
            binding::COLORIZE_BINDING_COLOR,
            vk::DescriptorType::STORAGE_IMAGE,
            compute,
        ),
        (
            binding::COLORIZE_BINDING_LUMINANCE,
            vk::DescriptorType::STORAGE_IMAGE,
            compute,
        ),
    ]
}

impl ColorizePass {
    pub fn new(context: &Context) -> Result<ColorizePass> {
        let device = &context.device;
        let size = std::mem::size_of::<ColorizeConstants>() as u32;
        let kernel = ComputeKernel::new(
            device,
            &context.pipeline_cache,
            "colorize",
            &shaders::COLORIZE_COMP,
            &bindings(),
            size,
        )?;
        let nearest = SamplerDesc::clamped(false);
        let sampler = match sampler(device, &nearest) {
            Ok(sampler) => sampler,
            Err(e) => {
                kernel.destroy(device);
                return Err(e);
            }
        };
        Ok(ColorizePass { kernel, sampler })
    }

    pub fn run(
        &self,
        context: &Context,
        grey: &image::GrayImage,
        base_hue: f64,
        bands: u32,
        method: Method,
    ) -> Result<ColorizeOutput> {
        let device = &context.device;
        let extent = vk::Extent2D {
            width: grey.width(),
            height: grey.height(),
        };
        let rgba: Vec<u8> = grey.as_raw().iter().flat_map(|&g| [g, g, g, 255]).collect();
        let mut uploader = Uploader::new(device)?;
        let input_desc = ImageDesc {
            name: "colorize.grey",
            format: vk::Format::R8G8B8A8_UNORM,
            extent,
            usage: vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
            mip_levels: 1,
            samples: vk::SampleCountFlags::TYPE_1,
        };
        let input = uploader.image(&input_desc, &rgba, Access::ComputeSampledRead);
        uploader.finish()?;
        let input = input?;
        let storage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
        let mut color = Image::new(
            device,
            &ImageDesc {
                name: "colorize.color",
                format: vk::Format::R8G8B8A8_UNORM,
                extent,
                usage: storage,
                mip_levels: 1,
                samples: vk::SampleCountFlags::TYPE_1,
            },
        )?;
        let mut luminance = Image::new(
            device,
            &ImageDesc {
                name: "colorize.luminance",
                format: vk::Format::R32_SFLOAT,
                extent,
                usage: storage,
                mip_levels: 1,
                samples: vk::SampleCountFlags::TYPE_1,
            },
        )?;
        let pool = descriptor::pool(device, "colorize", 1, &bindings())?;
        let set = descriptor::allocate(device, pool, self.kernel.set_layout, "colorize")?;
        let image_info = |view, layout, sampler| vk::DescriptorImageInfo {
            sampler,
            image_view: view,
            image_layout: layout,
        };
        descriptor::write_image(
            device,
            set,
            binding::COLORIZE_BINDING_GREY,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            image_info(
                input.view,
                vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                self.sampler,
            ),
        );
        descriptor::write_image(
            device,
            set,
            binding::COLORIZE_BINDING_COLOR,
            vk::DescriptorType::STORAGE_IMAGE,
            image_info(color.view, vk::ImageLayout::GENERAL, vk::Sampler::null()),
        );
        descriptor::write_image(
            device,
            set,
            binding::COLORIZE_BINDING_LUMINANCE,
            vk::DescriptorType::STORAGE_IMAGE,
            image_info(
                luminance.view,
                vk::ImageLayout::GENERAL,
                vk::Sampler::null(),
            ),
        );
        let mut timer = GpuTimer::new(device, "colorize.timestamps", 1)?;
        let commands = Commands::new(device, "colorize")?;
        let constants = ColorizeConstants {
            base_hue: base_hue as f32,
            bands,
            method: method.gpu_code(),
            pad0: 0,
        };
        let result = (|| -> Result<ColorizeOutput> {
            commands.begin(device)?;
            let cmd = commands.cmd;
            if let Some(t) = &mut timer {
                t.reset(device, cmd);
            }
            image_barrier(
                device,
                cmd,
                &mut color,
                Access::ComputeStorageWrite,
                Contents::Discard,
                "new image → colorize writes",
            );
            image_barrier(
                device,
                cmd,
                &mut luminance,
                Access::ComputeStorageWrite,
                Contents::Discard,
                "new image → colorize writes",
            );
            let scope = timer
                .as_mut()
                .and_then(|t| t.begin(device, cmd, "colorize"));
            let groups = [
                extent.width.div_ceil(WORKGROUP),
                extent.height.div_ceil(WORKGROUP),
                1,
            ];
            self.kernel.dispatch(
                device,
                cmd,
                set,
                as_bytes(std::slice::from_ref(&constants)),
                groups,
            );
            if let (Some(t), Some(scope)) = (&timer, scope) {
                t.end(device, cmd, scope);
            }
            commands.submit_and_wait(device)?;
            let gpu_ms = match &timer {
                Some(t) => t.results(device)?.first().and_then(|p| p.gpu_ms),
                None => None,
            };
            let pixels = read_image(device, &mut color)?;
            let y = read_image(device, &mut luminance)?;
            Ok(ColorizeOutput {
                image: image::RgbaImage::from_raw(extent.width, extent.height, pixels)
                    .expect("readback size"),
                luminance: y
                    .chunks_exact(4)
                    .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
                    .collect(),
                gpu_ms,
            })
        })();
        commands.destroy(device);
        if let Some(t) = timer {
            t.destroy(device);
        }
        // SAFETY: the submission finished (or never started).
        unsafe { device.raw.destroy_descriptor_pool(pool, None) };
        luminance.destroy(device);
        color.destroy(device);
        input.destroy(device);
        result
    }

    pub fn destroy(self, context: &Context) {
        let device = &context.device;
        // SAFETY: `run` waits for its submission; nothing else uses the sampler.
        unsafe { device.raw.destroy_sampler(self.sampler, None) };
        self.kernel.destroy(device);
    }
}
