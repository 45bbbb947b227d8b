//! The compute shape of a post pass: a kernel over the output in workgroups of
//! [`TILE_SIZE`]² pixels, each of which may load its tile and an apron into shared memory once
//! and read every tap from there (the way gather kernels are written for GPUs). It reads its
//! inputs as the fragment shape does (texels through a nearest sampler, filtered through a
//! bilinear one, at POST_BINDING_SOURCE, POST_BINDING_SECOND, … of POST_SET, after the frame's
//! set) and stores its output to a storage image at POST_BINDING_OUTPUT.
//!
//! Which shape a pass runs in is [`Kernel`]; [`crate::passes::post::PostPass`] records either.
//! On lavapipe a dispatch is not bracketed by its own timestamps (ENVIRONMENT.md): a compute
//! pass's cost is the frame's wall clock against the same frame with the fragment kernel.

use ash::vk;

use crate::error::Result;
use crate::gpu_types::binding::{self, TILE_SIZE};
use crate::passes::fullscreen::{Fullscreen, InputKind, InputSamplers};
use crate::shaders::Spirv;
use crate::vk::descriptor::{self, Binding};
use crate::vk::pipeline::{self, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

/// Which shader a post pass with two kernels runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kernel {
    /// A fullscreen triangle and a fragment shader writing a colour attachment.
    Fragment,
    /// A compute shader over [`TILE_SIZE`]² tiles, storing to a storage image.
    Compute,
}

impl Kernel {
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Fragment => "fragment",
            Kernel::Compute => "compute",
        }
    }
}

/// A post pass's shader as made, in either kernel: a fragment shader over a fullscreen triangle
/// (its shape and pipeline), or a compute kernel over tiles.
pub enum Program {
    Fragment {
        fullscreen: Fullscreen,
        pipeline: vk::Pipeline,
    },
    Compute(TileKernel),
}

impl Program {
    /// How the kernel reads its inputs and writes its outputs, for the pass's graph uses.
    pub fn accesses(&self) -> (Access, Access) {
        match self {
            Program::Fragment { .. } => (Access::FragmentSampledRead, Access::ColorAttachmentWrite),
            Program::Compute(_) => (Access::ComputeSampledRead, Access::ComputeStorageWrite),
        }
    }

    pub fn destroy(self, device: &Device) {
        match self {
            Program::Fragment {
                fullscreen,
                pipeline,
            } => {
                // SAFETY: the device is idle.
                unsafe { device.raw.destroy_pipeline(pipeline, None) };
                fullscreen.destroy(device);
            }
            Program::Compute(tile) => tile.destroy(device),
        }
    }
}

/// Workgroups covering `extent`.
pub fn groups(extent: vk::Extent2D) -> [u32; 3] {
    [
        extent.width.div_ceil(TILE_SIZE),
        extent.height.div_ceil(TILE_SIZE),
        1,
    ]
}

/// What a tile kernel reads and writes: its inputs' kinds in binding order, how many storage
/// images it writes (at POST_BINDING_OUTPUT, POST_BINDING_OUTPUT + 1, …), how many sets of
/// them it keeps (a pass that reads a history binds each frame parity's images to its own set),
/// and its push constants' size in bytes (0: none).
#[derive(Clone, Copy)]
pub struct Shape<'a> {
    pub inputs: &'a [InputKind],
    pub outputs: u32,
    pub sets: u32,
    pub push_bytes: u32,
}

impl<'a> Shape<'a> {
    /// One set, one output.
    pub fn simple(inputs: &'a [InputKind], push_bytes: u32) -> Shape<'a> {
        Shape {
            inputs,
            outputs: 1,
            sets: 1,
            push_bytes,
        }
    }
}

pub struct TileKernel {
    inputs: Vec<InputKind>,
    outputs: u32,
    set_layout: vk::DescriptorSetLayout,
    pub layout: vk::PipelineLayout,
    pub pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
    sets: Vec<vk::DescriptorSet>,
    samplers: InputSamplers,
}

/// The set's bindings: the inputs in order from POST_BINDING_SOURCE, then the outputs.
fn bindings(inputs: &[InputKind], outputs: u32) -> Vec<Binding> {
    let stage = vk::ShaderStageFlags::COMPUTE;
    let mut bindings: Vec<Binding> = inputs
        .iter()
        .enumerate()
        .map(|(i, kind)| {
            assert!(*kind != InputKind::Buffer, "a tile kernel reads images");
            let at = binding::POST_BINDING_SOURCE + i as u32;
            (at, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, stage)
        })
        .collect();
    assert!(bindings.len() < binding::POST_BINDING_OUTPUT as usize);
    for j in 0..outputs {
        let at = binding::POST_BINDING_OUTPUT + j;
        bindings.push((at, vk::DescriptorType::STORAGE_IMAGE, stage));
    }
    bindings
}

impl TileKernel {
    /// `compute` (specialized with `constants`) of `shape`.
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        name: &str,
        frame_layout: vk::DescriptorSetLayout,
        (compute, shape): (&Spirv, Shape),
        constants: &Specialization,
    ) -> Result<TileKernel> {
        // Made into a value with null handles first, so that a failure part-way destroys what
        // was made (destroying a null handle is a no-op).
        let mut made = TileKernel {
            inputs: shape.inputs.to_vec(),
            outputs: shape.outputs,
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            pipeline: vk::Pipeline::null(),
            pool: vk::DescriptorPool::null(),
            sets: Vec::new(),
            samplers: InputSamplers::null(),
        };
        match made.create(
            device,
            cache,
            name,
            frame_layout,
            (compute, shape),
            constants,
        ) {
            Ok(()) => Ok(made),
            Err(e) => {
                made.destroy(device);
                Err(e)
            }
        }
    }

    fn create(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        name: &str,
        frame_layout: vk::DescriptorSetLayout,
        (compute, shape): (&Spirv, Shape),
        constants: &Specialization,
    ) -> Result<()> {
        let bindings = bindings(&self.inputs, self.outputs);
        self.set_layout = descriptor::set_layout(device, name, &bindings)?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::COMPUTE)
            .size(shape.push_bytes)];
        let push: &[vk::PushConstantRange] = if shape.push_bytes == 0 { &[] } else { &push };
        self.layout = pipeline::layout(device, name, &[frame_layout, self.set_layout], push)?;
        // The pool holds every set's descriptors: the bindings once per set.
        let every_set: Vec<Binding> = (0..shape.sets).flat_map(|_| bindings.clone()).collect();
        self.pool = descriptor::pool(device, name, shape.sets, &every_set)?;
        for _ in 0..shape.sets {
            let set = descriptor::allocate(device, self.pool, self.set_layout, name)?;
            self.sets.push(set);
        }
        self.samplers = InputSamplers::new(device)?;
        let module = shader::module(device, compute)?;
        let pipeline =
            pipeline::compute_specialized(device, cache, name, self.layout, module, constants);
        // SAFETY: the module is not needed once the pipeline exists (or failed).
        unsafe { device.raw.destroy_shader_module(module, None) };
        self.pipeline = pipeline?;
        Ok(())
    }

    /// Points the inputs of set `set` at `views` (SHADER_READ_ONLY_OPTIMAL) and its outputs at
    /// `outputs` (GENERAL). The set must not be in use.
    pub fn bind(
        &self,
        device: &Device,
        set: usize,
        views: &[vk::ImageView],
        outputs: &[vk::ImageView],
    ) {
        assert_eq!(views.len(), self.inputs.len(), "one view per input");
        assert_eq!(outputs.len(), self.outputs as usize, "one view per output");
        let set = self.sets[set];
        for (i, (&view, &kind)) in views.iter().zip(&self.inputs).enumerate() {
            let at = (set, binding::POST_BINDING_SOURCE + i as u32);
            self.samplers.write(device, at, kind, view);
        }
        for (j, &output) in outputs.iter().enumerate() {
            descriptor::write_image(
                device,
                set,
                binding::POST_BINDING_OUTPUT + j as u32,
                vk::DescriptorType::STORAGE_IMAGE,
                vk::DescriptorImageInfo {
                    sampler: vk::Sampler::null(),
                    image_view: output,
                    image_layout: vk::ImageLayout::GENERAL,
                },
            );
        }
    }

    /// Dispatches the tiles of `extent` with the frame's set, set `set` and `constants`.
    pub fn record(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        (frame_set, set): (vk::DescriptorSet, usize),
        extent: vk::Extent2D,
        constants: &[u8],
    ) {
        let [x, y, z] = groups(extent);
        let raw = &device.raw;
        // SAFETY: `cmd` is recording outside a rendering; the sets and the push range match
        // the layout.
        unsafe {
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                self.layout,
                binding::FRAME_SET,
                &[frame_set, self.sets[set]],
                &[],
            );
            if !constants.is_empty() {
                raw.cmd_push_constants(
                    cmd,
                    self.layout,
                    vk::ShaderStageFlags::COMPUTE,
                    0,
                    constants,
                );
            }
            raw.cmd_dispatch(cmd, x, y, z);
        }
    }

    pub fn destroy(&self, device: &Device) {
        self.samplers.destroy(device);
        // SAFETY: the device is idle.
        unsafe {
            device.raw.destroy_pipeline(self.pipeline, None);
            device.raw.destroy_descriptor_pool(self.pool, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// Which kernel each post pass with a compute twin runs (`--compute`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Kernels {
    pub outline_composite: Kernel,
    /// Both passes of the glow's blur (`outline_glow_h`, `outline_glow_v`).
    pub outline_glow: Kernel,
    pub taa: Kernel,
    /// The depth of field's half-resolution composite.
    pub dof_composite: Kernel,
    /// The god rays' half-resolution upsample (the march at half resolution).
    pub god_rays_upsample: Kernel,
}

/// The passes with a compute twin, by their pass names (`outline_glow`: both of the glow's).
pub const TWINNED: [&str; 5] = [
    "outline_composite",
    "outline_glow",
    "taa",
    "dof_composite",
    "god_rays_upsample",
];

impl Default for Kernels {
    /// The faster of the two on the frame's wall clock on this project's machine (the report's
    /// `kernels` section): the outline composite's tile and the DOF composite's and god rays'
    /// upsample's windows save more fetches than their loads and stores cost; TAA's tile does
    /// not (docs/frame-cost.md).
    fn default() -> Kernels {
        Kernels {
            outline_composite: Kernel::Compute,
            outline_glow: Kernel::Fragment,
            taa: Kernel::Fragment,
            dof_composite: Kernel::Compute,
            god_rays_upsample: Kernel::Compute,
        }
    }
}

impl Kernels {
    pub fn all(kernel: Kernel) -> Kernels {
        Kernels {
            outline_composite: kernel,
            outline_glow: kernel,
            taa: kernel,
            dof_composite: kernel,
            god_rays_upsample: kernel,
        }
    }

    /// The names of the passes that run as compute (the glow's two for `outline_glow`).
    pub fn compute_pass_names(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        if self.outline_composite == Kernel::Compute {
            names.push("outline_composite");
        }
        if self.outline_glow == Kernel::Compute {
            names.extend(["outline_glow_h", "outline_glow_v"]);
        }
        if self.taa == Kernel::Compute {
            names.push("taa");
        }
        if self.dof_composite == Kernel::Compute {
            names.push("dof_composite");
        }
        if self.god_rays_upsample == Kernel::Compute {
            names.push("god_rays_upsample");
        }
        names
    }

    /// The pass `name`'s kernel (None: it has no compute twin).
    pub fn get(mut self, name: &str) -> Option<Kernel> {
        self.get_mut(name).copied()
    }

    /// The pass `name`'s kernel, to change (None: it has no compute twin).
    pub fn get_mut(&mut self, name: &str) -> Option<&mut Kernel> {
        match name {
            "outline_composite" => Some(&mut self.outline_composite),
            "outline_glow" => Some(&mut self.outline_glow),
            "taa" => Some(&mut self.taa),
            "dof_composite" => Some(&mut self.dof_composite),
            "god_rays_upsample" => Some(&mut self.god_rays_upsample),
            _ => None,
        }
    }

    /// `default`, `all`, `none`, or a comma-separated list of the passes to run as compute (the
    /// others as fragment).
    pub fn parse(text: &str) -> std::result::Result<Kernels, String> {
        match text {
            "default" => return Ok(Kernels::default()),
            "all" => return Ok(Kernels::all(Kernel::Compute)),
            "none" => return Ok(Kernels::all(Kernel::Fragment)),
            _ => {}
        }
        let mut kernels = Kernels::all(Kernel::Fragment);
        for name in text.split(',').map(str::trim) {
            let Some(kernel) = kernels.get_mut(name) else {
                return Err(format!(
                    "'{name}' has no compute kernel: the passes that do are {}; or say \
                     'default', 'all' or 'none'",
                    TWINNED.join(", ")
                ));
            };
            *kernel = Kernel::Compute;
        }
        Ok(kernels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernels_parse_names_and_refuse_unknown_passes() {
        assert_eq!(
            Kernels::parse("all").unwrap().outline_composite,
            Kernel::Compute
        );
        assert_eq!(
            Kernels::parse("none").unwrap().outline_composite,
            Kernel::Fragment
        );
        let listed = Kernels::parse("outline_composite").unwrap();
        assert_eq!(listed.outline_composite, Kernel::Compute);
        let glow = Kernels::parse("outline_glow").unwrap().compute_pass_names();
        assert_eq!(glow, ["outline_glow_h", "outline_glow_v"]);
        assert!(Kernels::parse("none")
            .unwrap()
            .compute_pass_names()
            .is_empty());
        let error = Kernels::parse("outline_composite,forward").unwrap_err();
        assert!(error.contains("'forward'") && error.contains("outline_composite"));
    }

    #[test]
    fn groups_cover_the_extent() {
        let extent = vk::Extent2D {
            width: 160,
            height: 90,
        };
        assert_eq!(groups(extent), [10, 6, 1]);
    }
}
