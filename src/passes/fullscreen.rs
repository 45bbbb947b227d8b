//! What every fullscreen pass shares (resolve, copy, tonemap, the post chain): one triangle over
//! the target (`fullscreen.vert.glsl`), a fragment shader that reads its inputs through its own
//! set, and one colour attachment. Inputs are images read with texelFetch (nearest sampler),
//! images sampled with bilinear filtering (a linear, clamp-to-edge sampler: the course bloom's
//! bright pass and composite, the fisheye warp), or storage buffers (the exposure state). Each pass keeps its own
//! pipelines (specialized as it needs) and states its own uses.

use ash::vk;

use crate::error::Result;
use crate::gpu_scene::sampler;
use crate::scene::SamplerDesc;
use crate::shaders::{self, Spirv};
use crate::vk::buffer::Buffer;
use crate::vk::descriptor::{self, Binding};
use crate::vk::image::Image;
use crate::vk::pipeline::{self, ClipY, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::Device;

/// How a fullscreen shader reads one of its inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// An image read with texelFetch (nearest, clamped).
    Texels,
    /// An image sampled with bilinear filtering, clamped to its edges.
    Filtered,
    /// A storage buffer.
    Buffer,
}

/// What an input is bound to (in the order of the inputs).
#[derive(Clone, Copy)]
pub enum Bound<'a> {
    /// An image view (a whole image's, or one mip level's) in SHADER_READ_ONLY_OPTIMAL.
    View(vk::ImageView),
    Buffer(&'a Buffer),
}

/// The two samplers a post pass's image inputs are read through, by [`InputKind`]: nearest,
/// clamped (texelFetch) and bilinear, clamped (filtered). Shared by the fragment shape and the
/// compute one ([`crate::passes::tile::TileKernel`]).
pub struct InputSamplers {
    nearest: vk::Sampler,
    linear: vk::Sampler,
}

impl InputSamplers {
    /// Null handles, for a value made step by step (destroying them is a no-op).
    pub fn null() -> InputSamplers {
        InputSamplers {
            nearest: vk::Sampler::null(),
            linear: vk::Sampler::null(),
        }
    }

    pub fn new(device: &Device) -> Result<InputSamplers> {
        let mut made = InputSamplers::null();
        made.nearest = sampler(device, &SamplerDesc::clamped(false))?;
        match sampler(device, &SamplerDesc::clamped(true)) {
            Ok(linear) => made.linear = linear,
            Err(e) => {
                made.destroy(device);
                return Err(e);
            }
        }
        Ok(made)
    }

    /// Points `binding` of `set` at `view` (SHADER_READ_ONLY_OPTIMAL) through the sampler an
    /// input of `kind` is read with.
    pub fn write(
        &self,
        device: &Device,
        (set, binding): (vk::DescriptorSet, u32),
        kind: InputKind,
        view: vk::ImageView,
    ) {
        let sampler = match kind {
            InputKind::Filtered => self.linear,
            InputKind::Texels => self.nearest,
            InputKind::Buffer => panic!("input {binding} is a buffer, not an image"),
        };
        descriptor::write_image(
            device,
            set,
            binding,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::DescriptorImageInfo {
                sampler,
                image_view: view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            },
        );
    }

    pub fn destroy(&self, device: &Device) {
        // SAFETY: the device is idle; no set using them is in flight.
        unsafe {
            device.raw.destroy_sampler(self.nearest, None);
            device.raw.destroy_sampler(self.linear, None);
        }
    }
}

pub struct Fullscreen {
    /// The pass's own set (after the frame's, `FRAME_SET`) and its inputs' bindings in it.
    set_index: u32,
    inputs: Vec<(u32, InputKind)>,
    set_layout: vk::DescriptorSetLayout,
    pub layout: vk::PipelineLayout,
    vertex: vk::ShaderModule,
    fragment: vk::ShaderModule,
    pool: vk::DescriptorPool,
    /// One set of the inputs, or several (a pass that reads a history target binds each frame
    /// parity's images to its own set).
    sets: Vec<vk::DescriptorSet>,
    samplers: InputSamplers,
}

impl Fullscreen {
    /// `fragment` reads its input at (`set_index`, `binding`) and takes `push_constant_bytes` of
    /// push constants (0: none).
    pub fn new(
        device: &Device,
        name: &str,
        frame_layout: vk::DescriptorSetLayout,
        fragment: &Spirv,
        (set_index, binding): (u32, u32),
        push_constant_bytes: u32,
    ) -> Result<Fullscreen> {
        Fullscreen::with_inputs(
            device,
            name,
            frame_layout,
            fragment,
            set_index,
            &[(binding, InputKind::Texels)],
            push_constant_bytes,
        )
    }

    /// A fullscreen shader with several inputs: (binding, kind) in set `set_index`.
    pub fn with_inputs(
        device: &Device,
        name: &str,
        frame_layout: vk::DescriptorSetLayout,
        fragment: &Spirv,
        set_index: u32,
        inputs: &[(u32, InputKind)],
        push_constant_bytes: u32,
    ) -> Result<Fullscreen> {
        Fullscreen::with_sets(
            device,
            name,
            frame_layout,
            fragment,
            set_index,
            inputs,
            push_constant_bytes,
            1,
        )
    }

    /// As [`Fullscreen::with_inputs`], with `set_count` sets of the inputs.
    #[allow(clippy::too_many_arguments)]
    pub fn with_sets(
        device: &Device,
        name: &str,
        frame_layout: vk::DescriptorSetLayout,
        fragment: &Spirv,
        set_index: u32,
        inputs: &[(u32, InputKind)],
        push_constant_bytes: u32,
        set_count: u32,
    ) -> Result<Fullscreen> {
        let bindings: Vec<Binding> = inputs
            .iter()
            .map(|&(binding, kind)| {
                let kind = match kind {
                    InputKind::Buffer => vk::DescriptorType::STORAGE_BUFFER,
                    _ => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                };
                (binding, kind, vk::ShaderStageFlags::FRAGMENT)
            })
            .collect();
        // Made step by step into a value with null handles, so that a failure part-way destroys
        // what was made (destroying a null handle is a no-op).
        let mut made = Fullscreen {
            set_index,
            inputs: inputs.to_vec(),
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            vertex: vk::ShaderModule::null(),
            fragment: vk::ShaderModule::null(),
            pool: vk::DescriptorPool::null(),
            sets: Vec::new(),
            samplers: InputSamplers::null(),
        };
        match made.create(
            device,
            name,
            frame_layout,
            fragment,
            &bindings,
            push_constant_bytes,
            set_count,
        ) {
            Ok(()) => Ok(made),
            Err(e) => {
                made.destroy(device);
                Err(e)
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn create(
        &mut self,
        device: &Device,
        name: &str,
        frame_layout: vk::DescriptorSetLayout,
        fragment: &Spirv,
        bindings: &[Binding],
        push_constant_bytes: u32,
        set_count: u32,
    ) -> Result<()> {
        self.set_layout = descriptor::set_layout(device, name, bindings)?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::FRAGMENT)
            .size(push_constant_bytes)];
        let push: &[vk::PushConstantRange] = match push_constant_bytes {
            0 => &[],
            _ => &push,
        };
        self.layout = pipeline::layout(device, name, &[frame_layout, self.set_layout], push)?;
        // The pool holds every set's descriptors: the bindings once per set.
        let every_set: Vec<Binding> = (0..set_count).flat_map(|_| bindings.to_vec()).collect();
        self.pool = descriptor::pool(device, name, set_count, &every_set)?;
        for _ in 0..set_count {
            let set = descriptor::allocate(device, self.pool, self.set_layout, name)?;
            self.sets.push(set);
        }
        self.vertex = shader::module(device, &shaders::FULLSCREEN_VERT)?;
        self.fragment = shader::module(device, fragment)?;
        self.samplers = InputSamplers::new(device)?;
        Ok(())
    }

    /// A pipeline writing a `format` attachment, the fragment shader specialized with `constants`.
    pub fn pipeline(
        &self,
        device: &Device,
        cache: &PipelineCache,
        name: &str,
        format: vk::Format,
        constants: &Specialization,
    ) -> Result<vk::Pipeline> {
        self.pipeline_formats(device, cache, name, &[format], constants)
    }

    /// A pipeline writing one attachment per format (locations 0, 1, … in order).
    pub fn pipeline_formats(
        &self,
        device: &Device,
        cache: &PipelineCache,
        name: &str,
        formats: &[vk::Format],
        constants: &Specialization,
    ) -> Result<vk::Pipeline> {
        pipeline::fullscreen(
            device,
            cache,
            name,
            self.layout,
            self.vertex,
            self.fragment,
            formats,
            constants,
        )
    }

    /// Points the (first) input at `image`. The set must not be in use (before the first frame,
    /// or with the device idle).
    pub fn bind(&self, device: &Device, image: &Image) {
        self.bind_all(device, &[Bound::View(image.view)]);
    }

    /// Points each input, in order, at what `bound` gives.
    pub fn bind_all(&self, device: &Device, bound: &[Bound]) {
        self.bind_set(device, 0, bound);
    }

    /// Points each input of set `index` at what `bound` gives.
    pub fn bind_set(&self, device: &Device, index: usize, bound: &[Bound]) {
        assert_eq!(bound.len(), self.inputs.len(), "one binding per input");
        for (&(binding, kind), bound) in self.inputs.iter().zip(bound) {
            match (*bound, kind) {
                (Bound::Buffer(buffer), InputKind::Buffer) => descriptor::write_buffer(
                    device,
                    self.sets[index],
                    binding,
                    vk::DescriptorType::STORAGE_BUFFER,
                    buffer.raw,
                ),
                (Bound::View(view), InputKind::Texels | InputKind::Filtered) => {
                    let at = (self.sets[index], binding);
                    self.samplers.write(device, at, kind, view)
                }
                _ => panic!("input {binding} bound to the wrong kind of resource"),
            }
        }
    }

    /// Draws the triangle with `pipeline` into `target` (its view covers `extent`), pushing
    /// `constants` when the layout has a push range.
    pub fn record(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        pipeline: vk::Pipeline,
        target: vk::RenderingAttachmentInfo,
        extent: vk::Extent2D,
        constants: &[u8],
    ) {
        self.record_set(device, cmd, pipeline, 0, &[target], extent, constants);
    }

    /// Draws the triangle with `pipeline` into `targets` (locations 0, 1, …) with set `set`.
    #[allow(clippy::too_many_arguments)]
    pub fn record_set(
        &self,
        device: &Device,
        cmd: vk::CommandBuffer,
        pipeline: vk::Pipeline,
        set: usize,
        targets: &[vk::RenderingAttachmentInfo],
        extent: vk::Extent2D,
        constants: &[u8],
    ) {
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .color_attachments(targets);
        let raw = &device.raw;
        // y down: gl_FragCoord then addresses the input's texels row by row.
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Down);
        // SAFETY: `cmd` is recording inside the rendering; the set and the push range match the
        // layout; the pipeline was made for the attachment's format.
        unsafe {
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
            raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                self.set_index,
                &[self.sets[set]],
                &[],
            );
            if !constants.is_empty() {
                raw.cmd_push_constants(
                    cmd,
                    self.layout,
                    vk::ShaderStageFlags::FRAGMENT,
                    0,
                    constants,
                );
            }
            raw.cmd_draw(cmd, 3, 1, 0, 0);
            raw.cmd_end_rendering(cmd);
        }
    }

    pub fn destroy(self, device: &Device) {
        self.samplers.destroy(device);
        // SAFETY: the device is idle; the pass destroyed its pipelines first.
        unsafe {
            device.raw.destroy_descriptor_pool(self.pool, None);
            device.raw.destroy_shader_module(self.vertex, None);
            device.raw.destroy_shader_module(self.fragment, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}
