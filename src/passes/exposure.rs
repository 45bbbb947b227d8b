//! Auto exposure: `exposure_histogram` (`exposure_histogram.comp.glsl`) counts the HDR image's
//! log2 luminances into 128 bins (one texel per stride² cell, [`metering_stride`]), then `exposure` (`exposure.comp.glsl`) meters the 50–95 %
//! window, maps it to middle grey, clamps and adapts; the tonemap reads the adapted EV from the
//! exposure buffer (`tonemap_auto.frag.glsl`). Both buffers are persistent graph targets: the
//! adapted exposure is the state a frame hands to the next.
//!
//! Compute passes (histograms need atomics); on lavapipe a dispatch is not bracketed by its own
//! timestamps, so their cost is measured by wall time (`bench --without exposure`), see docs/frame-cost.md.
//! CPU reference: [`crate::reference::exposure`].

use ash::vk;

use crate::error::Result;
use crate::gpu_scene::sampler;
use crate::gpu_types::{
    binding, ExposureConstants, ExposureHistogram, ExposureState, HistogramConstants,
    EXPOSURE_BINS, EXPOSURE_GROUP,
};
use crate::graph::{Graph, TargetDesc, TargetId, Use};
use crate::passes::{Pass, Recording};
use crate::reference::exposure::{Bins, Metering};
use crate::scene::SamplerDesc;
use crate::shaders;
use crate::vk::buffer::as_bytes;
use crate::vk::descriptor::{self, Binding};
use crate::vk::pipeline::{ComputeKernel, PipelineCache};
use crate::vk::sync::Access;
use crate::vk::Device;

/// log2 luminance range of the histogram: 32 stops, 1e-5 to 65536, so that the darkest corner
/// the forward pass can write above zero and the HDR ceiling (65504) both have a bin; with 128
/// bins a bin is ¼ EV.
pub const DEFAULT_MIN_LOG2: f32 = -16.0;
pub const DEFAULT_MAX_LOG2: f32 = 16.0;
/// The metering window: ranks 50 % to 95 % of the finite texels.
pub const DEFAULT_WINDOW: (f32, f32) = (0.5, 0.95);
/// The exposure clamp, stops: ±12 EV around 0 covers a moonlit night to the sun-lit snow of a
/// linear HDR scene whose sun is ~3 (what the glTF scenes here use).
pub const DEFAULT_RANGE: (f32, f32) = (-12.0, 12.0);
/// Adaptation time constants, seconds: towards a brighter scene (light adaptation, fast) and
/// towards a darker one (dark adaptation, slower). The eye's own take minutes for full dark
/// adaptation; games use seconds so that the effect is seen.
pub const DEFAULT_ADAPT: (f32, f32) = (0.5, 2.0);

/// The histogram's range (creation time: it sizes nothing, but the bins' meaning is fixed).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    pub min_log2: f32,
    pub max_log2: f32,
    /// Meter one texel per stride × stride cell; None: [`metering_stride`] of the frame.
    pub stride: Option<u32>,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            min_log2: DEFAULT_MIN_LOG2,
            max_log2: DEFAULT_MAX_LOG2,
            stride: None,
        }
    }
}

impl Config {
    pub fn bins(&self) -> Bins {
        Bins {
            count: EXPOSURE_BINS,
            min_log2: f64::from(self.min_log2),
            max_log2: f64::from(self.max_log2),
        }
    }
}

/// What may change between frames.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    /// Stops added to the metered exposure.
    pub compensation: f32,
    /// (min, max) of the exposure, stops.
    pub range: (f32, f32),
    /// (towards brighter, towards darker) time constants, seconds.
    pub adapt: (f32, f32),
    /// The metering window's rank fractions.
    pub window: (f32, f32),
    /// Seconds since the previous frame; None: the measured frame interval.
    pub dt: Option<f32>,
    /// Apply each frame's target at once (no adaptation).
    pub instant: bool,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            compensation: 0.0,
            range: DEFAULT_RANGE,
            adapt: DEFAULT_ADAPT,
            window: DEFAULT_WINDOW,
            dt: None,
            instant: false,
        }
    }
}

impl Params {
    pub fn metering(&self) -> Metering {
        Metering {
            low: f64::from(self.window.0),
            high: f64::from(self.window.1),
            compensation: f64::from(self.compensation),
            min_ev: f64::from(self.range.0),
            max_ev: f64::from(self.range.1),
        }
    }
}

/// Texels the histogram meters at least: one per stride × stride cell is kept. 65536 is a 256²
/// grid, far more than a camera's metering zones; a 720p frame meters one texel in 9 (102 400).
pub const METERED_TEXELS: u32 = 1 << 16;

/// The histogram's stride for a `width`×`height` frame: the largest whole stride that still
/// keeps at least [`METERED_TEXELS`] texels (1 for frames up to 256×256 and a little beyond).
pub fn metering_stride(width: u32, height: u32) -> u32 {
    let pixels = f64::from(width) * f64::from(height);
    ((pixels / f64::from(METERED_TEXELS)).sqrt().floor() as u32).max(1)
}

/// The texels the histogram meters in a `width`×`height` image (row-major) with `stride`, for
/// the CPU reference: each stride cell's centre.
pub fn metered_texels(texels: &[[f32; 4]], width: u32, height: u32, stride: u32) -> Vec<[f32; 4]> {
    let stride = stride.max(1);
    let mut kept = Vec::new();
    for y in (0..height.div_ceil(stride)).map(|j| j * stride + stride / 2) {
        for x in (0..width.div_ceil(stride)).map(|i| i * stride + stride / 2) {
            if x < width && y < height {
                kept.push(texels[(y * width + x) as usize]);
            }
        }
    }
    kept
}

/// The two buffers of the exposure passes, as graph targets.
pub fn histogram_target() -> TargetDesc {
    TargetDesc::buffer(
        "exposure_histogram",
        std::mem::size_of::<ExposureHistogram>() as u64,
    )
    .persistent()
}

pub fn state_target() -> TargetDesc {
    TargetDesc::buffer("exposure", std::mem::size_of::<ExposureState>() as u64).persistent()
}

/// What the exposure pass left in its buffer (`ExposureState`), decoded.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Metered {
    /// The adapted exposure, stops (what the tonemap applies).
    pub ev: f32,
    /// What the last frame asked for, stops.
    pub target_ev: f32,
    /// Mean log2 luminance of the metering window.
    pub scene_ev: f32,
    /// Texels binned and texels excluded (NaN, ±Inf) in the last frame.
    pub finite: u32,
    pub non_finite: u32,
    /// The last frame's histogram.
    pub histogram: Vec<u32>,
}

/// Decodes the exposure buffer's bytes (the `ExposureState` layout).
pub fn decode_state(bytes: &[u8]) -> Metered {
    let word = |i: usize| u32::from_le_bytes(bytes[i * 4..i * 4 + 4].try_into().unwrap());
    let histogram_start = std::mem::offset_of!(ExposureState, histogram) / 4;
    Metered {
        ev: f32::from_bits(word(0)),
        target_ev: f32::from_bits(word(1)),
        scene_ev: f32::from_bits(word(2)),
        finite: word(4),
        non_finite: word(5),
        histogram: (0..EXPOSURE_BINS)
            .map(|i| word(histogram_start + i))
            .collect(),
    }
}

/// A compute kernel with its one descriptor set.
struct Kernel {
    kernel: ComputeKernel,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
}

impl Kernel {
    fn new(
        device: &Device,
        cache: &PipelineCache,
        name: &str,
        spirv: &shaders::Spirv,
        bindings: &[Binding],
        push_bytes: usize,
    ) -> Result<Kernel> {
        let kernel = ComputeKernel::new(device, cache, name, spirv, bindings, push_bytes as u32)?;
        let pool = match descriptor::pool(device, name, 1, bindings) {
            Ok(pool) => pool,
            Err(e) => {
                kernel.destroy(device);
                return Err(e);
            }
        };
        match descriptor::allocate(device, pool, kernel.set_layout, name) {
            Ok(set) => Ok(Kernel { kernel, pool, set }),
            Err(e) => {
                // SAFETY: nothing was allocated from the pool.
                unsafe { device.raw.destroy_descriptor_pool(pool, None) };
                kernel.destroy(device);
                Err(e)
            }
        }
    }

    fn destroy(self, device: &Device) {
        // SAFETY: the device is idle.
        unsafe { device.raw.destroy_descriptor_pool(self.pool, None) };
        self.kernel.destroy(device);
    }
}

const COMPUTE: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const STORAGE: vk::DescriptorType = vk::DescriptorType::STORAGE_BUFFER;

/// `exposure_histogram`: HDR image → histogram (added to; the exposure pass clears it).
pub struct HistogramPass {
    kernel: Kernel,
    sampler: vk::Sampler,
    config: Config,
    hdr: TargetId,
    histogram: TargetId,
}

impl HistogramPass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        config: Config,
        hdr: TargetId,
        histogram: TargetId,
    ) -> Result<HistogramPass> {
        let bindings = [
            (
                binding::EXPOSURE_BINDING_HDR,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                COMPUTE,
            ),
            (binding::EXPOSURE_BINDING_HISTOGRAM, STORAGE, COMPUTE),
        ];
        let size = std::mem::size_of::<HistogramConstants>();
        let kernel = Kernel::new(
            device,
            cache,
            "exposure_histogram",
            &shaders::EXPOSURE_HISTOGRAM_COMP,
            &bindings,
            size,
        )?;
        let nearest = SamplerDesc::clamped(false);
        let sampler = match sampler(device, &nearest) {
            Ok(s) => s,
            Err(e) => {
                kernel.destroy(device);
                return Err(e);
            }
        };
        Ok(HistogramPass {
            kernel,
            sampler,
            config,
            hdr,
            histogram,
        })
    }
}

impl Pass for HistogramPass {
    fn name(&self) -> &str {
        "exposure_histogram"
    }

    fn uses(&self) -> Vec<Use> {
        vec![
            Use::read(self.hdr, Access::ComputeSampledRead),
            Use::read(self.histogram, Access::ComputeBufferReadWrite),
        ]
    }

    fn bind(&mut self, device: &Device, graph: &Graph) {
        let set = self.kernel.set;
        descriptor::write_image(
            device,
            set,
            binding::EXPOSURE_BINDING_HDR,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::DescriptorImageInfo {
                sampler: self.sampler,
                image_view: graph.image(self.hdr).view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            },
        );
        let histogram = graph.buffer(self.histogram).raw;
        descriptor::write_buffer(
            device,
            set,
            binding::EXPOSURE_BINDING_HISTOGRAM,
            STORAGE,
            histogram,
        );
    }

    fn record(&self, r: &Recording) {
        let extent = r.graph.image(self.hdr).extent;
        let stride = self
            .config
            .stride
            .unwrap_or_else(|| metering_stride(extent.width, extent.height))
            .max(1);
        let constants = HistogramConstants {
            min_log2: self.config.min_log2,
            max_log2: self.config.max_log2,
            width: extent.width,
            height: extent.height,
            stride,
            pad0: 0,
            pad1: 0,
            pad2: 0,
        };
        let groups = [
            extent.width.div_ceil(stride).div_ceil(EXPOSURE_GROUP),
            extent.height.div_ceil(stride).div_ceil(EXPOSURE_GROUP),
            1,
        ];
        let bytes = as_bytes(std::slice::from_ref(&constants));
        self.kernel
            .kernel
            .dispatch(r.device, r.cmd, self.kernel.set, bytes, groups);
    }

    fn destroy(self: Box<Self>, device: &Device) {
        // SAFETY: the device is idle.
        unsafe { device.raw.destroy_sampler(self.sampler, None) };
        self.kernel.destroy(device);
    }
}

/// `exposure`: histogram → adapted exposure (and the histogram cleared).
pub struct ExposurePass {
    kernel: Kernel,
    config: Config,
    histogram: TargetId,
    state: TargetId,
}

impl ExposurePass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        config: Config,
        histogram: TargetId,
        state: TargetId,
    ) -> Result<ExposurePass> {
        let bindings = [
            (binding::EXPOSURE_BINDING_HISTOGRAM, STORAGE, COMPUTE),
            (binding::EXPOSURE_BINDING_STATE, STORAGE, COMPUTE),
        ];
        let size = std::mem::size_of::<ExposureConstants>();
        let kernel = Kernel::new(
            device,
            cache,
            "exposure",
            &shaders::EXPOSURE_COMP,
            &bindings,
            size,
        )?;
        Ok(ExposurePass {
            kernel,
            config,
            histogram,
            state,
        })
    }
}

impl Pass for ExposurePass {
    fn name(&self) -> &str {
        "exposure"
    }

    fn uses(&self) -> Vec<Use> {
        vec![
            Use::read(self.histogram, Access::ComputeBufferReadWrite),
            Use::read(self.state, Access::ComputeBufferReadWrite),
        ]
    }

    fn bind(&mut self, device: &Device, graph: &Graph) {
        let set = self.kernel.set;
        let (histogram, state) = (
            graph.buffer(self.histogram).raw,
            graph.buffer(self.state).raw,
        );
        descriptor::write_buffer(
            device,
            set,
            binding::EXPOSURE_BINDING_HISTOGRAM,
            STORAGE,
            histogram,
        );
        descriptor::write_buffer(device, set, binding::EXPOSURE_BINDING_STATE, STORAGE, state);
    }

    fn record(&self, r: &Recording) {
        let p = &r.inputs.params.exposure;
        let constants = ExposureConstants {
            min_log2: self.config.min_log2,
            max_log2: self.config.max_log2,
            low: p.window.0,
            high: p.window.1,
            compensation: p.compensation,
            min_ev: p.range.0,
            max_ev: p.range.1,
            dt: p.dt.unwrap_or(r.inputs.dt),
            tau_brighter: p.adapt.0,
            tau_darker: p.adapt.1,
            instant: u32::from(p.instant),
            pad0: 0,
        };
        let bytes = as_bytes(std::slice::from_ref(&constants));
        self.kernel
            .kernel
            .dispatch(r.device, r.cmd, self.kernel.set, bytes, [1, 1, 1]);
    }

    fn destroy(self: Box<Self>, device: &Device) {
        self.kernel.destroy(device);
    }
}
