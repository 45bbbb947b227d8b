//! Shadow pass (`shadow.vert.glsl`; `shadow.frag.glsl` for alpha-MASK casters only): the scene's
//! depth from one casting light (the key directional light, or a spot light) into a D32 shadow
//! map, with constant + slope-scaled depth bias. One pass per caster, each with its own map
//! target.
//!
//! Standard depth (0 at the light's side, LESS), not reversed-Z: the key light's projection is
//! orthographic, so depth is linear in distance and reversing it buys no precision. Open meshes
//! and thin planes cast with both faces; a closed, outward-wound draw only with the faces turned
//! towards the light, which hold its nearest depth anyway (`--shadow-cull`, [`ShadowCull`]). Alpha-MASK materials cast with their cut-out
//! (the forward pass's alpha test in a fragment stage of their own pipeline); alpha-BLEND ones
//! cast nothing (a shadow-map texel is all or nothing: a half-transparent caster would need a
//! coloured or stochastic map).

use ash::vk;

use crate::error::Result;
use crate::gpu_scene::GpuScene;
use crate::gpu_types::{ShadowDrawConstants, MAX_SHADOW_CASTERS};
use crate::graph::{Clear, TargetDesc, TargetId, TargetSize, Use};
use crate::passes::forward::{
    material_bindings, material_set, vertex_attributes, vertex_binding, Fallbacks,
};
use crate::passes::{Pass, Recording};
use crate::scene::closed::closed_outward;
use crate::scene::shadow::cube_face_clip_from_world;
use crate::scene::Scene;
use crate::shaders;
use crate::vk::buffer::as_bytes;
use crate::vk::descriptor;
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

pub const SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Standard depth clears to the far plane, 1.
const SHADOW_CLEAR: f32 = 1.0;

/// Shadow maps as a frame has them (`--shadows on`): present means the casting lights cast.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    /// Shadow map edge, texels.
    pub size: u32,
    /// Which faces the depth pass draws (`--shadow-cull`).
    pub cull: ShadowCull,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            size: DEFAULT_SHADOW_SIZE,
            cull: DEFAULT_SHADOW_CULL,
        }
    }
}

/// Both faces by default: culling the closed draws' far faces is 40 % of the dense scene's shadow
/// pass (19.4 → 11.6 ms at 2048²), but `sweep shadows --at-defaults` put it at a higher error on
/// the default scene (misclassified 0.063 → 0.075 % of receivers, leaks 0.044 → 0.060 %, FLIP
/// 0.0009 → 0.0011: outline texels lose the back face's nearer biased depth) and the off-screen
/// caster's (0.028 → 0.030 %), lower on the grazing sun's (0.080 → 0.078 %), the same elsewhere.
/// A faster point at a higher error is a setting, not the default.
pub const DEFAULT_SHADOW_CULL: ShadowCull = ShadowCull::None;

/// Which faces the shadow pass draws (`--shadow-cull`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ShadowCull {
    /// Faces turned away from the light are culled on closed, outward-wound draws
    /// ([`crate::scene::closed`]): the same map, about half the rasterised area. Open draws keep
    /// both faces.
    Closed,
    /// Both faces of every draw (open meshes and thin planes cast from either side).
    None,
}

/// What may change from one frame to the next.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    pub bias: DepthBias,
    /// Normal offset in shadow-map texels (world size of one texel × this, along the normal).
    pub normal_offset: f32,
    pub filter: ShadowFilter,
    /// Per-tap depth from the receiver plane's slope (Isidoro 2006).
    pub receiver_plane: bool,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            bias: DEFAULT_SHADOW_BIAS,
            normal_offset: DEFAULT_NORMAL_OFFSET,
            filter: DEFAULT_SHADOW_FILTER,
            receiver_plane: false,
        }
    }
}

/// Chosen for no visible acne (docs/effects/shadows.md): acne inside lit regions is its own objective
/// (`sweep shadows --at-defaults`: specks and clusters apart from leaks and boundary errors). At
/// 2048² and 1280×720, against the terminator-aware truth, slope bias 5 with a normal offset of
/// 0.5 texels × sin θ leaves no acne pixel on the default scene (392 at the old default, slope 1
/// and no offset, most of them the low-poly spheres' terminator) nor on the four lesson scenes
/// (grazing sun, thin box, off-screen caster, point lamp), with leaks of 0.044 % of the default
/// scene's receivers (0.022 % before; the bound, 0.094 %). The depth bias' constant
/// term is left at 0: in D32 units (≈ 6e-8 of the light's depth range) the sweep could not
/// tell 500 from 0. Filtering does not lower the error against a sharp sun.
pub const DEFAULT_SHADOW_FILTER: ShadowFilter = ShadowFilter::None;
pub const DEFAULT_SHADOW_SIZE: u32 = 2048;
pub const DEFAULT_SHADOW_BIAS: DepthBias = DepthBias {
    constant: 0.0,
    slope: 5.0,
};
/// Texels (× sin θ, see `forward_shading.glsl`).
pub const DEFAULT_NORMAL_OFFSET: f32 = 0.5;

/// Shadow filters (`--pcf`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
pub enum ShadowFilter {
    #[value(name = "none")]
    #[serde(rename = "none")]
    None,
    #[value(name = "3x3")]
    #[serde(rename = "3x3")]
    Pcf3x3,
    #[value(name = "5x5")]
    #[serde(rename = "5x5")]
    Pcf5x5,
    #[value(name = "poisson16")]
    #[serde(rename = "poisson16")]
    Poisson16,
}

impl ShadowFilter {
    pub const ALL: [ShadowFilter; 4] = [
        ShadowFilter::None,
        ShadowFilter::Pcf3x3,
        ShadowFilter::Pcf5x5,
        ShadowFilter::Poisson16,
    ];

    pub fn gpu_code(self) -> u32 {
        use crate::gpu_types::*;
        match self {
            ShadowFilter::None => SHADOW_FILTER_NONE,
            ShadowFilter::Pcf3x3 => SHADOW_FILTER_PCF3X3,
            ShadowFilter::Pcf5x5 => SHADOW_FILTER_PCF5X5,
            ShadowFilter::Poisson16 => SHADOW_FILTER_POISSON16,
        }
    }

    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            ShadowFilter::None => "none",
            ShadowFilter::Pcf3x3 => "3x3",
            ShadowFilter::Pcf5x5 => "5x5",
            ShadowFilter::Poisson16 => "poisson16",
        }
    }
}

/// The target of caster `index`'s map (`shadow_map`, then `shadow_map[1]`, …): `size`², or for
/// a point light with faces of `cube_face` texels the 3 × 2 atlas of its six faces.
pub fn map_target(index: usize, size: u32, cube_face: Option<u32>) -> TargetDesc {
    let name = match index {
        0 => "shadow_map".to_string(),
        i => format!("shadow_map[{i}]"),
    };
    let extent = match cube_face {
        None => vk::Extent2D {
            width: size,
            height: size,
        },
        Some(face) => vk::Extent2D {
            width: 3 * face,
            height: 2 * face,
        },
    };
    TargetDesc::new(&name, SHADOW_FORMAT)
        .size(TargetSize::Fixed(extent))
        .clear(Clear::Depth(SHADOW_CLEAR))
}

/// Timing labels of the shadow passes, by caster index ("shadow" is the first caster's).
pub const SHADOW_LABELS: [&str; MAX_SHADOW_CASTERS] =
    ["shadow", "shadow[1]", "shadow[2]", "shadow[3]"];
/// Depth bias as `vkCmdSetDepthBias` takes it. `constant` is in units of the depth format's
/// minimum resolvable difference (for D32 float, 2^(e − 23) with e the primitive's largest depth
/// exponent); `slope` multiplies the primitive's largest depth slope (Vulkan §28.10.4).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DepthBias {
    pub constant: f32,
    pub slope: f32,
}

/// How one draw casts.
#[derive(Clone, Copy, PartialEq)]
enum Cast {
    /// Depth only, no fragment stage: both faces.
    Solid,
    /// Depth only, the faces turned away from the light culled (a closed, outward-wound draw).
    Closed,
    /// Alpha MASK: through the cut-out fragment stage, with its material set.
    Masked {
        set: vk::DescriptorSet,
        alpha_factor: f32,
        alpha_cutoff: f32,
    },
    /// Alpha BLEND: casts nothing (docs/effects/shadows.md).
    None,
}

/// One caster's depth pass.
pub struct ShadowPass {
    /// Which caster of the frame's list this pass renders.
    caster: usize,
    material_set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    /// Opaque casters (no fragment stage): both faces, and closed ones with the faces turned
    /// away from the light culled; alpha-MASK casters (`shadow.frag.glsl`) when the scene has any.
    solid: vk::Pipeline,
    closed: vk::Pipeline,
    masked: Option<vk::Pipeline>,
    pool: vk::DescriptorPool,
    fallbacks: Option<Fallbacks>,
    /// Per draw of the scene, in its order.
    casts: Vec<Cast>,
    map: TargetId,
}

impl ShadowPass {
    /// The pass of caster `caster`, rendering `scene`'s draws into `map` (a [`map_target`]);
    /// `cull`: closed draws cast with the faces turned towards the light only.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        caster: usize,
        map: TargetId,
        cull: bool,
        scene: &Scene,
        gpu: &GpuScene,
    ) -> Result<ShadowPass> {
        // Null handles first: whatever a failing step leaves, `destroy` frees.
        let mut pass = ShadowPass {
            caster,
            material_set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            solid: vk::Pipeline::null(),
            closed: vk::Pipeline::null(),
            masked: None,
            pool: vk::DescriptorPool::null(),
            fallbacks: None,
            casts: Vec::new(),
            map,
        };
        match pass.create(device, cache, frame_layout, cull, scene, gpu) {
            Ok(()) => Ok(pass),
            Err(e) => {
                Box::new(pass).destroy(device);
                Err(e)
            }
        }
    }

    /// The layouts, the pipelines, the cut-out casters' material sets and the per-draw casts.
    fn create(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        cull: bool,
        scene: &Scene,
        gpu: &GpuScene,
    ) -> Result<()> {
        self.material_set_layout =
            descriptor::set_layout(device, "shadow.material", &material_bindings())?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
            .size(std::mem::size_of::<ShadowDrawConstants>() as u32)];
        let sets = [frame_layout, self.material_set_layout];
        self.layout = pipeline::layout(device, "shadow", &sets, &push)?;
        let masked_materials = masked_materials(scene);
        let count = masked_materials.len() as u32;
        let pool_bindings: Vec<_> = (0..count)
            .flat_map(|_| material_bindings().map(|b| (b, 1)))
            .collect();
        self.pool = descriptor::pool_counted(device, "shadow", count.max(1), &pool_bindings)?;
        self.solid = self.pipeline(device, cache, None, false)?;
        if cull {
            self.closed = self.pipeline(device, cache, None, true)?;
        }
        let mut sets: Vec<Option<vk::DescriptorSet>> = vec![None; scene.materials.len()];
        if !masked_materials.is_empty() {
            self.create_masked(device, cache, scene, gpu, &masked_materials, &mut sets)?;
        }
        self.casts = casts(scene, &sets, cull);
        Ok(())
    }

    /// What the cut-out casters need: the fallbacks, a material set for each of
    /// `masked_materials` (into `sets`), the pipeline with the cut-out fragment stage.
    fn create_masked(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        scene: &Scene,
        gpu: &GpuScene,
        masked_materials: &[usize],
        sets: &mut [Option<vk::DescriptorSet>],
    ) -> Result<()> {
        let fallbacks = self.fallbacks.insert(Fallbacks::new(device)?);
        for &m in masked_materials {
            let layout = self.material_set_layout;
            sets[m] = Some(material_set(
                device, self.pool, layout, scene, gpu, fallbacks, m,
            )?);
        }
        let fragment = shader::module(device, &shaders::SHADOW_FRAG)?;
        let masked = self.pipeline(device, cache, Some(fragment), false);
        // SAFETY: the module is not needed once the pipeline exists (or failed).
        unsafe { device.raw.destroy_shader_module(fragment, None) };
        self.masked = Some(masked?);
        Ok(())
    }

    /// Every casting draw with `light_clip_from_world`: the two-faced solid ones, the closed
    /// ones, then the cut-out ones (one pipeline bind each).
    fn record_draws(&self, r: &Recording, light_clip_from_world: glam::Mat4) {
        let (cmd, raw) = (r.cmd, &r.device.raw);
        for group in [Cast::Solid, Cast::Closed, Cast::None] {
            // Cast::None stands for the cut-out group here: blended draws never cast.
            let pipeline = match (group, self.masked) {
                (Cast::Solid, _) => self.solid,
                (Cast::Closed, _) => self.closed,
                (_, Some(p)) => p,
                (_, None) => continue,
            };
            if pipeline == vk::Pipeline::null() {
                continue;
            }
            // SAFETY: made for this layout and rendering.
            unsafe { raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline) };
            self.record_group(r, light_clip_from_world, group);
        }
    }

    /// The draws that cast as `group` (`Cast::None`: the cut-out ones, each with its material
    /// set and alpha test), with the pipeline of the group bound.
    fn record_group(&self, r: &Recording, light_clip_from_world: glam::Mat4, group: Cast) {
        let (device, cmd, raw) = (r.device, r.cmd, &r.device.raw);
        let masked = group == Cast::None;
        let draws = r
            .scene
            .draws
            .iter()
            .zip(r.inputs.transforms)
            .zip(&self.casts);
        for ((draw, world_from_object), cast) in draws {
            let (alpha_factor, alpha_cutoff) = match (*cast, masked) {
                (Cast::Solid | Cast::Closed, false) if *cast == group => (1.0, 0.0),
                (
                    Cast::Masked {
                        set,
                        alpha_factor,
                        alpha_cutoff,
                    },
                    true,
                ) => {
                    // SAFETY: the set matches SHADOW_SET_MATERIAL of the layout.
                    unsafe {
                        raw.cmd_bind_descriptor_sets(
                            cmd,
                            vk::PipelineBindPoint::GRAPHICS,
                            self.layout,
                            crate::gpu_types::binding::SHADOW_SET_MATERIAL,
                            &[set],
                            &[],
                        )
                    };
                    (alpha_factor, alpha_cutoff)
                }
                _ => continue,
            };
            let constants = ShadowDrawConstants {
                light_clip_from_object: (light_clip_from_world * *world_from_object)
                    .to_cols_array_2d(),
                alpha_factor,
                alpha_cutoff,
                ..ShadowDrawConstants::default()
            };
            // SAFETY: the push range matches the layout's.
            unsafe {
                raw.cmd_push_constants(
                    cmd,
                    self.layout,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    as_bytes(std::slice::from_ref(&constants)),
                )
            };
            draw.record(device, cmd);
        }
    }

    /// The depth pipeline: without a fragment stage, or with the cut-out one; `cull`: the faces
    /// turned away from the light culled.
    fn pipeline(
        &self,
        device: &Device,
        cache: &PipelineCache,
        fragment: Option<vk::ShaderModule>,
        cull: bool,
    ) -> Result<vk::Pipeline> {
        let vertex = shader::module(device, &shaders::SHADOW_VERT)?;
        let bindings = [vertex_binding()];
        // Position, and the two uv sets the cut-out fragment stage reads.
        let attributes: Vec<_> = vertex_attributes()
            .into_iter()
            .filter(|a| [0, 2, 4].contains(&a.location))
            .collect();
        let pipeline = pipeline::graphics(
            device,
            cache,
            &GraphicsDesc {
                name: match (fragment, cull) {
                    (None, false) => "shadow",
                    (None, true) => "shadow[closed]",
                    (Some(_), _) => "shadow[alpha mask]",
                },
                layout: self.layout,
                vertex,
                fragment,
                vertex_bindings: &bindings,
                vertex_attributes: &attributes,
                // The light's view is right-handed like the camera's, but the map is drawn y down
                // (ClipY::Down, no flipped viewport), which mirrors the winding: a face wound
                // counter-clockwise seen from the light, turned towards it, rasterises as a back
                // face. So FRONT culls the faces turned away.
                cull_mode: match cull {
                    true => vk::CullModeFlags::FRONT,
                    false => vk::CullModeFlags::NONE,
                },
                color_formats: &[],
                depth_format: Some(SHADOW_FORMAT),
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
        pipeline
    }
}

/// The materials drawn through the cut-out fragment stage: alpha MASK, not blended.
fn masked_materials(scene: &Scene) -> Vec<usize> {
    (0..scene.materials.len())
        .filter(|&m| {
            let material = &scene.materials[m];
            material.alpha_cutoff.is_some() && !material.blend
        })
        .collect()
}

/// How each draw of `scene` casts, in its order; `sets[m]`: material m's set when it is cut
/// out; `cull`: closed draws cast with the faces turned towards the light only.
fn casts(scene: &Scene, sets: &[Option<vk::DescriptorSet>], cull: bool) -> Vec<Cast> {
    scene
        .draws
        .iter()
        .map(|draw| {
            let material = &scene.materials[draw.material];
            match (material.blend, sets[draw.material]) {
                (true, _) => Cast::None,
                (false, Some(set)) => Cast::Masked {
                    set,
                    alpha_factor: material.base_color_factor.w,
                    alpha_cutoff: material.alpha_cutoff.unwrap_or(0.0),
                },
                (false, None) if cull && closed_outward(&scene.vertices, &scene.indices, draw) => {
                    Cast::Closed
                }
                (false, None) => Cast::Solid,
            }
        })
        .collect()
}

impl Pass for ShadowPass {
    fn name(&self) -> &str {
        SHADOW_LABELS[self.caster]
    }

    fn uses(&self) -> Vec<Use> {
        vec![Use::write(self.map, Access::DepthAttachmentReadWrite)]
    }

    fn record(&self, r: &Recording) {
        let (device, cmd) = (r.device, r.cmd);
        let frustum = &r.inputs.casters[self.caster];
        let bias = r.inputs.params.shadows.bias;
        let depth = r.attachment(self.map);
        let extent = r.graph.image(self.map).extent;
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent,
        };
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .depth_attachment(&depth);
        let raw = &device.raw;
        // y down: v = clip y · ½ + ½ then grows with the row, as texture v does.
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Down);
        // SAFETY: `cmd` is recording inside the rendering; both pipelines enable dynamic bias.
        unsafe { raw.cmd_set_depth_bias(cmd, bias.constant, 0.0, bias.slope) };
        r.scene.bind_geometry(device, cmd);
        match frustum.cube {
            None => self.record_draws(r, frustum.light_clip_from_world),
            Some(cube) => {
                // The six faces into their tiles of the atlas (one rendering, one clear).
                let face = extent.width / 3;
                for k in 0..6 {
                    let tile = vk::Rect2D {
                        offset: vk::Offset2D {
                            x: (k % 3 * face) as i32,
                            y: (k / 3 * face) as i32,
                        },
                        extent: vk::Extent2D {
                            width: face,
                            height: face,
                        },
                    };
                    let viewport = vk::Viewport {
                        x: tile.offset.x as f32,
                        y: tile.offset.y as f32,
                        width: face as f32,
                        height: face as f32,
                        min_depth: 0.0,
                        max_depth: 1.0,
                    };
                    // SAFETY: viewport and scissor are dynamic states of both pipelines.
                    unsafe {
                        raw.cmd_set_viewport(cmd, 0, &[viewport]);
                        raw.cmd_set_scissor(cmd, 0, &[tile]);
                    }
                    self.record_draws(r, cube_face_clip_from_world(&cube, k as usize));
                }
            }
        }
        // SAFETY: inside the rendering begun above.
        unsafe { raw.cmd_end_rendering(cmd) };
    }

    fn destroy(self: Box<Self>, device: &Device) {
        let pass = *self;
        if let Some(fallbacks) = pass.fallbacks {
            fallbacks.destroy(device);
        }
        // SAFETY: the device is idle; the sets are freed with their pool; a null pipeline (a
        // failed creation) is ignored by vkDestroyPipeline.
        unsafe {
            device.raw.destroy_pipeline(pass.solid, None);
            device.raw.destroy_pipeline(pass.closed, None);
            if let Some(masked) = pass.masked {
                device.raw.destroy_pipeline(masked, None);
            }
            device.raw.destroy_descriptor_pool(pass.pool, None);
            device.raw.destroy_pipeline_layout(pass.layout, None);
            device
                .raw
                .destroy_descriptor_set_layout(pass.material_set_layout, None);
        }
    }
}
