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
use crate::vk::image::image_barrier;
use crate::vk::image::{Image, ImageDesc};
use crate::vk::pipeline::ComputeKernel;
use crate::vk::readback::read_image;
use crate::vk::sync::{Access, Contents};
use crate::vk::timing::GpuTimer;
use crate::vk::{Context, Device};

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
        let input = upload_grey(device, grey, extent)?;
        let mut written = Written::new(device, extent)?;
        let pool = descriptor::pool(device, "colorize", 1, &bindings())?;
        let set = descriptor::allocate(device, pool, self.kernel.set_layout, "colorize")?;
        self.write_set(device, set, &input, &written);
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
            self.record(
                device,
                commands.cmd,
                &mut timer,
                set,
                &constants,
                &mut written,
            );
            commands.submit_and_wait(device)?;
            written.read_back(device, &timer)
        })();
        commands.destroy(device);
        if let Some(t) = timer {
            t.destroy(device);
        }
        // SAFETY: the submission finished (or never started).
        unsafe { device.raw.destroy_descriptor_pool(pool, None) };
        written.destroy(device);
        input.destroy(device);
        result
    }

    /// Points the set at the grey input (sampled, nearest) and the two storage images.
    fn write_set(&self, device: &Device, set: vk::DescriptorSet, input: &Image, written: &Written) {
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
            image_info(
                written.color.view,
                vk::ImageLayout::GENERAL,
                vk::Sampler::null(),
            ),
        );
        descriptor::write_image(
            device,
            set,
            binding::COLORIZE_BINDING_LUMINANCE,
            vk::DescriptorType::STORAGE_IMAGE,
            image_info(
                written.luminance.view,
                vk::ImageLayout::GENERAL,
                vk::Sampler::null(),
            ),
        );
    }

    /// Records the run: the timer's reset, both images made writable, the dispatch over every
    /// pixel between the "colorize" timestamps.
    fn record(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        timer: &mut Option<GpuTimer>,
        set: vk::DescriptorSet,
        constants: &ColorizeConstants,
        written: &mut Written,
    ) {
        if let Some(t) = timer.as_mut() {
            t.reset(device, cmd);
        }
        image_barrier(
            device,
            cmd,
            &mut written.color,
            Access::ComputeStorageWrite,
            Contents::Discard,
            "new image → colorize writes",
        );
        image_barrier(
            device,
            cmd,
            &mut written.luminance,
            Access::ComputeStorageWrite,
            Contents::Discard,
            "new image → colorize writes",
        );
        let scope = timer
            .as_mut()
            .and_then(|t| t.begin(device, cmd, "colorize"));
        let extent = written.color.extent;
        let groups = [
            extent.width.div_ceil(WORKGROUP),
            extent.height.div_ceil(WORKGROUP),
            1,
        ];
        self.kernel.dispatch(
            device,
            cmd,
            set,
            as_bytes(std::slice::from_ref(constants)),
            groups,
        );
        if let (Some(t), Some(scope)) = (timer.as_ref(), scope) {
            t.end(device, cmd, scope);
        }
    }

    pub fn destroy(self, context: &Context) {
        let device = &context.device;
        // SAFETY: `run` waits for its submission; nothing else uses the sampler.
        unsafe { device.raw.destroy_sampler(self.sampler, None) };
        self.kernel.destroy(device);
    }
}

/// Uploads the grey image as RGBA8 (grey in red, green and blue), ready for the kernel to sample.
fn upload_grey(device: &Device, grey: &image::GrayImage, extent: vk::Extent2D) -> Result<Image> {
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
    input
}

/// The two images the kernel writes and the CPU reads back.
struct Written {
    /// sRGB-encoded colour.
    color: Image,
    /// Luminance Y of each pixel's linear colour.
    luminance: Image,
}

impl Written {
    fn new(device: &Device, extent: vk::Extent2D) -> Result<Written> {
        let storage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
        let color = Image::new(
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
        let luminance = Image::new(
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
        Ok(Written { color, luminance })
    }

    /// The dispatch's GPU time and both images, after the submission finished.
    fn read_back(&mut self, device: &Device, timer: &Option<GpuTimer>) -> Result<ColorizeOutput> {
        let gpu_ms = match timer {
            Some(t) => t.results(device)?.first().and_then(|p| p.gpu_ms),
            None => None,
        };
        let extent = self.color.extent;
        let pixels = read_image(device, &mut self.color)?;
        let y = read_image(device, &mut self.luminance)?;
        Ok(ColorizeOutput {
            image: image::RgbaImage::from_raw(extent.width, extent.height, pixels)
                .expect("readback size"),
            luminance: y
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
                .collect(),
            gpu_ms,
        })
    }

    fn destroy(self, device: &Device) {
        self.luminance.destroy(device);
        self.color.destroy(device);
    }
}
