//! Tonemap pass: exposure, tone curve and display encoding, HDR → display image.
//!
//! Two forms, because the difference is a lesson:
//! - [`DisplayEncoding::Shader`] (`tonemap.comp.glsl`): a compute shader applies the exact sRGB
//!   curve itself and stores into a UNORM storage image (storage images cannot be `_SRGB`).
//! - [`DisplayEncoding::Hardware`] (`fullscreen.vert.glsl` + `tonemap.frag.glsl`): a fragment
//!   shader writes display-linear values to an `_SRGB` colour attachment and the hardware encodes.
//!
//! Only the form in use is created.

use ash::vk;

use crate::color::tonemap::Operator;
use crate::error::Result;
use crate::gpu_scene::sampler;
use crate::gpu_types::{binding, TonemapConstants, ENCODE_LINEAR, ENCODE_SRGB};
use crate::scene::{SamplerDesc, Wrap};
use crate::shaders;
use crate::vk::buffer::as_bytes;
use crate::vk::descriptor::{self, Binding};
use crate::vk::image::Image;
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DisplayEncoding {
    /// The compute shader applies IEC 61966-2-1 and writes R8G8B8A8_UNORM (or any storage
    /// format it is given, for analysis).
    Shader,
    /// The fragment shader writes linear values; an R8G8B8A8_SRGB attachment encodes them.
    Hardware,
    /// The compute shader writes display-linear values, no encoding (analysis, `avance tonemap`).
    /// Not a display target: not offered on the command line.
    #[value(skip)]
    Linear,
}

impl DisplayEncoding {
    pub fn display_format(self) -> vk::Format {
        match self {
            DisplayEncoding::Shader => vk::Format::R8G8B8A8_UNORM,
            DisplayEncoding::Hardware => vk::Format::R8G8B8A8_SRGB,
            DisplayEncoding::Linear => vk::Format::R32G32B32A32_SFLOAT,
        }
    }

    pub fn display_usage(self) -> vk::ImageUsageFlags {
        match self {
            DisplayEncoding::Shader | DisplayEncoding::Linear => vk::ImageUsageFlags::STORAGE,
            DisplayEncoding::Hardware => vk::ImageUsageFlags::COLOR_ATTACHMENT,
        }
    }
}

/// What one frame asks of the pass.
#[derive(Clone, Copy, Debug)]
pub struct TonemapSettings {
    pub operator: Operator,
    /// Exposure in stops: the HDR value is multiplied by 2^EV.
    pub exposure_ev: f32,
    /// White point of extended Reinhard (linear, after exposure).
    pub white: f32,
    /// Draw the tearing test pattern, its bars moved by this many pixels, instead of the image.
    pub tearing_pattern: Option<f32>,
}

pub struct TonemapPass {
    pub encoding: DisplayEncoding,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    /// Nearest, clamped: the shaders read texels with texelFetch, never filter.
    sampler: vk::Sampler,
}

fn bindings(encoding: DisplayEncoding) -> Vec<Binding> {
    match encoding {
        DisplayEncoding::Shader | DisplayEncoding::Linear => vec![
            (
                binding::TONEMAP_BINDING_HDR,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                vk::ShaderStageFlags::COMPUTE,
            ),
            (
                binding::TONEMAP_BINDING_DISPLAY,
                vk::DescriptorType::STORAGE_IMAGE,
                vk::ShaderStageFlags::COMPUTE,
            ),
        ],
        DisplayEncoding::Hardware => vec![(
            binding::TONEMAP_BINDING_HDR,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::ShaderStageFlags::FRAGMENT,
        )],
    }
}

/// Workgroup edge of `tonemap.comp.glsl` (local_size_x = local_size_y = 8).
const WORKGROUP: u32 = 8;

impl TonemapPass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        encoding: DisplayEncoding,
    ) -> Result<TonemapPass> {
        let bindings = bindings(encoding);
        let set_layout = descriptor::set_layout(device, "tonemap", &bindings)?;
        let stage = match encoding {
            DisplayEncoding::Shader | DisplayEncoding::Linear => vk::ShaderStageFlags::COMPUTE,
            DisplayEncoding::Hardware => vk::ShaderStageFlags::FRAGMENT,
        };
        let push = [vk::PushConstantRange::default()
            .stage_flags(stage)
            .size(std::mem::size_of::<TonemapConstants>() as u32)];
        let layout = pipeline::layout(device, "tonemap", &[set_layout], &push)?;
        let pipeline = match encoding {
            DisplayEncoding::Shader | DisplayEncoding::Linear => {
                let module = shader::module(device, &shaders::TONEMAP_COMP)?;
                let pipeline = pipeline::compute(device, cache, "tonemap", layout, module);
                // SAFETY: the module is not needed once the pipeline exists (or failed).
                unsafe { device.raw.destroy_shader_module(module, None) };
                pipeline?
            }
            DisplayEncoding::Hardware => {
                let vertex = shader::module(device, &shaders::FULLSCREEN_VERT)?;
                let fragment = shader::module(device, &shaders::TONEMAP_FRAG)?;
                let pipeline = pipeline::graphics(
                    device,
                    cache,
                    &GraphicsDesc {
                        name: "tonemap",
                        layout,
                        vertex,
                        fragment: Some(fragment),
                        vertex_bindings: &[],
                        vertex_attributes: &[],
                        cull_mode: vk::CullModeFlags::NONE,
                        color_formats: &[encoding.display_format()],
                        depth_format: None,
                        depth_compare: vk::CompareOp::ALWAYS,
                        depth_bias: false,
                    },
                );
                // SAFETY: as above.
                unsafe {
                    device.raw.destroy_shader_module(vertex, None);
                    device.raw.destroy_shader_module(fragment, None);
                }
                pipeline?
            }
        };
        let pool = descriptor::pool(device, "tonemap", 1, &bindings)?;
        let set = descriptor::allocate(device, pool, set_layout, "tonemap")?;
        let sampler = sampler(
            device,
            &SamplerDesc {
                mag_linear: false,
                min_linear: false,
                mipmap_linear: None,
                wrap_u: Wrap::ClampToEdge,
                wrap_v: Wrap::ClampToEdge,
            },
        )?;
        Ok(TonemapPass {
            encoding,
            set_layout,
            layout,
            pipeline,
            pool,
            set,
            sampler,
        })
    }

    /// Points the pass at its input and output. The set must not be in use (call before the first
    /// frame, or after the device is idle when targets are recreated).
    pub fn bind(&self, device: &Device, hdr: &Image, display: &Image) {
        let hdr_info = vk::DescriptorImageInfo {
            sampler: self.sampler,
            image_view: hdr.view,
            image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        };
        descriptor::write_image(
            device,
            self.set,
            binding::TONEMAP_BINDING_HDR,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            hdr_info,
        );
        if self.encoding != DisplayEncoding::Hardware {
            let display_info = vk::DescriptorImageInfo {
                sampler: vk::Sampler::null(),
                image_view: display.view,
                image_layout: vk::ImageLayout::GENERAL,
            };
            descriptor::write_image(
                device,
                self.set,
                binding::TONEMAP_BINDING_DISPLAY,
                vk::DescriptorType::STORAGE_IMAGE,
                display_info,
            );
        }
    }

    /// The input (as bound) must be in ComputeSampledRead / FragmentSampledRead and `display` in
    /// ComputeStorageWrite / ColorAttachmentWrite, per [`TonemapPass::input_access`] and
    /// [`TonemapPass::output_access`].
    pub fn record(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        display: &Image,
        settings: &TonemapSettings,
    ) {
        let constants = TonemapConstants {
            exposure_scale: (f64::from(settings.exposure_ev)).exp2() as f32,
            op: settings.operator.gpu_code(),
            encode: match self.encoding {
                DisplayEncoding::Shader => ENCODE_SRGB,
                DisplayEncoding::Hardware | DisplayEncoding::Linear => ENCODE_LINEAR,
            },
            white: settings.white,
            pattern: u32::from(settings.tearing_pattern.is_some()),
            pattern_offset: settings.tearing_pattern.unwrap_or(0.0),
            pad0: 0,
            pad1: 0,
        };
        let bytes = as_bytes(std::slice::from_ref(&constants));
        let raw = &device.raw;
        match self.encoding {
            DisplayEncoding::Shader | DisplayEncoding::Linear => {
                let groups_x = display.extent.width.div_ceil(WORKGROUP);
                let groups_y = display.extent.height.div_ceil(WORKGROUP);
                // SAFETY: `cmd` is recording; the set is bound to live images in the layouts
                // named above; the push range matches the layout.
                unsafe {
                    raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
                    raw.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::COMPUTE,
                        self.layout,
                        binding::TONEMAP_SET,
                        &[self.set],
                        &[],
                    );
                    raw.cmd_push_constants(
                        cmd,
                        self.layout,
                        vk::ShaderStageFlags::COMPUTE,
                        0,
                        bytes,
                    );
                    raw.cmd_dispatch(cmd, groups_x, groups_y, 1);
                }
            }
            DisplayEncoding::Hardware => self.record_fragment(device, cmd, display, bytes),
        }
    }

    fn record_fragment(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        display: &Image,
        constants: &[u8],
    ) {
        // Every pixel is written by the fullscreen triangle: nothing to load or clear.
        let color = [vk::RenderingAttachmentInfo::default()
            .image_view(display.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::DONT_CARE)
            .store_op(vk::AttachmentStoreOp::STORE)];
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: display.extent,
        };
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&color);
        let raw = &device.raw;
        // SAFETY: as in `record`.
        unsafe {
            // y down: gl_FragCoord then addresses the HDR image's texels row by row.
            pipeline::begin_rendering(device, cmd, &rendering, display.extent, ClipY::Down);
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                binding::TONEMAP_SET,
                &[self.set],
                &[],
            );
            raw.cmd_push_constants(
                cmd,
                self.layout,
                vk::ShaderStageFlags::FRAGMENT,
                0,
                constants,
            );
            raw.cmd_draw(cmd, 3, 1, 0, 0);
            raw.cmd_end_rendering(cmd);
        }
    }

    pub fn input_access(&self) -> Access {
        match self.encoding {
            DisplayEncoding::Shader | DisplayEncoding::Linear => Access::ComputeSampledRead,
            DisplayEncoding::Hardware => Access::FragmentSampledRead,
        }
    }

    pub fn output_access(&self) -> Access {
        match self.encoding {
            DisplayEncoding::Shader | DisplayEncoding::Linear => Access::ComputeStorageWrite,
            DisplayEncoding::Hardware => Access::ColorAttachmentWrite,
        }
    }

    pub fn destroy(self, device: &Device) {
        // SAFETY: the device is idle.
        unsafe {
            device.raw.destroy_sampler(self.sampler, None);
            device.raw.destroy_descriptor_pool(self.pool, None);
            device.raw.destroy_pipeline(self.pipeline, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// Runs the compute form of the pass once over `values` and reads the results back: display-
/// linear, or sRGB-encoded with `encode_srgb`. For `avance tonemap --gpu` and the colour report.
pub fn tonemap_values(
    context: &crate::vk::Context,
    settings: &TonemapSettings,
    encode_srgb: bool,
    values: &[[f32; 3]],
) -> Result<Vec<[f32; 3]>> {
    use crate::vk::commands::{Commands, Uploader};
    use crate::vk::image::ImageDesc;
    use crate::vk::sync::{image_barrier, Contents};
    /// Rows of the value grid: values.len() is folded into a WIDTH-wide image.
    const WIDTH: u32 = 256;
    let device = &context.device;
    let height = (values.len() as u32).div_ceil(WIDTH).max(1);
    let mut texels = vec![[0f32; 4]; (WIDTH * height) as usize];
    for (texel, v) in texels.iter_mut().zip(values) {
        *texel = [v[0], v[1], v[2], 1.0];
    }
    let extent = vk::Extent2D {
        width: WIDTH,
        height,
    };
    let format = vk::Format::R32G32B32A32_SFLOAT;
    let mut uploader = Uploader::new(device)?;
    let input_desc = ImageDesc {
        name: "tonemap_values.input",
        format,
        extent,
        usage: vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
        mip_levels: 1,
    };
    let input = uploader.image(&input_desc, as_bytes(&texels), Access::ComputeSampledRead);
    uploader.finish()?;
    let input = input?;
    let output_desc = ImageDesc {
        name: "tonemap_values.output",
        format,
        extent,
        usage: vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC,
        mip_levels: 1,
    };
    let mut output = Image::new(device, &output_desc)?;
    let encoding = if encode_srgb {
        DisplayEncoding::Shader
    } else {
        DisplayEncoding::Linear
    };
    let pass = TonemapPass::new(device, &context.pipeline_cache, encoding)?;
    pass.bind(device, &input, &output);
    let commands = Commands::new(device, "tonemap_values")?;
    let result = (|| {
        commands.begin(device)?;
        image_barrier(
            device,
            commands.cmd,
            &mut output,
            Access::ComputeStorageWrite,
            Contents::Discard,
            "new image → tonemap writes",
        );
        pass.record(device, commands.cmd, &output, settings);
        commands.submit_and_wait(device)?;
        crate::vk::readback::read_image(device, &mut output)
    })();
    commands.destroy(device);
    pass.destroy(device);
    output.destroy(device);
    input.destroy(device);
    let bytes = result?;
    Ok(bytes
        .chunks_exact(16)
        .take(values.len())
        .map(|t| [0, 1, 2].map(|c| f32::from_le_bytes(t[c * 4..c * 4 + 4].try_into().unwrap())))
        .collect())
}
