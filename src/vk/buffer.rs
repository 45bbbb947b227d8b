//! Buffers with their gpu-allocator memory and debug name.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result, VkResultExt};
use crate::vk::device::Device;

pub struct Buffer {
    pub raw: vk::Buffer,
    pub size: u64,
    /// The Rust field's name, also the Vulkan debug name and the allocation name.
    pub name: String,
    allocation: Allocation,
}

impl Buffer {
    pub fn new(
        device: &Device,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Buffer> {
        // Vulkan forbids zero-sized buffers; an empty scene still binds something valid.
        let size = size.max(4);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.call("vkCreateBuffer")?;
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let allocation = device
            .allocator()
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear: true,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|source| {
                // SAFETY: unused buffer, destroyed on the error path.
                unsafe { device.raw.destroy_buffer(raw, None) };
                Error::Allocation {
                    name: name.to_string(),
                    source,
                }
            })?;
        // SAFETY: the allocation satisfies `requirements`; the buffer is not bound yet.
        unsafe {
            device
                .raw
                .bind_buffer_memory(raw, allocation.memory(), allocation.offset())
        }
        .call("vkBindBufferMemory")?;
        device.set_name(raw, name);
        Ok(Buffer {
            raw,
            size,
            name: name.to_string(),
            allocation,
        })
    }

    /// The mapped bytes of a host-visible buffer (after the GPU's writes are made visible).
    pub fn mapped(&self) -> &[u8] {
        self.allocation
            .mapped_slice()
            .expect("mapped() on a buffer that is not host-visible")
    }

    /// Copies `bytes` to `offset` of a host-visible buffer.
    pub fn write(&mut self, offset: usize, bytes: &[u8]) {
        let slice = self
            .allocation
            .mapped_slice_mut()
            .expect("write() on a buffer that is not host-visible");
        slice[offset..offset + bytes.len()].copy_from_slice(bytes);
    }

    pub fn destroy(self, device: &Device) {
        // SAFETY: the caller guarantees the GPU no longer uses the buffer.
        unsafe { device.raw.destroy_buffer(self.raw, None) };
        if let Err(e) = device.allocator().free(self.allocation) {
            log::warn!("freeing {}: {e}", self.name);
        }
    }
}

/// Views plain-old-data values as bytes, for uploads. `T` must have no padding that the GPU reads
/// as data: the `#[repr(C)]` GPU types spell their padding out as fields.
pub fn as_bytes<T: Copy>(values: &[T]) -> &[u8] {
    // SAFETY: any initialised `T: Copy` value is readable as bytes; the length is exact.
    unsafe {
        std::slice::from_raw_parts(values.as_ptr().cast::<u8>(), std::mem::size_of_val(values))
    }
}
