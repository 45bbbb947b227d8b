//! Barriers as named access states. Each pass states how it touches a resource (an [`Access`]);
//! one table maps that to the synchronization2 (stage, access, layout) triple, so every barrier
//! in the frame reads `from → to` with its reason beside it.
//!
//! This file knows raw handles only; the barriers of an `Image` that
//! tracks its own access (`image_barrier` and its kin) are in `vk/image.rs`, on top of these.

use ash::vk;

use crate::vk::buffer::Buffer;
use crate::vk::device::Device;

/// How a command touches a resource.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// Not yet touched (freshly created image): contents undefined.
    Nothing,
    TransferWrite,
    TransferRead,
    /// Colour attachment writes, and the writes of a colour resolve into its resolve target
    /// (resolves run in the colour-attachment-output stage).
    ColorAttachmentWrite,
    /// A multisampled colour attachment that the rendering also resolves: written by the draws,
    /// then read by the resolve at the end of the rendering.
    MultisampleColorWrite,
    /// Depth test and write (reads and writes during the fragment tests).
    DepthAttachmentReadWrite,
    /// Depth test without writes, in the read-only depth layout: a pass that draws over the depth
    /// a prepass laid down (the forward pass after the SSAO prepass).
    DepthAttachmentRead,
    /// A multisampled depth attachment that the rendering resolves: tested and written by the
    /// draws, then read by the depth resolve, which runs in the colour-attachment-output stage
    /// with colour-attachment accesses (the spec's render pass chapter, "multisample resolve
    /// operations"; synchronization validation models it the same way).
    MultisampleDepthReadWrite,
    /// The single-sample target of a depth resolve. Conservative: both the colour-output stage
    /// where resolves run and the late fragment tests.
    DepthResolveWrite,
    FragmentSampledRead,
    ComputeSampledRead,
    ComputeStorageWrite,
    /// The CPU reads a mapped buffer after a fence wait.
    HostRead,
    /// Vertex and index fetch.
    VertexInputRead,
    /// Uniform and storage buffers read by the vertex and fragment stages.
    ShaderBufferRead,
    /// A storage buffer read and written by a compute shader (atomics, read-modify-write).
    ComputeBufferReadWrite,
    /// A storage buffer read by a fragment shader.
    FragmentBufferRead,
    /// A swapchain image as vkAcquireNextImageKHR hands it over; the submission waits for the
    /// acquire semaphore at the blit stage, so the barrier's first scope is that stage.
    SwapchainAcquired,
    /// Ready for vkQueuePresentKHR (the present waits on a semaphore, not on a stage).
    Present,
}

/// The synchronization2 scope and image layout of one access.
pub(crate) type State = (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout);

/// The (stage, access, layout) of one [`Access`]: the one table all barriers come from. The
/// attachments of a rendering and the buffer accesses have their own parts of the table.
pub(crate) fn state(access: Access) -> State {
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
    match access {
        Access::Nothing => (S::NONE, A::NONE, L::UNDEFINED),
        // Copies, blits and clears (vkCmdClearColorImage runs in the CLEAR stage).
        Access::TransferWrite => (
            S::COPY | S::BLIT | S::CLEAR,
            A::TRANSFER_WRITE,
            L::TRANSFER_DST_OPTIMAL,
        ),
        Access::TransferRead => (S::COPY | S::BLIT, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL),
        Access::ColorAttachmentWrite
        | Access::MultisampleColorWrite
        | Access::DepthAttachmentReadWrite
        | Access::DepthAttachmentRead
        | Access::MultisampleDepthReadWrite
        | Access::DepthResolveWrite => attachment_state(access),
        Access::FragmentSampledRead => (
            S::FRAGMENT_SHADER,
            A::SHADER_SAMPLED_READ,
            L::SHADER_READ_ONLY_OPTIMAL,
        ),
        Access::ComputeSampledRead => (
            S::COMPUTE_SHADER,
            A::SHADER_SAMPLED_READ,
            L::SHADER_READ_ONLY_OPTIMAL,
        ),
        Access::ComputeStorageWrite => (S::COMPUTE_SHADER, A::SHADER_STORAGE_WRITE, L::GENERAL),
        Access::SwapchainAcquired => (S::BLIT, A::NONE, L::UNDEFINED),
        Access::Present => (S::NONE, A::NONE, L::PRESENT_SRC_KHR),
        Access::HostRead
        | Access::VertexInputRead
        | Access::ShaderBufferRead
        | Access::ComputeBufferReadWrite
        | Access::FragmentBufferRead => buffer_state(access),
    }
}

/// The part of the table for the attachments of a rendering (colour, depth and their resolves).
fn attachment_state(access: Access) -> State {
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
    match access {
        Access::ColorAttachmentWrite => (
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE,
            L::COLOR_ATTACHMENT_OPTIMAL,
        ),
        Access::MultisampleColorWrite => (
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE,
            L::COLOR_ATTACHMENT_OPTIMAL,
        ),
        Access::DepthAttachmentReadWrite => (
            S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
            A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
            L::DEPTH_ATTACHMENT_OPTIMAL,
        ),
        Access::DepthAttachmentRead => (
            S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
            A::DEPTH_STENCIL_ATTACHMENT_READ,
            L::DEPTH_READ_ONLY_OPTIMAL,
        ),
        Access::MultisampleDepthReadWrite => (
            S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS | S::COLOR_ATTACHMENT_OUTPUT,
            A::DEPTH_STENCIL_ATTACHMENT_READ
                | A::DEPTH_STENCIL_ATTACHMENT_WRITE
                | A::COLOR_ATTACHMENT_READ,
            L::DEPTH_ATTACHMENT_OPTIMAL,
        ),
        Access::DepthResolveWrite => (
            S::COLOR_ATTACHMENT_OUTPUT | S::LATE_FRAGMENT_TESTS,
            A::COLOR_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
            L::DEPTH_ATTACHMENT_OPTIMAL,
        ),
        other => unreachable!("{other:?} is not an attachment access"),
    }
}

/// The part of the table for buffer accesses, which have no layout.
fn buffer_state(access: Access) -> State {
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
    match access {
        Access::HostRead => (S::HOST, A::HOST_READ, L::UNDEFINED),
        Access::VertexInputRead => (
            S::VERTEX_ATTRIBUTE_INPUT | S::INDEX_INPUT,
            A::VERTEX_ATTRIBUTE_READ | A::INDEX_READ,
            L::UNDEFINED,
        ),
        Access::ShaderBufferRead => (
            S::VERTEX_SHADER | S::FRAGMENT_SHADER,
            A::UNIFORM_READ | A::SHADER_STORAGE_READ,
            L::UNDEFINED,
        ),
        // Buffers have no layout; GENERAL stands for "none" so that the graph's per-subresource
        // states never read a buffer as a new, undefined image.
        Access::ComputeBufferReadWrite => (
            S::COMPUTE_SHADER,
            A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE,
            L::GENERAL,
        ),
        Access::FragmentBufferRead => (S::FRAGMENT_SHADER, A::SHADER_STORAGE_READ, L::GENERAL),
        other => unreachable!("{other:?} is not a buffer access"),
    }
}

impl Access {
    /// Whether the access writes (a barrier after it guards against RAW and WAW hazards).
    pub fn writes(self) -> bool {
        matches!(
            self,
            Access::TransferWrite
                | Access::ColorAttachmentWrite
                | Access::MultisampleColorWrite
                | Access::DepthAttachmentReadWrite
                | Access::MultisampleDepthReadWrite
                | Access::DepthResolveWrite
                | Access::ComputeStorageWrite
                | Access::ComputeBufferReadWrite
        )
    }

    /// Whether the access is an attachment of a rendering (it has load and store operations).
    pub fn is_attachment(self) -> bool {
        matches!(
            self,
            Access::ColorAttachmentWrite
                | Access::MultisampleColorWrite
                | Access::DepthAttachmentReadWrite
                | Access::DepthAttachmentRead
                | Access::MultisampleDepthReadWrite
                | Access::DepthResolveWrite
        )
    }

    /// The image usage the access needs.
    pub fn image_usage(self) -> vk::ImageUsageFlags {
        use vk::ImageUsageFlags as U;
        match self {
            Access::TransferWrite => U::TRANSFER_DST,
            Access::TransferRead => U::TRANSFER_SRC,
            Access::ColorAttachmentWrite | Access::MultisampleColorWrite => U::COLOR_ATTACHMENT,
            Access::DepthAttachmentReadWrite
            | Access::DepthAttachmentRead
            | Access::MultisampleDepthReadWrite
            | Access::DepthResolveWrite => U::DEPTH_STENCIL_ATTACHMENT,
            Access::FragmentSampledRead | Access::ComputeSampledRead => U::SAMPLED,
            Access::ComputeStorageWrite => U::STORAGE,
            _ => U::empty(),
        }
    }

    /// The buffer usage the access needs (empty: not a buffer access).
    pub fn buffer_usage(self) -> vk::BufferUsageFlags {
        use vk::BufferUsageFlags as U;
        match self {
            Access::ComputeBufferReadWrite | Access::FragmentBufferRead => U::STORAGE_BUFFER,
            Access::TransferRead => U::TRANSFER_SRC,
            Access::TransferWrite => U::TRANSFER_DST,
            _ => U::empty(),
        }
    }
}

/// Whether an image's old contents matter to the next access.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contents {
    Keep,
    /// The next access overwrites everything: the transition may start from UNDEFINED.
    Discard,
}

/// A buffer barrier from one access to another (buffers have no layout).
pub fn buffer_barrier(
    device: &Device,
    cmd: vk::CommandBuffer,
    buffer: &Buffer,
    from: Access,
    to: Access,
    why: &str,
) {
    let (src_stage, src_access, _) = state(from);
    let (dst_stage, dst_access, _) = state(to);
    log::trace!("barrier {}: {from:?} → {to:?}: {why}", buffer.name);
    let barrier = [vk::BufferMemoryBarrier2::default()
        .src_stage_mask(src_stage)
        .src_access_mask(src_access)
        .dst_stage_mask(dst_stage)
        .dst_access_mask(dst_access)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer.raw)
        .offset(0)
        .size(vk::WHOLE_SIZE)];
    let dependency = vk::DependencyInfo::default().buffer_memory_barriers(&barrier);
    // SAFETY: `cmd` is recording; the buffer belongs to this device.
    unsafe { device.raw.cmd_pipeline_barrier2(cmd, &dependency) };
}

/// One image barrier on `range` of `image` from `from` to `to`, recorded on its own.
pub(crate) fn record_raw_barrier(
    device: &Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    from: Access,
    to: Access,
    contents: Contents,
) {
    let (src_stage, src_access, old_layout) = state(from);
    let (dst_stage, dst_access, new_layout) = state(to);
    let old_layout = if contents == Contents::Discard {
        vk::ImageLayout::UNDEFINED
    } else {
        old_layout
    };
    let barrier = [raw_image_barrier(
        image,
        range,
        (src_stage, src_access),
        (dst_stage, dst_access),
        (old_layout, new_layout),
    )];
    record_barriers(device, cmd, &barrier);
}

/// One image barrier from (stage, access, layout) to (stage, access, layout), for the frame graph,
/// which derives both sides itself and records a pass's barriers in one batch.
pub fn raw_image_barrier(
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    src: (vk::PipelineStageFlags2, vk::AccessFlags2),
    dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
    layouts: (vk::ImageLayout, vk::ImageLayout),
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(src.0)
        .src_access_mask(src.1)
        .dst_stage_mask(dst.0)
        .dst_access_mask(dst.1)
        .old_layout(layouts.0)
        .new_layout(layouts.1)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(range)
}

/// Records image and buffer barriers as one `vkCmdPipelineBarrier2` (nothing when both are
/// empty).
pub fn record_dependency(
    device: &Device,
    cmd: vk::CommandBuffer,
    images: &[vk::ImageMemoryBarrier2],
    buffers: &[vk::BufferMemoryBarrier2],
) {
    if images.is_empty() && buffers.is_empty() {
        return;
    }
    let dependency = vk::DependencyInfo::default()
        .image_memory_barriers(images)
        .buffer_memory_barriers(buffers);
    // SAFETY: `cmd` is recording; every image and buffer belongs to this device.
    unsafe { device.raw.cmd_pipeline_barrier2(cmd, &dependency) };
}

/// A whole-buffer barrier between two (stage, access) scopes, for the frame graph.
pub fn raw_buffer_barrier(
    buffer: vk::Buffer,
    src: (vk::PipelineStageFlags2, vk::AccessFlags2),
    dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
) -> vk::BufferMemoryBarrier2<'static> {
    vk::BufferMemoryBarrier2::default()
        .src_stage_mask(src.0)
        .src_access_mask(src.1)
        .dst_stage_mask(dst.0)
        .dst_access_mask(dst.1)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer)
        .offset(0)
        .size(vk::WHOLE_SIZE)
}

/// Records `barriers` as one `vkCmdPipelineBarrier2` (nothing when empty).
pub fn record_barriers(
    device: &Device,
    cmd: vk::CommandBuffer,
    barriers: &[vk::ImageMemoryBarrier2],
) {
    if barriers.is_empty() {
        return;
    }
    let dependency = vk::DependencyInfo::default().image_memory_barriers(barriers);
    // SAFETY: `cmd` is recording; every image belongs to this device.
    unsafe { device.raw.cmd_pipeline_barrier2(cmd, &dependency) };
}

/// A whole-image colour barrier on an image avance does not own (a swapchain image).
pub fn foreign_image_barrier(
    device: &Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    from: Access,
    to: Access,
    contents: Contents,
    why: &str,
) {
    log::trace!("barrier swapchain image: {from:?} → {to:?}: {why}");
    let range = vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .level_count(1)
        .layer_count(1);
    record_raw_barrier(device, cmd, image, range, from, to, contents);
}
