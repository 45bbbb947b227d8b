//! Command pools and buffers: a one-shot submission (uploads, readbacks) and the [`Uploader`]
//! that stages every upload of a scene into one submission.

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Result, VkResultExt};
use crate::vk::buffer::Buffer;
use crate::vk::device::Device;
use crate::vk::image::{image_barrier, image_level_barrier, Image, ImageDesc};
use crate::vk::sync::{buffer_barrier, Access, Contents};

/// A command buffer with its pool and a fence: record, submit, wait.
pub struct Commands {
    pool: vk::CommandPool,
    pub cmd: vk::CommandBuffer,
    fence: vk::Fence,
}

impl Commands {
    pub fn new(device: &Device, name: &str) -> Result<Commands> {
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        // SAFETY: valid create info on a live device.
        let pool = unsafe { device.raw.create_command_pool(&pool_info, None) }
            .call("vkCreateCommandPool")?;
        let alloc_info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool was just created.
        let cmd = unsafe { device.raw.allocate_command_buffers(&alloc_info) }
            .call("vkAllocateCommandBuffers")?[0];
        // Signalled at creation so that the first `begin` need not special-case its wait.
        let fence_info = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
        // SAFETY: valid create info on a live device.
        let fence = unsafe { device.raw.create_fence(&fence_info, None) }.call("vkCreateFence")?;
        device.set_name(pool, name);
        device.set_name(cmd, name);
        device.set_name(fence, name);
        Ok(Commands { pool, cmd, fence })
    }

    /// Waits for the previous submission of this buffer, then starts recording again.
    pub fn begin(&self, device: &Device) -> Result<()> {
        self.wait(device)?;
        // SAFETY: the fence wait above guarantees the GPU finished with the pool's buffers.
        unsafe { device.raw.reset_fences(&[self.fence]) }.call("vkResetFences")?;
        // SAFETY: as above.
        unsafe {
            device
                .raw
                .reset_command_pool(self.pool, vk::CommandPoolResetFlags::empty())
        }
        .call("vkResetCommandPool")?;
        let info = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the buffer was reset with its pool.
        unsafe { device.raw.begin_command_buffer(self.cmd, &info) }.call("vkBeginCommandBuffer")
    }

    /// Ends recording and submits, waiting on `waits` (semaphore, stage) and signalling `signals`
    /// when done; the fence signals too.
    pub fn submit_with(
        &self,
        device: &Device,
        waits: &[(vk::Semaphore, vk::PipelineStageFlags2)],
        signals: &[vk::Semaphore],
    ) -> Result<()> {
        // SAFETY: the buffer is recording.
        unsafe { device.raw.end_command_buffer(self.cmd) }.call("vkEndCommandBuffer")?;
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
        let wait_infos: Vec<vk::SemaphoreSubmitInfo> = waits
            .iter()
            .map(|&(s, stage)| {
                vk::SemaphoreSubmitInfo::default()
                    .semaphore(s)
                    .stage_mask(stage)
            })
            .collect();
        // Signalled when everything in the submission has finished.
        let signal_infos: Vec<vk::SemaphoreSubmitInfo> = signals
            .iter()
            .map(|&s| {
                vk::SemaphoreSubmitInfo::default()
                    .semaphore(s)
                    .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)
            })
            .collect();
        let submit = [vk::SubmitInfo2::default()
            .command_buffer_infos(&buffers)
            .wait_semaphore_infos(&wait_infos)
            .signal_semaphore_infos(&signal_infos)];
        // SAFETY: single-threaded queue use; the fence was reset in `begin`.
        unsafe { device.raw.queue_submit2(device.queue, &submit, self.fence) }
            .call("vkQueueSubmit2")
    }

    /// Ends recording and submits; the fence signals when the GPU is done.
    pub fn submit(&self, device: &Device) -> Result<()> {
        // SAFETY: the buffer is recording.
        unsafe { device.raw.end_command_buffer(self.cmd) }.call("vkEndCommandBuffer")?;
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
        let submit = [vk::SubmitInfo2::default().command_buffer_infos(&buffers)];
        // SAFETY: single-threaded queue use; the fence was reset in `begin`.
        unsafe { device.raw.queue_submit2(device.queue, &submit, self.fence) }
            .call("vkQueueSubmit2")
    }

    pub fn wait(&self, device: &Device) -> Result<()> {
        // SAFETY: the fence belongs to this device.
        unsafe { device.raw.wait_for_fences(&[self.fence], true, u64::MAX) }.call("vkWaitForFences")
    }

    pub fn submit_and_wait(&self, device: &Device) -> Result<()> {
        self.submit(device)?;
        self.wait(device)
    }

    pub fn destroy(self, device: &Device) {
        // SAFETY: the caller waited for the fence (or the device is idle).
        unsafe {
            device.raw.destroy_fence(self.fence, None);
            device.raw.destroy_command_pool(self.pool, None);
        }
    }
}

/// Collects staging copies into one command buffer; `finish` submits them and frees the staging.
pub struct Uploader<'d> {
    device: &'d Device,
    commands: Commands,
    staging: Vec<Buffer>,
}

impl<'d> Uploader<'d> {
    pub fn new(device: &'d Device) -> Result<Uploader<'d>> {
        let commands = Commands::new(device, "upload")?;
        commands.begin(device)?;
        Ok(Uploader {
            device,
            commands,
            staging: Vec::new(),
        })
    }

    fn stage(&mut self, name: &str, bytes: &[u8]) -> Result<vk::Buffer> {
        let mut staging = Buffer::new(
            self.device,
            &format!("{name}.staging"),
            bytes.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging.write(0, bytes);
        let raw = staging.raw;
        self.staging.push(staging);
        Ok(raw)
    }

    /// A device-local buffer holding `bytes`, readable by `consumer` once the upload is finished.
    pub fn buffer(
        &mut self,
        name: &str,
        usage: vk::BufferUsageFlags,
        bytes: &[u8],
        consumer: Access,
    ) -> Result<Buffer> {
        let device = self.device;
        let buffer = Buffer::new(
            device,
            name,
            bytes.len() as u64,
            usage | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        if bytes.is_empty() {
            return Ok(buffer);
        }
        let source = match self.stage(name, bytes) {
            Ok(source) => source,
            Err(e) => {
                buffer.destroy(device);
                return Err(e);
            }
        };
        let region = [vk::BufferCopy::default().size(bytes.len() as u64)];
        // SAFETY: both buffers are at least `bytes.len()` long; the command buffer is recording.
        unsafe {
            device
                .raw
                .cmd_copy_buffer(self.commands.cmd, source, buffer.raw, &region)
        };
        buffer_barrier(
            device,
            self.commands.cmd,
            &buffer,
            Access::TransferWrite,
            consumer,
            "upload copy → first read by the frame (RAW)",
        );
        Ok(buffer)
    }

    /// A sampled image from tightly packed RGBA8 pixels, with a full mip chain made by blits when
    /// `mip_levels > 1`, ready for `consumer`.
    pub fn image(&mut self, desc: &ImageDesc, pixels: &[u8], consumer: Access) -> Result<Image> {
        let device = self.device;
        let cmd = self.commands.cmd;
        let mut image = Image::new(device, desc)?;
        let source = match self.stage(desc.name, pixels) {
            Ok(source) => source,
            Err(e) => {
                image.destroy(device);
                return Err(e);
            }
        };
        image_barrier(
            device,
            cmd,
            &mut image,
            Access::TransferWrite,
            Contents::Discard,
            "new image → upload copy",
        );
        let region = [image.level0_copy()];
        // SAFETY: the staging buffer holds width × height × 4 bytes; the image is TRANSFER_DST.
        unsafe {
            device.raw.cmd_copy_buffer_to_image(
                cmd,
                source,
                image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &region,
            )
        };
        self.generate_mips(&image);
        self.hand_over(&mut image, consumer);
        Ok(image)
    }

    /// The barriers from the upload (and the mip blits) to `consumer`, level by level when the
    /// blits left the levels in different accesses.
    fn hand_over(&self, image: &mut Image, consumer: Access) {
        let device = self.device;
        let cmd = self.commands.cmd;
        if image.mip_levels > 1 {
            let last = image.mip_levels - 1;
            for level in 0..last {
                image_level_barrier(
                    device,
                    cmd,
                    image,
                    level,
                    Access::TransferRead,
                    consumer,
                    Contents::Keep,
                    "mip blit source → shader sampling",
                );
            }
            image_level_barrier(
                device,
                cmd,
                image,
                last,
                Access::TransferWrite,
                consumer,
                Contents::Keep,
                "last mip blit → shader sampling (RAW)",
            );
            image.access = consumer;
        } else {
            image_barrier(
                device,
                cmd,
                image,
                consumer,
                Contents::Keep,
                "upload copy → shader sampling (RAW)",
            );
        }
    }

    /// Each level is a linear-filtered 2:1 blit of the one above. Every level starts as
    /// TransferWrite (the whole-image barrier in `image`) and ends as TransferRead, but the last.
    fn generate_mips(&self, image: &Image) {
        let device = self.device;
        let cmd = self.commands.cmd;
        let (mut width, mut height) = (image.extent.width as i32, image.extent.height as i32);
        for level in 1..image.mip_levels {
            image_level_barrier(
                device,
                cmd,
                image,
                level - 1,
                Access::TransferWrite,
                Access::TransferRead,
                Contents::Keep,
                "level written → read as blit source",
            );
            let (next_width, next_height) = ((width / 2).max(1), (height / 2).max(1));
            let layers = |mip_level| {
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(image.aspect)
                    .mip_level(mip_level)
                    .layer_count(1)
            };
            let blit = [vk::ImageBlit2::default()
                .src_subresource(layers(level - 1))
                .src_offsets([
                    vk::Offset3D::default(),
                    vk::Offset3D {
                        x: width,
                        y: height,
                        z: 1,
                    },
                ])
                .dst_subresource(layers(level))
                .dst_offsets([
                    vk::Offset3D::default(),
                    vk::Offset3D {
                        x: next_width,
                        y: next_height,
                        z: 1,
                    },
                ])];
            let info = vk::BlitImageInfo2::default()
                .src_image(image.raw)
                .src_image_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
                .dst_image(image.raw)
                .dst_image_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
                .regions(&blit)
                .filter(vk::Filter::LINEAR);
            // SAFETY: levels are in the layouts named above; the format supports linear blits
            // (checked by the caller when it chose `mip_levels`).
            unsafe { device.raw.cmd_blit_image2(cmd, &info) };
            (width, height) = (next_width, next_height);
        }
    }

    /// Gives up the uploads recorded so far (an error on the way): frees the staging buffers and
    /// the command buffer without submitting. The destinations already made are the caller's.
    pub fn abandon(self) {
        for buffer in self.staging {
            buffer.destroy(self.device);
        }
        self.commands.destroy(self.device);
    }

    pub fn finish(self) -> Result<()> {
        let result = self.commands.submit_and_wait(self.device);
        for buffer in self.staging {
            buffer.destroy(self.device);
        }
        self.commands.destroy(self.device);
        result
    }
}

/// Levels of a full mip chain for `extent`, or 1 when `format` cannot be blitted with linear
/// filtering on this device.
pub fn mip_levels_for(device: &Device, format: vk::Format, extent: vk::Extent2D) -> u32 {
    // SAFETY: plain query on the device's physical device.
    let properties = unsafe {
        device
            .instance
            .get_physical_device_format_properties(device.physical, format)
    };
    let needed = vk::FormatFeatureFlags::BLIT_SRC
        | vk::FormatFeatureFlags::BLIT_DST
        | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR;
    if !properties.optimal_tiling_features.contains(needed) {
        return 1;
    }
    32 - extent.width.max(extent.height).max(1).leading_zeros()
}
