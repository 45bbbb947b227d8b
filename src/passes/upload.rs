//! `upload`: an HDR image from the host into `hdr`, in place of the shadow and forward passes
//! (`Config::hdr_input`). The post chain and the tonemap then run on exactly the texels a test
//! or a sweep chose: the hard-case corpus (NaN, ±Inf, 1e30, denormals, a black frame, one 1e6
//! firefly), an impulse for the bloom's kernel, a frame for the exposure's CPU reference. The
//! texels are converted to half floats on the CPU as the forward pass's target would store them
//! (1e30 and 65520 become +Inf there: what the post chain must survive).

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result};
use crate::graph::{Graph, TargetId, Use};
use crate::passes::{FrameInputs, Pass, Recording};
use crate::vk::buffer::Buffer;
use crate::vk::pipeline::PipelineCache;
use crate::vk::sync::Access;
use crate::vk::Device;

/// Bytes of one RGBA16F texel.
const TEXEL_BYTES: u64 = 8;

pub struct UploadPass {
    /// One staging buffer per frame slot (a slot's buffer is free once its fence signalled).
    staging: Vec<Buffer>,
    hdr: TargetId,
    extent: vk::Extent2D,
}

impl UploadPass {
    pub fn new(
        device: &Device,
        slots: usize,
        hdr: TargetId,
        extent: vk::Extent2D,
    ) -> Result<UploadPass> {
        let mut pass = UploadPass {
            staging: Vec::new(),
            hdr,
            extent,
        };
        if let Err(e) = pass.allocate(device, slots) {
            Box::new(pass).destroy(device);
            return Err(e);
        }
        Ok(pass)
    }

    /// New staging buffers for the current extent, one per slot; the old ones stay if this fails.
    fn allocate(&mut self, device: &Device, slots: usize) -> Result<()> {
        let bytes = u64::from(self.extent.width) * u64::from(self.extent.height) * TEXEL_BYTES;
        let mut made = Vec::with_capacity(slots);
        for slot in 0..slots {
            let buffer = Buffer::new(
                device,
                &format!("upload.staging[{slot}]"),
                bytes,
                vk::BufferUsageFlags::TRANSFER_SRC,
                MemoryLocation::CpuToGpu,
            );
            match buffer {
                Ok(buffer) => made.push(buffer),
                Err(e) => {
                    for buffer in made {
                        buffer.destroy(device);
                    }
                    return Err(e);
                }
            }
        }
        for old in std::mem::replace(&mut self.staging, made) {
            old.destroy(device);
        }
        Ok(())
    }
}

impl Pass for UploadPass {
    fn name(&self) -> &str {
        "upload"
    }

    fn uses(&self) -> Vec<Use> {
        vec![Use::write(self.hdr, Access::TransferWrite)]
    }

    fn bind(&mut self, _device: &Device, graph: &Graph) {
        self.extent = graph.image(self.hdr).extent;
    }

    fn prepare(
        &mut self,
        device: &Device,
        _cache: &PipelineCache,
        inputs: &FrameInputs,
    ) -> Result<()> {
        let texels = inputs.hdr_input.ok_or_else(|| {
            Error::InvalidArgument("an hdr_input renderer needs its texels (set_hdr_input)".into())
        })?;
        let count = (self.extent.width * self.extent.height) as usize;
        if texels.len() != count {
            return Err(Error::InvalidArgument(format!(
                "hdr input: {} texels for a {}×{} frame ({count})",
                texels.len(),
                self.extent.width,
                self.extent.height
            )));
        }
        let bytes = count as u64 * TEXEL_BYTES;
        if self.staging[inputs.slot].size < bytes {
            // Only after a resize, with the device idle: no frame uses the old buffers.
            let slots = self.staging.len();
            self.allocate(device, slots)?;
        }
        let halves: Vec<u8> = texels
            .iter()
            .flat_map(|t| t.map(|c| half::f16::from_f32(c).to_le_bytes()))
            .flatten()
            .collect();
        self.staging[inputs.slot].write(0, &halves);
        Ok(())
    }

    fn record(&self, r: &Recording) {
        let image = r.graph.image(self.hdr);
        let region = [image.level0_copy()];
        // SAFETY: the graph moved hdr to TRANSFER_DST; the staging buffer holds its texels.
        unsafe {
            r.device.raw.cmd_copy_buffer_to_image(
                r.cmd,
                self.staging[r.inputs.slot].raw,
                image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &region,
            )
        };
    }

    fn destroy(self: Box<Self>, device: &Device) {
        for buffer in self.staging {
            buffer.destroy(device);
        }
    }
}
