//! The [`Renderer`]: the uploaded scene, the passes, the graph and the frame slots; recording,
//! submitting, resizing and the host readbacks of the targets.

use std::cell::RefCell;
use std::rc::Rc;
use std::time::Instant;

use ash::vk;
use glam::Mat4;

use crate::error::{Error, Result};
use crate::gpu_scene::GpuScene;
use crate::graph::{Graph, GraphReport, TargetId};
use crate::passes::bloom;
use crate::passes::exposure;
use crate::passes::overlay::{Overlay, OverlayFrame};
use crate::passes::ssao;
use crate::passes::taa;
use crate::passes::{FrameInputs, FrameParams, Pass, Recording};
use crate::scene::camera::{self, View};
use crate::scene::shadow::{fit_directional, ShadowFrustum};
use crate::scene::Scene;
use crate::slot::{frame_data, FrameClock, Slot, Slots};
use crate::vk::timing::PassTime;
use crate::vk::{Context, Device};

use super::casters::{casters_for, Caster};
use super::config::{
    check_config, check_perspective, fisheye_yfov, folds_bloom, render_view, settled, Config,
    DebugView,
};
use super::pass_list::{build_frame, destroy_all};
use super::present::{present_frame, PresentTarget};
use super::targets::FrameTargets;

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

/// The analysis outputs read back: one texel per pixel, row-major from the top.
pub struct Analysis {
    pub position: Vec<[f32; 4]>,
    pub normal_visibility: Vec<[f32; 4]>,
    pub key_direct: Vec<[f32; 4]>,
}

pub struct Renderer {
    config: Config,
    /// Read at each frame's recording: change freely between frames.
    pub params: FrameParams,
    /// The camera; may move between frames (velocity follows it).
    pub view: View,
    gpu: GpuScene,
    casters: Vec<Caster>,
    targets: FrameTargets,
    /// In GPU order.
    passes: Vec<Box<dyn Pass>>,
    graph: Graph,
    slots: Slots,
    /// Each draw's world transform now and in the last frame submitted.
    transforms: Vec<Mat4>,
    previous_transforms: Vec<Mat4>,
    previous_clip_from_world: Option<Mat4>,
    frame_index: usize,
    started: Instant,
    last_submit: Option<Instant>,
    hdr_input: Option<Vec<[f32; 4]>>,
    /// The fisheye source's vertical field at the current size.
    fisheye_yfov: Option<f32>,
    /// The bloom levels asked for (the chain has fewer when the frame is too small for them).
    requested_bloom_levels: u32,
    /// The viewer's UI state, kept across rebuilds (and while the overlay is off, once made).
    overlay: Option<Rc<RefCell<Overlay>>>,
}

impl Renderer {
    pub fn new(context: &Context, scene: &Scene, config: Config) -> Result<Renderer> {
        let device = &context.device;
        let requested_bloom_levels = config.bloom.map_or(1, |b| b.levels);
        let config = settled(config);
        check_config(device, &config)?;
        let aspect = config.width as f32 / config.height as f32;
        let view = camera::fit(scene.camera.as_ref(), &scene.bounds, aspect);
        check_perspective(&config, &view, scene)?;
        let casters = casters_for(scene, &config, &view);
        let gpu = GpuScene::upload(device, scene)?;
        let mut slots = match Slots::new(device, config.frames_in_flight) {
            Ok(slots) => slots,
            Err(e) => {
                gpu.destroy(device);
                return Err(e);
            }
        };
        let overlay = match new_overlay(device, &config) {
            Ok(overlay) => overlay,
            Err(e) => {
                slots.destroy(device);
                gpu.destroy(device);
                return Err(e);
            }
        };
        let built = build_frame(
            context,
            scene,
            &gpu,
            &config,
            &casters,
            &mut slots,
            overlay.as_ref(),
        );
        let (targets, passes, graph) = match built {
            Ok(frame) => frame,
            Err(e) => {
                slots.destroy(device);
                gpu.destroy(device);
                if let Some(o) = overlay.and_then(|o| Rc::try_unwrap(o).ok()) {
                    o.into_inner().destroy(device);
                }
                return Err(e);
            }
        };
        let transforms: Vec<Mat4> = scene.draws.iter().map(|d| d.world_from_object).collect();
        Ok(Renderer {
            config,
            params: FrameParams::default(),
            view,
            gpu,
            casters,
            targets,
            passes,
            graph,
            slots,
            previous_transforms: transforms.clone(),
            transforms,
            previous_clip_from_world: None,
            frame_index: 0,
            started: Instant::now(),
            last_submit: None,
            hdr_input: None,
            fisheye_yfov: fisheye_yfov(&config),
            requested_bloom_levels,
            overlay,
        })
    }

    /// The UI the `overlay` pass draws in the next frame (nothing without `Config::overlay`).
    pub fn set_overlay(&mut self, frame: OverlayFrame) {
        if let Some(overlay) = self.overlay.as_ref().filter(|_| self.config.overlay) {
            overlay.borrow_mut().set(frame);
        }
    }

    /// A creation-time change (an effect on or off, a method, a sample count, the overlay): the
    /// frame's targets and passes are built anew for `config` at the current size; the scene's
    /// buffers, the pipeline cache, the camera, the parameters and the overlay's textures stay.
    /// On an error the renderer keeps its old frame.
    pub fn reconfigure(&mut self, context: &Context, scene: &Scene, config: Config) -> Result<()> {
        let device = &context.device;
        let requested_bloom_levels = config.bloom.map_or(1, |b| b.levels);
        let config = settled(Config {
            width: self.config.width,
            height: self.config.height,
            frames_in_flight: self.config.frames_in_flight,
            ..config
        });
        check_config(device, &config)?;
        if self.overlay.is_some() {
            // Its UI pipeline was made for the display format.
            if config.encoding != self.config.encoding {
                return Err(Error::InvalidArgument(
                    "the display encoding is fixed for a renderer with an overlay (its UI \
                     pipeline is made for the display format)"
                        .into(),
                ));
            }
        }
        check_perspective(&config, &self.view, scene)?;
        device.wait_idle()?;
        self.finish(device)?;
        if config.overlay && self.overlay.is_none() {
            let overlay = Overlay::new(
                device,
                config.encoding.display_format(),
                config.frames_in_flight,
            )?;
            self.overlay = Some(Rc::new(RefCell::new(overlay)));
        }
        let casters = casters_for(scene, &config, &self.view);
        let old_casters = std::mem::replace(&mut self.casters, casters);
        if let Err(e) = self.rebuild(context, scene, &config) {
            self.casters = old_casters;
            return Err(e);
        }
        self.config = config;
        self.requested_bloom_levels = requested_bloom_levels;
        self.fisheye_yfov = fisheye_yfov(&self.config);
        // Other targets: no history to blend with, no velocity from the old frame.
        self.cut();
        Ok(())
    }

    /// The texels the `upload` pass writes into `hdr` each frame (`Config::hdr_input`): RGBA,
    /// row-major from the top, one per pixel.
    pub fn set_hdr_input(&mut self, texels: Vec<[f32; 4]>) {
        self.hdr_input = Some(texels);
    }

    /// The camera the frame renders with: [`Renderer::view`], its field widened for the fisheye
    /// warp when that is on.
    pub fn render_view(&self) -> View {
        render_view(&self.config, &self.view, self.fisheye_yfov)
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    pub fn targets(&self) -> &FrameTargets {
        &self.targets
    }

    /// The passes and targets of the frame and the barriers of a steady-state frame.
    pub fn graph_report(&self) -> GraphReport {
        self.graph.report()
    }

    /// Moves draw `index` (in the scene's order) to `world_from_object` from the next frame on;
    /// its velocity follows.
    pub fn set_draw_transform(&mut self, index: usize, world_from_object: Mat4) {
        self.transforms[index] = world_from_object;
    }

    /// Poses the scene's animation at `time` seconds: every draw's transform (the velocity then
    /// follows from the last frame's) and, when the file's camera is animated, the camera.
    /// Nothing without an animation.
    pub fn animate(&mut self, scene: &Scene, time: f32) {
        let Some(animation) = &scene.animation else {
            return;
        };
        let pose = animation.pose(time);
        for (transform, posed) in self.transforms.iter_mut().zip(pose.draws) {
            *transform = posed;
        }
        if let (Some(world), Some(camera)) = (pose.camera, &scene.camera) {
            let mut camera = camera.clone();
            camera.world_from_view = world;
            let aspect = self.config.width as f32 / self.config.height as f32;
            let view = camera::fit(Some(&camera), &scene.bounds, aspect);
            self.set_view(scene, view);
        }
    }

    /// A camera cut: the next frame keeps no history (TAA starts over) and no motion from the
    /// last one.
    pub fn cut(&mut self) {
        self.graph.reset_history();
        self.previous_clip_from_world = None;
    }

    /// The key light's fitted shadow frustum, when it casts.
    pub fn shadow_frustum(&self) -> Option<&ShadowFrustum> {
        self.casters
            .first()
            .filter(|c| c.light == 0)
            .map(|c| &c.frustum)
    }

    /// How many lights cast through a shadow map this frame.
    pub fn shadow_caster_count(&self) -> usize {
        self.casters.len()
    }

    /// Records and submits the next frame. Returns the stats of the frame that last used this
    /// slot, which had to finish before its command buffer could be reused.
    pub fn render(&mut self, context: &Context) -> Result<Option<FrameStats>> {
        let (slot, finished) = self.begin_frame(&context.device)?;
        self.submit_frame(context, slot, None)?;
        Ok(finished)
    }

    /// Waits for the next slot's previous frame and returns the slot with that frame's stats.
    /// The slot's per-frame objects (its acquire semaphore, for a window) are free after this.
    pub fn begin_frame(&mut self, device: &Device) -> Result<(usize, Option<FrameStats>)> {
        let slot = self.frame_index % self.slots.slots.len();
        self.frame_index += 1;
        Ok((slot, self.collect(device, slot)?))
    }

    /// Records and submits the frame of `slot` (from [`Renderer::begin_frame`]); with a
    /// `present` target, the display image is blitted into the acquired swapchain image.
    pub fn submit_frame(
        &mut self,
        context: &Context,
        slot: usize,
        present: Option<&PresentTarget>,
    ) -> Result<()> {
        let device = &context.device;
        let start = Instant::now();
        let view = self.render_view();
        if let Some(t) = self.config.taa {
            let samples = self.config.msaa.map_or(1, |m| m.samples);
            self.params.jitter =
                taa::jitter(self.frame_index as u64, t.jitter_count) * taa::jitter_scale(samples);
        }
        self.write_frame_data(slot, start, &view);
        let frusta: Vec<ShadowFrustum> = self.casters.iter().map(|c| c.frustum).collect();
        let extent = self.graph.extent();
        let inputs = FrameInputs {
            view: &view,
            params: &self.params,
            casters: &frusta,
            transforms: &self.transforms,
            previous_transforms: &self.previous_transforms,
            slot,
            extent,
            aspect: extent.width as f32 / extent.height as f32,
            dt: self
                .last_submit
                .map_or(0.0, |t| start.duration_since(t).as_secs_f32()),
            hdr_input: self.hdr_input.as_deref(),
            motionless: self
                .previous_clip_from_world
                .is_none_or(|p| p == view.clip_from_world())
                && self.transforms == self.previous_transforms
                && self.hdr_input.is_none(),
        };
        for pass in &mut self.passes {
            pass.prepare(device, &context.pipeline_cache, &inputs)?;
        }
        let frame = &mut self.slots.slots[slot];
        record_passes(
            device,
            &mut self.graph,
            &self.passes,
            frame,
            &self.gpu,
            &inputs,
        )?;
        match present {
            None => frame.commands.submit(device)?,
            Some(target) => {
                present_frame(device, &mut self.graph, self.targets.display, frame, target)?
            }
        }
        frame.in_flight = Some(start.elapsed().as_secs_f64() * 1e6);
        self.previous_clip_from_world = Some(view.clip_from_world());
        self.previous_transforms.clone_from(&self.transforms);
        self.last_submit = Some(start);
        Ok(())
    }

    /// Writes the shared data of the frame recorded in `slot` at `now`.
    fn write_frame_data(&mut self, slot: usize, now: Instant, view: &View) {
        let clock = FrameClock {
            frame_index: self.frame_index as u32,
            time: now.duration_since(self.started).as_secs_f32(),
            dt: self
                .last_submit
                .map_or(0.0, |t| now.duration_since(t).as_secs_f32()),
        };
        let data = frame_data(
            view,
            self.previous_clip_from_world,
            self.params.jitter,
            self.graph.extent(),
            &clock,
        );
        self.slots.slots[slot].write(&data);
    }

    /// New targets (and camera aspect, and fitted key-light frustum) for a new size.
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
        // The bloom chain has as many levels as asked for, or as the new size holds.
        let bloom = self.config.bloom.map(|b| bloom::Config {
            levels: self
                .requested_bloom_levels
                .min(bloom::max_levels(width, height)),
            ..b
        });
        let config = Config {
            width,
            height,
            bloom,
            ..self.config
        };
        check_config(device, &config)?;
        let dof_radius = |c: &Config| c.dof.map(|d| d.max_radius_at(c.height));
        if config.bloom != self.config.bloom || dof_radius(&config) != dof_radius(&self.config) {
            // Another mip count, or another largest DOF radius (its tiles' size, its
            // constants): other targets and passes, so the frame is built anew.
            self.rebuild(context, scene, &config)?;
        } else {
            self.graph.resize(device, vk::Extent2D { width, height })?;
            for pass in &mut self.passes {
                pass.bind(device, &self.graph);
            }
        }
        self.config = config;
        self.fisheye_yfov = fisheye_yfov(&self.config);
        let view = camera::fit(
            scene.camera.as_ref(),
            &scene.bounds,
            width as f32 / height as f32,
        );
        self.set_view(scene, view);
        // The camera jumped: no motion between the last frame and the next.
        self.previous_clip_from_world = None;
        Ok(())
    }

    /// Moves the camera and refits the key light's shadow frustum to what the frame will see
    /// (the fisheye's wider frame included). Assigning [`Renderer::view`] directly keeps the
    /// frustum fitted to the old view.
    pub fn set_view(&mut self, scene: &Scene, view: View) {
        self.view = view;
        let Some(shadows) = self.config.shadows else {
            return;
        };
        let seen = self.render_view();
        for caster in &mut self.casters {
            if caster.light == 0 && !caster.frustum.perspective {
                if let Some(frustum) = fit_directional(
                    &seen,
                    &scene.bounds,
                    scene.lights[0].direction,
                    shadows.size,
                ) {
                    caster.frustum = frustum;
                }
            }
        }
    }

    /// Builds the targets, passes and graph anew for `config` (the device idle), replacing the
    /// old ones; persistent state (the exposure) starts over.
    fn rebuild(&mut self, context: &Context, scene: &Scene, config: &Config) -> Result<()> {
        let device = &context.device;
        for slot in &mut self.slots.slots {
            if let Some(timer) = slot.timer.take() {
                timer.destroy(device);
            }
        }
        let built = build_frame(
            context,
            scene,
            &self.gpu,
            config,
            &self.casters,
            &mut self.slots,
            self.overlay.as_ref(),
        );
        let (targets, passes, graph) = match built {
            Ok(built) => built,
            Err(e) => {
                // The old frame stays: timers sized for its passes again (whatever a partial
                // build made is destroyed first; without timers it still renders, untimed).
                for slot in &mut self.slots.slots {
                    if let Some(timer) = slot.timer.take() {
                        timer.destroy(device);
                    }
                }
                if self
                    .slots
                    .create_timers(device, self.passes.len() as u32)
                    .is_err()
                {
                    for slot in &mut self.slots.slots {
                        if let Some(timer) = slot.timer.take() {
                            timer.destroy(device);
                        }
                    }
                }
                return Err(e);
            }
        };
        let old_passes = std::mem::replace(&mut self.passes, passes);
        let old_graph = std::mem::replace(&mut self.graph, graph);
        old_graph.destroy(device);
        destroy_all(device, old_passes);
        self.targets = targets;
        Ok(())
    }

    /// Waits for `slot`'s frame, if one is in flight, and reads its timings.
    fn collect(&mut self, device: &Device, slot: usize) -> Result<Option<FrameStats>> {
        let slot = &mut self.slots.slots[slot];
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
        let count = self.slots.slots.len();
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
        let count = self.slots.slots.len();
        let mut stats = Vec::new();
        for k in 0..count {
            if let Some(s) = self.collect(device, (self.frame_index + k) % count)? {
                stats.push(s);
            }
        }
        Ok(stats)
    }

    /// Mip 0 of an exported target (the display, hdr, the debug view's, the analysis outputs,
    /// the copy baseline's), tightly packed, after waiting for the frames in flight.
    pub fn read(&mut self, device: &Device, target: TargetId) -> Result<Vec<u8>> {
        self.finish(device)?;
        self.graph.read(device, target)
    }

    /// The tonemapped image as sRGB-encoded RGBA8.
    pub fn read_display(&mut self, device: &Device) -> Result<image::RgbaImage> {
        let bytes = self.read(device, self.targets.display)?;
        let extent = self.graph.extent();
        Ok(
            image::RgbaImage::from_raw(extent.width, extent.height, bytes)
                .expect("readback size matches the image"),
        )
    }

    /// The linear HDR image, RGBA, row-major from the top.
    pub fn read_hdr(&mut self, device: &Device) -> Result<Vec<[f32; 4]>> {
        let bytes = self.read(device, self.targets.hdr)?;
        Ok(halves(&bytes))
    }

    /// The classic baseline's HDR image (`classic_hdr`), RGBA, row-major from the top.
    pub fn read_classic(&mut self, device: &Device) -> Result<Vec<[f32; 4]>> {
        if !self.config.baseline.classic {
            return Err(Error::InvalidArgument(
                "the classic baseline's image needs Config::baseline.classic".into(),
            ));
        }
        let bytes = self.read(device, self.targets.classic.hdr)?;
        Ok(halves(&bytes))
    }

    /// What the tonemap reads: the post chain's output (`hdr` itself without a post pass). With a
    /// bloom folded into the tonemap there is no such image: create the renderer with
    /// `Config::keep_post`.
    pub fn read_post(&mut self, device: &Device) -> Result<Vec<[f32; 4]>> {
        if folds_bloom(&self.config) {
            return Err(Error::InvalidArgument(
                "the bloom's composite is folded into the tonemap: create the renderer with \
                 Config::keep_post to read the post chain's image"
                    .into(),
            ));
        }
        let bytes = self.read(device, self.targets.post_output(&self.config))?;
        Ok(halves(&bytes))
    }

    /// The exposure state after the frames submitted so far (None without auto exposure).
    pub fn read_exposure(&mut self, device: &Device) -> Result<Option<exposure::Metered>> {
        if self.config.exposure.is_none() {
            return Ok(None);
        }
        self.finish(device)?;
        let bytes = self.graph.read_buffer(device, self.targets.exposure)?;
        Ok(Some(exposure::decode_state(&bytes)))
    }

    fn require_debug(&self, view: DebugView) -> Result<()> {
        match self.config.debug == Some(view) {
            true => Ok(()),
            false => Err(Error::InvalidArgument(format!(
                "the renderer was created without debug view {view:?}, which exports that target"
            ))),
        }
    }

    /// The first caster's shadow map (`DebugView::ShadowMap`): (edge, depths row-major from the
    /// top); None when no light casts.
    pub fn read_shadow_map(&mut self, device: &Device) -> Result<Option<(u32, Vec<f32>)>> {
        self.require_debug(DebugView::ShadowMap)?;
        let Some(&map) = self.targets.shadow_maps.first() else {
            return Ok(None);
        };
        let bytes = self.read(device, map)?;
        let size = self.graph.image(map).extent.width;
        Ok(Some((size, f32s(&bytes))))
    }

    /// Reversed-Z depth per pixel (`DebugView::Depth`): 1 at the near plane, 0 where nothing is.
    pub fn read_depth(&mut self, device: &Device) -> Result<Vec<f32>> {
        self.require_debug(DebugView::Depth)?;
        Ok(f32s(&self.read(device, self.targets.depth)?))
    }

    /// View-space normals per pixel (`DebugView::Normals`), decoded and normalised; zero where
    /// nothing is drawn.
    pub fn read_normals(&mut self, device: &Device) -> Result<Vec<[f32; 3]>> {
        self.require_debug(DebugView::Normals)?;
        let bytes = self.read(device, self.targets.normals)?;
        Ok(bytes
            .chunks_exact(4)
            .map(|b| decode_normal(u32::from_le_bytes(b.try_into().unwrap())))
            .collect())
    }

    /// Screen-space velocity per pixel (`DebugView::Velocity`): how many pixels (x right, y down)
    /// the surface seen there moved since the previous frame.
    pub fn read_velocity(&mut self, device: &Device) -> Result<Vec<[f32; 2]>> {
        self.require_debug(DebugView::Velocity)?;
        let bytes = self.read(device, self.targets.velocity)?;
        Ok(bytes
            .chunks_exact(4)
            .map(|t| [0, 1].map(|c| half::f16::from_le_bytes([t[2 * c], t[2 * c + 1]]).to_f32()))
            .collect())
    }

    /// The SSAO passes' output (`DebugView::Ao`): visibility (1 open, 0 occluded) and view
    /// depth per texel, at the passes' resolution (half the frame's, rounded up, at half).
    pub fn read_ao(&mut self, device: &Device) -> Result<ssao::AoImage> {
        self.require_debug(DebugView::Ao)?;
        let config = self
            .config
            .ssao
            .expect("--debug ao is refused without --ssao");
        let target = self.targets.ssao.output(&config);
        let bytes = self.read(device, target)?;
        let extent = self.graph.image(target).extent;
        let channel = |c: usize| -> Vec<f32> {
            bytes
                .chunks_exact(4)
                .map(|t| half::f16::from_le_bytes([t[2 * c], t[2 * c + 1]]).to_f32())
                .collect()
        };
        Ok(ssao::AoImage {
            width: extent.width,
            height: extent.height,
            visibility: channel(0),
            depth: channel(1),
        })
    }

    /// The analysis outputs, when the renderer was created with `analysis`.
    pub fn read_analysis(&mut self, device: &Device) -> Result<Option<Analysis>> {
        if !self.config.analysis {
            return Ok(None);
        }
        let texels = |bytes: Vec<u8>| -> Vec<[f32; 4]> {
            f32s(&bytes)
                .chunks_exact(4)
                .map(|t| [t[0], t[1], t[2], t[3]])
                .collect()
        };
        let [position, normal_visibility, key_direct] = self.targets.analysis;
        Ok(Some(Analysis {
            position: texels(self.read(device, position)?),
            normal_visibility: texels(self.read(device, normal_visibility)?),
            key_direct: texels(self.read(device, key_direct)?),
        }))
    }

    pub fn destroy(self, device: &Device) -> Result<()> {
        device.wait_idle()?;
        self.slots.destroy(device);
        self.graph.destroy(device);
        for pass in self.passes.into_iter().rev() {
            pass.destroy(device);
        }
        if let Some(overlay) = self.overlay.and_then(|o| Rc::try_unwrap(o).ok()) {
            overlay.into_inner().destroy(device);
        }
        self.gpu.destroy(device);
        Ok(())
    }
}

/// Records every pass of the frame into `frame`'s command buffer, in GPU order: each pass's
/// barriers from the graph, its debug label and its timestamps around its commands.
fn record_passes(
    device: &Device,
    graph: &mut Graph,
    passes: &[Box<dyn Pass>],
    frame: &mut Slot,
    gpu: &GpuScene,
    inputs: &FrameInputs,
) -> Result<()> {
    frame.commands.begin(device)?;
    let cmd = frame.commands.cmd;
    if let Some(timer) = &mut frame.timer {
        timer.reset(device, cmd);
    }
    graph.begin_frame();
    for (index, pass) in passes.iter().enumerate() {
        graph.record_barriers(device, cmd, index);
        device.begin_label(cmd, pass.name());
        let scope = frame
            .timer
            .as_mut()
            .and_then(|t| t.begin(device, cmd, pass.name()));
        pass.record(&Recording {
            device,
            cmd,
            graph: &graph,
            pass: index,
            frame_set: frame.set,
            scene: gpu,
            inputs: &inputs,
        });
        if let (Some(timer), Some(scope)) = (&frame.timer, scope) {
            timer.end(device, cmd, scope);
        }
        device.end_label(cmd);
    }
    Ok(())
}

/// The viewer's overlay pass state, when the configuration asks for it.
fn new_overlay(device: &Device, config: &Config) -> Result<Option<Rc<RefCell<Overlay>>>> {
    if !config.overlay {
        return Ok(None);
    }
    let overlay = Overlay::new(
        device,
        config.encoding.display_format(),
        config.frames_in_flight,
    )?;
    Ok(Some(Rc::new(RefCell::new(overlay))))
}

/// RGBA16F texels as f32.
pub(super) fn halves(bytes: &[u8]) -> Vec<[f32; 4]> {
    bytes
        .chunks_exact(8)
        .map(|texel| {
            let channel =
                |i: usize| half::f16::from_le_bytes([texel[2 * i], texel[2 * i + 1]]).to_f32();
            [channel(0), channel(1), channel(2), channel(3)]
        })
        .collect()
}

pub(super) fn f32s(bytes: &[u8]) -> Vec<f32> {
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

/// An A2B10G10R10 texel of the normals target (n · ½ + ½ in r, g, b) as a unit vector; zero for
/// the cleared background.
pub fn decode_normal(texel: u32) -> [f32; 3] {
    let channel = |shift: u32| ((texel >> shift) & 0x3ff) as f32 / 1023.0 * 2.0 - 1.0;
    let v = glam::Vec3::new(channel(0), channel(10), channel(20));
    match texel >> 30 {
        0 => [0.0; 3],
        _ => v.normalize_or_zero().to_array(),
    }
}
