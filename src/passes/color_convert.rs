//! Colour conversion pass (`color_convert.comp.glsl`): the GLSL twins of `color::convert` over a
//! storage buffer of triples. Used standalone: `avance color convert --gpu`, the tests, the report.

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::color::{Conditions, Space, Vec3};
use crate::error::Result;
use crate::gpu_types::{binding, ColorConvertConstants};
use crate::shaders;
use crate::vk::buffer::{as_bytes, Buffer};
use crate::vk::commands::Commands;
use crate::vk::descriptor::{self, Binding};
use crate::vk::pipeline::ComputeKernel;
use crate::vk::sync::{buffer_barrier, Access};
use crate::vk::timing::GpuTimer;
use crate::vk::{Context, Device};

/// Invocations per workgroup (`local_size_x` of the shader).
const WORKGROUP: u32 = 64;

/// The GPU's results and the dispatch's GPU time.
pub struct GpuConversion {
    pub values: Vec<[f32; 3]>,
    pub gpu_ms: Option<f64>,
}

fn constants(from: Space, to: Space, conditions: &Conditions, count: u32) -> ColorConvertConstants {
    let (f, c, n_c) = conditions.cam02.surround.factors();
    let w = conditions.white;
    ColorConvertConstants {
        white: [
            w[0] as f32,
            w[1] as f32,
            w[2] as f32,
            conditions.cam02_scale as f32,
        ],
        viewing: [
            conditions.cam02.adapting_luminance as f32,
            (conditions.cam02.background) as f32,
            f as f32,
            c as f32,
        ],
        n_c: n_c as f32,
        from_space: from.gpu_code(),
        to_space: to.gpu_code(),
        count,
    }
}

/// The pipeline of the pass, reusable across [`ColorConvertPass::run`] calls.
pub struct ColorConvertPass {
    kernel: ComputeKernel,
}

fn bindings() -> [Binding; 2] {
    let compute = vk::ShaderStageFlags::COMPUTE;
    [
        (
            binding::COLOR_BINDING_INPUT,
            vk::DescriptorType::STORAGE_BUFFER,
            compute,
        ),
        (
            binding::COLOR_BINDING_OUTPUT,
            vk::DescriptorType::STORAGE_BUFFER,
            compute,
        ),
    ]
}

impl ColorConvertPass {
    pub fn new(context: &Context) -> Result<ColorConvertPass> {
        let size = std::mem::size_of::<ColorConvertConstants>() as u32;
        let kernel = ComputeKernel::new(
            &context.device,
            &context.pipeline_cache,
            "color_convert",
            &shaders::COLOR_CONVERT_COMP,
            &bindings(),
            size,
        )?;
        Ok(ColorConvertPass { kernel })
    }

    /// Converts `values` from `from` to `to` (f32 on the GPU); one submission, waited on.
    pub fn run(
        &self,
        context: &Context,
        from: Space,
        to: Space,
        conditions: &Conditions,
        values: &[Vec3],
    ) -> Result<GpuConversion> {
        let device = &context.device;
        let (input, output) = buffers(device, values)?;
        let pool = descriptor::pool(device, "color_convert", 1, &bindings())?;
        let set = descriptor::allocate(device, pool, self.kernel.set_layout, "color_convert")?;
        descriptor::write_buffer(
            device,
            set,
            binding::COLOR_BINDING_INPUT,
            vk::DescriptorType::STORAGE_BUFFER,
            input.raw,
        );
        descriptor::write_buffer(
            device,
            set,
            binding::COLOR_BINDING_OUTPUT,
            vk::DescriptorType::STORAGE_BUFFER,
            output.raw,
        );
        let mut timer = GpuTimer::new(device, "color_convert.timestamps", 1)?;
        let commands = Commands::new(device, "color_convert")?;
        let push_constants = constants(from, to, conditions, values.len() as u32);
        let result = (|| -> Result<GpuConversion> {
            commands.begin(device)?;
            self.record(
                device,
                commands.cmd,
                &mut timer,
                set,
                &push_constants,
                &output,
            );
            commands.submit_and_wait(device)?;
            let gpu_ms = match &timer {
                Some(t) => t.results(device)?.first().and_then(|p| p.gpu_ms),
                None => None,
            };
            let values = results(&output, values.len());
            Ok(GpuConversion { values, gpu_ms })
        })();
        commands.destroy(device);
        if let Some(t) = timer {
            t.destroy(device);
        }
        // SAFETY: the submission finished (or never started); sets go with their pool.
        unsafe { device.raw.destroy_descriptor_pool(pool, None) };
        output.destroy(device);
        input.destroy(device);
        result
    }

    /// Records the timer's reset, the dispatch over `constants.count` triples between the
    /// "color_convert" timestamps, and the barrier that makes the results visible to the CPU.
    fn record(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        timer: &mut Option<GpuTimer>,
        set: vk::DescriptorSet,
        constants: &ColorConvertConstants,
        output: &Buffer,
    ) {
        if let Some(t) = timer.as_mut() {
            t.reset(device, cmd);
        }
        let scope = timer
            .as_mut()
            .and_then(|t| t.begin(device, cmd, "color_convert"));
        let groups = constants.count.div_ceil(WORKGROUP).max(1);
        self.kernel.dispatch(
            device,
            cmd,
            set,
            as_bytes(std::slice::from_ref(constants)),
            [groups, 1, 1],
        );
        if let (Some(t), Some(scope)) = (timer.as_ref(), scope) {
            t.end(device, cmd, scope);
        }
        buffer_barrier(
            device,
            cmd,
            output,
            Access::ComputeStorageWrite,
            Access::HostRead,
            "conversion writes → CPU reads the results",
        );
    }

    pub fn destroy(self, context: &Context) {
        self.kernel.destroy(&context.device);
    }
}

/// The input buffer, holding `values` packed as f32 (x, y, z, 0), and the output buffer the CPU
/// reads, each 16 bytes a triple.
fn buffers(device: &Device, values: &[Vec3]) -> Result<(Buffer, Buffer)> {
    let bytes = (values.len().max(1) * 16) as u64;
    let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
    let mut input = Buffer::new(
        device,
        "color_convert.input",
        bytes,
        storage,
        MemoryLocation::CpuToGpu,
    )?;
    let output = Buffer::new(
        device,
        "color_convert.output",
        bytes,
        storage,
        MemoryLocation::GpuToCpu,
    )?;
    let packed: Vec<[f32; 4]> = values
        .iter()
        .map(|v| [v[0] as f32, v[1] as f32, v[2] as f32, 0.0])
        .collect();
    input.write(0, as_bytes(&packed));
    Ok((input, output))
}

/// The first `count` triples of the output buffer.
fn results(output: &Buffer, count: usize) -> Vec<[f32; 3]> {
    output.mapped()[..count * 16]
        .chunks_exact(16)
        .map(|t| [0, 1, 2].map(|c| f32::from_le_bytes(t[c * 4..c * 4 + 4].try_into().unwrap())))
        .collect()
}

/// One conversion on the GPU: creates the pass, runs it, destroys it.
pub fn convert_on_gpu(
    context: &Context,
    from: Space,
    to: Space,
    conditions: &Conditions,
    values: &[Vec3],
) -> Result<GpuConversion> {
    let pass = ColorConvertPass::new(context)?;
    let result = pass.run(context, from, to, conditions, values);
    pass.destroy(context);
    result
}
