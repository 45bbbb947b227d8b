//! Copies of GPU images to the CPU, for PNG/EXR output and for tests. One submission per call and
//! a wait: readback is a tool, not part of a frame's timing.

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::Result;
use crate::vk::buffer::Buffer;
use crate::vk::commands::Commands;
use crate::vk::device::Device;
use crate::vk::image::{image_barrier_from, Image};
use crate::vk::sync::{buffer_barrier, Access};

/// Bytes per texel of the colour formats avance reads back.
pub fn texel_bytes(format: vk::Format) -> Option<u64> {
    match format {
        vk::Format::R8G8B8A8_UNORM
        | vk::Format::R8G8B8A8_SRGB
        | vk::Format::B8G8R8A8_UNORM
        | vk::Format::B8G8R8A8_SRGB => Some(4),
        vk::Format::R16G16B16A16_SFLOAT => Some(8),
        vk::Format::R32G32B32A32_SFLOAT => Some(16),
        vk::Format::D32_SFLOAT | vk::Format::R32_SFLOAT => Some(4),
        vk::Format::A2B10G10R10_UNORM_PACK32 | vk::Format::R16G16_SFLOAT => Some(4),
        _ => None,
    }
}

/// Mip level 0 of `image`, tightly packed, row by row from the top.
pub fn read_image(device: &Device, image: &mut Image) -> Result<Vec<u8>> {
    let from = std::mem::replace(&mut image.access, Access::TransferRead);
    let image = &*image;
    read_level0_with(device, image, |cmd| {
        image_barrier_from(
            device,
            cmd,
            image,
            from,
            Access::TransferRead,
            "last writer → readback copy (RAW)",
        )
    })
}

/// Mip level 0 of `image`, after `to_transfer_read` has recorded the barrier that puts it in
/// TransferRead (the frame graph records its own, from the state it tracks).
pub fn read_level0_with(
    device: &Device,
    image: &Image,
    to_transfer_read: impl FnOnce(vk::CommandBuffer),
) -> Result<Vec<u8>> {
    let texel = texel_bytes(image.format).expect("read_image: format without a known texel size");
    let size = u64::from(image.extent.width) * u64::from(image.extent.height) * texel;
    read_through_staging(device, &image.name, size, |cmd, staging| {
        to_transfer_read(cmd);
        let region = [image.level0_copy()];
        // SAFETY: the buffer holds the whole level; the image is in TRANSFER_SRC_OPTIMAL.
        unsafe {
            device.raw.cmd_copy_image_to_buffer(
                cmd,
                image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                staging,
                &region,
            )
        };
    })
}

/// `size` bytes the GPU copies into a host-visible staging buffer: `copy` records the barrier
/// its source needs and the copy into the given buffer; one submission and a wait, then the
/// staging bytes. What it made is freed on every path.
pub fn read_through_staging(
    device: &Device,
    name: &str,
    size: u64,
    copy: impl FnOnce(vk::CommandBuffer, vk::Buffer),
) -> Result<Vec<u8>> {
    let staging = Buffer::new(
        device,
        &format!("{name}.readback"),
        size,
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
    )?;
    let commands = match Commands::new(device, "readback") {
        Ok(commands) => commands,
        Err(e) => {
            staging.destroy(device);
            return Err(e);
        }
    };
    let result = (|| {
        commands.begin(device)?;
        let cmd = commands.cmd;
        copy(cmd, staging.raw);
        buffer_barrier(
            device,
            cmd,
            &staging,
            Access::TransferWrite,
            Access::HostRead,
            "readback copy → CPU reads the mapped buffer",
        );
        commands.submit_and_wait(device)?;
        Ok(staging.mapped()[..size as usize].to_vec())
    })();
    commands.destroy(device);
    staging.destroy(device);
    result
}
