//! Frame slots: one per frame in flight, each with its command buffer, fence, timestamp pool and
//! the frame's shared data ([`FrameData`]: view, projection and their inverses, the previous
//! frame's `clip_from_world`, sub-pixel jitter, frame index, time, dt), which every pass may read
//! through the slot's set at `FRAME_SET`.
//!
//! Recording a slot first waits for that slot's fence (its previous frame), so the CPU never
//! rewrites a uniform buffer the GPU may still read.

use ash::vk;
use glam::{Mat4, Vec2, Vec3};
use gpu_allocator::MemoryLocation;

use crate::error::Result;
use crate::gpu_types::{binding, FrameData};
use crate::scene::camera::View;
use crate::vk::buffer::{as_bytes, Buffer};
use crate::vk::commands::Commands;
use crate::vk::descriptor::{self, Binding};
use crate::vk::timing::GpuTimer;
use crate::vk::Device;

pub struct Slot {
    pub commands: Commands,
    pub timer: Option<GpuTimer>,
    /// CPU record time of the frame now in flight in this slot, if one is.
    pub in_flight: Option<f64>,
    data: Buffer,
    pub set: vk::DescriptorSet,
}

/// The slots and the set layout of their shared data.
pub struct Slots {
    /// `FRAME_SET`'s layout: every pass's pipeline layout starts with it.
    pub set_layout: vk::DescriptorSetLayout,
    pool: vk::DescriptorPool,
    pub slots: Vec<Slot>,
}

fn bindings() -> [Binding; 1] {
    [(
        binding::FRAME_BINDING_DATA,
        vk::DescriptorType::UNIFORM_BUFFER,
        vk::ShaderStageFlags::VERTEX
            | vk::ShaderStageFlags::FRAGMENT
            | vk::ShaderStageFlags::COMPUTE,
    )]
}

impl Slots {
    /// `count` slots, without timers yet ([`Slots::create_timers`], once the passes are known).
    pub fn new(device: &Device, count: usize) -> Result<Slots> {
        let set_layout = descriptor::set_layout(device, "frame", &bindings())?;
        let pool_bindings: Vec<Binding> = (0..count).flat_map(|_| bindings()).collect();
        let pool = descriptor::pool(device, "frame", count as u32, &pool_bindings)?;
        let mut slots = Slots {
            set_layout,
            pool,
            slots: Vec::new(),
        };
        for i in 0..count {
            match Slot::new(device, &slots, i) {
                Ok(slot) => slots.slots.push(slot),
                Err(e) => {
                    slots.destroy(device);
                    return Err(e);
                }
            }
        }
        Ok(slots)
    }

    /// Gives every slot a timestamp pool for `passes` passes.
    pub fn create_timers(&mut self, device: &Device, passes: u32) -> Result<()> {
        for (i, slot) in self.slots.iter_mut().enumerate() {
            slot.timer = GpuTimer::new(device, &format!("frame[{i}].timestamps"), passes)?;
        }
        Ok(())
    }

    pub fn destroy(self, device: &Device) {
        for slot in self.slots {
            if let Some(timer) = slot.timer {
                timer.destroy(device);
            }
            slot.commands.destroy(device);
            slot.data.destroy(device);
        }
        // SAFETY: the device is idle; the sets are freed with their pool.
        unsafe {
            device.raw.destroy_descriptor_pool(self.pool, None);
            device
                .raw
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

impl Slot {
    fn new(device: &Device, slots: &Slots, index: usize) -> Result<Slot> {
        let name = format!("frame[{index}]");
        let data = Buffer::new(
            device,
            &format!("{name}.data"),
            std::mem::size_of::<FrameData>() as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let set = descriptor::allocate(device, slots.pool, slots.set_layout, &name)?;
        descriptor::write_buffer(
            device,
            set,
            binding::FRAME_BINDING_DATA,
            vk::DescriptorType::UNIFORM_BUFFER,
            data.raw,
        );
        Ok(Slot {
            commands: Commands::new(device, &name)?,
            timer: None,
            in_flight: None,
            data,
            set,
        })
    }

    /// Writes this frame's shared data (the slot's fence has been waited on).
    pub fn write(&mut self, data: &FrameData) {
        self.data.write(0, as_bytes(std::slice::from_ref(data)));
    }
}

/// `clip_from_view` moved by `jitter` pixels (x right, y down) on an image of `extent` pixels: a
/// clip-space translation scaled by w, so every point moves by the same sub-pixel offset.
pub fn jittered(clip_from_view: Mat4, jitter: Vec2, extent: vk::Extent2D) -> Mat4 {
    // Clip y points up (the viewport flips it), so a pixel offset down is a negative NDC offset.
    let ndc = Vec3::new(
        2.0 * jitter.x / extent.width as f32,
        -2.0 * jitter.y / extent.height as f32,
        0.0,
    );
    Mat4::from_translation(ndc) * clip_from_view
}

/// What the CPU knows of one frame that every pass may want.
pub struct FrameClock {
    pub frame_index: u32,
    pub time: f32,
    pub dt: f32,
}

/// The shared data of a frame seen through `view` at `extent`, after a frame seen through
/// `previous` (None on the first frame: no motion).
pub fn frame_data(
    view: &View,
    previous: Option<Mat4>,
    jitter: Vec2,
    extent: vk::Extent2D,
    clock: &FrameClock,
) -> FrameData {
    let unjittered = view.clip_from_world();
    let clip_from_view = jittered(view.clip_from_view, jitter, extent);
    let clip_from_world = clip_from_view * view.view_from_world;
    let m = |m: Mat4| m.to_cols_array_2d();
    FrameData {
        clip_from_world: m(clip_from_world),
        world_from_clip: m(clip_from_world.inverse()),
        view_from_world: m(view.view_from_world),
        clip_from_view: m(clip_from_view),
        view_from_clip: m(clip_from_view.inverse()),
        unjittered_clip_from_world: m(unjittered),
        previous_clip_from_world: m(previous.unwrap_or(unjittered)),
        // w = 0 marks an orthographic view: xyz is then the direction towards the camera, the
        // same for every point (forward_shading.glsl's view vector).
        camera_position: match view.ymag {
            None => view.position.extend(1.0).to_array(),
            Some(_) => {
                let towards = view
                    .view_from_world
                    .inverse()
                    .transform_vector3(glam::Vec3::Z);
                towards.normalize().extend(0.0).to_array()
            }
        },
        extent: [extent.width as f32, extent.height as f32],
        jitter: jitter.to_array(),
        near: view.near,
        far: view.far,
        time: clock.time,
        dt: clock.dt,
        frame_index: clock.frame_index,
        ..FrameData::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A jitter of (0.25, −0.5) pixels moves every projected point by exactly that, near or far.
    #[test]
    fn jitter_moves_projected_points_by_its_pixels() {
        let extent = vk::Extent2D {
            width: 320,
            height: 180,
        };
        let projection = crate::scene::camera::reversed_z_perspective(0.8, 16.0 / 9.0, 0.1, 100.0);
        let jitter = Vec2::new(0.25, -0.5);
        let moved = jittered(projection, jitter, extent);
        for p in [Vec3::new(0.3, -0.2, -1.0), Vec3::new(-20.0, 9.0, -90.0)] {
            let pixel = |m: Mat4| {
                let c = m * p.extend(1.0);
                let ndc = c.truncate() / c.w;
                Vec2::new(
                    (ndc.x * 0.5 + 0.5) * extent.width as f32,
                    (0.5 - ndc.y * 0.5) * extent.height as f32,
                )
            };
            let offset = pixel(moved) - pixel(projection);
            assert!((offset - jitter).abs().max_element() < 1e-3, "{offset}");
        }
    }
}
