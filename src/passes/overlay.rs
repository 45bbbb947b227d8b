//! `overlay`: the viewer's immediate-mode UI (egui, drawn by `egui-ash-renderer`) into `display`
//! at the end of the frame, loaded and drawn over, so the window, the screenshots and the
//! readbacks all show the frame as the person saw it. Its own pass: its own timing, barriers and
//! debug label, like every other.
//!
//! The UI's state (its textures, its per-frame vertex buffers) lives in [`Overlay`], shared with
//! the [`crate::frame::Renderer`] that feeds it each frame, so that rebuilding the frame for a
//! creation-time change keeps the font atlas and its buffers.

use std::cell::RefCell;
use std::rc::Rc;

use ash::vk;

use crate::error::{Error, Result, VkResultExt};
use crate::graph::{Graph, TargetId, Use};
use crate::passes::{FrameInputs, Pass, Recording};
use crate::vk::pipeline::{self, ClipY, PipelineCache};
use crate::vk::sync::Access;
use crate::vk::Device;

/// What the UI produced this frame: egui's texture changes and its tessellated shapes.
#[derive(Default)]
pub struct OverlayFrame {
    pub textures: egui::TexturesDelta,
    pub primitives: Vec<egui::ClippedPrimitive>,
    pub pixels_per_point: f32,
}

fn renderer_error(e: egui_ash_renderer::RendererError) -> Error {
    Error::InvalidArgument(format!("the overlay's renderer: {e}"))
}

/// egui's renderer and the frame it draws next.
pub struct Overlay {
    renderer: egui_ash_renderer::Renderer<egui_ash_renderer::allocator::DefaultAllocator>,
    /// For egui-ash-renderer's texture uploads (one-time command buffers it submits and waits).
    upload_pool: vk::CommandPool,
    frame: OverlayFrame,
    /// Textures egui let go of, freed once the frames that may still sample them are done.
    to_free: std::collections::VecDeque<(u64, Vec<egui::TextureId>)>,
    frames_in_flight: u64,
    prepared: u64,
}

impl Overlay {
    /// An overlay drawing into `format` (the display image's) with `frames_in_flight` vertex
    /// buffers.
    pub fn new(device: &Device, format: vk::Format, frames_in_flight: usize) -> Result<Overlay> {
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        // SAFETY: a valid create info on a live device.
        let upload_pool =
            unsafe { device.raw.create_command_pool(&info, None) }.call("vkCreateCommandPool")?;
        device.set_name(upload_pool, "overlay.upload_pool");
        let srgb = matches!(
            format,
            vk::Format::R8G8B8A8_SRGB | vk::Format::B8G8R8A8_SRGB
        );
        let renderer = egui_ash_renderer::Renderer::with_default_allocator(
            &device.instance,
            device.physical,
            device.raw.clone(),
            egui_ash_renderer::RenderMode::DynamicRendering(egui_ash_renderer::DynamicRendering {
                color_attachment_format: format,
                depth_attachment_format: None,
                stencil_attachment_format: None,
            }),
            egui_ash_renderer::Options {
                in_flight_frames: frames_in_flight.max(1),
                srgb_framebuffer: srgb,
                ..Default::default()
            },
        );
        match renderer {
            Ok(renderer) => Ok(Overlay {
                renderer,
                upload_pool,
                frame: OverlayFrame::default(),
                to_free: Default::default(),
                frames_in_flight: frames_in_flight.max(1) as u64,
                prepared: 0,
            }),
            Err(e) => {
                // SAFETY: nothing was allocated from the pool.
                unsafe { device.raw.destroy_command_pool(upload_pool, None) };
                Err(renderer_error(e))
            }
        }
    }

    /// The UI to draw in the next frame (replacing any not drawn yet; texture changes add up).
    pub fn set(&mut self, frame: OverlayFrame) {
        let mut textures = std::mem::take(&mut self.frame.textures);
        textures.append(frame.textures);
        self.frame = OverlayFrame { textures, ..frame };
    }

    /// Before recording: the texture uploads (waited for), and the frees that are now safe.
    fn prepare(&mut self, device: &Device) -> Result<()> {
        self.prepared += 1;
        let set = std::mem::take(&mut self.frame.textures.set);
        if !set.is_empty() {
            // egui-ash-renderer replaces a texture's image and descriptor set at once (a partial
            // update writes it from UNDEFINED): the frames in flight that sample it must be done.
            // Rare: the font atlas at start and after a scale change.
            device.wait_idle()?;
        }
        for (id, deltas) in &set {
            for delta in deltas {
                self.renderer
                    .set_texture(device.queue, self.upload_pool, *id, delta)
                    .map_err(renderer_error)?;
            }
        }
        let free: Vec<egui::TextureId> = std::mem::take(&mut self.frame.textures.free)
            .into_iter()
            .collect();
        if !free.is_empty() {
            self.to_free.push_back((self.prepared, free));
        }
        // A frame recorded `frames_in_flight` frames ago has finished: its slot was waited for.
        while let Some((at, _)) = self.to_free.front() {
            if self.prepared < at + self.frames_in_flight {
                break;
            }
            let (_, ids) = self.to_free.pop_front().unwrap();
            for id in ids {
                self.renderer.free_texture(id).map_err(renderer_error)?;
            }
        }
        Ok(())
    }

    pub fn destroy(self, device: &Device) {
        drop(self.renderer);
        // SAFETY: the device is idle; the pool's command buffers were freed by their owner.
        unsafe { device.raw.destroy_command_pool(self.upload_pool, None) };
    }
}

pub struct OverlayPass {
    overlay: Rc<RefCell<Overlay>>,
    display: TargetId,
}

impl OverlayPass {
    pub fn new(overlay: Rc<RefCell<Overlay>>, display: TargetId) -> OverlayPass {
        OverlayPass { overlay, display }
    }
}

impl Pass for OverlayPass {
    fn name(&self) -> &str {
        "overlay"
    }

    fn uses(&self) -> Vec<Use> {
        // Drawn over the finished frame: loaded, blended into, stored.
        vec![Use::read(self.display, Access::ColorAttachmentWrite)]
    }

    fn bind(&mut self, _device: &Device, _graph: &Graph) {}

    fn prepare(&mut self, device: &Device, _: &PipelineCache, _: &FrameInputs) -> Result<()> {
        self.overlay.borrow_mut().prepare(device)
    }

    fn record(&self, r: &Recording) {
        let extent = r.graph.extent();
        let colour = [r.attachment(self.display)];
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .color_attachments(&colour);
        pipeline::begin_rendering(r.device, r.cmd, &rendering, extent, ClipY::Down);
        let mut overlay = self.overlay.borrow_mut();
        let frame = std::mem::take(&mut overlay.frame.primitives);
        let ppp = overlay.frame.pixels_per_point.max(0.1);
        if let Err(e) = overlay.renderer.cmd_draw(r.cmd, extent, ppp, &frame) {
            // Recording cannot fail here; a lost overlay frame is logged, the frame goes on.
            log::error!("the overlay was not drawn: {e}");
        }
        // SAFETY: inside the rendering begun above.
        unsafe { r.device.raw.cmd_end_rendering(r.cmd) };
    }

    fn destroy(self: Box<Self>, _device: &Device) {
        // The overlay itself belongs to the renderer (it outlives rebuilds).
    }
}
