//! The frame graph: passes declare what they read and write ([`Use`]); the graph allocates the
//! targets that some pass uses, derives their usage flags and each attachment's load and store
//! operations, and records one batched barrier before each pass, with every barrier's reason
//! derived from the uses ("forward ColorAttachmentWrite → tonemap FragmentSampledRead on hdr
//! (RAW)", logged at trace level).
//!
//! # Design notes
//!
//! - **Order is the list's.** Passes run in the order they are declared; the graph neither
//!   reorders them nor aliases memory. What it saves is wiring: a pass states its uses once and
//!   the targets, usages, load/store ops and barriers follow.
//! - **Off means absent.** A target that no pass uses (and the host does not export) is not
//!   allocated; an attachment is stored only when a later use, the host or the next frame reads
//!   it, so a depth buffer that nothing samples stays `DONT_CARE`.
//! - **States per mip level.** Each mip level of each image keeps its own layout, last write and
//!   reads ([`plan::SubresourceState`]), so a downsample chain is one target whose levels
//!   transition independently.
//! - **History targets** are ping-pong pairs: each frame writes one image and may read the one
//!   the previous frame wrote ([`Use::previous`]). They survive frames, and a resize reallocates
//!   them, after which [`Graph::history_valid`] is false for one frame.
//! - **Shared by frames in flight.** Targets are shared by every frame slot. States persist across
//!   frames on the one queue, so each frame's first barriers start from what the previous frame
//!   (or a readback) left.
//! - **Buffers** are targets too ([`TargetDesc::buffer`]): small device-local storage buffers
//!   (a histogram, the exposure state) whose uses get buffer barriers from the same states, and
//!   that the host reads through a staging copy ([`Graph::read_buffer`]). A *persistent* buffer
//!   keeps its contents from frame to frame (zeroed when allocated), so a pass may read it before
//!   any pass of the frame writes it: state carried across frames (the adapted exposure) without
//!   a history pair.
//! - **Names.** Every image and view carries its target's name (`VK_EXT_debug_utils`), and the
//!   frame labels each pass, so RenderDoc shows the graph with the code's names.

pub mod plan;
mod targets;

use std::sync::Arc;

use ash::vk;

use crate::error::{Error, Result};
use crate::vk::buffer::Buffer;
use crate::vk::image::Image;
use crate::vk::readback::{read_level0_with, read_through_staging};
use crate::vk::sync::{
    raw_buffer_barrier, raw_image_barrier, record_barriers, record_dependency, Access, Contents,
};
use crate::vk::Device;

use plan::{AttachmentOps, Party, Plan, SubresourceState, TargetShape};
pub use plan::{Hazard, PassDecl, Side, TargetId, Use, ALL_MIPS};
use targets::{fresh_state, Allocated};
pub use targets::{Clear, TargetDesc, TargetSize, TargetTable};

pub struct Graph {
    table: TargetTable,
    passes: Vec<PassDecl>,
    exports: Vec<TargetId>,
    plan: Plan,
    extent: vk::Extent2D,
    targets: Vec<Option<Allocated>>,
    /// Frames begun (the first frame is 1).
    frame: u64,
    /// The frame count when history targets were last (re)allocated.
    history_epoch: u64,
}

/// What `render --json` and `avance graph` say of the frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GraphReport {
    pub passes: Vec<PassReport>,
    pub targets: Vec<TargetReport>,
    /// Image barriers a steady-state frame records (the second frame, from the first's states).
    pub barriers: usize,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct PassReport {
    pub name: String,
    pub reads: Vec<String>,
    pub writes: Vec<String>,
    /// Each barrier before the pass in a steady-state frame, with its reason.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub barriers: Vec<String>,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct TargetReport {
    pub name: String,
    pub format: String,
    pub width: u32,
    pub height: u32,
    pub mips: u32,
    pub samples: u32,
    /// Device memory of the target (both images of a history target).
    pub bytes: u64,
}

impl Graph {
    /// Plans `passes` over `table` and allocates the targets they use at `extent`. `exports` are
    /// read back by the host (or blitted to a window) after the frame.
    pub fn new(
        device: &Device,
        table: TargetTable,
        passes: Vec<PassDecl>,
        exports: Vec<TargetId>,
        extent: vk::Extent2D,
    ) -> Result<Graph> {
        let shapes: Vec<TargetShape> = table
            .targets
            .iter()
            .map(|t| TargetShape {
                name: t.name.clone(),
                mips: t.mips,
                history: t.history,
                clears: t.clear.is_some(),
                persistent: t.persistent,
            })
            .collect();
        let plan = plan::plan(&shapes, &passes, &exports)
            .map_err(|message| Error::InvalidArgument(format!("frame graph: {message}")))?;
        let mut graph = Graph {
            targets: (0..table.targets.len()).map(|_| None).collect(),
            table,
            passes,
            exports,
            plan,
            extent,
            frame: 0,
            history_epoch: 0,
        };
        if let Err(e) = graph.allocate(device, |_| true) {
            graph.destroy(device);
            return Err(e);
        }
        Ok(graph)
    }

    /// (Re)allocates the used targets that `select` picks, with fresh states.
    fn allocate(&mut self, device: &Device, select: impl Fn(&TargetDesc) -> bool) -> Result<()> {
        for (index, desc) in self.table.targets.iter().enumerate() {
            let usage = self.plan.usage[index];
            if !self.plan.used[index] || !select(desc) {
                continue;
            }
            if let Some(old) = self.targets[index].take() {
                old.destroy(device);
            }
            let allocated = match desc.bytes {
                Some(bytes) => {
                    let usage = self.plan.buffer_usage[index];
                    Allocated::new_buffer(device, desc, bytes, usage, self.frame)?
                }
                None => Allocated::new_images(device, desc, usage, desc.extent(self.extent))?,
            };
            self.targets[index] = Some(allocated);
        }
        Ok(())
    }

    /// New frame-sized targets for a new extent (fixed-size ones are kept); history restarts.
    /// Call with the device idle, then rebind every pass.
    pub fn resize(&mut self, device: &Device, extent: vk::Extent2D) -> Result<()> {
        self.extent = extent;
        self.allocate(device, |d| {
            !matches!(d.size, TargetSize::Fixed(_)) || d.history
        })?;
        self.history_epoch = self.frame;
        Ok(())
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }

    /// Starts a frame: history targets swap their images.
    pub fn begin_frame(&mut self) {
        self.frame += 1;
    }

    /// Drops the history: the next frame's [`Graph::history_valid`] is false (a camera cut).
    pub fn reset_history(&mut self) {
        self.history_epoch = self.frame;
    }

    /// Whether the previous images of history targets hold a frame's output (false on the first
    /// frame after creation or a resize, when they are undefined).
    pub fn history_valid(&self) -> bool {
        self.frame > self.history_epoch + 1
    }

    fn side_index(&self, target: TargetId, side: Side) -> usize {
        if !self.table.targets[target.0].history {
            return 0;
        }
        let current = (self.frame % 2) as usize;
        match side {
            Side::Current => current,
            Side::Previous => 1 - current,
        }
    }

    fn allocated(&self, target: TargetId) -> &Allocated {
        self.targets[target.0].as_ref().unwrap_or_else(|| {
            panic!(
                "target {} is not allocated: no pass declared a use of it",
                self.table.targets[target.0].name
            )
        })
    }

    /// The image of `target` this frame writes. Panics for a target no pass uses: a pass may
    /// only touch what it declared.
    pub fn image(&self, target: TargetId) -> &Image {
        &self.allocated(target).images[self.side_index(target, Side::Current)]
    }

    /// The buffer of a buffer target. Panics for a target no pass uses, or an image.
    pub fn buffer(&self, target: TargetId) -> &Buffer {
        self.allocated(target)
            .buffer
            .as_ref()
            .unwrap_or_else(|| panic!("target {} is an image", self.table.targets[target.0].name))
    }

    /// The image of a history target that the previous frame wrote.
    pub fn previous(&self, target: TargetId) -> &Image {
        &self.allocated(target).images[self.side_index(target, Side::Previous)]
    }

    /// The load and store operations the plan chose for `target` in pass `pass`.
    pub fn attachment_ops(&self, pass: usize, target: TargetId) -> AttachmentOps {
        let uses = &self.passes[pass].uses;
        let index = uses
            .iter()
            .position(|u| u.target == target && u.access.is_attachment())
            .unwrap_or_else(|| {
                panic!(
                    "pass {} declared no attachment use of {}",
                    self.passes[pass].name, self.table.targets[target.0].name
                )
            });
        self.plan.ops[pass][index].expect("attachment uses have ops")
    }

    /// A rendering attachment for `target` in pass `pass`: its view, the layout of its use, the
    /// planned load/store ops and the target's clear value.
    pub fn attachment(
        &self,
        pass: usize,
        target: TargetId,
    ) -> vk::RenderingAttachmentInfo<'static> {
        let ops = self.attachment_ops(pass, target);
        let u = self.passes[pass]
            .uses
            .iter()
            .find(|u| u.target == target && u.access.is_attachment())
            .expect("found by attachment_ops");
        let access = u.access;
        let image = self.image(target);
        // A mip chain's attachment is the one level the use names (a view of that level).
        let view = match image.mip_levels {
            1 => image.view,
            _ => image.level_view(u.base_mip),
        };
        let (_, _, layout) = crate::vk::sync::state(access);
        let clear = match self.table.targets[target.0].clear {
            Some(Clear::Color(rgba)) => vk::ClearValue {
                color: vk::ClearColorValue { float32: rgba },
            },
            Some(Clear::Depth(depth)) => vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue { depth, stencil: 0 },
            },
            None => vk::ClearValue::default(),
        };
        vk::RenderingAttachmentInfo::default()
            .image_view(view)
            .image_layout(layout)
            .load_op(ops.load)
            .store_op(ops.store)
            .clear_value(clear)
    }

    /// Records the barriers pass `pass` needs before it runs, as one `vkCmdPipelineBarrier2`.
    pub fn record_barriers(&mut self, device: &Device, cmd: vk::CommandBuffer, pass: usize) {
        let uses = self.passes[pass].uses.clone();
        let who = self.passes[pass].name.clone();
        let mut images = Vec::new();
        let mut buffers = Vec::new();
        for u in &uses {
            match self.table.targets[u.target.0].bytes {
                Some(_) => buffers.extend(self.buffer_transition(u, &who)),
                None => images.extend(self.transition(u, &who)),
            }
        }
        record_dependency(device, cmd, &images, &buffers);
    }

    /// Updates the state of buffer use `u` and returns its barrier (None for a first use, or a
    /// read after the same read).
    fn buffer_transition(
        &mut self,
        u: &Use,
        who: &Arc<str>,
    ) -> Option<vk::BufferMemoryBarrier2<'static>> {
        let frame = self.frame;
        let name = self.table.targets[u.target.0].name.as_str();
        let allocated = self.targets[u.target.0]
            .as_mut()
            .expect("a declared use's target is allocated");
        let party = Party {
            access: u.access,
            who: who.clone(),
            frame,
        };
        let state = &mut allocated.states[0][0];
        let barrier = plan::transition(state, party, Contents::Keep);
        // Buffers have no layout: whatever the access's table entry says, stay at "none".
        state.layout = vk::ImageLayout::GENERAL;
        let barrier = barrier.filter(|b| b.src.0 != vk::PipelineStageFlags2::NONE)?;
        log::trace!("barrier: {}", barrier.reason(name));
        let raw = allocated.buffer.as_ref().expect("a buffer target").raw;
        Some(raw_buffer_barrier(raw, barrier.src, barrier.dst))
    }

    /// A use outside the declared passes (the host's readback, the blit into a window's image):
    /// records its barrier on its own.
    pub fn record_use(&mut self, device: &Device, cmd: vk::CommandBuffer, u: Use, who: &str) {
        let barriers = self.transition(&u, &Arc::from(who));
        record_barriers(device, cmd, &barriers);
    }

    /// Updates the states of `u`'s subresources and returns its barriers, merging consecutive mip
    /// levels that need the same one.
    fn transition(&mut self, u: &Use, who: &Arc<str>) -> Vec<vk::ImageMemoryBarrier2<'static>> {
        let side = self.side_index(u.target, u.side);
        let frame = self.frame;
        let name = self.table.targets[u.target.0].name.as_str();
        let allocated = self.targets[u.target.0]
            .as_mut()
            .expect("a declared use's target is allocated");
        let image = &allocated.images[side];
        let mips = u.mips(image.mip_levels);
        let mut plans: Vec<(u32, plan::BarrierPlan)> = Vec::new();
        for level in mips {
            let party = Party {
                access: u.access,
                who: who.clone(),
                frame,
            };
            let state = &mut allocated.states[side][level as usize];
            if let Some(barrier) = plan::transition(state, party, u.contents) {
                log::trace!("barrier: {} (mip {level})", barrier.reason(name));
                plans.push((level, barrier));
            }
        }
        let mut barriers: Vec<vk::ImageMemoryBarrier2> = Vec::new();
        let mut previous: Option<(u32, &plan::BarrierPlan)> = None;
        for (level, b) in &plans {
            let range = vk::ImageSubresourceRange::default()
                .aspect_mask(image.aspect)
                .base_mip_level(*level)
                .level_count(1)
                .layer_count(1);
            let same = previous.is_some_and(|(l, p)| {
                l + 1 == *level
                    && (p.src, p.dst, p.old_layout, p.new_layout)
                        == (b.src, b.dst, b.old_layout, b.new_layout)
            });
            match (same, barriers.last_mut()) {
                (true, Some(last)) => last.subresource_range.level_count += 1,
                _ => barriers.push(raw_image_barrier(
                    image.raw,
                    range,
                    b.src,
                    b.dst,
                    (b.old_layout, b.new_layout),
                )),
            }
            previous = Some((*level, b));
        }
        barriers
    }

    /// The contents of buffer `target` after the frames submitted so far: one submission that
    /// copies it (after the barrier its state asks for) into a host-visible staging buffer, and a
    /// wait.
    pub fn read_buffer(&mut self, device: &Device, target: TargetId) -> Result<Vec<u8>> {
        let u = Use::read(target, Access::TransferRead);
        let barrier = self.buffer_transition(&u, &Arc::from("readback"));
        let source = self.buffer(target);
        read_through_staging(device, &source.name, source.size, |cmd, staging| {
            record_dependency(device, cmd, &[], barrier.as_slice());
            let region = [vk::BufferCopy::default().size(source.size)];
            // SAFETY: both buffers hold `size` bytes; the barrier ordered the copy after the
            // buffer's last GPU use.
            unsafe {
                device
                    .raw
                    .cmd_copy_buffer(cmd, source.raw, staging, &region)
            };
        })
    }

    /// Mip level 0 of `target` as the host sees it after the frames submitted so far: waits for
    /// the GPU. The target must be exported (or otherwise TRANSFER_SRC).
    pub fn read(&mut self, device: &Device, target: TargetId) -> Result<Vec<u8>> {
        let u = Use::read(target, Access::TransferRead);
        let barriers = self.transition(&u, &Arc::from("readback"));
        read_level0_with(device, self.image(target), |cmd| {
            record_barriers(device, cmd, &barriers)
        })
    }

    /// The passes, their reads and writes, the allocated targets and the barriers of a
    /// steady-state frame (simulated on the CPU from fresh states: the second of two frames).
    pub fn report(&self) -> GraphReport {
        let steady = self.simulate_steady_state();
        let passes = self
            .passes
            .iter()
            .zip(steady)
            .map(|(pass, barriers)| PassReport {
                name: pass.name.to_string(),
                reads: pass
                    .uses
                    .iter()
                    .filter(|u| u.reads())
                    .map(|u| self.use_name(u))
                    .collect(),
                writes: pass
                    .uses
                    .iter()
                    .filter(|u| u.writes())
                    .map(|u| self.use_name(u))
                    .collect(),
                barriers,
            })
            .collect::<Vec<_>>();
        let targets = self.target_reports();
        let barriers = passes.iter().map(|p| p.barriers.len()).sum();
        GraphReport {
            passes,
            targets,
            barriers,
        }
    }

    /// The target of `u` as the report names it: with " (previous)" for a history target's
    /// previous image, and the mips when the use does not cover the whole chain.
    fn use_name(&self, u: &Use) -> String {
        let desc = &self.table.targets[u.target.0];
        let mut name = desc.name.clone();
        if u.side == Side::Previous {
            name.push_str(" (previous)");
        }
        if desc.mips > 1 {
            let mips = u.mips(desc.mips);
            match mips.len() {
                1 => name.push_str(&format!(" mip {}", mips.start)),
                n if n as u32 != desc.mips => {
                    name.push_str(&format!(" mips {}..{}", mips.start, mips.end))
                }
                _ => {}
            }
        }
        name
    }

    /// The allocated targets, in table order, with their sizes and device memory.
    fn target_reports(&self) -> Vec<TargetReport> {
        self.table
            .targets
            .iter()
            .zip(&self.targets)
            .filter_map(|(desc, allocated)| {
                let allocated = allocated.as_ref()?;
                if let Some(buffer) = &allocated.buffer {
                    return Some(TargetReport {
                        name: desc.name.clone(),
                        format: "buffer".into(),
                        width: 0,
                        height: 0,
                        mips: 1,
                        samples: 1,
                        bytes: buffer.size,
                    });
                }
                let image = &allocated.images[0];
                Some(TargetReport {
                    name: desc.name.clone(),
                    format: format!("{:?}", desc.format),
                    width: image.extent.width,
                    height: image.extent.height,
                    mips: desc.mips,
                    samples: desc.samples.as_raw(),
                    bytes: allocated.images.iter().map(|i| i.bytes).sum(),
                })
            })
            .collect()
    }

    /// The reasons of each pass's barriers in the second of two frames, with exports read back
    /// after each (what `render` does), from fresh states. Mip levels are counted one by one.
    fn simulate_steady_state(&self) -> Vec<Vec<String>> {
        let mut states = self.fresh_states();
        let mut reasons = vec![Vec::new(); self.passes.len()];
        for frame in 1..=2u64 {
            for (p, pass) in self.passes.iter().enumerate() {
                for u in &pass.uses {
                    let history = self.table.targets[u.target.0].history;
                    let side = simulated_side(history, u.side, frame);
                    let target = &mut states[u.target.0][side];
                    for b in self.simulate_use(target, u, &pass.name, frame) {
                        if frame == 2 {
                            let name = &self.table.targets[u.target.0].name;
                            reasons[p].push(b.reason(name));
                        }
                    }
                }
            }
            for e in &self.exports {
                let party = Party {
                    access: Access::TransferRead,
                    who: "readback".into(),
                    frame,
                };
                let history = self.table.targets[e.0].history;
                let state = &mut states[e.0][simulated_side(history, Side::Current, frame)][0];
                plan::transition(state, party, Contents::Keep);
            }
        }
        reasons
    }

    /// Per target, per image, per mip level: the state of a target nothing has touched (no
    /// images for a target that is not allocated).
    fn fresh_states(&self) -> Vec<Vec<Vec<SubresourceState>>> {
        self.targets
            .iter()
            .zip(&self.table.targets)
            .map(|(t, desc)| {
                t.as_ref().map_or(Vec::new(), |a| {
                    a.states
                        .iter()
                        .map(|s| vec![fresh_state(desc); s.len()])
                        .collect()
                })
            })
            .collect()
    }

    /// The barriers `u` (by pass `who`) needs in simulated frame `frame`, one per mip level that
    /// needs one, updating `states` (the mip levels of the image the use touches). A buffer keeps
    /// its contents and its "none" layout, and its first use needs no barrier.
    fn simulate_use(
        &self,
        states: &mut [SubresourceState],
        u: &Use,
        who: &Arc<str>,
        frame: u64,
    ) -> Vec<plan::BarrierPlan> {
        let levels = states.len() as u32;
        let is_buffer = self.table.targets[u.target.0].bytes.is_some();
        let mut barriers = Vec::new();
        for level in u.mips(levels) {
            let party = Party {
                access: u.access,
                who: who.clone(),
                frame,
            };
            let state = &mut states[level as usize];
            let contents = match is_buffer {
                true => Contents::Keep,
                false => u.contents,
            };
            let barrier = plan::transition(state, party, contents);
            if is_buffer {
                state.layout = vk::ImageLayout::GENERAL;
            }
            let barrier =
                barrier.filter(|b| !is_buffer || b.src.0 != vk::PipelineStageFlags2::NONE);
            barriers.extend(barrier);
        }
        barriers
    }

    pub fn destroy(self, device: &Device) {
        for allocated in self.targets.into_iter().flatten() {
            allocated.destroy(device);
        }
    }
}

/// Which image of a target a simulated frame `frame` uses for `side`: the only one of an ordinary
/// target, and for a history target the one `Graph::side_index` would pick in that frame.
fn simulated_side(history: bool, side: Side, frame: u64) -> usize {
    match (history, side) {
        (false, _) => 0,
        (true, Side::Current) => (frame % 2) as usize,
        (true, Side::Previous) => 1 - (frame % 2) as usize,
    }
}
