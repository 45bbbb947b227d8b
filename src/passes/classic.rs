//! Classic baseline (`bench --baseline classic`): the frame of the textbook shadow-mapping
//! example, timed beside avance's own, so that the shadow and forward passes are stated as
//! multiples of what the same work costs without avance's features (`classic_multiple`).
//!
//! - **classic_shadow** (`classic_shadow.vert.glsl`, no fragment stage): the opaque draws into
//!   its own D16 map of the frame's `--shadow-size`, with the textbook constant + slope depth bias
//!   and no normal offset, in the key light's fitted frustum (the same as avance's `shadow`).
//!   Both faces are drawn, as in the examples, so open meshes cast.
//! - **classic** (`classic.vert.glsl` + `classic.frag.glsl`): the opaque draws with Lambert from
//!   the key light times the base colour (its texture where it has one) plus the forward pass's
//!   constant ambient, and one comparison of that map or the frame's `--pcf` footprint, into its
//!   own HDR colour and depth targets of the frame's formats. Back faces are culled where the
//!   material is single-sided, as avance's forward pass does, so both passes draw the same
//!   triangles.
//!
//! Nothing else: no specular, no other light, no emission, no normal offset, no extra output.
//! Single-sample only (`--msaa` is refused with it): the yardstick is the one-sample frame.

use std::collections::HashMap;

use ash::vk;
use glam::Vec3;
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result};
use crate::gpu_scene::GpuScene;
use crate::gpu_types::{binding, spec, ClassicDrawConstants, ClassicUniforms, ShadowDrawConstants};
use crate::graph::{Clear, Graph, TargetDesc, TargetId, TargetSize, Use};
use crate::passes::forward::{
    material_bindings, material_set, shadow_sampler, vertex_attributes, vertex_binding, Fallbacks,
    AMBIENT_RADIANCE,
};
use crate::passes::shadow::{DepthBias, ShadowFilter};
use crate::passes::{FrameInputs, Pass, Recording};
use crate::scene::{LightKind, Scene};
use crate::shaders;
use crate::vk::buffer::{as_bytes, Buffer};
use crate::vk::descriptor::{self, Binding};
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

/// The examples' shadow-map format: 16-bit unorm depth.
pub const CLASSIC_SHADOW_FORMAT: vk::Format = vk::Format::D16_UNORM;
/// The textbook bias (Sascha Willems' Vulkan `shadowmapping` example: depthBiasConstant 1.25,
/// depthBiasSlope 1.75), in D16 units and multiples of the depth slope (Vulkan §28.10.4).
pub const CLASSIC_SHADOW_BIAS: DepthBias = DepthBias {
    constant: 1.25,
    slope: 1.75,
};
/// Standard depth clears to the far plane, 1.
const CLASSIC_SHADOW_CLEAR: f32 = 1.0;

/// The classic passes' own targets: their map, colour and depth (declared with the frame's).
#[derive(Clone, Copy, Debug)]
pub struct Targets {
    pub shadow_map: TargetId,
    pub hdr: TargetId,
    pub depth: TargetId,
}

/// The baseline's targets, `size`² for the map; `hdr` and `depth` in the frame's formats.
pub fn declare(
    table: &mut crate::graph::TargetTable,
    size: u32,
    hdr_format: vk::Format,
    depth_format: vk::Format,
    background: Clear,
    depth_clear: Clear,
) -> Targets {
    let extent = vk::Extent2D {
        width: size.max(1),
        height: size.max(1),
    };
    Targets {
        shadow_map: table.add(
            TargetDesc::new("classic_shadow_map", CLASSIC_SHADOW_FORMAT)
                .size(TargetSize::Fixed(extent))
                .clear(Clear::Depth(CLASSIC_SHADOW_CLEAR)),
        ),
        hdr: table.add(TargetDesc::new("classic_hdr", hdr_format).clear(background)),
        depth: table.add(TargetDesc::new("classic_depth", depth_format).clear(depth_clear)),
    }
}

/// The draws the examples draw: every draw whose material is neither blended nor cut out.
fn opaque_draws(scene: &Scene) -> Vec<usize> {
    (0..scene.draws.len())
        .filter(|&i| {
            let material = &scene.materials[scene.draws[i].material];
            !material.blend && material.alpha_cutoff.is_none()
        })
        .collect()
}

/// The key light the classic pass shades with: the scene's first light, which must be
/// directional (the examples have one sun).
fn key_light(scene: &Scene) -> Result<(Vec3, Vec3)> {
    match scene.lights.first() {
        Some(light) if light.kind == LightKind::Directional => Ok((
            -light.direction.normalize_or(Vec3::NEG_Y),
            light.color * light.intensity,
        )),
        _ => Err(Error::InvalidArgument(format!(
            "--baseline classic shades with the key directional light (the scene's first light); \
             {} has none",
            scene.path.display()
        ))),
    }
}

/// `classic_shadow`: the opaque draws' depth from the key light into `classic_shadow_map`.
pub struct ClassicShadowPass {
    /// Which caster of the frame's list is the key light (its frustum is this pass's).
    caster: usize,
    map: TargetId,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    draws: Vec<usize>,
}

impl ClassicShadowPass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        caster: usize,
        map: TargetId,
        scene: &Scene,
    ) -> Result<ClassicShadowPass> {
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX)
            .size(std::mem::size_of::<ShadowDrawConstants>() as u32)];
        let layout = pipeline::layout(device, "classic_shadow", &[], &push)?;
        let vertex = match shader::module(device, &shaders::CLASSIC_SHADOW_VERT) {
            Ok(vertex) => vertex,
            Err(e) => {
                // SAFETY: nothing uses the layout yet.
                unsafe { device.raw.destroy_pipeline_layout(layout, None) };
                return Err(e);
            }
        };
        let bindings = [vertex_binding()];
        let attributes = [vertex_attributes()[0]];
        let created = pipeline::graphics(
            device,
            cache,
            &GraphicsDesc {
                name: "classic_shadow",
                layout,
                vertex,
                fragment: None,
                vertex_bindings: &bindings,
                vertex_attributes: &attributes,
                cull_mode: vk::CullModeFlags::NONE,
                color_formats: &[],
                depth_format: Some(CLASSIC_SHADOW_FORMAT),
                depth_compare: vk::CompareOp::LESS,
                depth_write: true,
                depth_bias: true,
                blend: false,
                blend_also: None,
                samples: vk::SampleCountFlags::TYPE_1,
                specialization: None,
            },
        );
        // SAFETY: the module is not needed once the pipeline exists (or failed).
        unsafe { device.raw.destroy_shader_module(vertex, None) };
        match created {
            Ok(pipeline) => Ok(ClassicShadowPass {
                caster,
                map,
                layout,
                pipeline,
                draws: opaque_draws(scene),
            }),
            Err(e) => {
                // SAFETY: nothing uses the layout.
                unsafe { device.raw.destroy_pipeline_layout(layout, None) };
                Err(e)
            }
        }
    }
}

impl Pass for ClassicShadowPass {
    fn name(&self) -> &str {
        "classic_shadow"
    }

    fn uses(&self) -> Vec<Use> {
        vec![Use::write(self.map, Access::DepthAttachmentReadWrite)]
    }

    fn record(&self, r: &Recording) {
        let (device, cmd, raw) = (r.device, r.cmd, &r.device.raw);
        let light_clip_from_world = r.inputs.casters[self.caster].light_clip_from_world;
        let depth = r.attachment(self.map);
        let extent = r.graph.image(self.map).extent;
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .depth_attachment(&depth);
        // y down, as avance's shadow pass: v = clip y · ½ + ½ grows with the row.
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Down);
        let bias = CLASSIC_SHADOW_BIAS;
        // SAFETY: `cmd` is recording inside the rendering; the pipeline enables dynamic bias.
        unsafe {
            raw.cmd_set_depth_bias(cmd, bias.constant, 0.0, bias.slope);
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
        }
        r.scene.bind_geometry(device, cmd);
        for &index in &self.draws {
            let constants = ShadowDrawConstants {
                light_clip_from_object: (light_clip_from_world * r.inputs.transforms[index])
                    .to_cols_array_2d(),
                ..ShadowDrawConstants::default()
            };
            // SAFETY: the push range matches the layout's.
            unsafe {
                raw.cmd_push_constants(
                    cmd,
                    self.layout,
                    vk::ShaderStageFlags::VERTEX,
                    0,
                    as_bytes(std::slice::from_ref(&constants)),
                )
            };
            r.scene.draws[index].record(device, cmd);
        }
        // SAFETY: inside the rendering begun above.
        unsafe { raw.cmd_end_rendering(cmd) };
    }

    fn destroy(self: Box<Self>, device: &Device) {
        // SAFETY: the device is idle.
        unsafe {
            device.raw.destroy_pipeline(self.pipeline, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
        }
    }
}

/// What one classic pipeline is specialized for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Variant {
    filter: u32,
    textured: bool,
    double_sided: bool,
}

/// One classic draw: its scene index, material set and constants.
struct ClassicDraw {
    index: usize,
    set: vk::DescriptorSet,
    textured: bool,
    double_sided: bool,
    base_color_factor: [f32; 4],
}

/// `classic`: Lambert + ambient with the classic map's visibility into `classic_hdr`.
pub struct ClassicPass {
    targets: Targets,
    /// The key light's caster index, None when it casts nothing (`--shadows off`).
    caster: Option<usize>,
    to_light: Vec3,
    radiance: Vec3,
    shadow_texel: f32,
    pass_set_layout: vk::DescriptorSetLayout,
    material_set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    vertex: vk::ShaderModule,
    fragment: vk::ShaderModule,
    hdr_format: vk::Format,
    depth_format: vk::Format,
    pipelines: HashMap<Variant, vk::Pipeline>,
    /// This frame's shadow filter (FrameParams' `--pcf`), chosen in `prepare`, and the filter
    /// whose pipelines `prepare` last made sure of.
    filter: u32,
    prepared: Option<u32>,
    pool: vk::DescriptorPool,
    /// Per frame slot: its uniform buffer and pass set.
    slots: Vec<(Buffer, vk::DescriptorSet)>,
    draws: Vec<ClassicDraw>,
    fallbacks: Option<Fallbacks>,
    shadow_sampler: vk::Sampler,
}

fn pass_bindings() -> [Binding; 2] {
    let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
    [
        (
            binding::CLASSIC_BINDING_UNIFORMS,
            vk::DescriptorType::UNIFORM_BUFFER,
            stages,
        ),
        (
            binding::CLASSIC_BINDING_SHADOW_MAP,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            vk::ShaderStageFlags::FRAGMENT,
        ),
    ]
}

/// The pool's descriptors: one pass set per frame slot, one material set per material.
fn pool_sizes(frames: usize, materials: u32) -> Vec<(Binding, u32)> {
    let mut pool_bindings: Vec<(Binding, u32)> = Vec::new();
    for _ in 0..frames {
        pool_bindings.extend(pass_bindings().map(|b| (b, 1)));
    }
    for _ in 0..materials {
        pool_bindings.extend(material_bindings().map(|b| (b, 1)));
    }
    pool_bindings
}

/// Frame slot `slot`'s uniform buffer and its pass set, pointed at it.
fn slot_resources(
    device: &Device,
    pool: vk::DescriptorPool,
    layout: vk::DescriptorSetLayout,
    slot: usize,
) -> Result<(Buffer, vk::DescriptorSet)> {
    let name = format!("classic[{slot}]");
    let uniforms = Buffer::new(
        device,
        &format!("{name}.uniforms"),
        std::mem::size_of::<ClassicUniforms>() as u64,
        vk::BufferUsageFlags::UNIFORM_BUFFER,
        MemoryLocation::CpuToGpu,
    )?;
    let set = descriptor::allocate(device, pool, layout, &name);
    let set = match set {
        Ok(set) => set,
        Err(e) => {
            uniforms.destroy(device);
            return Err(e);
        }
    };
    descriptor::write_buffer(
        device,
        set,
        binding::CLASSIC_BINDING_UNIFORMS,
        vk::DescriptorType::UNIFORM_BUFFER,
        uniforms.raw,
    );
    Ok((uniforms, set))
}

/// The opaque draws with their material sets (`material_sets[m]` for material m).
fn classic_draws(scene: &Scene, material_sets: &[vk::DescriptorSet]) -> Vec<ClassicDraw> {
    opaque_draws(scene)
        .into_iter()
        .map(|index| {
            let m = scene.draws[index].material;
            let material = &scene.materials[m];
            ClassicDraw {
                index,
                set: material_sets[m],
                textured: material.base_color_texture.is_some(),
                double_sided: material.double_sided,
                base_color_factor: material.base_color_factor.to_array(),
            }
        })
        .collect()
}

/// What [`ClassicPass::new`] draws with.
pub struct ClassicDesc {
    pub frames_in_flight: usize,
    pub targets: Targets,
    /// The key light's index in the frame's casters (None: it casts no shadow).
    pub caster: Option<usize>,
    pub shadow_size: u32,
    pub hdr_format: vk::Format,
    pub depth_format: vk::Format,
}

impl ClassicPass {
    pub fn new(
        device: &Device,
        scene: &Scene,
        gpu: &GpuScene,
        frame_layout: vk::DescriptorSetLayout,
        desc: &ClassicDesc,
    ) -> Result<ClassicPass> {
        let (to_light, radiance) = key_light(scene)?;
        // Null handles first: whatever a failing step leaves, `destroy` frees.
        let mut pass = ClassicPass {
            targets: desc.targets,
            caster: desc.caster,
            to_light,
            radiance,
            shadow_texel: 1.0 / desc.shadow_size.max(1) as f32,
            pass_set_layout: vk::DescriptorSetLayout::null(),
            material_set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            vertex: vk::ShaderModule::null(),
            fragment: vk::ShaderModule::null(),
            hdr_format: desc.hdr_format,
            depth_format: desc.depth_format,
            pipelines: HashMap::new(),
            filter: ShadowFilter::None.gpu_code(),
            prepared: None,
            pool: vk::DescriptorPool::null(),
            slots: Vec::new(),
            draws: Vec::new(),
            fallbacks: None,
            shadow_sampler: vk::Sampler::null(),
        };
        match pass.create(device, scene, gpu, frame_layout, desc.frames_in_flight) {
            Ok(()) => Ok(pass),
            Err(e) => {
                Box::new(pass).destroy(device);
                Err(e)
            }
        }
    }

    fn create(
        &mut self,
        device: &Device,
        scene: &Scene,
        gpu: &GpuScene,
        frame_layout: vk::DescriptorSetLayout,
        frames: usize,
    ) -> Result<()> {
        self.pass_set_layout = descriptor::set_layout(device, "classic.pass", &pass_bindings())?;
        self.material_set_layout =
            descriptor::set_layout(device, "classic.material", &material_bindings())?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
            .size(std::mem::size_of::<ClassicDrawConstants>() as u32)];
        let sets = [frame_layout, self.pass_set_layout, self.material_set_layout];
        self.layout = pipeline::layout(device, "classic", &sets, &push)?;
        self.vertex = shader::module(device, &shaders::CLASSIC_VERT)?;
        self.fragment = shader::module(device, &shaders::CLASSIC_FRAG)?;
        let materials = scene.materials.len() as u32;
        self.pool = descriptor::pool_counted(
            device,
            "classic",
            materials + frames as u32,
            &pool_sizes(frames, materials),
        )?;
        let fallbacks = self.fallbacks.insert(Fallbacks::new(device)?);
        self.shadow_sampler = shadow_sampler(device)?;
        for slot in 0..frames {
            let resources = slot_resources(device, self.pool, self.pass_set_layout, slot)?;
            self.slots.push(resources);
        }
        let layout = self.material_set_layout;
        let material_sets = (0..scene.materials.len())
            .map(|m| material_set(device, self.pool, layout, scene, gpu, fallbacks, m))
            .collect::<Result<Vec<_>>>()?;
        self.draws = classic_draws(scene, &material_sets);
        Ok(())
    }

    /// The pipeline of `variant`, created on first use.
    fn pipeline(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        variant: Variant,
    ) -> Result<vk::Pipeline> {
        if let Some(&pipeline) = self.pipelines.get(&variant) {
            return Ok(pipeline);
        }
        let constants = Specialization::new()
            .with(spec::CLASSIC_SPEC_SHADOW_FILTER, variant.filter)
            .with(spec::CLASSIC_SPEC_TEXTURE, u32::from(variant.textured))
            .with(spec::CLASSIC_SPEC_SHADOW, u32::from(self.caster.is_some()));
        let bindings = [vertex_binding()];
        let attributes = &vertex_attributes()[..3];
        let name = format!("classic[{variant:?}]");
        let pipeline = pipeline::graphics(
            device,
            cache,
            &GraphicsDesc {
                name: &name,
                layout: self.layout,
                vertex: self.vertex,
                fragment: Some(self.fragment),
                vertex_bindings: &bindings,
                vertex_attributes: attributes,
                cull_mode: match variant.double_sided {
                    true => vk::CullModeFlags::NONE,
                    false => vk::CullModeFlags::BACK,
                },
                color_formats: &[self.hdr_format],
                depth_format: Some(self.depth_format),
                depth_compare: pipeline::REVERSED_Z_COMPARE,
                depth_write: true,
                depth_bias: false,
                blend: false,
                blend_also: None,
                samples: vk::SampleCountFlags::TYPE_1,
                specialization: Some(&constants),
            },
        )?;
        self.pipelines.insert(variant, pipeline);
        Ok(pipeline)
    }

    fn variant(&self, draw: &ClassicDraw) -> Variant {
        Variant {
            filter: self.filter,
            textured: draw.textured,
            double_sided: draw.double_sided,
        }
    }

    /// Every draw, binding a pipeline where its variant differs from the one before: its
    /// material set, its constants with this frame's transform, the draw call.
    fn record_draws(&self, r: &Recording) {
        let (device, cmd, raw) = (r.device, r.cmd, &r.device.raw);
        let mut bound = None;
        for draw in &self.draws {
            let variant = self.variant(draw);
            if bound != Some(variant) {
                // SAFETY: created in `prepare` for this frame's filter, with this layout.
                unsafe {
                    raw.cmd_bind_pipeline(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        self.pipelines[&variant],
                    )
                };
                bound = Some(variant);
            }
            let constants = ClassicDrawConstants {
                world_from_object: r.inputs.transforms[draw.index].to_cols_array_2d(),
                base_color_factor: draw.base_color_factor,
            };
            // SAFETY: the set matches FORWARD_SET_MATERIAL of the layout; the push range is the
            // layout's.
            unsafe {
                raw.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.layout,
                    binding::FORWARD_SET_MATERIAL,
                    &[draw.set],
                    &[],
                );
                raw.cmd_push_constants(
                    cmd,
                    self.layout,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    as_bytes(std::slice::from_ref(&constants)),
                );
            }
            r.scene.draws[draw.index].record(device, cmd);
        }
    }
}

impl Pass for ClassicPass {
    fn name(&self) -> &str {
        "classic"
    }

    fn uses(&self) -> Vec<Use> {
        let mut uses = Vec::new();
        if self.caster.is_some() {
            uses.push(Use::read(
                self.targets.shadow_map,
                Access::FragmentSampledRead,
            ));
        }
        uses.push(Use::write(self.targets.hdr, Access::ColorAttachmentWrite));
        uses.push(Use::write(
            self.targets.depth,
            Access::DepthAttachmentReadWrite,
        ));
        uses
    }

    fn bind(&mut self, device: &Device, graph: &Graph) {
        // Without a caster the shader never reads it, but the descriptor must be valid.
        let view = match (self.caster, &self.fallbacks) {
            (Some(_), _) => graph.image(self.targets.shadow_map).view,
            (None, Some(fallbacks)) => fallbacks.shadow_view(),
            (None, None) => return,
        };
        let info = vk::DescriptorImageInfo {
            sampler: self.shadow_sampler,
            image_view: view,
            image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        };
        for &(_, set) in &self.slots {
            descriptor::write_image(
                device,
                set,
                binding::CLASSIC_BINDING_SHADOW_MAP,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                info,
            );
        }
    }

    fn prepare(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        inputs: &FrameInputs,
    ) -> Result<()> {
        let shadow_from_world = self.caster.map_or(glam::Mat4::IDENTITY, |c| {
            inputs.casters[c].light_clip_from_world
        });
        let uniforms = ClassicUniforms {
            shadow_from_world: shadow_from_world.to_cols_array_2d(),
            to_light: self.to_light.extend(0.0).to_array(),
            radiance: self.radiance.extend(0.0).to_array(),
            ambient: AMBIENT_RADIANCE.extend(0.0).to_array(),
            shadow_texel: self.shadow_texel,
            ..ClassicUniforms::default()
        };
        self.slots[inputs.slot]
            .0
            .write(0, as_bytes(std::slice::from_ref(&uniforms)));
        // A new filter needs its variants (created once each, then kept).
        let filter = inputs.params.shadows.filter.gpu_code();
        if self.prepared != Some(filter) {
            self.filter = filter;
            for i in 0..self.draws.len() {
                let variant = self.variant(&self.draws[i]);
                self.pipeline(device, cache, variant)?;
            }
            self.prepared = Some(filter);
        }
        Ok(())
    }

    fn record(&self, r: &Recording) {
        let (device, cmd, raw) = (r.device, r.cmd, &r.device.raw);
        let colour = [r.attachment(self.targets.hdr)];
        let depth = r.attachment(self.targets.depth);
        let extent = r.graph.image(self.targets.hdr).extent;
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .color_attachments(&colour)
            .depth_attachment(&depth);
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Up);
        r.scene.bind_geometry(device, cmd);
        let sets = [r.frame_set, self.slots[r.inputs.slot].1];
        // SAFETY: `cmd` is recording; the sets match the layout's first two set layouts.
        unsafe {
            raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                binding::FRAME_SET,
                &sets,
                &[],
            )
        };
        self.record_draws(r);
        // SAFETY: inside the rendering begun above.
        unsafe { raw.cmd_end_rendering(cmd) };
    }

    fn destroy(self: Box<Self>, device: &Device) {
        let pass = *self;
        if let Some(fallbacks) = pass.fallbacks {
            fallbacks.destroy(device);
        }
        for (uniforms, _) in pass.slots {
            uniforms.destroy(device);
        }
        // SAFETY: the device is idle; sets are freed with their pool; null handles (a failed
        // creation) are ignored by the destroy calls.
        unsafe {
            device.raw.destroy_sampler(pass.shadow_sampler, None);
            device.raw.destroy_descriptor_pool(pass.pool, None);
            for pipeline in pass.pipelines.into_values() {
                device.raw.destroy_pipeline(pipeline, None);
            }
            device.raw.destroy_shader_module(pass.vertex, None);
            device.raw.destroy_shader_module(pass.fragment, None);
            device.raw.destroy_pipeline_layout(pass.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(pass.material_set_layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(pass.pass_set_layout, None);
        }
    }
}
