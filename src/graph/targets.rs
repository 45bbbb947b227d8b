//! The graph's targets: their declarations ([`TargetDesc`] in a [`TargetTable`]) and, once the
//! plan says some pass uses one, its allocation: one image (two for a history target) with a
//! state per mip level, or a zeroed storage buffer.

use ash::vk;

use crate::error::Result;
use crate::graph::plan::{Party, SubresourceState, TargetId};
use crate::vk::buffer::Buffer;
use crate::vk::commands::Commands;
use crate::vk::image::{Image, ImageDesc};
use crate::vk::sync::Access;
use crate::vk::Device;

/// How big a target is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetSize {
    /// The frame's extent.
    Full,
    /// The frame's extent ÷ n, rounded up (reduced-resolution effects).
    Divided(u32),
    /// A fixed extent that does not follow the frame (shadow maps).
    Fixed(vk::Extent2D),
}

/// What a discarding attachment write of the target clears it to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Clear {
    Color([f32; 4]),
    Depth(f32),
}

/// One target of the table: allocated only if some pass uses it.
#[derive(Clone, Debug)]
pub struct TargetDesc {
    /// The field's name in the code, the debug-utils name and the JSON name.
    pub name: String,
    pub format: vk::Format,
    pub size: TargetSize,
    pub mips: u32,
    pub samples: vk::SampleCountFlags,
    /// A ping-pong pair kept across frames.
    pub history: bool,
    /// The clear value of a discarding attachment write (None: DONT_CARE).
    pub clear: Option<Clear>,
    /// Some(bytes): a storage buffer of that size instead of an image.
    pub bytes: Option<u64>,
    /// Contents survive from frame to frame (buffers only; zeroed when allocated).
    pub persistent: bool,
}

impl TargetDesc {
    /// A single-sample, single-level target of the frame's size.
    pub fn new(name: &str, format: vk::Format) -> TargetDesc {
        TargetDesc {
            name: name.to_string(),
            format,
            size: TargetSize::Full,
            mips: 1,
            samples: vk::SampleCountFlags::TYPE_1,
            history: false,
            clear: None,
            bytes: None,
            persistent: false,
        }
    }

    /// A host-visible storage buffer of `bytes`, zeroed when allocated. It does not follow the
    /// frame's size: a resize keeps it.
    pub fn buffer(name: &str, bytes: u64) -> TargetDesc {
        TargetDesc {
            size: TargetSize::Fixed(vk::Extent2D::default()),
            bytes: Some(bytes),
            ..TargetDesc::new(name, vk::Format::UNDEFINED)
        }
    }

    /// Keeps its contents across frames (see the design notes).
    pub fn persistent(self) -> TargetDesc {
        assert!(self.bytes.is_some(), "only buffers persist across frames");
        TargetDesc {
            persistent: true,
            ..self
        }
    }

    pub fn size(self, size: TargetSize) -> TargetDesc {
        TargetDesc { size, ..self }
    }

    pub fn mips(self, mips: u32) -> TargetDesc {
        TargetDesc { mips, ..self }
    }

    pub fn samples(self, samples: vk::SampleCountFlags) -> TargetDesc {
        TargetDesc { samples, ..self }
    }

    pub fn history(self) -> TargetDesc {
        TargetDesc {
            history: true,
            ..self
        }
    }

    pub fn clear(self, clear: Clear) -> TargetDesc {
        TargetDesc {
            clear: Some(clear),
            ..self
        }
    }

    /// The target's extent when the frame's is `frame`.
    pub(super) fn extent(&self, frame: vk::Extent2D) -> vk::Extent2D {
        match self.size {
            TargetSize::Full => frame,
            TargetSize::Divided(n) => vk::Extent2D {
                width: frame.width.div_ceil(n.max(1)),
                height: frame.height.div_ceil(n.max(1)),
            },
            TargetSize::Fixed(extent) => extent,
        }
    }
}

/// The table of targets, in declaration order; [`TargetTable::add`] returns the id passes use.
#[derive(Clone, Debug, Default)]
pub struct TargetTable {
    pub(super) targets: Vec<TargetDesc>,
}

impl TargetTable {
    pub fn add(&mut self, desc: TargetDesc) -> TargetId {
        self.targets.push(desc);
        TargetId(self.targets.len() - 1)
    }

    pub fn desc(&self, id: TargetId) -> &TargetDesc {
        &self.targets[id.0]
    }
}

/// One allocated target: one image (two for history) or a buffer, and per image, per mip (one
/// state for a buffer), its state.
pub(super) struct Allocated {
    pub(super) images: Vec<Image>,
    pub(super) buffer: Option<Buffer>,
    pub(super) states: Vec<Vec<SubresourceState>>,
}

/// The state of a target nothing has touched: an undefined image, or a buffer (no layout).
pub(super) fn fresh_state(desc: &TargetDesc) -> SubresourceState {
    match desc.bytes {
        Some(_) => SubresourceState {
            layout: vk::ImageLayout::GENERAL,
            ..SubresourceState::default()
        },
        None => SubresourceState::default(),
    }
}

/// Fills a new buffer with zeros on the GPU (one submission and a wait: allocation time only).
fn zero(device: &Device, buffer: &Buffer) -> Result<()> {
    let commands = Commands::new(device, "graph.zero_buffer")?;
    let result = (|| {
        commands.begin(device)?;
        // SAFETY: the buffer is new, TRANSFER_DST, and not in use.
        unsafe {
            device
                .raw
                .cmd_fill_buffer(commands.cmd, buffer.raw, 0, vk::WHOLE_SIZE, 0)
        };
        commands.submit_and_wait(device)
    })();
    commands.destroy(device);
    result
}

impl Allocated {
    /// A zeroed device-local buffer target of `bytes` (a discrete GPU's atomics stay in its
    /// memory), readable through a copy; its first use waits for the zero fill.
    pub(super) fn new_buffer(
        device: &Device,
        desc: &TargetDesc,
        bytes: u64,
        usage: vk::BufferUsageFlags,
        frame: u64,
    ) -> Result<Allocated> {
        let usage = usage | vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC;
        let location = gpu_allocator::MemoryLocation::GpuOnly;
        let buffer = Buffer::new(device, &desc.name, bytes, usage, location)?;
        if let Err(e) = zero(device, &buffer) {
            buffer.destroy(device);
            return Err(e);
        }
        // The fill is a transfer write the first use must wait for (a fence wait does
        // not make device writes visible to later device reads; a barrier does).
        let filled = SubresourceState {
            writer: Some(Party {
                access: Access::TransferWrite,
                who: "zero fill".into(),
                frame,
            }),
            ..fresh_state(desc)
        };
        Ok(Allocated {
            images: Vec::new(),
            buffer: Some(buffer),
            states: vec![vec![filled]],
        })
    }

    /// The image of an image target at `extent` (two, `name[0]` and `name[1]`, for a history
    /// target), every mip level in a fresh state.
    pub(super) fn new_images(
        device: &Device,
        desc: &TargetDesc,
        usage: vk::ImageUsageFlags,
        extent: vk::Extent2D,
    ) -> Result<Allocated> {
        let count = if desc.history { 2 } else { 1 };
        let mut images = Vec::with_capacity(count);
        for side in 0..count {
            let name = match desc.history {
                true => format!("{}[{side}]", desc.name),
                false => desc.name.clone(),
            };
            let image = Image::new(
                device,
                &ImageDesc {
                    name: &name,
                    format: desc.format,
                    extent,
                    usage,
                    mip_levels: desc.mips,
                    samples: desc.samples,
                },
            );
            match image {
                Ok(image) => images.push(image),
                Err(e) => {
                    for image in images {
                        image.destroy(device);
                    }
                    return Err(e);
                }
            }
        }
        let states = vec![vec![SubresourceState::default(); desc.mips as usize]; count];
        Ok(Allocated {
            images,
            buffer: None,
            states,
        })
    }

    pub(super) fn destroy(self, device: &Device) {
        for image in self.images {
            image.destroy(device);
        }
        if let Some(buffer) = self.buffer {
            buffer.destroy(device);
        }
    }
}
