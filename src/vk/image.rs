//! 2D images with a view of the whole mip chain (and one per level when there are several), their
//! memory, debug name and current [`Access`], and the barriers of images outside the frame graph
//! (uploads, one-shot tools; the graph tracks its targets' states per mip level itself). The
//! access table they use lives in [`crate::vk::sync`], which knows nothing of `Image`.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result, VkResultExt};
use crate::vk::device::Device;
use crate::vk::sync::{record_raw_barrier, Access, Contents};

pub struct ImageDesc<'a> {
    pub name: &'a str,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub usage: vk::ImageUsageFlags,
    pub mip_levels: u32,
    /// Samples per pixel (`TYPE_1` except multisampled render targets).
    pub samples: vk::SampleCountFlags,
}

pub struct Image {
    pub raw: vk::Image,
    /// All mip levels (null for an image with transfer usage only).
    pub view: vk::ImageView,
    /// One view per mip level when there are several (a pass writes one level and reads
    /// another); empty for single-level images, whose `view` is that level.
    pub level_views: Vec<vk::ImageView>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub mip_levels: u32,
    pub samples: vk::SampleCountFlags,
    /// Bytes of device memory the image occupies (its memory requirements' size).
    pub bytes: u64,
    pub aspect: vk::ImageAspectFlags,
    pub name: String,
    /// The last access recorded on this image: the source of its next barrier.
    pub access: Access,
    allocation: Allocation,
}

pub fn is_depth_format(format: vk::Format) -> bool {
    matches!(
        format,
        vk::Format::D32_SFLOAT
            | vk::Format::D16_UNORM
            | vk::Format::D24_UNORM_S8_UINT
            | vk::Format::D32_SFLOAT_S8_UINT
    )
}

/// Creates the image and binds it to a new allocation of device-local memory.
fn create_bound(
    device: &Device,
    desc: &ImageDesc,
) -> Result<(vk::Image, vk::MemoryRequirements, Allocation)> {
    let info = vk::ImageCreateInfo::default()
        .image_type(vk::ImageType::TYPE_2D)
        .format(desc.format)
        .extent(vk::Extent3D {
            width: desc.extent.width,
            height: desc.extent.height,
            depth: 1,
        })
        .mip_levels(desc.mip_levels)
        .array_layers(1)
        .samples(desc.samples)
        .tiling(vk::ImageTiling::OPTIMAL)
        .usage(desc.usage)
        .sharing_mode(vk::SharingMode::EXCLUSIVE)
        .initial_layout(vk::ImageLayout::UNDEFINED);
    // SAFETY: valid create info on a live device.
    let raw = unsafe { device.raw.create_image(&info, None) }.call("vkCreateImage")?;
    // SAFETY: `raw` was just created on this device.
    let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
    let allocation = device
        .allocator()
        .allocate(&AllocationCreateDesc {
            name: desc.name,
            requirements,
            location: MemoryLocation::GpuOnly,
            linear: false,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })
        .map_err(|source| {
            // SAFETY: unused image, destroyed on the error path.
            unsafe { device.raw.destroy_image(raw, None) };
            Error::Allocation {
                name: desc.name.to_string(),
                source,
            }
        })?;
    // SAFETY: the allocation satisfies `requirements`; the image is not bound yet.
    unsafe {
        device
            .raw
            .bind_image_memory(raw, allocation.memory(), allocation.offset())
    }
    .call("vkBindImageMemory")?;
    Ok((raw, requirements, allocation))
}

/// The view of all mip levels and, when there are several, one view per level (none for an
/// image with transfer usage only).
fn create_views(
    device: &Device,
    desc: &ImageDesc,
    raw: vk::Image,
    aspect: vk::ImageAspectFlags,
) -> Result<(vk::ImageView, Vec<vk::ImageView>)> {
    let range = vk::ImageSubresourceRange::default()
        .aspect_mask(aspect)
        .level_count(desc.mip_levels)
        .layer_count(1);
    let make_view = |range: vk::ImageSubresourceRange, name: &str| {
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(desc.format)
            .subresource_range(range);
        // SAFETY: the image is bound to memory; the view's range lies inside it.
        let view =
            unsafe { device.raw.create_image_view(&view_info, None) }.call("vkCreateImageView")?;
        device.set_name(view, name);
        Ok::<_, Error>(view)
    };
    // An image only copied to and from (transfer usage alone) can have no view.
    let viewable = desc.usage.intersects(
        vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::STORAGE
            | vk::ImageUsageFlags::COLOR_ATTACHMENT
            | vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
    );
    let view = match viewable {
        true => make_view(range, desc.name)?,
        false => vk::ImageView::null(),
    };
    let mut level_views = Vec::new();
    if viewable && desc.mip_levels > 1 {
        for level in 0..desc.mip_levels {
            let range = range.base_mip_level(level).level_count(1);
            level_views.push(make_view(range, &format!("{}[mip {level}]", desc.name))?);
        }
    }
    Ok((view, level_views))
}

impl Image {
    pub fn new(device: &Device, desc: &ImageDesc) -> Result<Image> {
        let (raw, requirements, allocation) = create_bound(device, desc)?;
        let aspect = if is_depth_format(desc.format) {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        let (view, level_views) = create_views(device, desc, raw, aspect)?;
        device.set_name(raw, desc.name);
        Ok(Image {
            raw,
            view,
            level_views,
            format: desc.format,
            extent: desc.extent,
            mip_levels: desc.mip_levels,
            samples: desc.samples,
            bytes: requirements.size,
            aspect,
            name: desc.name.to_string(),
            access: Access::Nothing,
            allocation,
        })
    }

    /// The view of mip `level` alone.
    pub fn level_view(&self, level: u32) -> vk::ImageView {
        if self.level_views.is_empty() {
            self.view
        } else {
            self.level_views[level as usize]
        }
    }

    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect)
            .level_count(self.mip_levels)
            .layer_count(1)
    }

    /// A tightly packed buffer ↔ image copy of the whole of mip level 0.
    pub fn level0_copy(&self) -> vk::BufferImageCopy {
        vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(self.aspect)
                    .layer_count(1),
            )
            .image_extent(vk::Extent3D {
                width: self.extent.width,
                height: self.extent.height,
                depth: 1,
            })
    }

    pub fn destroy(self, device: &Device) {
        // SAFETY: the caller guarantees the GPU no longer uses the image or its view.
        unsafe {
            for view in self.level_views {
                device.raw.destroy_image_view(view, None);
            }
            if self.view != vk::ImageView::null() {
                device.raw.destroy_image_view(self.view, None);
            }
            device.raw.destroy_image(self.raw, None);
        }
        if let Err(e) = device.allocator().free(self.allocation) {
            log::warn!("freeing {}: {e}", self.name);
        }
    }
}

/// Moves `image` from its current access to `to`. `why` names producer, consumer and hazard; it
/// is logged at trace level so a frame's barriers can be read back in order.
pub fn image_barrier(
    device: &Device,
    cmd: vk::CommandBuffer,
    image: &mut Image,
    to: Access,
    contents: Contents,
    why: &str,
) {
    log::trace!("barrier {}: {:?} → {to:?}: {why}", image.name, image.access);
    record_raw_barrier(
        device,
        cmd,
        image.raw,
        image.full_range(),
        image.access,
        to,
        contents,
    );
    image.access = to;
}

/// Moves the whole of `image` from `from` to `to`, keeping its contents, when the caller tracks
/// its state (a readback of an image whose `access` was already updated).
pub fn image_barrier_from(
    device: &Device,
    cmd: vk::CommandBuffer,
    image: &Image,
    from: Access,
    to: Access,
    why: &str,
) {
    log::trace!("barrier {}: {from:?} → {to:?}: {why}", image.name);
    record_raw_barrier(
        device,
        cmd,
        image.raw,
        image.full_range(),
        from,
        to,
        Contents::Keep,
    );
}

/// A barrier on one mip level, from `from` to `to` (mip-chain generation). The caller sets
/// `image.access` once every level agrees again.
#[allow(clippy::too_many_arguments)]
pub fn image_level_barrier(
    device: &Device,
    cmd: vk::CommandBuffer,
    image: &Image,
    level: u32,
    from: Access,
    to: Access,
    contents: Contents,
    why: &str,
) {
    log::trace!(
        "barrier {} level {level}: {from:?} → {to:?}: {why}",
        image.name
    );
    let range = vk::ImageSubresourceRange::default()
        .aspect_mask(image.aspect)
        .base_mip_level(level)
        .level_count(1)
        .layer_count(1);
    record_raw_barrier(device, cmd, image.raw, range, from, to, contents);
}
