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
//!
//! The pass is here; `draws.rs` holds how every pass that draws the scene records a draw (the
//! vertex layout, the per-draw constants), `sets.rs` the descriptor sets and their fallbacks.

mod draws;
mod sets;

use std::collections::HashMap;

use ash::vk;
use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::gpu_scene::GpuScene;
use crate::gpu_types::{
    binding, spec, DrawConstants, ForwardUniforms, ShadowCaster, AO_FULL, AO_HALF, AO_OFF,
    DEBUG_VIEW_NONE, DEBUG_VIEW_SHADOW_MASK, MATERIAL_BLEND, MATERIAL_DOUBLE_SIDED, MAX_LIGHTS,
    MAX_SHADOW_CASTERS, OUTPUT_ANALYSIS, OUTPUT_NORMALS, OUTPUT_VELOCITY, TOON_COURSE, TOON_OFF,
};
use crate::graph::{Graph, TargetId, Use};
use crate::passes::{FrameInputs, Pass, Recording};
use crate::scene::{LightKind, Scene};
use crate::shaders;
use crate::vk::buffer::as_bytes;
use crate::vk::descriptor;
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

pub use draws::shininess;
pub(crate) use draws::{draw_records, record_draw, vertex_attributes, vertex_binding, DrawRecord};
use sets::{descriptor_pool, pass_bindings, slot_resources, SlotResources};
pub(crate) use sets::{material_bindings, material_set, shadow_sampler, Fallbacks};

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

/// The pass's set layouts (its own set, the material set) and its pipeline layout: the frame
/// set, the pass set, the material set and the per-draw push constants.
fn layouts(
    device: &Device,
    frame_layout: vk::DescriptorSetLayout,
) -> Result<(
    vk::DescriptorSetLayout,
    vk::DescriptorSetLayout,
    vk::PipelineLayout,
)> {
    let pass_set_layout = descriptor::set_layout_counted(device, "forward.pass", &pass_bindings())?;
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
    Ok((pass_set_layout, material_set_layout, layout))
}

/// The vertex and fragment modules of the pass.
fn shader_modules(
    device: &Device,
    targets: &ForwardTargets,
) -> Result<(vk::ShaderModule, vk::ShaderModule)> {
    // The velocity interpolants only where the velocity output is written: every
    // interpolant costs per vertex and per triangle (include/forward_interface.glsl).
    let (vertex, fragment) = match targets.velocity {
        Some(_) => (
            &shaders::FORWARD_VELOCITY_VERT,
            &shaders::FORWARD_VELOCITY_FRAG,
        ),
        None => (&shaders::FORWARD_VERT, &shaders::FORWARD_FRAG),
    };
    let vertex = shader::module(device, vertex)?;
    let fragment = shader::module(device, fragment)?;
    Ok((vertex, fragment))
}

impl ForwardPass {
    pub fn new(
        device: &Device,
        scene: &Scene,
        gpu: &GpuScene,
        frame_layout: vk::DescriptorSetLayout,
        desc: &ForwardDesc,
    ) -> Result<ForwardPass> {
        let (pass_set_layout, material_set_layout, layout) = layouts(device, frame_layout)?;
        let (vertex, fragment) = shader_modules(device, &desc.targets)?;
        let frames = desc.frames_in_flight;
        let pool = descriptor_pool(device, frames, scene.materials.len() as u32)?;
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

    /// Without independentBlend a blended draw's every attachment blends alike: refused where
    /// that includes the shadow analysis (RGBA32F, whose blending is not guaranteed).
    fn check_blend(&self, device: &Device, blended: bool) -> Result<()> {
        if blended && self.targets.analysis.is_some() && !device.features.independent_blend {
            return Err(Error::InvalidArgument(
                "the shadow analysis of a scene with alpha-BLEND materials needs the device's \
                 independentBlend feature (avance info lists it); use another device or a scene \
                 without blended materials"
                    .into(),
            ));
        }
        Ok(())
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
        self.check_blend(device, blended)?;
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
                // A blended surface's velocity composites over what is behind it as its
                // radiance does (coverage-weighted), at the velocity output's attachment.
                blend_also: self
                    .targets
                    .velocity
                    .map(|_| 1 + usize::from(self.targets.normals.is_some())),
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

    /// This frame's uniforms (ambient, the shadow texel and normal offset, the casters) and,
    /// with the velocity output, every draw's previous transform, into the slot's buffers.
    fn write_slot(&mut self, inputs: &FrameInputs) {
        let shadows = &inputs.params.shadows;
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
    }

    /// The order the draws are recorded in this frame (`order`).
    fn draw_order(&self, inputs: &FrameInputs) -> Vec<usize> {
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
        order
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
        self.write_slot(inputs);
        let params = inputs.params;
        let shadows = &params.shadows;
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
        self.order = self.draw_order(inputs);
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
