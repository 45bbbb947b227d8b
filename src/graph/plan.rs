//! The graph's decisions, with no Vulkan calls: which targets some pass uses and the usage flags
//! their uses need, each attachment's load and store operations, and the barrier each use needs
//! given what the subresource went through before. [`super::Graph`] records what this decides;
//! the tests (plan/tests.rs) hold it to the RAW / WAR / WAW, read→same-read and per-mip rules.
//!
//! **The state of a subresource** (one mip level of one image) is its layout, the last write
//! (who, which access, in which frame) and the reads since that write. A use then needs:
//! - a read: nothing if the same access already read it since the write and the layout stays
//!   (read→same-read); else a barrier from the write (RAW) that also waits for the earlier
//!   readers (the first of them brought the layout transition, which the read must follow);
//! - a write: a barrier from the readers since the last write (WAR; an execution dependency
//!   suffices, the write was made visible to them already), or from the last write (WAW).
//!
//! States persist across frames, so the first barrier of a frame starts from whatever the last
//! frame (or a readback) left, which is what makes targets shared by frames in flight safe on one
//! queue.

use std::ops::Range;
use std::sync::Arc;

use ash::vk;

use crate::vk::sync::{state as access_state, Access, Contents};

/// A target of the graph, by its index in the target table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TargetId(pub usize);

/// Which image of a history target (a ping-pong pair kept across frames) a use means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The image this frame writes (the only image of an ordinary target).
    Current,
    /// The image the previous frame wrote.
    Previous,
}

/// Every mip level from `base_mip` on.
pub const ALL_MIPS: u32 = u32::MAX;

/// One use of a target by a pass: how it touches which mip levels, and whether the old contents
/// matter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Use {
    pub target: TargetId,
    pub access: Access,
    pub base_mip: u32,
    pub mip_count: u32,
    pub contents: Contents,
    pub side: Side,
}

impl Use {
    /// Overwrites every texel of the mips used: old contents are discarded.
    pub fn write(target: TargetId, access: Access) -> Use {
        Use {
            target,
            access,
            base_mip: 0,
            mip_count: ALL_MIPS,
            contents: Contents::Discard,
            side: Side::Current,
        }
    }

    /// Reads the current contents (or, with a write access, updates them in place).
    pub fn read(target: TargetId, access: Access) -> Use {
        Use {
            contents: Contents::Keep,
            ..Use::write(target, access)
        }
    }

    /// Only mip `level`.
    pub fn mip(self, level: u32) -> Use {
        Use {
            base_mip: level,
            mip_count: 1,
            ..self
        }
    }

    /// The previous frame's image of a history target.
    pub fn previous(self) -> Use {
        Use {
            side: Side::Previous,
            ..self
        }
    }

    pub fn reads(&self) -> bool {
        self.contents == Contents::Keep
    }

    pub fn writes(&self) -> bool {
        self.access.writes()
    }

    /// The mip levels used, of a target with `levels` levels.
    pub fn mips(&self, levels: u32) -> Range<u32> {
        let end = if self.mip_count == ALL_MIPS {
            levels
        } else {
            self.base_mip.saturating_add(self.mip_count).min(levels)
        };
        self.base_mip.min(end)..end
    }
}

/// A pass as the graph sees it: its name (timing label, debug label, JSON key) and its uses.
#[derive(Clone, Debug)]
pub struct PassDecl {
    pub name: Arc<str>,
    pub uses: Vec<Use>,
}

/// What the planner needs to know of a target.
#[derive(Clone, Debug)]
pub struct TargetShape {
    pub name: String,
    pub mips: u32,
    pub history: bool,
    /// Whether a discarding attachment write clears it (else its load op is DONT_CARE).
    pub clears: bool,
    /// Its contents survive frames: it may be read before this frame writes it.
    pub persistent: bool,
}

/// Load and store operations of one attachment use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AttachmentOps {
    pub load: vk::AttachmentLoadOp,
    pub store: vk::AttachmentStoreOp,
}

/// Everything the graph decides once, from the declarations.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Per target, whether some pass uses it (else it is not allocated).
    pub used: Vec<bool>,
    /// Per target, the image usage its uses need.
    pub usage: Vec<vk::ImageUsageFlags>,
    /// Per target, the buffer usage its uses need (buffer targets).
    pub buffer_usage: Vec<vk::BufferUsageFlags>,
    /// Per pass, per use: load/store operations of attachment uses (None for other uses).
    pub ops: Vec<Vec<Option<AttachmentOps>>>,
}

/// Plans `passes` (in GPU order) over `targets`; `exports` are read by the host after the frame.
/// An error names the pass and target of a declaration that cannot work.
pub fn plan(
    targets: &[TargetShape],
    passes: &[PassDecl],
    exports: &[TargetId],
) -> Result<Plan, String> {
    let mut usage = vec![vk::ImageUsageFlags::empty(); targets.len()];
    let mut buffer_usage = vec![vk::BufferUsageFlags::empty(); targets.len()];
    let mut used = vec![false; targets.len()];
    let mut written: Vec<Vec<Range<u32>>> = vec![Vec::new(); targets.len()];
    for pass in passes {
        for u in &pass.uses {
            let mips = check_use(targets, pass, u, &written)?;
            if u.writes() && u.side == Side::Current {
                written[u.target.0].push(mips);
            }
            usage[u.target.0] |= u.access.image_usage();
            buffer_usage[u.target.0] |= u.access.buffer_usage();
            used[u.target.0] = true;
        }
    }
    for e in exports {
        if !used.get(e.0).copied().unwrap_or(false) {
            let name = targets.get(e.0).map_or("?", |t| t.name.as_str());
            return Err(format!("target {name} is exported but no pass writes it"));
        }
        usage[e.0] |= vk::ImageUsageFlags::TRANSFER_SRC;
    }
    let ops = passes
        .iter()
        .enumerate()
        .map(|(p, pass)| {
            pass.uses
                .iter()
                .map(|u| {
                    u.access
                        .is_attachment()
                        .then(|| attachment_ops(targets, passes, exports, p, u))
                })
                .collect()
        })
        .collect();
    Ok(Plan {
        used,
        usage,
        buffer_usage,
        ops,
    })
}

/// The mips `u` (in `pass`) touches, once the use is known to work: its target and mips exist, a
/// previous image is asked only of a history target, and a read of this frame's image follows a
/// write of every mip it reads (`written`: per target, the mips written so far this frame) unless
/// the target persists across frames.
fn check_use(
    targets: &[TargetShape],
    pass: &PassDecl,
    u: &Use,
    written: &[Vec<Range<u32>>],
) -> Result<Range<u32>, String> {
    let shape = targets
        .get(u.target.0)
        .ok_or_else(|| format!("pass {}: target {} does not exist", pass.name, u.target.0))?;
    let mips = u.mips(shape.mips);
    if mips.is_empty() {
        return Err(format!(
            "pass {}: target {} has no mip {}",
            pass.name, shape.name, u.base_mip
        ));
    }
    if u.side == Side::Previous && !shape.history {
        return Err(format!(
            "pass {}: target {} is not a history target; it has no previous frame",
            pass.name, shape.name
        ));
    }
    let earlier = &written[u.target.0];
    let covered = mips.clone().all(|m| earlier.iter().any(|w| w.contains(&m)));
    if u.reads() && u.side == Side::Current && !covered && !shape.persistent {
        return Err(format!(
            "pass {}: reads target {} (mips {mips:?}) before any pass writes it this frame",
            pass.name, shape.name
        ));
    }
    Ok(mips)
}

/// The load and store operations of attachment use `u` in pass `p`.
fn attachment_ops(
    targets: &[TargetShape],
    passes: &[PassDecl],
    exports: &[TargetId],
    p: usize,
    u: &Use,
) -> AttachmentOps {
    AttachmentOps {
        load: match (u.contents, targets[u.target.0].clears) {
            (Contents::Keep, _) => vk::AttachmentLoadOp::LOAD,
            (Contents::Discard, true) => vk::AttachmentLoadOp::CLEAR,
            (Contents::Discard, false) => vk::AttachmentLoadOp::DONT_CARE,
        },
        // A read-only attachment (a depth test over a prepass) stores nothing:
        // STORE and DONT_CARE are both writes in the synchronization model,
        // NONE (Vulkan 1.3) leaves the contents untouched and unaccessed.
        store: match (
            u.access.writes(),
            read_later(targets, passes, exports, p, u),
        ) {
            (false, _) => vk::AttachmentStoreOp::NONE,
            (true, true) => vk::AttachmentStoreOp::STORE,
            (true, false) => vk::AttachmentStoreOp::DONT_CARE,
        },
    }
}

/// Whether what `u` (in pass `p`) leaves in its mips is read afterwards: by the first later use of
/// the same image that overlaps them, by the host (an export), or, for a history target, by the
/// next frame as its previous image.
fn read_later(
    targets: &[TargetShape],
    passes: &[PassDecl],
    exports: &[TargetId],
    p: usize,
    u: &Use,
) -> bool {
    let shape = &targets[u.target.0];
    let mips = u.mips(shape.mips);
    let overlaps = |other: &Use| {
        let m = other.mips(shape.mips);
        other.target == u.target && other.side == u.side && m.start < mips.end && mips.start < m.end
    };
    if let Some(next) = passes[p + 1..]
        .iter()
        .flat_map(|pass| &pass.uses)
        .find(|other| overlaps(other))
    {
        return next.reads();
    }
    let read_next_frame = shape.history
        && u.side == Side::Current
        && passes
            .iter()
            .flat_map(|pass| &pass.uses)
            .any(|other| other.target == u.target && other.side == Side::Previous && other.reads());
    exports.contains(&u.target) || read_next_frame
}

/// Who touched a subresource: a pass (or the host's "readback", or "present") in some frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Party {
    pub access: Access,
    pub who: Arc<str>,
    pub frame: u64,
}

/// What one mip level of one image went through since its last write.
#[derive(Clone, Debug, PartialEq)]
pub struct SubresourceState {
    pub layout: vk::ImageLayout,
    pub writer: Option<Party>,
    pub readers: Vec<Party>,
}

impl Default for SubresourceState {
    /// A new image: undefined contents, never touched.
    fn default() -> SubresourceState {
        SubresourceState {
            layout: vk::ImageLayout::UNDEFINED,
            writer: None,
            readers: Vec::new(),
        }
    }
}

/// The hazard a barrier guards against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Hazard {
    /// Read after write.
    #[serde(rename = "RAW")]
    Raw,
    /// Write after read.
    #[serde(rename = "WAR")]
    War,
    /// Write after write.
    #[serde(rename = "WAW")]
    Waw,
    /// A read that needs another layout than the earlier reads left (no data hazard).
    #[serde(rename = "layout")]
    Layout,
    /// The first use of a new (or reallocated) image: a layout transition from UNDEFINED.
    #[serde(rename = "first use")]
    FirstUse,
}

impl std::fmt::Display for Hazard {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(match self {
            Hazard::Raw => "RAW",
            Hazard::War => "WAR",
            Hazard::Waw => "WAW",
            Hazard::Layout => "layout",
            Hazard::FirstUse => "first use",
        })
    }
}

/// One barrier: both scopes, both layouts, the hazard, and what it waits for.
#[derive(Clone, Debug, PartialEq)]
pub struct BarrierPlan {
    pub src: (vk::PipelineStageFlags2, vk::AccessFlags2),
    pub dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
    pub old_layout: vk::ImageLayout,
    pub new_layout: vk::ImageLayout,
    pub hazard: Hazard,
    /// The earlier accesses it orders `next` after (empty for a first use).
    pub after: Vec<Party>,
    pub next: Party,
}

impl BarrierPlan {
    /// "forward ColorAttachmentWrite → tonemap FragmentSampledRead on hdr (RAW)", naming earlier
    /// frames' passes as such.
    pub fn reason(&self, target: &str) -> String {
        let party = |p: &Party| {
            let frame = match self.next.frame.saturating_sub(p.frame) {
                0 => String::new(),
                1 => "previous frame's ".into(),
                n => format!("{n} frames earlier, "),
            };
            format!("{frame}{} {:?}", p.who, p.access)
        };
        let from = match self.after.is_empty() {
            true => "nothing (new image)".to_string(),
            false => self.after.iter().map(party).collect::<Vec<_>>().join(" + "),
        };
        format!(
            "{from} → {} {:?} on {target} ({})",
            self.next.who, self.next.access, self.hazard
        )
    }
}

fn stage_access(p: &Party) -> (vk::PipelineStageFlags2, vk::AccessFlags2) {
    let (stage, access, _) = access_state(p.access);
    (stage, access)
}

fn stages(parties: &[Party]) -> vk::PipelineStageFlags2 {
    parties
        .iter()
        .fold(vk::PipelineStageFlags2::NONE, |s, p| s | stage_access(p).0)
}

/// What a barrier after `state` waits for (its first scope), the hazard, and the accesses it
/// orders the next one after, for a next access that `writes` and keeps the layout or not.
fn source_scope(
    state: &SubresourceState,
    writes: bool,
    same_layout: bool,
) -> (
    (vk::PipelineStageFlags2, vk::AccessFlags2),
    Hazard,
    Vec<Party>,
) {
    let after_readers = || state.readers.clone();
    match (&state.writer, writes) {
        _ if state.layout == vk::ImageLayout::UNDEFINED && state.writer.is_none() => (
            (vk::PipelineStageFlags2::NONE, vk::AccessFlags2::NONE),
            Hazard::FirstUse,
            after_readers(),
        ),
        // The readers saw the write already: an execution dependency on them suffices.
        (_, true) if !state.readers.is_empty() => (
            (stages(&state.readers), vk::AccessFlags2::NONE),
            Hazard::War,
            after_readers(),
        ),
        (Some(writer), true) => (stage_access(writer), Hazard::Waw, vec![writer.clone()]),
        (Some(writer), false) => {
            // A read also waits for the earlier readers: the first of them came with the layout
            // transition, which this read must follow too (an execution dependency on the writer
            // alone would not order it after the transition), and a read that changes the
            // layout rewrites the memory they read.
            let (stage, access) = stage_access(writer);
            let mut after = vec![writer.clone()];
            after.extend(state.readers.iter().cloned());
            let hazard = match state.readers.is_empty() || same_layout {
                true => Hazard::Raw,
                false => Hazard::Layout,
            };
            ((stage | stages(&state.readers), access), hazard, after)
        }
        (None, _) => (
            (stages(&state.readers), vk::AccessFlags2::NONE),
            Hazard::Layout,
            after_readers(),
        ),
    }
}

/// The barrier `next` needs after `state` (None: read→same-read, nothing to do), and `state`
/// updated to after it.
pub fn transition(
    state: &mut SubresourceState,
    next: Party,
    contents: Contents,
) -> Option<BarrierPlan> {
    let (dst_stage, mut dst_access, new_layout) = access_state(next.access);
    if contents == Contents::Keep && next.access == Access::ColorAttachmentWrite {
        // LOAD reads the attachment before the draws write it.
        dst_access |= vk::AccessFlags2::COLOR_ATTACHMENT_READ;
    }
    let writes = next.access.writes();
    let same_layout = state.layout == new_layout;
    if !writes && same_layout && state.readers.iter().any(|r| r.access == next.access) {
        return None;
    }
    let (src, hazard, after) = source_scope(state, writes, same_layout);
    let old_layout = match contents {
        Contents::Discard => vk::ImageLayout::UNDEFINED,
        Contents::Keep => state.layout,
    };
    state.layout = new_layout;
    if writes {
        state.writer = Some(next.clone());
        state.readers.clear();
    } else {
        if !same_layout {
            state.readers.clear();
        }
        state.readers.push(next.clone());
    }
    Some(BarrierPlan {
        src,
        dst: (dst_stage, dst_access),
        old_layout,
        new_layout,
        hazard,
        after,
        next,
    })
}

#[cfg(test)]
mod tests;
