//! Synthetic GPU load (`busy.comp.glsl`) for the latency lab's `--gpu-load MS`: a chain of
//! dispatches a frame whose length is calibrated against timestamps at creation. Created only
//! when asked for.
//!
//! Each dispatch loops at most [`PROBE_ITERATIONS`] times and the load is their number: llvmpipe
//! stops a shader loop after 65535 iterations (gallivm's loop limiter), so one long dispatch
//! cost the same ~3 ms whatever was asked (measured: 25 and 50 ms asked both added 5 ms a frame).

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result};
use crate::graph::Use;
use crate::passes::{Pass, Recording};
use crate::shaders;
use crate::vk::buffer::{as_bytes, Buffer};
use crate::vk::commands::Commands;
use crate::vk::descriptor::{self, Binding};
use crate::vk::pipeline::ComputeKernel;
use crate::vk::sync::{buffer_barrier, Access};
use crate::vk::timing::GpuTimer;
use crate::vk::{Context, Device};

/// Invocations of the one workgroup (`local_size_x`).
const INVOCATIONS: u64 = 64;
/// Iterations of one dispatch: under llvmpipe's 65535-iteration loop limit.
const PROBE_ITERATIONS: u32 = 1 << 15;

pub struct BusyPass {
    kernel: ComputeKernel,
    sink: Buffer,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    pub iterations: u32,
    /// Dispatches a frame, each of `iterations`.
    pub dispatches: u32,
}

fn bindings() -> [Binding; 1] {
    [(
        0,
        vk::DescriptorType::STORAGE_BUFFER,
        vk::ShaderStageFlags::COMPUTE,
    )]
}

impl BusyPass {
    /// A pass whose dispatch takes about `target_ms` on this device.
    pub fn new(context: &Context, target_ms: f64) -> Result<BusyPass> {
        let device = &context.device;
        let kernel = ComputeKernel::new(
            device,
            &context.pipeline_cache,
            "gpu_load",
            &shaders::BUSY_COMP,
            &bindings(),
            4,
        )?;
        let sink = Buffer::new(
            device,
            "gpu_load.sink",
            INVOCATIONS * 4,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::GpuOnly,
        )?;
        let pool = descriptor::pool(device, "gpu_load", 1, &bindings())?;
        let set = descriptor::allocate(device, pool, kernel.set_layout, "gpu_load")?;
        descriptor::write_buffer(device, set, 0, vk::DescriptorType::STORAGE_BUFFER, sink.raw);
        let mut pass = BusyPass {
            kernel,
            sink,
            pool,
            set,
            iterations: PROBE_ITERATIONS,
            dispatches: 1,
        };
        let measured = match pass.calibrate(device) {
            Ok(ms) => ms,
            Err(e) => {
                Box::new(pass).destroy(device);
                return Err(e);
            }
        };
        if measured.is_nan() || measured <= 1e-3 {
            Box::new(pass).destroy(device);
            return Err(Error::InvalidArgument(format!(
                "--gpu-load: the calibrating dispatch read {measured} ms on the timestamps; \
                 this device cannot time its load"
            )));
        }
        // Whole dispatches, each a share of the target under the loop limit.
        pass.dispatches = (target_ms / measured).ceil().max(1.0) as u32;
        pass.iterations = ((f64::from(PROBE_ITERATIONS) * target_ms
            / (measured * f64::from(pass.dispatches)))
        .round() as u32)
            .clamp(1, PROBE_ITERATIONS);
        log::info!(
            "gpu load: {} dispatches of {} iterations for {target_ms} ms ({measured:.3} ms for \
             {PROBE_ITERATIONS})",
            pass.dispatches,
            pass.iterations
        );
        Ok(pass)
    }

    /// GPU ms of one dispatch at the current iteration count (a warm-up, then a timed one).
    fn calibrate(&self, device: &Device) -> Result<f64> {
        let mut timer = GpuTimer::new(device, "gpu_load.calibration", 1)?.ok_or(
            Error::MissingFeature("timestamp queries (to calibrate --gpu-load)"),
        )?;
        let commands = Commands::new(device, "gpu_load.calibration")?;
        let mut measure = || -> Result<f64> {
            commands.begin(device)?;
            timer.reset(device, commands.cmd);
            let scope = timer.begin(device, commands.cmd, "gpu_load");
            self.dispatch(device, commands.cmd);
            if let Some(scope) = scope {
                timer.end(device, commands.cmd, scope);
            }
            commands.submit_and_wait(device)?;
            Ok(timer
                .results(device)?
                .first()
                .and_then(|p| p.gpu_ms)
                .unwrap_or(0.0))
        };
        let result = measure().and_then(|_| measure());
        commands.destroy(device);
        timer.destroy(device);
        result
    }

    fn dispatch(&self, device: &Device, cmd: vk::CommandBuffer) {
        buffer_barrier(
            device,
            cmd,
            &self.sink,
            Access::ComputeStorageWrite,
            Access::ComputeStorageWrite,
            "the previous dispatch of the load wrote the sink → this one overwrites it (WAW)",
        );
        self.kernel.dispatch(
            device,
            cmd,
            self.set,
            as_bytes(&[self.iterations]),
            [1, 1, 1],
        );
    }
}

impl Pass for BusyPass {
    fn name(&self) -> &str {
        "gpu_load"
    }

    /// No image: its only resource is its own sink buffer, guarded by its own barrier.
    fn uses(&self) -> Vec<Use> {
        Vec::new()
    }

    fn record(&self, r: &Recording) {
        for _ in 0..self.dispatches {
            self.dispatch(r.device, r.cmd);
        }
    }

    fn destroy(self: Box<Self>, device: &Device) {
        // SAFETY: the device is idle.
        unsafe { device.raw.destroy_descriptor_pool(self.pool, None) };
        self.sink.destroy(device);
        self.kernel.destroy(device);
    }
}
