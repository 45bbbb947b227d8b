//! The fullscreen passes of the post chain (bloom, vignette, fisheye) share one shape: a
//! fragment shader over one output (a whole image or one mip level), inputs read as texels or
//! filtered, one pipeline made at creation, push constants computed from the frame's inputs.
//! [`PostPass`] is that shape; each effect's file says which shader, inputs and constants. A
//! pass with a compute twin ([`PostPass::with_kernel`]) may run it instead, over tiles
//! ([`crate::passes::tile`]), with the same inputs and constants.

use ash::vk;

use crate::error::Result;
use crate::gpu_types::binding;
use crate::graph::{Graph, TargetId, TargetTable, Use};
use crate::passes::fullscreen::{Bound, Fullscreen, InputKind};
use crate::passes::tile::{Kernel, Program, Shape as TileShape, TileKernel};
use crate::passes::{FrameInputs, Pass, Recording};
use crate::shaders::Spirv;
use crate::vk::buffer::as_bytes;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

/// One image a post pass reads: a target, one of its mip levels (None: the whole image, which
/// must have one level), and how the shader reads it.
#[derive(Clone, Copy, Debug)]
pub struct Input {
    pub target: TargetId,
    pub mip: Option<u32>,
    pub kind: InputKind,
}

impl Input {
    pub fn texels(target: TargetId) -> Input {
        Input {
            target,
            mip: None,
            kind: InputKind::Texels,
        }
    }

    pub fn filtered(target: TargetId) -> Input {
        Input {
            target,
            mip: None,
            kind: InputKind::Filtered,
        }
    }

    pub fn mip(self, level: u32) -> Input {
        Input {
            mip: Some(level),
            ..self
        }
    }
}

/// Push constants of one frame, from what the CPU knows of it.
pub type Constants = Box<dyn Fn(&FrameInputs) -> Push>;

/// Largest push-constant block a post pass has, bytes (`GodRaysMarchConstants`: 112); within
/// the 128 bytes of push constants every Vulkan device guarantees (maxPushConstantsSize).
const PUSH_CAPACITY: usize = 128;

/// One pass's push constants by value: no allocation per pass and frame.
#[derive(Clone, Copy)]
pub struct Push {
    bytes: [u8; PUSH_CAPACITY],
    len: usize,
}

impl Push {
    /// No push constants (a layout without a push range).
    pub fn none() -> Push {
        Push {
            bytes: [0; PUSH_CAPACITY],
            len: 0,
        }
    }

    /// The bytes of one `#[repr(C)]` GPU struct.
    pub fn of<T: Copy>(value: &T) -> Push {
        let source = as_bytes(std::slice::from_ref(value));
        assert!(
            source.len() <= PUSH_CAPACITY,
            "push constants over {PUSH_CAPACITY} bytes"
        );
        let mut push = Push::none();
        push.bytes[..source.len()].copy_from_slice(source);
        push.len = source.len();
        push
    }

    pub fn bytes(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
}

/// What a post pass is made of.
pub struct PostDesc<'a> {
    pub name: String,
    pub fragment: &'a Spirv,
    pub specialization: Specialization,
    /// Bound at POST_BINDING_SOURCE, POST_BINDING_SECOND, … in order.
    pub inputs: Vec<Input>,
    pub output: TargetId,
    pub output_mip: Option<u32>,
    pub push_bytes: u32,
    pub constants: Constants,
}

pub struct PostPass {
    name: String,
    shape: Program,
    /// The fragment kernel's pipeline for a motionless frame ([`PostPass::add_still`]).
    still: Option<vk::Pipeline>,
    inputs: Vec<Input>,
    output: TargetId,
    output_mip: Option<u32>,
    constants: Constants,
}

impl PostPass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        table: &TargetTable,
        desc: PostDesc,
    ) -> Result<PostPass> {
        let bindings: Vec<(u32, InputKind)> = desc
            .inputs
            .iter()
            .enumerate()
            .map(|(i, input)| (binding::POST_BINDING_SOURCE + i as u32, input.kind))
            .collect();
        let fullscreen = Fullscreen::with_inputs(
            device,
            &desc.name,
            frame_layout,
            desc.fragment,
            binding::POST_SET,
            &bindings,
            desc.push_bytes,
        )?;
        let format = table.desc(desc.output).format;
        let pipeline =
            match fullscreen.pipeline(device, cache, &desc.name, format, &desc.specialization) {
                Ok(pipeline) => pipeline,
                Err(e) => {
                    fullscreen.destroy(device);
                    return Err(e);
                }
            };
        Ok(PostPass::of(
            desc,
            Program::Fragment {
                fullscreen,
                pipeline,
            },
        ))
    }

    /// The pass of `desc` with the compute kernel `compute` (its twin of `desc.fragment`, with
    /// the same inputs, constants and specialization) where `kernel` says so.
    pub fn with_kernel(
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        table: &TargetTable,
        desc: PostDesc,
        (kernel, compute): Twin,
    ) -> Result<PostPass> {
        if kernel == Kernel::Fragment {
            return PostPass::new(device, cache, frame_layout, table, desc);
        }
        let kinds: Vec<InputKind> = desc.inputs.iter().map(|input| input.kind).collect();
        let tile = TileKernel::new(
            device,
            cache,
            &desc.name,
            frame_layout,
            (compute, TileShape::simple(&kinds, desc.push_bytes)),
            &desc.specialization,
        )?;
        Ok(PostPass::of(desc, Program::Compute(tile)))
    }

    /// A second pipeline of the fragment kernel, with `specialization`, recorded instead on a
    /// motionless frame ([`crate::passes::FrameInputs::motionless`]): for a pass that only acts on
    /// motion, what it computes there in fewer fetches. Nothing for a compute kernel.
    pub fn add_still(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        table: &TargetTable,
        specialization: &Specialization,
    ) -> Result<()> {
        if let Program::Fragment { fullscreen, .. } = &self.shape {
            let format = table.desc(self.output).format;
            let name = format!("{}_still", self.name);
            self.still = Some(fullscreen.pipeline(device, cache, &name, format, specialization)?);
        }
        Ok(())
    }

    fn of(desc: PostDesc, shape: Program) -> PostPass {
        PostPass {
            name: desc.name,
            shape,
            still: None,
            inputs: desc.inputs,
            output: desc.output,
            output_mip: desc.output_mip,
            constants: desc.constants,
        }
    }
}

impl Pass for PostPass {
    fn name(&self) -> &str {
        &self.name
    }

    fn uses(&self) -> Vec<Use> {
        let (read, write) = self.shape.accesses();
        let mut uses: Vec<Use> = self
            .inputs
            .iter()
            .map(|input| {
                let u = Use::read(input.target, read);
                input.mip.map_or(u, |m| u.mip(m))
            })
            .collect();
        // Every texel of the output is written (by the fullscreen triangle, or by the tiles).
        let write = Use::write(self.output, write);
        uses.push(self.output_mip.map_or(write, |m| write.mip(m)));
        uses
    }

    fn bind(&mut self, device: &Device, graph: &Graph) {
        let view = |target: TargetId, mip: Option<u32>| {
            let image = graph.image(target);
            mip.map_or(image.view, |m| image.level_view(m))
        };
        let views: Vec<vk::ImageView> = self
            .inputs
            .iter()
            .map(|input| view(input.target, input.mip))
            .collect();
        match &self.shape {
            Program::Fragment { fullscreen, .. } => {
                let bound: Vec<Bound> = views.into_iter().map(Bound::View).collect();
                fullscreen.bind_all(device, &bound);
            }
            Program::Compute(tile) => {
                tile.bind(device, 0, &views, &[view(self.output, self.output_mip)]);
            }
        }
    }

    fn record(&self, r: &Recording) {
        let image = r.graph.image(self.output);
        let mip = self.output_mip.unwrap_or(0);
        let extent = vk::Extent2D {
            width: (image.extent.width >> mip).max(1),
            height: (image.extent.height >> mip).max(1),
        };
        let constants = (self.constants)(r.inputs);
        let (fullscreen, pipeline) = match &self.shape {
            Program::Fragment {
                fullscreen,
                pipeline,
            } => match self.still {
                Some(still) if r.inputs.motionless => (fullscreen, still),
                _ => (fullscreen, *pipeline),
            },
            Program::Compute(tile) => {
                tile.record(r.device, r.cmd, (r.frame_set, 0), extent, constants.bytes());
                return;
            }
        };
        // The frame's set too (view, projection and their inverses): the SSAO passes read it.
        // SAFETY: `cmd` is recording; set FRAME_SET of the layout is the frame's set layout.
        unsafe {
            r.device.raw.cmd_bind_descriptor_sets(
                r.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                fullscreen.layout,
                binding::FRAME_SET,
                &[r.frame_set],
                &[],
            )
        };
        fullscreen.record(
            r.device,
            r.cmd,
            pipeline,
            r.attachment(self.output),
            extent,
            constants.bytes(),
        );
    }

    fn destroy(self: Box<Self>, device: &Device) {
        if let Some(still) = self.still {
            // SAFETY: the device is idle.
            unsafe { device.raw.destroy_pipeline(still, None) };
        }
        self.shape.destroy(device);
    }
}

/// One post pass per description, in order; on an error those already made are destroyed.
pub fn make_all(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    descs: Vec<PostDesc>,
) -> Result<Vec<PostPass>> {
    let descs = descs.into_iter().map(|desc| (desc, None)).collect();
    make_twinned(device, cache, frame_layout, table, descs)
}

/// A pass's compute twin of its fragment shader, and the kernel to run.
pub type Twin<'a> = (Kernel, &'a Spirv);

/// The passes of `descs`, each with its compute twin and the kernel to run where it has one
/// ([`PostPass::with_kernel`]); on a failure, those made are destroyed.
pub fn make_twinned(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    descs: Vec<(PostDesc, Option<Twin>)>,
) -> Result<Vec<PostPass>> {
    let mut made = Vec::new();
    for (desc, twin) in descs {
        let pass = match twin {
            Some(twin) => PostPass::with_kernel(device, cache, frame_layout, table, desc, twin),
            None => PostPass::new(device, cache, frame_layout, table, desc),
        };
        match pass {
            Ok(pass) => made.push(pass),
            Err(e) => {
                for pass in made {
                    Box::new(pass).destroy(device);
                }
                return Err(e);
            }
        }
    }
    Ok(made)
}
