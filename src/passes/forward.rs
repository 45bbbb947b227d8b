//! Forward pass (`forward.vert.glsl`, `forward.frag.glsl`): every draw of the scene into the HDR
//! colour target (RGBA16F) with a reversed-Z D32 depth buffer, plus the outputs that later passes
//! or the host read (view-space normals, screen-space velocity, the shadow analysis), each only
//! when something reads it.
//!
//! **Pipelines hold only what they use.** The scene's lights and casters, the outputs and the
//! debug view are specialization constants of every pipeline; each material combination of the
//! scene (base colour texture, emissive texture, normal map, alpha mask, double-sided) is a
//! variant; and this frame's toon mode, shadow filter, receiver-plane and normal-offset choices
//! select a variant that is created on first use and kept. A material without a normal map pays nothing for
//! tangent frames, a frame without receiver-plane bias takes no Jacobian inverse.
//!
//! **MSAA** (when the targets are multisampled): the draws write multisampled attachments that
//! the rendering resolves at its end into single-sample targets: colour by average (or not at
//! all, for a later weighted resolve pass), normals and velocity by average, depth from sample 0.
//! Nothing after the resolve knows MSAA exists.

use std::collections::HashMap;

use ash::vk;
use glam::{Mat4, Vec3};
use gpu_allocator::MemoryLocation;

use crate::error::{Result, VkResultExt};
use crate::gpu_scene::{sampler, GpuScene};
use crate::gpu_types::{
    binding, spec, DrawConstants, ForwardUniforms, ShadowCaster, Vertex, AO_FULL, AO_HALF, AO_OFF,
    DEBUG_VIEW_NONE, DEBUG_VIEW_SHADOW_MASK, MATERIAL_ALPHA_MASK, MATERIAL_BASE_COLOR_TEXTURE,
    MATERIAL_BLEND, MATERIAL_DOUBLE_SIDED, MATERIAL_EMISSIVE_TEXTURE, MATERIAL_NORMAL_TEXTURE,
    MAX_LIGHTS, MAX_SHADOW_CASTERS, OUTPUT_ANALYSIS, OUTPUT_NORMALS, OUTPUT_VELOCITY, TOON_COURSE,
    TOON_OFF,
};
use crate::graph::{Graph, TargetId, Use};
use crate::passes::{FrameInputs, Pass, Recording};
use crate::scene::{LightKind, Material, SamplerDesc, Scene, Wrap};
use crate::shaders;
use crate::vk::buffer::{as_bytes, Buffer};
use crate::vk::commands::Uploader;
use crate::vk::descriptor::{self, Binding};
use crate::vk::image::{Image, ImageDesc};
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

pub const HDR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// View-space normals as n · ½ + ½: 10 bits a component (≈ 0.1° steps), 4 bytes a pixel, and a
/// linear encoding, so an MSAA average resolve gives the samples' mean normal.
pub const NORMALS_FORMAT: vk::Format = vk::Format::A2B10G10R10_UNORM_PACK32;
/// Velocity in pixels: half floats keep 1/1024 px near 0 and ~0.5 px at 1000 px of motion.
pub const VELOCITY_FORMAT: vk::Format = vk::Format::R16G16_SFLOAT;
/// Analysis outputs (world position; normal + shadow visibility): full f32 for exact positions.
pub const ANALYSIS_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// Radiance where nothing is drawn: a dim blue, linear. Tests check background pixels hold it.
pub const BACKGROUND_RADIANCE: [f32; 4] = [0.02, 0.03, 0.05, 1.0];
/// Reversed-Z clears depth to the far plane, which is 0.
pub const DEPTH_CLEAR: f32 = 0.0;
/// Constant ambient radiance × base colour, so faces turned from every light are not pure black.
pub const AMBIENT_RADIANCE: Vec3 = Vec3::new(0.03, 0.03, 0.035);

/// Toon shading (`--toon`): off, the course's shader, or N equal bands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Toon {
    Off,
    Course,
    Bands(u32),
}

impl std::str::FromStr for Toon {
    type Err = String;
    fn from_str(text: &str) -> std::result::Result<Toon, String> {
        match text {
            "off" | "0" => Ok(Toon::Off),
            "course" => Ok(Toon::Course),
            n => match n.parse::<u32>() {
                Ok(bands) if (2..=256).contains(&bands) => Ok(Toon::Bands(bands)),
                _ => Err(format!(
                    "--toon takes 'off', 'course' or a band count from 2 to 256, not '{text}'"
                )),
            },
        }
    }
}

impl Toon {
    fn gpu_code(self) -> i32 {
        match self {
            Toon::Off => TOON_OFF,
            Toon::Course => TOON_COURSE,
            Toon::Bands(n) => n as i32,
        }
    }
}

/// One output of the pass: the attachment the draws write and, when it is multisampled and
/// something reads it, the single-sample target the rendering resolves it into.
#[derive(Clone, Copy, Debug)]
pub struct Output {
    pub render: TargetId,
    pub resolve: Option<TargetId>,
}

impl Output {
    pub fn single(target: TargetId) -> Output {
        Output {
            render: target,
            resolve: None,
        }
    }

    /// The colour attachment of this output in `r`, resolved by average into its resolve target.
    pub(crate) fn colour_attachment(&self, r: &Recording) -> vk::RenderingAttachmentInfo<'static> {
        self.attachment(
            r,
            vk::ResolveModeFlags::AVERAGE,
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        )
    }

    /// The depth attachment of this output in `r`, resolved from sample 0.
    pub(crate) fn depth_attachment(&self, r: &Recording) -> vk::RenderingAttachmentInfo<'static> {
        self.attachment(
            r,
            vk::ResolveModeFlags::SAMPLE_ZERO,
            vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
        )
    }

    fn attachment(
        &self,
        r: &Recording,
        mode: vk::ResolveModeFlags,
        layout: vk::ImageLayout,
    ) -> vk::RenderingAttachmentInfo<'static> {
        let info = r.attachment(self.render);
        match self.resolve {
            Some(target) => info
                .resolve_mode(mode)
                .resolve_image_view(r.graph.image(target).view)
                .resolve_image_layout(layout),
            None => info,
        }
    }
}

/// The targets the pass writes; absent outputs are not written (their pipelines lack them).
#[derive(Clone, Copy, Debug)]
pub struct ForwardTargets {
    pub hdr: Output,
    pub depth: Output,
    pub normals: Option<Output>,
    pub velocity: Option<Output>,
    /// World position, normal + visibility, key light's contribution (single-sample only).
    pub analysis: Option<[TargetId; 3]>,
    pub samples: vk::SampleCountFlags,
    /// The depth prepass laid `depth.render` down: the pass tests EQUAL against it without
    /// writing (each pixel shaded once), and `depth` has no resolve here (the prepass resolved).
    pub prepassed: bool,
    /// The SSAO passes' output the ambient term reads, and whether it is half resolution.
    pub ao: Option<(TargetId, bool)>,
}

impl ForwardTargets {
    /// The colour outputs in fragment output location order, packed as `forward.frag.glsl`
    /// packs them: hdr, then whichever of normals, velocity and the analysis are present.
    fn colour(&self) -> Vec<Output> {
        let mut outputs = vec![self.hdr];
        outputs.extend(self.normals);
        outputs.extend(self.velocity);
        outputs.extend(self.analysis.into_iter().flatten().map(Output::single));
        outputs
    }

    fn outputs_code(&self) -> u32 {
        let mut code = 0;
        if self.normals.is_some() {
            code |= OUTPUT_NORMALS;
        }
        if self.velocity.is_some() {
            code |= OUTPUT_VELOCITY;
        }
        if self.analysis.is_some() {
            code |= OUTPUT_ANALYSIS;
        }
        code
    }

    fn ao_code(&self) -> u32 {
        match self.ao {
            None => AO_OFF,
            Some((_, false)) => AO_FULL,
            Some((_, true)) => AO_HALF,
        }
    }
}

/// What the pass is created for.
pub struct ForwardDesc<'a> {
    pub frames_in_flight: usize,
    pub targets: ForwardTargets,
    /// The shadow maps of the casting lights, in caster order: the map, the light it serves,
    /// whether its projection is perspective (a spot light).
    pub shadow_maps: Vec<(TargetId, usize, bool, bool)>,
    /// Edge of every shadow map, texels.
    pub shadow_size: u32,
    /// The forward pass shows the key light's shadow mask instead of shading (`--debug
    /// shadow-mask`).
    pub shadow_mask: bool,
    pub formats: &'a dyn Fn(TargetId) -> vk::Format,
}

/// The settings a pipeline variant is specialized for that may change between frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct FrameVariant {
    toon: i32,
    filter: u32,
    receiver_plane: bool,
    normal_offset: bool,
}

/// One recorded draw: what differs between draws, prepared once at creation (the forward pass
/// and the depth prepass, each with its own material sets).
pub(crate) struct DrawRecord {
    /// MATERIAL_* bits: which pipeline variant draws it.
    pub material: u32,
    pub constants: DrawConstants,
    pub material_set: vk::DescriptorSet,
    /// The draw's bounds' centre in object space (placed by this frame's transform to sort).
    pub center: Vec3,
}

/// Every draw of `scene`, in its order, with `material_sets[m]` for material m.
pub(crate) fn draw_records(scene: &Scene, material_sets: &[vk::DescriptorSet]) -> Vec<DrawRecord> {
    scene
        .draws
        .iter()
        .enumerate()
        .map(|(index, draw)| {
            let material = &scene.materials[draw.material];
            DrawRecord {
                material: material_code(material),
                constants: draw_constants(material, index as u32),
                material_set: material_sets[draw.material],
                center: draw
                    .world_from_object
                    .inverse()
                    .transform_point3(draw.bounds.center()),
            }
        })
        .collect()
}

/// Records draw `index` (`draw`) with `layout`: its material set, its constants with this
/// frame's transform, the draw call. The pipeline is bound by the caller.
pub(crate) fn record_draw(
    r: &Recording,
    layout: vk::PipelineLayout,
    draw: &DrawRecord,
    index: usize,
) {
    let (raw, cmd) = (&r.device.raw, r.cmd);
    let constants = DrawConstants {
        world_from_object: r.inputs.transforms[index].to_cols_array_2d(),
        ..draw.constants
    };
    // SAFETY: the material set matches set FORWARD_SET_MATERIAL of the layout; the push range
    // is the layout's.
    unsafe {
        raw.cmd_bind_descriptor_sets(
            cmd,
            vk::PipelineBindPoint::GRAPHICS,
            layout,
            binding::FORWARD_SET_MATERIAL,
            &[draw.material_set],
            &[],
        );
        raw.cmd_push_constants(
            cmd,
            layout,
            vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
            0,
            as_bytes(std::slice::from_ref(&constants)),
        );
    }
    r.scene.draws[index].record(r.device, cmd);
}

/// One frame slot's buffers and set.
struct SlotResources {
    uniforms: Buffer,
    /// The previous frame's transform of every draw (read only with the velocity output).
    previous_transforms: Buffer,
    set: vk::DescriptorSet,
}

/// 1×1 textures that stand in for absent material textures (never sampled: the variant without
/// the texture does not read it, but every descriptor of a set must be valid), and a 1×1 depth
/// image in the shadow-map slots no caster uses.
pub(crate) struct Fallbacks {
    white: Image,
    flat_normal: Image,
    shadow: Image,
    sampler: vk::Sampler,
}

pub struct ForwardPass {
    targets: ForwardTargets,
    shadow_maps: Vec<TargetId>,
    /// 1 / shadow map edge: one texel in uv units.
    shadow_texel: f32,
    pass_set_layout: vk::DescriptorSetLayout,
    material_set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    vertex: vk::ShaderModule,
    fragment: vk::ShaderModule,
    /// The constants every pipeline of the pass shares (scene lights, casters, outputs, debug).
    constants: Specialization,
    color_formats: Vec<vk::Format>,
    depth_format: vk::Format,
    pipelines: HashMap<(u32, FrameVariant), vk::Pipeline>,
    /// This frame's variant, chosen in `prepare`.
    variant: FrameVariant,
    pool: vk::DescriptorPool,
    slots: Vec<SlotResources>,
    draws: Vec<DrawRecord>,
    /// Draw order: by material variant, then front to back (early depth rejects more).
    order: Vec<usize>,
    fallbacks: Fallbacks,
    /// Depth comparison (LESS_OR_EQUAL: lit where the receiver is not behind the occluder).
    shadow_sampler: vk::Sampler,
}

fn pass_bindings() -> [(Binding, u32); 5] {
    let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
    [
        (
            (
                binding::FORWARD_BINDING_UNIFORMS,
                vk::DescriptorType::UNIFORM_BUFFER,
                stages,
            ),
            1,
        ),
        (
            (
                binding::FORWARD_BINDING_LIGHTS,
                vk::DescriptorType::UNIFORM_BUFFER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
            1,
        ),
        (
            (
                binding::FORWARD_BINDING_SHADOW_MAP,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
            MAX_SHADOW_CASTERS as u32,
        ),
        (
            (
                binding::FORWARD_BINDING_PREVIOUS_TRANSFORMS,
                vk::DescriptorType::STORAGE_BUFFER,
                vk::ShaderStageFlags::VERTEX,
            ),
            1,
        ),
        (
            (
                binding::FORWARD_BINDING_AO,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
            1,
        ),
    ]
}

pub(crate) fn material_bindings() -> [Binding; 4] {
    let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
    let fragment = vk::ShaderStageFlags::FRAGMENT;
    [
        (binding::FORWARD_BINDING_BASE_COLOR, sampled, fragment),
        (binding::FORWARD_BINDING_EMISSIVE, sampled, fragment),
        (binding::FORWARD_BINDING_NORMAL, sampled, fragment),
        (
            binding::FORWARD_BINDING_UV,
            vk::DescriptorType::UNIFORM_BUFFER,
            fragment,
        ),
    ]
}

/// Locations 0–4 of `forward.vert.glsl`, interleaved in one [`Vertex`] buffer.
/// The scene's one interleaved vertex buffer ([`Vertex`]) at binding 0, which every pass that
/// draws the scene reads.
pub(crate) fn vertex_binding() -> vk::VertexInputBindingDescription {
    vk::VertexInputBindingDescription {
        binding: 0,
        stride: std::mem::size_of::<Vertex>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }
}

pub(crate) fn vertex_attributes() -> [vk::VertexInputAttributeDescription; 5] {
    let attribute = |location, format, offset: usize| vk::VertexInputAttributeDescription {
        location,
        binding: 0,
        format,
        offset: offset as u32,
    };
    [
        attribute(
            0,
            vk::Format::R32G32B32_SFLOAT,
            std::mem::offset_of!(Vertex, position),
        ),
        attribute(
            1,
            vk::Format::R32G32B32_SFLOAT,
            std::mem::offset_of!(Vertex, normal),
        ),
        attribute(
            2,
            vk::Format::R32G32_SFLOAT,
            std::mem::offset_of!(Vertex, uv),
        ),
        attribute(
            3,
            vk::Format::R32G32B32A32_SFLOAT,
            std::mem::offset_of!(Vertex, tangent),
        ),
        attribute(
            4,
            vk::Format::R32G32_SFLOAT,
            std::mem::offset_of!(Vertex, uv1),
        ),
    ]
}

/// The MATERIAL_* bits of a material: the features its pipeline variant compiles in.
pub(crate) fn material_code(material: &Material) -> u32 {
    let mut code = 0;
    if material.base_color_texture.is_some() {
        code |= MATERIAL_BASE_COLOR_TEXTURE;
    }
    if material.emissive_texture.is_some() {
        code |= MATERIAL_EMISSIVE_TEXTURE;
    }
    if material.normal_texture.is_some() {
        code |= MATERIAL_NORMAL_TEXTURE;
    }
    if material.alpha_cutoff.is_some() {
        code |= MATERIAL_ALPHA_MASK;
    }
    if material.double_sided {
        code |= MATERIAL_DOUBLE_SIDED;
    }
    if material.blend {
        code |= MATERIAL_BLEND;
    }
    code
}

/// The lights the light block holds: the scene's first [`MAX_LIGHTS`].
pub(crate) fn light_count(scene: &Scene) -> u32 {
    scene.lights.len().min(MAX_LIGHTS) as u32
}

/// The constants every pipeline of the pass shares: what the scene's lights are, which cast
/// (byte c of CASTER_LIGHTS: the light caster c serves; lights past 254 cannot cast), the
/// outputs, the debug view.
fn shared_constants(scene: &Scene, desc: &ForwardDesc) -> Specialization {
    let local = scene
        .lights
        .iter()
        .any(|l| l.kind != LightKind::Directional);
    let spot = scene
        .lights
        .iter()
        .any(|l| matches!(l.kind, LightKind::Spot { .. }));
    let mut caster_lights = u32::MAX;
    let (mut perspective_casters, mut point_casters) = (0, 0);
    for (c, &(_, light, perspective, point)) in desc.shadow_maps.iter().enumerate() {
        point_casters |= u32::from(point) << c;
        let light = light.min(0xfe) as u32;
        caster_lights &= !(0xff << (8 * c));
        caster_lights |= light << (8 * c);
        perspective_casters |= u32::from(perspective) << c;
    }
    let debug = match desc.shadow_mask {
        true => DEBUG_VIEW_SHADOW_MASK,
        false => DEBUG_VIEW_NONE,
    };
    Specialization::new()
        .with(spec::FORWARD_SPEC_LIGHT_COUNT, light_count(scene))
        .with(spec::FORWARD_SPEC_LOCAL_LIGHTS, u32::from(local))
        .with(spec::FORWARD_SPEC_SPOT_LIGHTS, u32::from(spot))
        .with(spec::FORWARD_SPEC_CASTER_LIGHTS, caster_lights)
        .with(spec::FORWARD_SPEC_PERSPECTIVE_CASTERS, perspective_casters)
        .with(spec::FORWARD_SPEC_POINT_CASTERS, point_casters)
        .with(spec::FORWARD_SPEC_DEBUG_VIEW, debug)
        .with(spec::FORWARD_SPEC_OUTPUTS, desc.targets.outputs_code())
        .with(spec::FORWARD_SPEC_AO, desc.targets.ao_code())
}

impl ForwardPass {
    pub fn new(
        device: &Device,
        scene: &Scene,
        gpu: &GpuScene,
        frame_layout: vk::DescriptorSetLayout,
        desc: &ForwardDesc,
    ) -> Result<ForwardPass> {
        let pass_set_layout =
            descriptor::set_layout_counted(device, "forward.pass", &pass_bindings())?;
        let material_set_layout =
            descriptor::set_layout(device, "forward.material", &material_bindings())?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
            .size(std::mem::size_of::<DrawConstants>() as u32)];
        let layout = pipeline::layout(
            device,
            "forward",
            &[frame_layout, pass_set_layout, material_set_layout],
            &push,
        )?;
        // The velocity interpolants only where the velocity output is written: every
        // interpolant costs per vertex and per triangle (include/forward_interface.glsl).
        let (vertex, fragment) = match desc.targets.velocity {
            Some(_) => (
                &shaders::FORWARD_VELOCITY_VERT,
                &shaders::FORWARD_VELOCITY_FRAG,
            ),
            None => (&shaders::FORWARD_VERT, &shaders::FORWARD_FRAG),
        };
        let vertex = shader::module(device, vertex)?;
        let fragment = shader::module(device, fragment)?;

        let frames = desc.frames_in_flight;
        let material_count = scene.materials.len() as u32;
        let mut pool_bindings: Vec<(Binding, u32)> = Vec::new();
        for _ in 0..frames {
            pool_bindings.extend(pass_bindings());
        }
        for _ in 0..material_count {
            pool_bindings.extend(material_bindings().map(|b| (b, 1)));
        }
        let pool = descriptor::pool_counted(
            device,
            "forward",
            material_count + frames as u32,
            &pool_bindings,
        )?;
        let fallbacks = Fallbacks::new(device)?;
        let slots = (0..frames)
            .map(|i| slot_resources(device, pool, pass_set_layout, gpu, scene, i))
            .collect::<Result<Vec<_>>>()?;
        let material_sets = (0..scene.materials.len())
            .map(|m| material_set(device, pool, material_set_layout, scene, gpu, &fallbacks, m))
            .collect::<Result<Vec<_>>>()?;
        let draws = draw_records(scene, &material_sets);
        let format = |o: &Output| (desc.formats)(o.render);
        Ok(ForwardPass {
            targets: desc.targets,
            shadow_maps: desc.shadow_maps.iter().map(|&(t, _, _, _)| t).collect(),
            shadow_texel: 1.0 / desc.shadow_size.max(1) as f32,
            pass_set_layout,
            material_set_layout,
            layout,
            vertex,
            fragment,
            constants: shared_constants(scene, desc),
            color_formats: desc.targets.colour().iter().map(format).collect(),
            depth_format: (desc.formats)(desc.targets.depth.render),
            pipelines: HashMap::new(),
            variant: FrameVariant {
                toon: TOON_OFF,
                filter: 0,
                receiver_plane: false,
                normal_offset: false,
            },
            pool,
            slots,
            draws,
            order: Vec::new(),
            fallbacks,
            shadow_sampler: shadow_sampler(device)?,
        })
    }

    /// The pipeline for `material` × `variant`, created on first use.
    fn pipeline(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        material: u32,
        variant: FrameVariant,
    ) -> Result<vk::Pipeline> {
        if let Some(&pipeline) = self.pipelines.get(&(material, variant)) {
            return Ok(pipeline);
        }
        let constants = self
            .constants
            .clone()
            .with(spec::FORWARD_SPEC_MATERIAL, material)
            .with(spec::FORWARD_SPEC_TOON, variant.toon as u32)
            .with(spec::FORWARD_SPEC_SHADOW_FILTER, variant.filter)
            .with(
                spec::FORWARD_SPEC_RECEIVER_PLANE,
                u32::from(variant.receiver_plane),
            )
            .with(
                spec::FORWARD_SPEC_NORMAL_OFFSET,
                u32::from(variant.normal_offset),
            );
        let vertex_bindings = [vertex_binding()];
        let cull_mode = match material & MATERIAL_DOUBLE_SIDED {
            0 => vk::CullModeFlags::BACK,
            _ => vk::CullModeFlags::NONE,
        };
        let blended = material & MATERIAL_BLEND != 0;
        let name = format!("forward[material {material:#x}, {variant:?}]");
        let pipeline = pipeline::graphics(
            device,
            cache,
            &GraphicsDesc {
                name: &name,
                layout: self.layout,
                vertex: self.vertex,
                fragment: Some(self.fragment),
                vertex_bindings: &vertex_bindings,
                vertex_attributes: &vertex_attributes(),
                cull_mode,
                color_formats: &self.color_formats,
                depth_format: Some(self.depth_format),
                // Over the prepass's depth: only the fragment that laid it down passes. Blended
                // draws (not in the prepass) test against the opaque depth and write none.
                depth_compare: match (self.targets.prepassed, blended) {
                    (true, false) => vk::CompareOp::EQUAL,
                    _ => pipeline::REVERSED_Z_COMPARE,
                },
                depth_write: !self.targets.prepassed && !blended,
                depth_bias: false,
                blend: blended,
                samples: self.targets.samples,
                specialization: Some(&constants),
            },
        )?;
        self.pipelines.insert((material, variant), pipeline);
        Ok(pipeline)
    }

    /// The colour attachments of a recording, in output location order, and the depth
    /// attachment, with their resolves.
    fn attachments(
        &self,
        r: &Recording,
    ) -> (
        Vec<vk::RenderingAttachmentInfo<'static>>,
        vk::RenderingAttachmentInfo<'static>,
    ) {
        let colour = self
            .targets
            .colour()
            .iter()
            .map(|o| o.colour_attachment(r))
            .collect();
        (colour, self.targets.depth.depth_attachment(r))
    }
}

impl Pass for ForwardPass {
    fn name(&self) -> &str {
        "forward"
    }

    fn uses(&self) -> Vec<Use> {
        let mut uses: Vec<Use> = self
            .shadow_maps
            .iter()
            .map(|&map| Use::read(map, Access::FragmentSampledRead))
            .collect();
        for output in self.targets.colour() {
            let access = match output.resolve {
                Some(_) => Access::MultisampleColorWrite,
                None => Access::ColorAttachmentWrite,
            };
            uses.push(Use::write(output.render, access));
            if let Some(resolve) = output.resolve {
                uses.push(Use::write(resolve, Access::ColorAttachmentWrite));
            }
        }
        let depth = self.targets.depth;
        let access = match depth.resolve {
            Some(_) => Access::MultisampleDepthReadWrite,
            None => Access::DepthAttachmentReadWrite,
        };
        match self.targets.prepassed {
            true => uses.push(Use::read(depth.render, Access::DepthAttachmentRead)),
            false => uses.push(Use::write(depth.render, access)),
        }
        if let Some((ao, _)) = self.targets.ao {
            uses.push(Use::read(ao, Access::FragmentSampledRead));
        }
        if let Some(resolve) = depth.resolve {
            uses.push(Use::write(resolve, Access::DepthResolveWrite));
        }
        uses
    }

    fn bind(&mut self, device: &Device, graph: &Graph) {
        // Unused slots of the array hold the 1×1 placeholder: every descriptor must be valid.
        let infos: Vec<vk::DescriptorImageInfo> = (0..MAX_SHADOW_CASTERS)
            .map(|i| vk::DescriptorImageInfo {
                sampler: self.shadow_sampler,
                image_view: match self.shadow_maps.get(i) {
                    Some(&map) => graph.image(map).view,
                    None => self.fallbacks.shadow.view,
                },
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            })
            .collect();
        for slot in &self.slots {
            descriptor::write_images(
                device,
                slot.set,
                binding::FORWARD_BINDING_SHADOW_MAP,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                &infos,
            );
            // Without SSAO the shader never reads it, but the descriptor must be valid.
            let ao = vk::DescriptorImageInfo {
                sampler: self.fallbacks.sampler,
                image_view: match self.targets.ao {
                    Some((ao, _)) => graph.image(ao).view,
                    None => self.fallbacks.white.view,
                },
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            };
            descriptor::write_image(
                device,
                slot.set,
                binding::FORWARD_BINDING_AO,
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                ao,
            );
        }
    }

    fn prepare(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        inputs: &FrameInputs,
    ) -> Result<()> {
        let params = inputs.params;
        let shadows = &params.shadows;
        let uniforms = ForwardUniforms {
            ambient_radiance: AMBIENT_RADIANCE.extend(0.0).to_array(),
            shadow_texel: self.shadow_texel,
            shadow_normal_offset: shadows.normal_offset,
            casters: std::array::from_fn(|i| match inputs.casters.get(i) {
                Some(c) => ShadowCaster {
                    shadow_from_world: c.light_clip_from_world.to_cols_array_2d(),
                    texel_scale: c.texel_scale,
                    perspective: match c.cube {
                        Some(_) => 2,
                        None => u32::from(c.perspective),
                    },
                    cube_near: c.cube.map_or(0.0, |cube| cube.near),
                    cube_far: c.cube.map_or(0.0, |cube| cube.far),
                },
                None => ShadowCaster::default(),
            }),
            ..ForwardUniforms::default()
        };
        let slot = &mut self.slots[inputs.slot];
        slot.uniforms
            .write(0, as_bytes(std::slice::from_ref(&uniforms)));
        if self.targets.velocity.is_some() {
            let previous: Vec<[[f32; 4]; 4]> = inputs
                .previous_transforms
                .iter()
                .map(Mat4::to_cols_array_2d)
                .collect();
            slot.previous_transforms.write(0, as_bytes(&previous));
        }
        self.variant = FrameVariant {
            toon: params.toon.gpu_code(),
            filter: shadows.filter.gpu_code(),
            receiver_plane: shadows.receiver_plane,
            normal_offset: shadows.normal_offset != 0.0,
        };
        let mut materials: Vec<u32> = self.draws.iter().map(|d| d.material).collect();
        materials.sort_unstable();
        materials.dedup();
        for material in materials {
            self.pipeline(device, cache, material, self.variant)?;
        }
        // Opaque draws by variant (fewer pipeline binds), then front to back along the view
        // direction (early depth rejects more); then the blended ones back to front, each
        // primitive composited over what is behind it (sorted by its bounds' centre: two
        // blended primitives that interpenetrate are not sorted per triangle).
        let view = inputs.view.view_from_world;
        let transforms = inputs.transforms;
        let depth = |i: usize| {
            let world = transforms[i].transform_point3(self.draws[i].center);
            -view.transform_point3(world).z
        };
        let blended = |d: &DrawRecord| d.material & MATERIAL_BLEND != 0;
        let mut order: Vec<usize> = (0..self.draws.len()).collect();
        order.sort_by(|&ia, &ib| {
            let (a, b) = (&self.draws[ia], &self.draws[ib]);
            match (blended(a), blended(b)) {
                (false, false) => a
                    .material
                    .cmp(&b.material)
                    .then(depth(ia).total_cmp(&depth(ib))),
                (true, true) => depth(ib).total_cmp(&depth(ia)),
                (x, _) => x.cmp(&!x),
            }
        });
        self.order = order;
        Ok(())
    }

    fn record(&self, r: &Recording) {
        let (device, cmd) = (r.device, r.cmd);
        let (colour, depth) = self.attachments(r);
        let extent = r.graph.image(self.targets.hdr.render).extent;
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .color_attachments(&colour)
            .depth_attachment(&depth);
        let raw = &device.raw;
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Up);
        r.scene.bind_geometry(device, cmd);
        let sets = [r.frame_set, self.slots[r.inputs.slot].set];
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
        let mut bound = None;
        for &index in &self.order {
            let draw = &self.draws[index];
            if bound != Some(draw.material) {
                let pipeline = self.pipelines[&(draw.material, self.variant)];
                // SAFETY: created in `prepare` for this frame's variant, with this layout.
                unsafe { raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline) };
                bound = Some(draw.material);
            }
            record_draw(r, self.layout, draw, index);
        }
        // SAFETY: inside the rendering begun above.
        unsafe { raw.cmd_end_rendering(cmd) };
    }

    fn destroy(self: Box<Self>, device: &Device) {
        let pass = *self;
        pass.fallbacks.destroy(device);
        for slot in pass.slots {
            slot.uniforms.destroy(device);
            slot.previous_transforms.destroy(device);
        }
        // SAFETY: the device is idle; sets are freed with their pool.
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

/// One frame slot's uniform buffer, previous-transform buffer and pass set.
fn slot_resources(
    device: &Device,
    pool: vk::DescriptorPool,
    layout: vk::DescriptorSetLayout,
    gpu: &GpuScene,
    scene: &Scene,
    slot: usize,
) -> Result<SlotResources> {
    let name = format!("forward[{slot}]");
    let uniforms = Buffer::new(
        device,
        &format!("{name}.uniforms"),
        std::mem::size_of::<ForwardUniforms>() as u64,
        vk::BufferUsageFlags::UNIFORM_BUFFER,
        MemoryLocation::CpuToGpu,
    )?;
    let previous_transforms = Buffer::new(
        device,
        &format!("{name}.previous_transforms"),
        (scene.draws.len() * std::mem::size_of::<[[f32; 4]; 4]>()) as u64,
        vk::BufferUsageFlags::STORAGE_BUFFER,
        MemoryLocation::CpuToGpu,
    )?;
    let set = descriptor::allocate(device, pool, layout, &name)?;
    let buffers = [
        (
            binding::FORWARD_BINDING_UNIFORMS,
            vk::DescriptorType::UNIFORM_BUFFER,
            uniforms.raw,
        ),
        (
            binding::FORWARD_BINDING_LIGHTS,
            vk::DescriptorType::UNIFORM_BUFFER,
            gpu.light_buffer.raw,
        ),
        (
            binding::FORWARD_BINDING_PREVIOUS_TRANSFORMS,
            vk::DescriptorType::STORAGE_BUFFER,
            previous_transforms.raw,
        ),
    ];
    for (binding, kind, buffer) in buffers {
        descriptor::write_buffer(device, set, binding, kind, buffer);
    }
    Ok(SlotResources {
        uniforms,
        previous_transforms,
        set,
    })
}

/// Roughness is clamped so that the Blinn-Phong exponent stays finite (2/α² − 2 ≤ ~1.6e5).
const MIN_ROUGHNESS: f32 = 0.05;

/// The Blinn-Phong exponent 2/α² − 2 of glTF roughness r, α = r² (Walter et al. 2007's mapping
/// of a Beckmann-like width to a Phong exponent): once per draw on the CPU, where the fragment
/// stage had divided per fragment.
pub fn shininess(roughness: f32) -> f32 {
    let alpha = roughness.max(MIN_ROUGHNESS);
    let alpha = alpha * alpha;
    2.0 / (alpha * alpha) - 2.0
}

pub(crate) fn draw_constants(material: &Material, draw_index: u32) -> DrawConstants {
    DrawConstants {
        world_from_object: Mat4::IDENTITY.to_cols_array_2d(),
        base_color_factor: material.base_color_factor.to_array(),
        emissive: material
            .emissive
            .extend(material.alpha_cutoff.unwrap_or(0.0))
            .to_array(),
        metallic: material.metallic,
        shininess: shininess(material.roughness),
        normal_scale: material.normal_scale,
        draw_index,
    }
}

pub(crate) fn material_set(
    device: &Device,
    pool: vk::DescriptorPool,
    layout: vk::DescriptorSetLayout,
    scene: &Scene,
    gpu: &GpuScene,
    fallbacks: &Fallbacks,
    index: usize,
) -> Result<vk::DescriptorSet> {
    let material = &scene.materials[index];
    let set = descriptor::allocate(device, pool, layout, &format!("material {}", material.name))?;
    let info = |texture: Option<usize>, fallback: &Image| match texture {
        Some(t) => vk::DescriptorImageInfo {
            sampler: gpu.samplers[gpu.texture_samplers[t]],
            image_view: gpu.textures[t].view,
            image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        },
        None => vk::DescriptorImageInfo {
            sampler: fallbacks.sampler,
            image_view: fallback.view,
            image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        },
    };
    let textures = [
        (
            binding::FORWARD_BINDING_BASE_COLOR,
            info(material.base_color_texture, &fallbacks.white),
        ),
        (
            binding::FORWARD_BINDING_EMISSIVE,
            info(material.emissive_texture, &fallbacks.white),
        ),
        (
            binding::FORWARD_BINDING_NORMAL,
            info(material.normal_texture, &fallbacks.flat_normal),
        ),
    ];
    for (binding, info) in textures {
        descriptor::write_image(
            device,
            set,
            binding,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            info,
        );
    }
    descriptor::write_buffer_range(
        device,
        set,
        binding::FORWARD_BINDING_UV,
        vk::DescriptorType::UNIFORM_BUFFER,
        gpu.material_uv_buffer.raw,
        (
            index as u64 * gpu.material_uv_stride,
            std::mem::size_of::<crate::gpu_types::MaterialUv>() as u64,
        ),
    );
    Ok(set)
}

/// The depth-comparison sampler of the shadow map: nearest taps (the filters are explicit in the
/// shader, so every tap is one texel's test), clamped.
pub(crate) fn shadow_sampler(device: &Device) -> Result<vk::Sampler> {
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(vk::Filter::NEAREST)
        .min_filter(vk::Filter::NEAREST)
        .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
        .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
        .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
        .compare_enable(true)
        .compare_op(vk::CompareOp::LESS_OR_EQUAL)
        .max_lod(0.0);
    // SAFETY: valid create info on a live device.
    let sampler = unsafe { device.raw.create_sampler(&info, None) }.call("vkCreateSampler")?;
    device.set_name(sampler, "shadow_sampler");
    Ok(sampler)
}

impl Fallbacks {
    pub(crate) fn new(device: &Device) -> Result<Fallbacks> {
        let mut uploader = Uploader::new(device)?;
        let one = vk::Extent2D {
            width: 1,
            height: 1,
        };
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let desc = |name, format| ImageDesc {
            name,
            format,
            extent: one,
            usage,
            mip_levels: 1,
            samples: vk::SampleCountFlags::TYPE_1,
        };
        let sampled = Access::FragmentSampledRead;
        let white = uploader.image(
            &desc("fallback_white", vk::Format::R8G8B8A8_SRGB),
            &[255; 4],
            sampled,
        )?;
        // (0.5, 0.5, 1) in [0, 1] encodes the tangent-space normal (0, 0, 1).
        let flat_normal = uploader.image(
            &desc("fallback_flat_normal", vk::Format::R8G8B8A8_UNORM),
            &[128, 128, 255, 255],
            sampled,
        )?;
        let shadow = uploader.image(
            &desc("fallback_shadow_map", vk::Format::D32_SFLOAT),
            &1.0f32.to_le_bytes(),
            sampled,
        )?;
        uploader.finish()?;
        let sampler = sampler(
            device,
            &SamplerDesc {
                mag_linear: false,
                min_linear: false,
                mipmap_linear: None,
                wrap_u: Wrap::Repeat,
                wrap_v: Wrap::Repeat,
            },
        )?;
        Ok(Fallbacks {
            white,
            flat_normal,
            shadow,
            sampler,
        })
    }

    /// The 1×1 depth image that stands in for a shadow map no caster fills.
    pub(crate) fn shadow_view(&self) -> vk::ImageView {
        self.shadow.view
    }

    pub(crate) fn destroy(self, device: &Device) {
        // SAFETY: the device is idle.
        unsafe { device.raw.destroy_sampler(self.sampler, None) };
        self.white.destroy(device);
        self.flat_normal.destroy(device);
        self.shadow.destroy(device);
    }
}
