//! The frame, pass by pass, in the order the GPU runs it:
//!
//! 1. **shadow** — scene → `shadow_map` (D32) from the key directional light, when it casts.
//! 2. **forward** — scene → `hdr` (RGBA16F) with reversed-Z `depth` (D32), sampling the shadow
//!    map; with `analysis`, also world positions and normal + visibility (RGBA32F each).
//! 3. **tonemap** — `hdr` → `display` (RGBA8): exposure, tone curve, sRGB encoding.
//!
//! Frames in flight: each [`Slot`] has its own command buffer, fence, timestamp pool and uniform
//! buffer, so the CPU records frame N+1 while the GPU runs frame N. The render targets are shared
//! by all slots; the barriers at the top of a frame start from whatever the previous frame left
//! (write-after-read on `hdr`, write-after-write on `display`), so sharing is safe.

use std::time::Instant;

use ash::vk;
use glam::Vec3;

use crate::color::tonemap::Operator;
use crate::error::{Error, Result};
use crate::gpu_scene::GpuScene;
use crate::gpu_types::{
    FrameUniforms, ShadowCaster, DEBUG_VIEW_NONE, DEBUG_VIEW_SHADOW_MASK, MAX_SHADOW_CASTERS,
    SHADOW_FILTER_NONE, SHADOW_FILTER_PCF3X3, SHADOW_FILTER_PCF5X5, SHADOW_FILTER_POISSON16,
    TOON_COURSE, TOON_OFF,
};
use crate::passes::busy::BusyPass;
pub use crate::passes::forward::BACKGROUND_RADIANCE;
use crate::passes::forward::{
    AnalysisImages, ForwardOptions, ForwardPass, ForwardTargets, DEPTH_FORMAT, HDR_FORMAT,
};
pub use crate::passes::shadow::DepthBias;
use crate::passes::shadow::ShadowPass;
use crate::passes::tonemap::{DisplayEncoding, TonemapPass, TonemapSettings};
use crate::scene::camera::{self, View};
use crate::scene::shadow::{fit_directional, fit_spot, ShadowFrustum};
use crate::scene::LightKind;
use crate::scene::Scene;
use crate::vk::commands::Commands;
use crate::vk::image::{Image, ImageDesc};
use crate::vk::readback::read_image;
use crate::vk::sync::{foreign_image_barrier, image_barrier, Access, Contents};
use crate::vk::timing::{GpuTimer, PassTime};
use crate::vk::{Context, Device};

/// Constant ambient radiance × base colour, so faces turned from every light are not pure black.
pub const AMBIENT_RADIANCE: Vec3 = Vec3::new(0.03, 0.03, 0.035);
/// Passes a frame can time (forward, tonemap, and room for the ones to come).
const MAX_TIMED_PASSES: u32 = 16;

/// Toon shading (`--toon`): off, the course's shader, or N equal bands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Toon {
    Off,
    Course,
    Bands(u32),
}

impl std::str::FromStr for Toon {
    type Err = String;
    fn from_str(text: &str) -> std::result::Result<Toon, String> {
        match text {
            "off" | "0" => Ok(Toon::Off),
            "course" => Ok(Toon::Course),
            n => match n.parse::<u32>() {
                Ok(bands) if (2..=256).contains(&bands) => Ok(Toon::Bands(bands)),
                _ => Err(format!(
                    "--toon takes 'off', 'course' or a band count from 2 to 256, not '{text}'"
                )),
            },
        }
    }
}

impl Toon {
    fn gpu_code(self) -> i32 {
        match self {
            Toon::Off => TOON_OFF,
            Toon::Course => TOON_COURSE,
            Toon::Bands(n) => n as i32,
        }
    }
}

/// Shadow filters (`--pcf`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum ShadowFilter {
    #[value(name = "none")]
    #[serde(rename = "none")]
    None,
    #[value(name = "3x3")]
    #[serde(rename = "3x3")]
    Pcf3x3,
    #[value(name = "5x5")]
    #[serde(rename = "5x5")]
    Pcf5x5,
    #[value(name = "poisson16")]
    #[serde(rename = "poisson16")]
    Poisson16,
}

impl ShadowFilter {
    pub const ALL: [ShadowFilter; 4] = [
        ShadowFilter::None,
        ShadowFilter::Pcf3x3,
        ShadowFilter::Pcf5x5,
        ShadowFilter::Poisson16,
    ];

    fn gpu_code(self) -> u32 {
        match self {
            ShadowFilter::None => SHADOW_FILTER_NONE,
            ShadowFilter::Pcf3x3 => SHADOW_FILTER_PCF3X3,
            ShadowFilter::Pcf5x5 => SHADOW_FILTER_PCF5X5,
            ShadowFilter::Poisson16 => SHADOW_FILTER_POISSON16,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ShadowFilter::None => "none",
            ShadowFilter::Pcf3x3 => "3x3",
            ShadowFilter::Pcf5x5 => "5x5",
            ShadowFilter::Poisson16 => "poisson16",
        }
    }
}

/// The key light's shadow map. Defaults come from `avance sweep shadows` (README).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct ShadowSettings {
    pub enabled: bool,
    /// Shadow map edge, texels.
    pub size: u32,
    pub bias: DepthBias,
    /// Normal offset in shadow-map texels (world size of one texel × this, along the normal).
    pub normal_offset: f32,
    pub filter: ShadowFilter,
    /// Per-tap depth from the receiver plane's slope (Isidoro 2006).
    pub receiver_plane: bool,
}

impl Default for ShadowSettings {
    fn default() -> ShadowSettings {
        ShadowSettings {
            enabled: true,
            size: DEFAULT_SHADOW_SIZE,
            bias: DEFAULT_SHADOW_BIAS,
            normal_offset: DEFAULT_NORMAL_OFFSET,
            filter: DEFAULT_SHADOW_FILTER,
            receiver_plane: false,
        }
    }
}

/// Chosen from the sweep of the default scene (README, "Shadows"): the lowest misclassified
/// fraction at 2048² among the 72 settings tried (0.183 % of receivers at 1280×720). The depth
/// bias' constant term is left at 0: in D32 units (≈ 6e-8 of the light's depth range) the sweep
/// could not tell 500 from 0. Filtering does not lower the error against a sharp sun.
pub const DEFAULT_SHADOW_FILTER: ShadowFilter = ShadowFilter::None;
pub const DEFAULT_SHADOW_SIZE: u32 = 2048;
pub const DEFAULT_SHADOW_BIAS: DepthBias = DepthBias {
    constant: 0.0,
    slope: 1.0,
};
pub const DEFAULT_NORMAL_OFFSET: f32 = 0.0;

/// What the frame shows instead of the shaded image (`--debug`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DebugView {
    /// The light's depth map (written by the CLI from the shadow map itself).
    ShadowMap,
    /// The key light's visibility per pixel, 0 (shadowed) to 1 (lit).
    ShadowMask,
}

#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Settings {
    pub width: u32,
    pub height: u32,
    pub toon: Toon,
    pub tonemap: Operator,
    pub exposure_ev: f32,
    pub encoding: DisplayEncoding,
    pub frames_in_flight: usize,
    pub shadows: ShadowSettings,
    pub debug: Option<DebugView>,
    /// Forward also writes world positions and normal + visibility (shadow analysis).
    pub analysis: bool,
    /// Show the tearing test pattern (bars moved by this many pixels) instead of the scene.
    pub tearing_pattern: Option<f32>,
    /// Synthetic GPU work per frame, ms (the latency lab's `--gpu-load`).
    pub gpu_load_ms: Option<f32>,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            width: 1280,
            height: 720,
            toon: Toon::Off,
            tonemap: Operator::Hable,
            exposure_ev: 0.0,
            encoding: DisplayEncoding::Shader,
            frames_in_flight: 2,
            shadows: ShadowSettings::default(),
            debug: None,
            analysis: false,
            tearing_pattern: None,
            gpu_load_ms: None,
        }
    }
}

/// The images the passes draw into.
pub struct Targets {
    pub hdr: Image,
    pub depth: Image,
    pub display: Image,
    /// Only when the frame is analysed.
    pub analysis: Option<AnalysisImages>,
}

/// The analysis outputs read back: one texel per pixel, row-major from the top.
pub struct Analysis {
    pub position: Vec<[f32; 4]>,
    pub normal_visibility: Vec<[f32; 4]>,
    pub key_direct: Vec<[f32; 4]>,
}

impl Targets {
    fn new(
        device: &Device,
        extent: vk::Extent2D,
        encoding: DisplayEncoding,
        analysis: bool,
    ) -> Result<Targets> {
        let transfer = vk::ImageUsageFlags::TRANSFER_SRC;
        let hdr = Image::new(
            device,
            &ImageDesc {
                name: "hdr",
                format: HDR_FORMAT,
                extent,
                usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                    | vk::ImageUsageFlags::SAMPLED
                    | transfer,
                mip_levels: 1,
            },
        )?;
        let depth = Image::new(
            device,
            &ImageDesc {
                name: "depth",
                format: DEPTH_FORMAT,
                extent,
                usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
                mip_levels: 1,
            },
        )?;
        let display = Image::new(
            device,
            &ImageDesc {
                name: "display",
                format: encoding.display_format(),
                extent,
                usage: encoding.display_usage() | transfer,
                mip_levels: 1,
            },
        )?;
        let analysis = match analysis {
            true => Some(AnalysisImages::new(device, extent)?),
            false => None,
        };
        Ok(Targets {
            hdr,
            depth,
            display,
            analysis,
        })
    }

    fn destroy(self, device: &Device) {
        if let Some(analysis) = self.analysis {
            analysis.destroy(device);
        }
        self.display.destroy(device);
        self.depth.destroy(device);
        self.hdr.destroy(device);
    }
}

/// The timings of one finished frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameStats {
    pub passes: Vec<PassTime>,
    /// CPU time to record and submit the frame's command buffer, µs.
    pub cpu_record_us: f64,
    /// The device tick of the frame's last timestamp (its end), for calibrated timelines.
    #[serde(skip)]
    pub gpu_end_tick: Option<u64>,
}

struct Slot {
    commands: Commands,
    timer: Option<GpuTimer>,
    /// CPU record time of the frame now in flight in this slot, if one is.
    in_flight: Option<f64>,
}

pub struct Renderer {
    pub settings: Settings,
    pub view: View,
    light_count: u32,
    gpu: GpuScene,
    /// The shadow pass and its fitted frustum, when the key light casts.
    shadows: Vec<Caster>,
    /// Only with `gpu_load_ms`.
    busy: Option<BusyPass>,
    forward: ForwardPass,
    tonemap: TonemapPass,
    pub targets: Targets,
    slots: Vec<Slot>,
    frame_index: usize,
}

impl Renderer {
    pub fn new(context: &Context, scene: &Scene, settings: Settings) -> Result<Renderer> {
        let device = &context.device;
        let limit = device.properties.limits.max_image_dimension2_d;
        if settings.width == 0
            || settings.height == 0
            || settings.width > limit
            || settings.height > limit
        {
            return Err(Error::InvalidArgument(format!(
                "image size {}×{} is outside 1..={limit} (maxImageDimension2D)",
                settings.width, settings.height
            )));
        }
        let frames = settings.frames_in_flight.max(1);
        let aspect = settings.width as f32 / settings.height as f32;
        let view = camera::fit(scene.camera.as_ref(), &scene.bounds, aspect);
        let shadows = casters(context, scene, &view, &settings.shadows)?;
        let mut caster_of_light = vec![-1; scene.lights.len()];
        for (index, caster) in shadows.iter().enumerate() {
            caster_of_light[caster.light] = index as i32;
        }
        let gpu = GpuScene::upload(device, scene, &caster_of_light)?;
        let options = ForwardOptions {
            frames_in_flight: frames,
            shadow_maps: shadows.iter().map(|c| &c.pass.map).collect(),
            analysis: settings.analysis,
        };
        let forward = ForwardPass::new(device, &context.pipeline_cache, scene, &gpu, &options)?;
        let tonemap = TonemapPass::new(device, &context.pipeline_cache, settings.encoding)?;
        let busy = match settings.gpu_load_ms {
            Some(ms) => Some(BusyPass::new(context, f64::from(ms))?),
            None => None,
        };
        let extent = vk::Extent2D {
            width: settings.width,
            height: settings.height,
        };
        let targets = Targets::new(device, extent, settings.encoding, settings.analysis)?;
        tonemap.bind(device, &targets.hdr, &targets.display);
        let slots = (0..frames)
            .map(|i| {
                Ok(Slot {
                    commands: Commands::new(device, &format!("frame[{i}]"))?,
                    timer: GpuTimer::new(
                        device,
                        &format!("frame[{i}].timestamps"),
                        MAX_TIMED_PASSES,
                    )?,
                    in_flight: None,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Renderer {
            settings,
            view,
            light_count: gpu.light_count,
            gpu,
            shadows,
            busy,
            forward,
            tonemap,
            targets,
            slots,
            frame_index: 0,
        })
    }

    fn uniforms(&self) -> FrameUniforms {
        FrameUniforms {
            clip_from_world: self.view.clip_from_world().to_cols_array_2d(),
            camera_position: self.view.position.extend(1.0).to_array(),
            ambient_radiance: AMBIENT_RADIANCE.extend(0.0).to_array(),
            light_count: self.light_count,
            toon_bands: self.settings.toon.gpu_code(),
            shadow_casters: self.shadows.len() as u32,
            debug_view: match self.settings.debug {
                Some(DebugView::ShadowMask) => DEBUG_VIEW_SHADOW_MASK,
                _ => DEBUG_VIEW_NONE,
            },
            shadow_texel: 1.0 / self.settings.shadows.size as f32,
            shadow_normal_offset: self.settings.shadows.normal_offset,
            shadow_filter: self.settings.shadows.filter.gpu_code(),
            shadow_receiver_plane: u32::from(self.settings.shadows.receiver_plane),
            casters: std::array::from_fn(|i| match self.shadows.get(i) {
                Some(c) => ShadowCaster {
                    shadow_from_world: c.frustum.light_clip_from_world.to_cols_array_2d(),
                    texel_scale: c.frustum.texel_scale,
                    perspective: u32::from(c.frustum.perspective),
                    pad0: 0.0,
                    pad1: 0.0,
                },
                None => ShadowCaster::default(),
            }),
        }
    }

    /// The key light's fitted shadow frustum, when it casts.
    pub fn shadow_frustum(&self) -> Option<&ShadowFrustum> {
        self.shadows
            .first()
            .filter(|c| c.light == 0)
            .map(|c| &c.frustum)
    }

    /// How many lights cast through a shadow map this frame.
    pub fn shadow_caster_count(&self) -> usize {
        self.shadows.len()
    }

    /// The shadow map's depth, row-major from the top. Call after [`Renderer::finish`].
    pub fn read_shadow_map(&mut self, device: &Device) -> Result<Option<(u32, Vec<f32>)>> {
        let Some(Caster { pass, .. }) = self.shadows.first_mut() else {
            return Ok(None);
        };
        let bytes = read_image(device, &mut pass.map)?;
        let depth = bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect();
        Ok(Some((pass.map.extent.width, depth)))
    }

    /// The analysis outputs, when the renderer was created with `analysis`. Call after
    /// [`Renderer::finish`].
    pub fn read_analysis(&mut self, device: &Device) -> Result<Option<Analysis>> {
        let Some(analysis) = &mut self.targets.analysis else {
            return Ok(None);
        };
        let texels = |bytes: Vec<u8>| -> Vec<[f32; 4]> {
            bytes
                .chunks_exact(16)
                .map(|t| {
                    [0, 1, 2, 3]
                        .map(|c| f32::from_le_bytes(t[c * 4..c * 4 + 4].try_into().unwrap()))
                })
                .collect()
        };
        Ok(Some(Analysis {
            position: texels(read_image(device, &mut analysis.position)?),
            normal_visibility: texels(read_image(device, &mut analysis.normal_visibility)?),
            key_direct: texels(read_image(device, &mut analysis.key_direct)?),
        }))
    }

    /// Records and submits the next frame. Returns the stats of the frame that last used this
    /// slot, which had to finish before its command buffer could be reused.
    pub fn render(&mut self, device: &Device) -> Result<Option<FrameStats>> {
        let (slot, finished) = self.begin_frame(device)?;
        self.submit_frame(device, slot, None)?;
        Ok(finished)
    }

    /// Waits for the next slot's previous frame and returns the slot with that frame's stats.
    /// The slot's per-frame objects (its acquire semaphore, for a window) are free after this.
    pub fn begin_frame(&mut self, device: &Device) -> Result<(usize, Option<FrameStats>)> {
        let slot = self.frame_index % self.slots.len();
        self.frame_index += 1;
        Ok((slot, self.collect(device, slot)?))
    }

    /// Records and submits the frame of `slot` (from [`Renderer::begin_frame`]); with a
    /// `present` target, the display image is blitted into the acquired swapchain image.
    pub fn submit_frame(
        &mut self,
        device: &Device,
        slot_index: usize,
        present: Option<&PresentTarget>,
    ) -> Result<()> {
        let start = Instant::now();
        let uniforms = self.uniforms();
        self.forward.update(slot_index, &uniforms);
        let slot = &mut self.slots[slot_index];
        slot.commands.begin(device)?;
        let cmd = slot.commands.cmd;
        if let Some(timer) = &mut slot.timer {
            timer.reset(device, cmd);
        }
        record_frame(
            device,
            cmd,
            &mut slot.timer,
            &mut self.targets,
            &mut self.shadows,
            self.busy.as_ref(),
            &self.forward,
            &self.tonemap,
            &self.gpu,
            slot_index,
            &self.settings,
        );
        match present {
            None => slot.commands.submit(device)?,
            Some(target) => {
                record_present_blit(device, cmd, &mut self.targets.display, target);
                slot.commands.submit_with(
                    device,
                    &[(target.acquired, vk::PipelineStageFlags2::BLIT)],
                    &[target.rendered],
                )?;
            }
        }
        slot.in_flight = Some(start.elapsed().as_secs_f64() * 1e6);
        Ok(())
    }

    /// New targets (and camera aspect, and fitted key-light frustum) for a new size. Call with
    /// the device idle.
    pub fn resize(
        &mut self,
        context: &Context,
        scene: &Scene,
        width: u32,
        height: u32,
    ) -> Result<()> {
        let device = &context.device;
        device.wait_idle()?;
        self.finish(device)?;
        let extent = vk::Extent2D { width, height };
        let targets = Targets::new(
            device,
            extent,
            self.settings.encoding,
            self.settings.analysis,
        )?;
        std::mem::replace(&mut self.targets, targets).destroy(device);
        self.tonemap
            .bind(device, &self.targets.hdr, &self.targets.display);
        self.settings.width = width;
        self.settings.height = height;
        self.view = camera::fit(
            scene.camera.as_ref(),
            &scene.bounds,
            width as f32 / height as f32,
        );
        let size = self.settings.shadows.size;
        for caster in &mut self.shadows {
            if caster.light == 0 && !caster.frustum.perspective {
                if let Some(frustum) =
                    fit_directional(&self.view, &scene.bounds, scene.lights[0].direction, size)
                {
                    caster.frustum = frustum;
                }
            }
        }
        Ok(())
    }

    /// Waits for `slot`'s frame, if one is in flight, and reads its timings.
    fn collect(&mut self, device: &Device, slot: usize) -> Result<Option<FrameStats>> {
        let slot = &mut self.slots[slot];
        let Some(cpu_record_us) = slot.in_flight.take() else {
            return Ok(None);
        };
        slot.commands.wait(device)?;
        let (passes, gpu_end_tick) = match &slot.timer {
            Some(timer) => (timer.results(device)?, timer.last_tick(device)?),
            None => (vec![], None),
        };
        Ok(Some(FrameStats {
            passes,
            cpu_record_us,
            gpu_end_tick,
        }))
    }

    /// Waits for every frame in flight: (slot, its stats' last GPU tick) of each.
    pub fn finish_slots(&mut self, device: &Device) -> Result<Vec<(usize, Option<u64>)>> {
        let count = self.slots.len();
        let mut done = Vec::new();
        for k in 0..count {
            let slot = (self.frame_index + k) % count;
            if let Some(s) = self.collect(device, slot)? {
                done.push((slot, s.gpu_end_tick));
            }
        }
        Ok(done)
    }

    /// Waits for every frame in flight and returns their stats, oldest first.
    pub fn finish(&mut self, device: &Device) -> Result<Vec<FrameStats>> {
        let count = self.slots.len();
        let mut stats = Vec::new();
        for k in 0..count {
            if let Some(s) = self.collect(device, (self.frame_index + k) % count)? {
                stats.push(s);
            }
        }
        Ok(stats)
    }

    /// The tonemapped image as sRGB-encoded RGBA8. Call after [`Renderer::finish`].
    pub fn read_display(&mut self, device: &Device) -> Result<image::RgbaImage> {
        let bytes = read_image(device, &mut self.targets.display)?;
        let extent = self.targets.display.extent;
        Ok(
            image::RgbaImage::from_raw(extent.width, extent.height, bytes)
                .expect("readback size matches the image"),
        )
    }

    /// The linear HDR image, RGBA, row-major from the top. Call after [`Renderer::finish`].
    pub fn read_hdr(&mut self, device: &Device) -> Result<Vec<[f32; 4]>> {
        let bytes = read_image(device, &mut self.targets.hdr)?;
        Ok(bytes
            .chunks_exact(8)
            .map(|texel| {
                let channel =
                    |i: usize| half::f16::from_le_bytes([texel[2 * i], texel[2 * i + 1]]).to_f32();
                [channel(0), channel(1), channel(2), channel(3)]
            })
            .collect())
    }

    pub fn destroy(self, device: &Device) -> Result<()> {
        device.wait_idle()?;
        for slot in self.slots {
            if let Some(timer) = slot.timer {
                timer.destroy(device);
            }
            slot.commands.destroy(device);
        }
        self.targets.destroy(device);
        for caster in self.shadows {
            caster.pass.destroy(device);
        }
        if let Some(busy) = self.busy {
            busy.destroy(device);
        }
        self.tonemap.destroy(device);
        self.forward.destroy(device);
        self.gpu.destroy(device);
        Ok(())
    }
}

/// One frame's commands, pass by pass, with each barrier's reason.
#[allow(clippy::too_many_arguments)]
fn record_frame(
    device: &Device,
    cmd: vk::CommandBuffer,
    timer: &mut Option<GpuTimer>,
    targets: &mut Targets,
    shadows: &mut [Caster],
    busy: Option<&BusyPass>,
    forward: &ForwardPass,
    tonemap: &TonemapPass,
    gpu: &GpuScene,
    slot: usize,
    settings: &Settings,
) {
    let mut timed = |name: &'static str, cmd: vk::CommandBuffer, work: &mut dyn FnMut()| {
        let scope = timer.as_mut().map(|t| t.begin(device, cmd, name));
        work();
        if let (Some(t), Some(scope)) = (timer.as_ref(), scope) {
            t.end(device, cmd, scope);
        }
    };

    // 1. shadow, one pass per casting light
    for (index, Caster { pass, frustum, .. }) in shadows.iter_mut().enumerate() {
        image_barrier(
            device,
            cmd,
            &mut pass.map,
            Access::DepthAttachmentReadWrite,
            Contents::Discard,
            "previous frame's forward sampled the map → this frame's clear (WAR)",
        );
        let (clip, bias) = (frustum.light_clip_from_world, settings.shadows.bias);
        timed(SHADOW_LABELS[index], cmd, &mut || {
            pass.record(device, cmd, gpu, clip, bias)
        });
        image_barrier(
            device,
            cmd,
            &mut pass.map,
            Access::FragmentSampledRead,
            Contents::Keep,
            "shadow depth writes → forward's comparison taps (RAW)",
        );
    }

    // synthetic load (latency lab only)
    if let Some(busy) = busy {
        timed("gpu_load", cmd, &mut || busy.record(device, cmd));
    }

    // 2. forward
    image_barrier(
        device,
        cmd,
        &mut targets.hdr,
        Access::ColorAttachmentWrite,
        Contents::Discard,
        "previous frame's tonemap/readback read hdr → forward clears it (WAR)",
    );
    image_barrier(
        device,
        cmd,
        &mut targets.depth,
        Access::DepthAttachmentReadWrite,
        Contents::Discard,
        "previous frame's depth tests → this frame's clear (WAW)",
    );
    if let Some(analysis) = &mut targets.analysis {
        for image in analysis.images_mut() {
            image_barrier(
                device,
                cmd,
                image,
                Access::ColorAttachmentWrite,
                Contents::Discard,
                "previous frame's readback → forward clears the analysis target (WAR)",
            );
        }
    }
    let forward_targets = ForwardTargets {
        hdr: &targets.hdr,
        depth: &targets.depth,
        analysis: targets.analysis.as_ref(),
    };
    timed("forward", cmd, &mut || {
        forward.record(device, cmd, slot, gpu, &forward_targets)
    });

    // 3. tonemap
    image_barrier(
        device,
        cmd,
        &mut targets.hdr,
        tonemap.input_access(),
        Contents::Keep,
        "forward's colour writes → tonemap samples hdr (RAW)",
    );
    image_barrier(
        device,
        cmd,
        &mut targets.display,
        tonemap.output_access(),
        Contents::Discard,
        "previous frame's readback of display → tonemap overwrites it (WAR)",
    );
    let tonemap_settings = TonemapSettings {
        operator: settings.tonemap,
        exposure_ev: settings.exposure_ev,
        white: crate::color::tonemap::DEFAULT_REINHARD_WHITE as f32,
        tearing_pattern: settings.tearing_pattern,
    };
    timed("tonemap", cmd, &mut || {
        tonemap.record(device, cmd, &targets.display, &tonemap_settings)
    });
}

/// A swapchain image to present the frame into: written after `acquired` signals; `rendered`
/// is signalled when the frame is done (the present waits on it).
pub struct PresentTarget {
    pub image: vk::Image,
    pub extent: vk::Extent2D,
    pub acquired: vk::Semaphore,
    pub rendered: vk::Semaphore,
}

/// Copies the display image into the swapchain image (a blit: it converts RGBA ↔ BGRA and
/// scales if the window changed size under the frame).
fn record_present_blit(
    device: &Device,
    cmd: vk::CommandBuffer,
    display: &mut Image,
    target: &PresentTarget,
) {
    image_barrier(
        device,
        cmd,
        display,
        Access::TransferRead,
        Contents::Keep,
        "tonemap writes display → blit reads it (RAW)",
    );
    foreign_image_barrier(
        device,
        cmd,
        target.image,
        Access::SwapchainAcquired,
        Access::TransferWrite,
        Contents::Discard,
        "acquired image (semaphore waited at the blit) → blit writes it",
    );
    let layers = vk::ImageSubresourceLayers::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .layer_count(1);
    let corner = |e: vk::Extent2D| vk::Offset3D {
        x: e.width as i32,
        y: e.height as i32,
        z: 1,
    };
    let region = [vk::ImageBlit2::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner(display.extent)])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D::default(), corner(target.extent)])];
    let info = vk::BlitImageInfo2::default()
        .src_image(display.raw)
        .src_image_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
        .dst_image(target.image)
        .dst_image_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
        .regions(&region)
        .filter(vk::Filter::NEAREST);
    // SAFETY: both images are in the layouts the barriers above set; the swapchain was created
    // with TRANSFER_DST usage.
    unsafe { device.raw.cmd_blit_image2(cmd, &info) };
    foreign_image_barrier(
        device,
        cmd,
        target.image,
        Access::TransferWrite,
        Access::Present,
        Contents::Keep,
        "blit writes → present (the semaphore makes them visible)",
    );
}

/// One light's shadow map: its pass, its fitted frustum, and which light it serves.
struct Caster {
    pass: ShadowPass,
    frustum: ShadowFrustum,
    light: usize,
}

/// Timing labels of the shadow passes, by caster index ("shadow" is the key light's).
const SHADOW_LABELS: [&str; MAX_SHADOW_CASTERS] = ["shadow", "shadow[1]", "shadow[2]", "shadow[3]"];

/// The casting lights when shadows are on: the key light if directional (its frustum fitted to
/// the visible receivers), then spot lights (frustum = outer cone, depth fitted to the bounds),
/// at most MAX_SHADOW_CASTERS. Point lights do not cast. Nothing is allocated otherwise.
fn casters(
    context: &Context,
    scene: &Scene,
    view: &View,
    settings: &ShadowSettings,
) -> Result<Vec<Caster>> {
    if !settings.enabled {
        return Ok(Vec::new());
    }
    let device = &context.device;
    let limit = device.properties.limits.max_image_dimension2_d;
    if settings.size == 0 || settings.size > limit {
        return Err(Error::InvalidArgument(format!(
            "--shadow-size {} is outside 1..={limit} (maxImageDimension2D)",
            settings.size
        )));
    }
    let mut fitted = Vec::new();
    for (index, light) in scene.lights.iter().enumerate() {
        let frustum = match light.kind {
            LightKind::Directional if index == 0 => {
                fit_directional(view, &scene.bounds, light.direction, settings.size)
            }
            LightKind::Spot { outer, .. } => fit_spot(
                light.position,
                light.direction,
                outer,
                &scene.bounds,
                settings.size,
            ),
            _ => None,
        };
        if let Some(frustum) = frustum {
            if fitted.len() == MAX_SHADOW_CASTERS {
                log::warn!(
                    "{}: more than {MAX_SHADOW_CASTERS} lights cast; {} casts no shadow",
                    scene.path.display(),
                    light.name
                );
                continue;
            }
            fitted.push((index, frustum));
        }
    }
    let mut casters = Vec::new();
    for (light, frustum) in fitted {
        match ShadowPass::new(device, &context.pipeline_cache, scene, settings.size) {
            Ok(pass) => casters.push(Caster {
                pass,
                frustum,
                light,
            }),
            Err(e) => {
                for caster in casters {
                    caster.pass.destroy(device);
                }
                return Err(e);
            }
        }
    }
    Ok(casters)
}
