//! Depth prepass (`prepass.vert.glsl`, `prepass.frag.glsl`): every draw's depth and view-space
//! shading normal, before anything is shaded, for the passes that need them before the forward
//! pass (SSAO). Present only when such a pass is on.
//!
//! Its vertex shader computes `gl_Position` by the forward vertex shader's expression, both
//! `precise` (no fused or reordered operation), so the forward pass can then test EQUAL against this depth without writing it:
//! each pixel is shaded once, by the surface the prepass kept. Alpha-masked materials cut out
//! here as in the forward pass (alpha-BLEND draws are left out: they write no depth); normal maps
//! bend the normal as there, so `normals` is the same
//! target whichever pass writes it. With MSAA it renders the multisampled depth and normals and
//! resolves them (depth from sample 0, normals by average) for the passes that read them.
//!
//! The pipeline layout is the forward pass's shape with an empty set in the middle: the frame's
//! set, nothing at `FORWARD_SET_PASS` (the prepass reads no light or shadow), the material set
//! at `FORWARD_SET_MATERIAL` made from the same bindings, and the same push constants.

use std::collections::HashMap;

use ash::vk;

use crate::error::Result;
use crate::gpu_scene::GpuScene;
use crate::gpu_types::{binding, spec, DrawConstants, MATERIAL_BLEND, MATERIAL_DOUBLE_SIDED};
use crate::graph::Use;
use crate::passes::forward::{
    draw_records, material_bindings, material_set, record_draw, vertex_attributes, vertex_binding,
    DrawRecord, Fallbacks, Output,
};
use crate::passes::{FrameInputs, Pass, Recording};
use crate::scene::Scene;
use crate::shaders;
use crate::vk::descriptor;
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

/// What the prepass writes.
#[derive(Clone, Copy, Debug)]
pub struct PrepassTargets {
    pub depth: Output,
    pub normals: Output,
    pub samples: vk::SampleCountFlags,
}

pub struct PrepassPass {
    targets: PrepassTargets,
    empty_set_layout: vk::DescriptorSetLayout,
    material_set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    vertex: vk::ShaderModule,
    fragment: vk::ShaderModule,
    /// One pipeline per material variant of the scene, made at creation.
    pipelines: HashMap<u32, vk::Pipeline>,
    pool: vk::DescriptorPool,
    draws: Vec<DrawRecord>,
    /// Front to back along this frame's view: the depth test rejects the most.
    order: Vec<usize>,
    fallbacks: Option<Fallbacks>,
}

impl PrepassPass {
    /// Created with its depth and normals formats (those of the targets).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        scene: &Scene,
        gpu: &GpuScene,
        frame_layout: vk::DescriptorSetLayout,
        targets: PrepassTargets,
        depth_format: vk::Format,
        normals_format: vk::Format,
    ) -> Result<PrepassPass> {
        // Null handles first: whatever a failing step leaves, `destroy` frees (a null handle is
        // ignored by every vkDestroy*).
        let mut pass = PrepassPass {
            targets,
            empty_set_layout: vk::DescriptorSetLayout::null(),
            material_set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            vertex: vk::ShaderModule::null(),
            fragment: vk::ShaderModule::null(),
            pipelines: HashMap::new(),
            pool: vk::DescriptorPool::null(),
            draws: Vec::new(),
            order: Vec::new(),
            fallbacks: None,
        };
        let formats = (depth_format, normals_format);
        match pass.create(device, cache, scene, gpu, frame_layout, formats) {
            Ok(()) => Ok(pass),
            Err(e) => {
                Box::new(pass).destroy(device);
                Err(e)
            }
        }
    }

    /// Layouts, modules, the material sets, the draws and one pipeline per material variant.
    fn create(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        scene: &Scene,
        gpu: &GpuScene,
        frame_layout: vk::DescriptorSetLayout,
        formats: (vk::Format, vk::Format),
    ) -> Result<()> {
        let pass = self;
        pass.empty_set_layout = descriptor::set_layout(device, "prepass.empty", &[])?;
        pass.material_set_layout =
            descriptor::set_layout(device, "prepass.material", &material_bindings())?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
            .size(std::mem::size_of::<DrawConstants>() as u32)];
        pass.layout = pipeline::layout(
            device,
            "prepass",
            &[
                frame_layout,
                pass.empty_set_layout,
                pass.material_set_layout,
            ],
            &push,
        )?;
        pass.vertex = shader::module(device, &shaders::PREPASS_VERT)?;
        pass.fragment = shader::module(device, &shaders::PREPASS_FRAG)?;
        let material_count = scene.materials.len() as u32;
        let pool_bindings: Vec<_> = (0..material_count)
            .flat_map(|_| material_bindings().map(|b| (b, 1)))
            .collect();
        pass.pool =
            descriptor::pool_counted(device, "prepass", material_count.max(1), &pool_bindings)?;
        let fallbacks = pass.fallbacks.insert(Fallbacks::new(device)?);
        let sets = (0..scene.materials.len())
            .map(|m| {
                material_set(
                    device,
                    pass.pool,
                    pass.material_set_layout,
                    scene,
                    gpu,
                    fallbacks,
                    m,
                )
            })
            .collect::<Result<Vec<_>>>()?;
        pass.draws = draw_records(scene, &sets);
        for index in 0..pass.draws.len() {
            let material = pass.draws[index].material;
            if material & MATERIAL_BLEND == 0 && !pass.pipelines.contains_key(&material) {
                let pipeline = pass.pipeline(device, cache, material, formats)?;
                pass.pipelines.insert(material, pipeline);
            }
        }
        Ok(())
    }

    fn pipeline(
        &self,
        device: &Device,
        cache: &PipelineCache,
        material: u32,
        (depth_format, normals_format): (vk::Format, vk::Format),
    ) -> Result<vk::Pipeline> {
        let constants = Specialization::new().with(spec::FORWARD_SPEC_MATERIAL, material);
        let vertex_bindings = [vertex_binding()];
        let cull_mode = match material & MATERIAL_DOUBLE_SIDED {
            0 => vk::CullModeFlags::BACK,
            _ => vk::CullModeFlags::NONE,
        };
        pipeline::graphics(
            device,
            cache,
            &GraphicsDesc {
                name: &format!("prepass[material {material:#x}]"),
                layout: self.layout,
                vertex: self.vertex,
                fragment: Some(self.fragment),
                vertex_bindings: &vertex_bindings,
                vertex_attributes: &vertex_attributes(),
                cull_mode,
                color_formats: &[normals_format],
                depth_format: Some(depth_format),
                depth_compare: pipeline::REVERSED_Z_COMPARE,
                depth_write: true,
                depth_bias: false,
                blend: false,
                blend_also: None,
                samples: self.targets.samples,
                specialization: Some(&constants),
            },
        )
    }
}

impl Pass for PrepassPass {
    fn name(&self) -> &str {
        "prepass"
    }

    fn uses(&self) -> Vec<Use> {
        let (depth, normals) = (self.targets.depth, self.targets.normals);
        let mut uses = Vec::new();
        match normals.resolve {
            Some(resolve) => {
                uses.push(Use::write(normals.render, Access::MultisampleColorWrite));
                uses.push(Use::write(resolve, Access::ColorAttachmentWrite));
            }
            None => uses.push(Use::write(normals.render, Access::ColorAttachmentWrite)),
        }
        match depth.resolve {
            Some(resolve) => {
                uses.push(Use::write(depth.render, Access::MultisampleDepthReadWrite));
                uses.push(Use::write(resolve, Access::DepthResolveWrite));
            }
            None => uses.push(Use::write(depth.render, Access::DepthAttachmentReadWrite)),
        }
        uses
    }

    fn prepare(
        &mut self,
        _device: &Device,
        _cache: &PipelineCache,
        inputs: &FrameInputs,
    ) -> Result<()> {
        let view = inputs.view.view_from_world;
        let transforms = inputs.transforms;
        let depth = |i: usize| {
            let world = transforms[i].transform_point3(self.draws[i].center);
            -view.transform_point3(world).z
        };
        // Blended draws are not in the prepass: they neither occlude nor receive AO.
        let mut order: Vec<usize> = (0..self.draws.len())
            .filter(|&i| self.draws[i].material & MATERIAL_BLEND == 0)
            .collect();
        order.sort_by(|&a, &b| depth(a).total_cmp(&depth(b)));
        self.order = order;
        Ok(())
    }

    fn record(&self, r: &Recording) {
        let (device, cmd) = (r.device, r.cmd);
        let (depth, normals) = (self.targets.depth, self.targets.normals);
        let colour = [normals.colour_attachment(r)];
        let depth_info = depth.depth_attachment(r);
        let extent = r.graph.image(depth.render).extent;
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .color_attachments(&colour)
            .depth_attachment(&depth_info);
        let raw = &device.raw;
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Up);
        r.scene.bind_geometry(device, cmd);
        // SAFETY: `cmd` is recording; set FRAME_SET of the layout is the frame's.
        unsafe {
            raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                binding::FRAME_SET,
                &[r.frame_set],
                &[],
            )
        };
        let mut bound = None;
        for &index in &self.order {
            let draw = &self.draws[index];
            if bound != Some(draw.material) {
                // SAFETY: made at creation for this material variant, with this layout.
                unsafe {
                    raw.cmd_bind_pipeline(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        self.pipelines[&draw.material],
                    )
                };
                bound = Some(draw.material);
            }
            record_draw(r, self.layout, draw, index);
        }
        // SAFETY: inside the rendering begun above.
        unsafe { raw.cmd_end_rendering(cmd) };
    }

    fn destroy(self: Box<Self>, device: &Device) {
        let pass = *self;
        if let Some(fallbacks) = pass.fallbacks {
            fallbacks.destroy(device);
        }
        // SAFETY: the device is idle; the sets are freed with their pool.
        unsafe {
            for pipeline in pass.pipelines.into_values() {
                device.raw.destroy_pipeline(pipeline, None);
            }
            device.raw.destroy_descriptor_pool(pass.pool, None);
            device.raw.destroy_shader_module(pass.vertex, None);
            device.raw.destroy_shader_module(pass.fragment, None);
            device.raw.destroy_pipeline_layout(pass.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(pass.material_set_layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(pass.empty_set_layout, None);
        }
    }
}
