//! Presenting: the blit of `display` into an acquired swapchain image, and its submission.

use ash::vk;

use crate::error::Result;
use crate::graph::{Graph, TargetId, Use};
use crate::vk::sync::{foreign_image_barrier, Access, Contents};
use crate::vk::Device;

/// A swapchain image to present the frame into: written after `acquired` signals; `rendered`
/// is signalled when the frame is done (the present waits on it).
pub struct PresentTarget {
    pub image: vk::Image,
    pub extent: vk::Extent2D,
    pub acquired: vk::Semaphore,
    pub rendered: vk::Semaphore,
}

/// Ends `frame` with the blit of `display` into the acquired swapchain image and submits it:
/// waiting for the acquire at the blit, signalling the image's present semaphore.
pub(super) fn present_frame(
    device: &Device,
    graph: &mut Graph,
    display: TargetId,
    frame: &crate::slot::Slot,
    target: &PresentTarget,
) -> Result<()> {
    let cmd = frame.commands.cmd;
    graph.record_use(
        device,
        cmd,
        Use::read(display, Access::TransferRead),
        "present blit",
    );
    record_present_blit(device, cmd, graph.image(display), target);
    frame.commands.submit_with(
        device,
        &[(target.acquired, vk::PipelineStageFlags2::BLIT)],
        &[target.rendered],
    )
}

/// Copies the display image (in TransferRead) into the swapchain image: a blit, which converts
/// RGBA ↔ BGRA and scales if the window changed size under the frame.
pub(super) fn record_present_blit(
    device: &Device,
    cmd: vk::CommandBuffer,
    display: &crate::vk::image::Image,
    target: &PresentTarget,
) {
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
    // SAFETY: both images are in the layouts the barriers set; the swapchain was created with
    // TRANSFER_DST usage.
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
