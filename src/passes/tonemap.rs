//! Tonemap pass (`fullscreen.vert.glsl` + `tonemap.frag.glsl`): exposure, tone curve and display
//! encoding, HDR → display image.
//!
//! Where the sRGB encoding happens is a lesson, so both forms exist:
//! - [`DisplayEncoding::Shader`]: the shader applies the exact sRGB curve and writes a UNORM
//!   target;
//! - [`DisplayEncoding::Hardware`]: the shader writes display-linear values to an `_SRGB` target
//!   and the hardware encodes them when it stores.
//!
//! A fragment pass rather than a compute shader: on lavapipe a colour-attachment store measured
//! faster than a storage-image store (docs/frame-cost.md). The operator, the encoding and the
//! tearing pattern are specialization constants; each combination a frame asks for is created on
//! first use and kept.

use std::collections::HashMap;

use ash::vk;

use crate::color::tonemap::{Operator, DEFAULT_REINHARD_WHITE};
use crate::error::Result;
use crate::gpu_types::{
    binding, spec, TonemapConstants, BLOOM_COURSE, BLOOM_MIP, ENCODE_LINEAR, ENCODE_SRGB,
};
use crate::graph::{TargetId, Use};
use crate::passes::bloom::Method;
use crate::passes::fullscreen::{Bound, Fullscreen, InputKind};
use crate::passes::{Pass, Recording};
use crate::shaders;
use crate::vk::buffer::{as_bytes, Buffer};
use crate::vk::commands::{Commands, Uploader};
use crate::vk::descriptor;
use crate::vk::image::image_barrier;
use crate::vk::image::{Image, ImageDesc};
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::sync::{Access, Contents};
use crate::vk::{Context, Device};

/// Exposure in stops when none is given: +1 EV, Uncharted 2's exposure bias of 2, which puts
/// HDR 1.0 at 0.67 display-linear on Hable's curve (0.46 at 0 EV). The one default, used by the
/// library, the CLI and the viewer.
pub const DEFAULT_EXPOSURE_EV: f32 = 1.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DisplayEncoding {
    /// The shader applies IEC 61966-2-1 and writes R8G8B8A8_UNORM.
    Shader,
    /// The shader writes linear values; an R8G8B8A8_SRGB attachment encodes them.
    Hardware,
    /// Display-linear values, no encoding, in RGBA32F (analysis). Not a display target: not
    /// offered on the command line.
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

    fn encodes_in_shader(self) -> bool {
        self == DisplayEncoding::Shader
    }
}

/// What may change from one frame to the next.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    pub operator: Operator,
    /// Exposure in stops: the HDR value is multiplied by 2^EV.
    pub exposure_ev: f32,
    /// White point of extended Reinhard (linear, after exposure).
    pub white: f32,
    /// Draw the tearing test pattern, its bars moved by this many pixels, instead of the image.
    #[serde(skip)]
    pub tearing_pattern: Option<f32>,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            operator: Operator::Hable,
            exposure_ev: DEFAULT_EXPOSURE_EV,
            white: DEFAULT_REINHARD_WHITE as f32,
            tearing_pattern: None,
        }
    }
}

impl Params {
    fn constants(&self) -> TonemapConstants {
        TonemapConstants {
            exposure_scale: f64::from(self.exposure_ev).exp2() as f32,
            white: self.white,
            pattern_offset: self.tearing_pattern.unwrap_or(0.0),
            bloom_weight: 0.0,
            vignette: Default::default(),
        }
    }
}

/// The pipelines of the tonemap shader over any pair of images (the frame's pass, and `avance
/// tonemap --gpu`).
pub struct TonemapKernel {
    encode_srgb: bool,
    /// Reads the exposure pass's buffer (`tonemap_auto.frag.glsl`) instead of the push constant.
    auto_exposure: bool,
    /// The bloom's composite folded in (`tonemap_*bloom.frag.glsl`): which one.
    bloom: Option<Method>,
    /// The vignetting folded in (after the bloom): which falloff.
    vignette: Option<crate::passes::vignette::Mode>,
    /// Alpha holds the encoded colour's luma (for FXAA), else 1.
    luma_alpha: bool,
    format: vk::Format,
    fullscreen: Fullscreen,
    pipelines: HashMap<(Operator, bool), vk::Pipeline>,
}

impl TonemapKernel {
    /// Writes `format` targets, encoding sRGB in the shader when `encode_srgb`; with
    /// `auto_exposure`, the exposure comes from the exposure pass's buffer; with `bloom`, the
    /// bloom's composite of that method is applied first.
    pub fn new(
        device: &Device,
        frame_layout: vk::DescriptorSetLayout,
        encode_srgb: bool,
        format: vk::Format,
        auto_exposure: bool,
        bloom: Option<Method>,
    ) -> Result<TonemapKernel> {
        let mut inputs = vec![(binding::TONEMAP_BINDING_HDR, InputKind::Texels)];
        if auto_exposure {
            inputs.push((binding::TONEMAP_BINDING_EXPOSURE, InputKind::Buffer));
        }
        // Both composites sample the bloom bilinearly (the mip chain's level 0 at the pixel's
        // centre: the ¾–¼ weights of a 2× upsample).
        if bloom.is_some() {
            inputs.push((binding::TONEMAP_BINDING_BLOOM, InputKind::Filtered));
        }
        let fragment = match (auto_exposure, bloom.is_some()) {
            (true, true) => &shaders::TONEMAP_AUTO_BLOOM_FRAG,
            (true, false) => &shaders::TONEMAP_AUTO_FRAG,
            (false, true) => &shaders::TONEMAP_BLOOM_FRAG,
            (false, false) => &shaders::TONEMAP_FRAG,
        };
        Ok(TonemapKernel {
            encode_srgb,
            auto_exposure,
            bloom,
            vignette: None,
            luma_alpha: false,
            format,
            fullscreen: Fullscreen::with_inputs(
                device,
                "tonemap",
                frame_layout,
                fragment,
                binding::TONEMAP_SET,
                &inputs,
                std::mem::size_of::<TonemapConstants>() as u32,
            )?,
            pipelines: HashMap::new(),
        })
    }

    /// Points the kernel at its input (the device idle, or before the first frame).
    pub fn bind(&self, device: &Device, hdr: &Image) {
        self.bind_all(device, hdr, None, None);
    }

    /// Points the kernel at its input, the exposure buffer (auto exposure) and the bloom's
    /// level to composite (a view of one mip), each given exactly when the kernel reads it.
    pub fn bind_all(
        &self,
        device: &Device,
        hdr: &Image,
        exposure: Option<&Buffer>,
        bloom: Option<vk::ImageView>,
    ) {
        assert_eq!(
            exposure.is_some(),
            self.auto_exposure,
            "the exposure buffer"
        );
        assert_eq!(bloom.is_some(), self.bloom.is_some(), "the bloom's level");
        let mut bound = vec![Bound::View(hdr.view)];
        bound.extend(exposure.map(Bound::Buffer));
        bound.extend(bloom.map(Bound::View));
        self.fullscreen.bind_all(device, &bound);
    }

    /// The pipeline of `operator` (or of the tearing pattern), created on first use.
    pub fn prepare(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        params: &Params,
    ) -> Result<()> {
        let key = (params.operator, params.tearing_pattern.is_some());
        if self.pipelines.contains_key(&key) {
            return Ok(());
        }
        let encode = match self.encode_srgb {
            true => ENCODE_SRGB,
            false => ENCODE_LINEAR,
        };
        let mut constants = Specialization::new()
            .with(spec::TONEMAP_SPEC_OPERATOR, params.operator.gpu_code())
            .with(spec::TONEMAP_SPEC_ENCODE, encode)
            .with(spec::TONEMAP_SPEC_PATTERN, u32::from(key.1))
            .with(spec::TONEMAP_SPEC_LUMA, u32::from(self.luma_alpha));
        if let Some(method) = self.bloom {
            let code = match method {
                Method::Mip => BLOOM_MIP,
                Method::Course => BLOOM_COURSE,
            };
            constants = constants.with(spec::TONEMAP_SPEC_BLOOM, code);
        }
        if let Some(mode) = self.vignette {
            let code = crate::passes::vignette::code(mode) + 1;
            constants = constants.with(spec::TONEMAP_SPEC_VIGNETTE, code);
        }
        let name = format!(
            "tonemap[{:?}{}]",
            key.0,
            if key.1 { ", pattern" } else { "" }
        );
        let pipeline = self
            .fullscreen
            .pipeline(device, cache, &name, self.format, &constants)?;
        self.pipelines.insert(key, pipeline);
        Ok(())
    }

    /// Draws into `display` (an attachment whose view covers `extent`) with the pipeline
    /// [`TonemapKernel::prepare`] made for `params`; `folded` holds the folded composite's
    /// intensity and the folded vignetting's constants (unused without them).
    pub fn record(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        display: vk::RenderingAttachmentInfo,
        extent: vk::Extent2D,
        params: &Params,
        folded: Folded,
    ) {
        let pipeline = self.pipelines[&(params.operator, params.tearing_pattern.is_some())];
        let constants = TonemapConstants {
            bloom_weight: folded.bloom_weight,
            vignette: folded.vignette,
            ..params.constants()
        };
        self.fullscreen.record(
            device,
            cmd,
            pipeline,
            display,
            extent,
            as_bytes(std::slice::from_ref(&constants)),
        );
    }

    pub fn destroy(self, device: &Device) {
        for pipeline in self.pipelines.into_values() {
            // SAFETY: the device is idle.
            unsafe { device.raw.destroy_pipeline(pipeline, None) };
        }
        self.fullscreen.destroy(device);
    }
}

/// What the tonemap folds in, this frame: the bloom composite's intensity, the vignetting's
/// constants.
#[derive(Clone, Copy, Debug, Default)]
pub struct Folded {
    pub bloom_weight: f32,
    pub vignette: crate::gpu_types::VignetteConstants,
}

/// The frame's tonemap pass: `hdr` (the post chain's output) → `display`.
pub struct TonemapPass {
    kernel: TonemapKernel,
    hdr: TargetId,
    display: TargetId,
    /// The exposure buffer, with auto exposure.
    exposure: Option<TargetId>,
    /// The bloom composited here: (method, the target whose mip 0 holds the bloom).
    bloom: Option<(Method, TargetId)>,
}

impl TonemapPass {
    pub fn new(
        device: &Device,
        frame_layout: vk::DescriptorSetLayout,
        encoding: DisplayEncoding,
        hdr: TargetId,
        display: TargetId,
        exposure: Option<TargetId>,
        bloom: Option<(Method, TargetId)>,
    ) -> Result<TonemapPass> {
        Ok(TonemapPass {
            kernel: TonemapKernel::new(
                device,
                frame_layout,
                encoding.encodes_in_shader(),
                encoding.display_format(),
                exposure.is_some(),
                bloom.map(|b| b.0),
            )?,
            hdr,
            display,
            exposure,
            bloom,
        })
    }
}

impl TonemapPass {
    /// Writes the encoded colour's luma into alpha (FXAA's input), before the first frame.
    pub fn with_luma_alpha(mut self) -> TonemapPass {
        self.kernel.luma_alpha = true;
        self
    }

    /// Folds the vignetting in (after the bloom), before the first frame: no vignette pass and
    /// no image between it and the tonemap.
    pub fn with_vignette(mut self, mode: Option<crate::passes::vignette::Mode>) -> TonemapPass {
        self.kernel.vignette = mode;
        self
    }
}

impl Pass for TonemapPass {
    fn name(&self) -> &str {
        "tonemap"
    }

    fn uses(&self) -> Vec<Use> {
        let mut uses = vec![Use::read(self.hdr, Access::FragmentSampledRead)];
        if let Some(exposure) = self.exposure {
            uses.push(Use::read(exposure, Access::FragmentBufferRead));
        }
        if let Some((_, bloom)) = self.bloom {
            uses.push(Use::read(bloom, Access::FragmentSampledRead).mip(0));
        }
        // Every pixel is written by the fullscreen triangle: nothing to load or clear.
        uses.push(Use::write(self.display, Access::ColorAttachmentWrite));
        uses
    }

    fn bind(&mut self, device: &Device, graph: &crate::graph::Graph) {
        let exposure = self.exposure.map(|e| graph.buffer(e));
        let bloom = self.bloom.map(|(_, b)| graph.image(b).level_view(0));
        self.kernel
            .bind_all(device, graph.image(self.hdr), exposure, bloom);
    }

    fn prepare(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        inputs: &crate::passes::FrameInputs,
    ) -> Result<()> {
        self.kernel.prepare(device, cache, &inputs.params.tonemap)
    }

    fn record(&self, r: &Recording) {
        let extent = r.graph.image(self.display).extent;
        self.kernel.record(
            r.device,
            r.cmd,
            r.attachment(self.display),
            extent,
            &r.inputs.params.tonemap,
            Folded {
                bloom_weight: r.inputs.params.bloom.intensity,
                vignette: match self.kernel.vignette {
                    Some(_) => crate::passes::vignette::constants(r.inputs),
                    None => Default::default(),
                },
            },
        );
    }

    fn destroy(self: Box<Self>, device: &Device) {
        self.kernel.destroy(device);
    }
}

/// Rows of a value grid: the values are folded into an image this wide.
const VALUE_GRID_WIDTH: u32 = 256;

/// Runs the tonemap shader once over `values` (one texel each, alpha 1) into a `format` image
/// and returns its bytes, row by row (the grid is `VALUE_GRID_WIDTH` (256) wide). For `avance
/// tonemap --gpu`, the colour report and the tests.
pub fn tonemap_texels(
    context: &Context,
    params: &Params,
    encode_srgb: bool,
    format: vk::Format,
    values: &[[f32; 3]],
) -> Result<Vec<u8>> {
    let device = &context.device;
    // The kernel's layout starts with the frame set; nothing here reads it, so it is empty.
    let frame_layout = descriptor::set_layout(device, "tonemap_values.frame", &[])?;
    let result = match TonemapKernel::new(device, frame_layout, encode_srgb, format, false, None) {
        Ok(mut kernel) => {
            let result = run_once(context, &mut kernel, params, format, values);
            kernel.destroy(device);
            result
        }
        Err(e) => Err(e),
    };
    // SAFETY: the kernel (and its pipeline layout) is gone and the device idle.
    unsafe { device.raw.destroy_descriptor_set_layout(frame_layout, None) };
    result
}

fn run_once(
    context: &Context,
    kernel: &mut TonemapKernel,
    params: &Params,
    format: vk::Format,
    values: &[[f32; 3]],
) -> Result<Vec<u8>> {
    let device = &context.device;
    let (texels, extent) = value_grid(values);
    let (input, mut output) = grid_images(device, &texels, extent, format)?;
    let result = draw_once(context, kernel, params, &input, &mut output);
    output.destroy(device);
    input.destroy(device);
    result
}

/// `values` as RGBA texels (alpha 1) of a grid `VALUE_GRID_WIDTH` wide, the rest of its last row
/// zero, and the grid's extent.
fn value_grid(values: &[[f32; 3]]) -> (Vec<[f32; 4]>, vk::Extent2D) {
    let height = (values.len() as u32).div_ceil(VALUE_GRID_WIDTH).max(1);
    let mut texels = vec![[0f32; 4]; (VALUE_GRID_WIDTH * height) as usize];
    for (texel, v) in texels.iter_mut().zip(values) {
        *texel = [v[0], v[1], v[2], 1.0];
    }
    let extent = vk::Extent2D {
        width: VALUE_GRID_WIDTH,
        height,
    };
    (texels, extent)
}

/// The grid uploaded as an RGBA32F image the fragment stage samples, and the `format` image
/// the kernel draws into and the CPU reads back.
fn grid_images(
    device: &Device,
    texels: &[[f32; 4]],
    extent: vk::Extent2D,
    format: vk::Format,
) -> Result<(Image, Image)> {
    let desc = |name, format, usage| ImageDesc {
        name,
        format,
        extent,
        usage,
        mip_levels: 1,
        samples: vk::SampleCountFlags::TYPE_1,
    };
    let mut uploader = Uploader::new(device)?;
    let input = uploader.image(
        &desc(
            "tonemap_values.input",
            vk::Format::R32G32B32A32_SFLOAT,
            vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
        ),
        as_bytes(texels),
        Access::FragmentSampledRead,
    );
    uploader.finish()?;
    let input = input?;
    let output = Image::new(
        device,
        &desc(
            "tonemap_values.output",
            format,
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
        ),
    );
    match output {
        Ok(output) => Ok((input, output)),
        Err(e) => {
            input.destroy(device);
            Err(e)
        }
    }
}

/// Draws `input` through the kernel into `output` in one submission, waited on, and reads
/// `output` back.
fn draw_once(
    context: &Context,
    kernel: &mut TonemapKernel,
    params: &Params,
    input: &Image,
    output: &mut Image,
) -> Result<Vec<u8>> {
    let device = &context.device;
    let extent = output.extent;
    let commands = Commands::new(device, "tonemap_values");
    commands.and_then(|commands| {
        let result = (|| {
            kernel.bind(device, input);
            kernel.prepare(device, &context.pipeline_cache, params)?;
            commands.begin(device)?;
            image_barrier(
                device,
                commands.cmd,
                output,
                Access::ColorAttachmentWrite,
                Contents::Discard,
                "new image → tonemap writes",
            );
            let attachment = vk::RenderingAttachmentInfo::default()
                .image_view(output.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::DONT_CARE)
                .store_op(vk::AttachmentStoreOp::STORE);
            kernel.record(
                device,
                commands.cmd,
                attachment,
                extent,
                params,
                Folded::default(),
            );
            commands.submit_and_wait(device)?;
            crate::vk::readback::read_image(device, output)
        })();
        commands.destroy(device);
        result
    })
}

/// [`tonemap_texels`] into RGBA32F: display-linear values, or sRGB-encoded with `encode_srgb`.
pub fn tonemap_values(
    context: &Context,
    params: &Params,
    encode_srgb: bool,
    values: &[[f32; 3]],
) -> Result<Vec<[f32; 3]>> {
    let bytes = tonemap_texels(
        context,
        params,
        encode_srgb,
        vk::Format::R32G32B32A32_SFLOAT,
        values,
    )?;
    Ok(bytes
        .chunks_exact(16)
        .take(values.len())
        .map(|t| [0, 1, 2].map(|c| f32::from_le_bytes(t[c * 4..c * 4 + 4].try_into().unwrap())))
        .collect())
}
