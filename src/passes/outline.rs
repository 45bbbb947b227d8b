//! Outlines, the course's two techniques (`--outline hull|sobel|both`):
//!
//! - **Inverted hull** (`outline_hull`, `outline_hull.vert.glsl`): every opaque draw again with
//!   its front faces culled and its vertices pushed out along their normals, drawn against the
//!   frame's depth (tested, not written) into a coverage mask: what shows outside the object is
//!   the outline. Width constant in pixels whatever the distance (`--outline-width PX`), or in
//!   world units (`--outline-width-world W`). A hard-edged mesh has split normals (a cube's
//!   corner is three vertices with three normals): pushed along them its faces move apart and
//!   the hull opens at every edge. The hull therefore uses *smoothed* normals (the average of
//!   the normals of every vertex at the same position in the draw), computed when the pass is
//!   made; `--outline-normals file` keeps the file's to show the gaps.
//! - **Glow** (`outline_glow_h`, `outline_glow_v`): the hull mask blurred (a separable Gaussian,
//!   σ = radius / 2) and added around the outline as light (`--outline-glow RADIUS`).
//! - **Sobel** (in `outline_composite`): lines where the view-space normals (Sobel gradient) or
//!   the depth (Sobel-weighted second difference, zero on every plane) change abruptly, above
//!   `--outline-depth-threshold` / `--outline-normal-threshold`: creases and silhouettes, none
//!   on flat faces. A fullscreen fragment pass rather than compute: on lavapipe storage-image
//!   stores are several times slower than a colour attachment's (ENVIRONMENT, docs/frame-cost.md).
//!
//! `outline_composite` writes `outline_out` from `hdr`: the outline colour where a line is, the
//! glow added. It runs before TAA and the post chain, so TAA and FXAA smooth the lines (the hull
//! mask itself is one sample per pixel, also under MSAA) and bloom sees the glow as light.
//! Colours are linear radiance like the scene's (black stays black through any tone curve).

use std::collections::HashMap;

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::Result;
use crate::gpu_types::{
    binding, spec, OutlineCompositeConstants, OutlineGlowConstants, OutlineHullConstants,
};
use crate::graph::{Clear, TargetDesc, TargetId, TargetTable, Use};
use crate::passes::forward::{vertex_binding, DEPTH_FORMAT, HDR_FORMAT, VELOCITY_FORMAT};
use crate::passes::post::{Input, PostDesc, PostPass, Push};
use crate::passes::tile::Kernels;
use crate::passes::{Pass, Recording};
use crate::scene::Scene;
use crate::shaders;
use crate::vk::buffer::{as_bytes, Buffer};
use crate::vk::pipeline::{self, ClipY, GraphicsDesc, PipelineCache, Specialization};
use crate::vk::shader;
use crate::vk::sync::Access;
use crate::vk::Device;

/// The hull's coverage and the glow: one channel each.
pub const MASK_FORMAT: vk::Format = vk::Format::R8_UNORM;

/// `--outline`: which lines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    Off,
    Hull,
    Sobel,
    Both,
}

/// Which normals push the hull out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum HullNormals {
    /// The file's (split at hard edges: the hull opens there).
    File,
    /// The average over the vertices at each position (closed hull).
    Smooth,
}

/// Creation-time settings (what passes and targets exist, the shaders' constants).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    pub hull: bool,
    pub sobel: bool,
    /// The glow's radius in pixels (with the hull); None: no glow.
    pub glow: Option<u32>,
    /// The hull's width is in pixels (else world units).
    pub pixels: bool,
    pub normals: HullNormals,
}

/// Per-frame settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    /// Pixels (Config::pixels) or world units.
    pub width: f32,
    pub color: [f32; 3],
    pub glow_color: [f32; 3],
    pub depth_threshold: f32,
    pub normal_threshold: f32,
}

impl Default for Params {
    /// Black lines 2 pixels wide; the glow a soft white light; Sobel lines at a 10 % depth step
    /// (view depths 1.11× apart) or a 23° crease (|Δn| = 0.4).
    fn default() -> Params {
        Params {
            width: 2.0,
            color: [0.0; 3],
            glow_color: [2.0, 2.0, 2.0],
            depth_threshold: 0.1,
            normal_threshold: 0.4,
        }
    }
}

/// The outline passes' targets.
#[derive(Clone, Copy, Debug)]
pub struct Targets {
    pub mask: TargetId,
    pub glow_half: TargetId,
    pub glow: TargetId,
    pub output: TargetId,
}

pub fn declare(table: &mut TargetTable) -> Targets {
    Targets {
        mask: table.add(TargetDesc::new("outline_mask", MASK_FORMAT).clear(Clear::Color([0.0; 4]))),
        glow_half: table.add(TargetDesc::new("outline_glow_h", MASK_FORMAT)),
        glow: table.add(TargetDesc::new("outline_glow", MASK_FORMAT)),
        output: table.add(TargetDesc::new("outline_out", HDR_FORMAT)),
    }
}

/// Each vertex's hull normal: the file's, or the normalised sum of the normals of every vertex
/// of the same draw at the same position (positions equal to 1e-5).
pub fn hull_normals(scene: &Scene, normals: HullNormals) -> Vec<[f32; 3]> {
    let mut out: Vec<[f32; 3]> = scene.vertices.iter().map(|v| v.normal).collect();
    if normals == HullNormals::File {
        return out;
    }
    let key = |p: [f32; 3]| p.map(|c| (f64::from(c) * 1e5).round() as i64);
    for draw in &scene.draws {
        let first = draw.first_index as usize;
        let indices = &scene.indices[first..first + draw.index_count as usize];
        let mut vertices: Vec<usize> = indices
            .iter()
            .map(|&i| (i as i64 + i64::from(draw.vertex_offset)) as usize)
            .collect();
        vertices.sort_unstable();
        vertices.dedup();
        let mut sums: HashMap<[i64; 3], glam::Vec3> = HashMap::new();
        for &v in &vertices {
            let vertex = &scene.vertices[v];
            *sums.entry(key(vertex.position)).or_default() += glam::Vec3::from(vertex.normal);
        }
        for &v in &vertices {
            let sum = sums[&key(scene.vertices[v].position)];
            if sum.length_squared() > 1e-12 {
                out[v] = sum.normalize().to_array();
            }
        }
    }
    out
}

/// The inverted hull into `outline_mask`.
pub struct HullPass {
    layout: vk::PipelineLayout,
    vertex: vk::ShaderModule,
    fragment: vk::ShaderModule,
    pipeline: vk::Pipeline,
    normals: Option<Buffer>,
    /// The opaque draws (blended ones have no outline: they write no depth to test against).
    draws: Vec<usize>,
    mask: TargetId,
    depth: TargetId,
    /// The velocity target the hull's pixels are written into, where a later pass reads it
    /// (TAA, motion blur): the outline then moves with its object.
    velocity: Option<TargetId>,
}

/// The targets the hull draws into: its mask, tested against `depth`, and the velocity where a
/// later pass reads it.
#[derive(Clone, Copy, Debug)]
pub struct HullTargets {
    pub mask: TargetId,
    pub depth: TargetId,
    pub velocity: Option<TargetId>,
}

impl HullPass {
    pub fn new(
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        scene: &Scene,
        config: Config,
        targets: HullTargets,
    ) -> Result<HullPass> {
        let HullTargets {
            mask,
            depth,
            velocity,
        } = targets;
        let mut made = HullPass {
            layout: vk::PipelineLayout::null(),
            vertex: vk::ShaderModule::null(),
            fragment: vk::ShaderModule::null(),
            pipeline: vk::Pipeline::null(),
            normals: None,
            draws: (0..scene.draws.len())
                .filter(|&i| !scene.materials[scene.draws[i].material].blend)
                .collect(),
            mask,
            depth,
            velocity,
        };
        match made.create(device, cache, frame_layout, scene, config) {
            Ok(()) => Ok(made),
            Err(e) => {
                Box::new(made).destroy(device);
                Err(e)
            }
        }
    }

    fn create(
        &mut self,
        device: &Device,
        cache: &PipelineCache,
        frame_layout: vk::DescriptorSetLayout,
        scene: &Scene,
        config: Config,
    ) -> Result<()> {
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX)
            .size(std::mem::size_of::<OutlineHullConstants>() as u32)];
        self.layout = pipeline::layout(device, "outline_hull", &[frame_layout], &push)?;
        let (vertex, fragment) = match self.velocity {
            Some(_) => (
                &shaders::OUTLINE_HULL_VELOCITY_VERT,
                &shaders::OUTLINE_HULL_VELOCITY_FRAG,
            ),
            None => (&shaders::OUTLINE_HULL_VERT, &shaders::OUTLINE_HULL_FRAG),
        };
        self.vertex = shader::module(device, vertex)?;
        self.fragment = shader::module(device, fragment)?;
        self.normals = Some(hull_normal_buffer(device, scene, config.normals)?);
        let (bindings, attributes) = hull_vertex_input();
        let constants =
            Specialization::new().with(spec::OUTLINE_SPEC_PIXELS, u32::from(config.pixels));
        self.pipeline = pipeline::graphics(
            device,
            cache,
            &GraphicsDesc {
                name: "outline_hull",
                layout: self.layout,
                vertex: self.vertex,
                fragment: Some(self.fragment),
                vertex_bindings: &bindings,
                vertex_attributes: &attributes,
                cull_mode: vk::CullModeFlags::FRONT,
                color_formats: match self.velocity {
                    Some(_) => &[MASK_FORMAT, VELOCITY_FORMAT],
                    None => &[MASK_FORMAT],
                },
                depth_format: Some(DEPTH_FORMAT),
                depth_compare: pipeline::REVERSED_Z_COMPARE,
                depth_write: false,
                depth_bias: false,
                blend: false,
                blend_also: None,
                samples: vk::SampleCountFlags::TYPE_1,
                specialization: Some(&constants),
            },
        )?;
        Ok(())
    }
}

/// The hull normals of `scene` ([`hull_normals`]) in a vertex buffer, one per vertex.
fn hull_normal_buffer(device: &Device, scene: &Scene, normals: HullNormals) -> Result<Buffer> {
    let normals = hull_normals(scene, normals);
    let bytes = as_bytes(&normals);
    let mut buffer = Buffer::new(
        device,
        "outline_hull_normals",
        bytes.len() as u64,
        vk::BufferUsageFlags::VERTEX_BUFFER,
        MemoryLocation::CpuToGpu,
    )?;
    buffer.write(0, bytes);
    Ok(buffer)
}

/// The hull's vertex input: the position from the scene's vertex buffer (binding 0), the hull
/// normal from its own (binding 1, three floats a vertex).
fn hull_vertex_input() -> (
    [vk::VertexInputBindingDescription; 2],
    [vk::VertexInputAttributeDescription; 2],
) {
    let bindings = [
        vertex_binding(),
        vk::VertexInputBindingDescription {
            binding: 1,
            stride: 12,
            input_rate: vk::VertexInputRate::VERTEX,
        },
    ];
    let attributes = [
        vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(crate::gpu_types::Vertex, position) as u32,
        },
        vk::VertexInputAttributeDescription {
            location: 1,
            binding: 1,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 0,
        },
    ];
    (bindings, attributes)
}

impl Pass for HullPass {
    fn name(&self) -> &str {
        "outline_hull"
    }

    fn uses(&self) -> Vec<Use> {
        let mut uses = vec![
            Use::read(self.depth, Access::DepthAttachmentRead),
            Use::write(self.mask, Access::ColorAttachmentWrite),
        ];
        // Updated in place: the forward pass's velocity stays where the hull does not cover.
        uses.extend(
            self.velocity
                .map(|v| Use::read(v, Access::ColorAttachmentWrite)),
        );
        uses
    }

    fn record(&self, r: &Recording) {
        let (device, cmd, raw) = (r.device, r.cmd, &r.device.raw);
        let extent = r.graph.extent();
        let mut colour = vec![r.attachment(self.mask)];
        colour.extend(self.velocity.map(|v| r.attachment(v)));
        let depth = r.attachment(self.depth);
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .layer_count(1)
            .color_attachments(&colour)
            .depth_attachment(&depth);
        pipeline::begin_rendering(device, cmd, &rendering, extent, ClipY::Up);
        let normals = self.normals.as_ref().expect("made at creation");
        let width = r.inputs.params.outline.width;
        // SAFETY: `cmd` is recording inside the rendering; the pipeline, set and push range
        // match the layout; both vertex buffers and the index buffer live as long as the pass.
        unsafe {
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            raw.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                binding::FRAME_SET,
                &[r.frame_set],
                &[],
            );
            raw.cmd_bind_vertex_buffers(cmd, 0, &[r.scene.vertex_buffer.raw, normals.raw], &[0, 0]);
            raw.cmd_bind_index_buffer(cmd, r.scene.index_buffer.raw, 0, vk::IndexType::UINT32);
            for &index in &self.draws {
                let previous = r.inputs.previous_transforms[index];
                let constants = OutlineHullConstants {
                    world_from_object: r.inputs.transforms[index].to_cols_array_2d(),
                    width,
                    previous_rows: [0, 1, 2].map(|i| previous.row(i).to_array()),
                    ..OutlineHullConstants::default()
                };
                raw.cmd_push_constants(
                    cmd,
                    self.layout,
                    vk::ShaderStageFlags::VERTEX,
                    0,
                    as_bytes(std::slice::from_ref(&constants)),
                );
                r.scene.draws[index].record(device, cmd);
            }
            raw.cmd_end_rendering(cmd);
        }
    }

    fn destroy(self: Box<Self>, device: &Device) {
        // SAFETY: the device is idle; null handles are ignored.
        unsafe {
            device.raw.destroy_pipeline(self.pipeline, None);
            device.raw.destroy_shader_module(self.vertex, None);
            device.raw.destroy_shader_module(self.fragment, None);
            device.raw.destroy_pipeline_layout(self.layout, None);
        }
        if let Some(buffer) = self.normals {
            buffer.destroy(device);
        }
    }
}

/// What the composite reads besides the outlines' own targets.
#[derive(Clone, Copy, Debug)]
pub struct Sources {
    pub hdr: TargetId,
    pub depth: TargetId,
    pub normals: TargetId,
}

/// The glow's two blur passes (with the hull and a glow radius) and the composite, each with
/// the kernel `kernels` gives it.
pub fn post_passes(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    config: Config,
    targets: Targets,
    (sources, kernels): (Sources, Kernels),
) -> Result<Vec<PostPass>> {
    let glow = config.glow.filter(|_| config.hull);
    let mut descs = Vec::new();
    if let Some(radius) = glow {
        for desc in glow_descs(radius, targets) {
            descs.push((
                desc,
                Some((kernels.outline_glow, &shaders::OUTLINE_GLOW_COMP)),
            ));
        }
    }
    let composite = composite_desc(config, glow, targets, sources);
    let twin = (kernels.outline_composite, &shaders::OUTLINE_COMPOSITE_COMP);
    descs.push((composite, Some(twin)));
    crate::passes::post::make_twinned(device, cache, frame_layout, table, descs)
}

/// `outline_glow_h` and `outline_glow_v`: the hull mask blurred along x, then along y, by a
/// Gaussian of σ = `radius` / 2 (at least half a pixel) cut at `radius` pixels.
fn glow_descs(radius: u32, targets: Targets) -> Vec<PostDesc<'static>> {
    let mut descs = Vec::new();
    for (name, direction, input, output) in [
        (
            "outline_glow_h",
            [1.0, 0.0],
            targets.mask,
            targets.glow_half,
        ),
        (
            "outline_glow_v",
            [0.0, 1.0],
            targets.glow_half,
            targets.glow,
        ),
    ] {
        descs.push(PostDesc {
            name: name.into(),
            fragment: &shaders::OUTLINE_GLOW_FRAG,
            specialization: Specialization::new(),
            inputs: vec![Input::texels(input)],
            output,
            output_mip: None,
            push_bytes: std::mem::size_of::<OutlineGlowConstants>() as u32,
            constants: Box::new(move |_| {
                Push::of(&OutlineGlowConstants {
                    direction,
                    sigma: (radius as f32 * 0.5).max(0.5),
                    radius: radius as i32,
                })
            }),
        });
    }
    descs
}

/// `outline_composite`: `hdr` with the hull's and the Sobel lines in the outline colour and the
/// glow (`glow`: its radius, when it is on) added.
fn composite_desc(
    config: Config,
    glow: Option<u32>,
    targets: Targets,
    sources: Sources,
) -> PostDesc<'static> {
    // Absent inputs are bound to `hdr` (never read: the constants compile their reads out).
    let or_hdr = |on: bool, target: TargetId| Input::texels(if on { target } else { sources.hdr });
    PostDesc {
        name: "outline_composite".into(),
        fragment: &shaders::OUTLINE_COMPOSITE_FRAG,
        specialization: Specialization::new()
            .with(spec::OUTLINE_SPEC_HULL, u32::from(config.hull))
            .with(spec::OUTLINE_SPEC_SOBEL, u32::from(config.sobel))
            .with(spec::OUTLINE_SPEC_GLOW, u32::from(glow.is_some())),
        inputs: vec![
            Input::texels(sources.hdr),
            or_hdr(config.hull, targets.mask),
            or_hdr(glow.is_some(), targets.glow),
            or_hdr(config.sobel, sources.depth),
            or_hdr(config.sobel, sources.normals),
        ],
        output: targets.output,
        output_mip: None,
        push_bytes: std::mem::size_of::<OutlineCompositeConstants>() as u32,
        constants: Box::new(|inputs| {
            let p = &inputs.params.outline;
            let [r, g, b] = p.color;
            let [gr, gg, gb] = p.glow_color;
            Push::of(&OutlineCompositeConstants {
                color: [r, g, b, 0.0],
                glow: [gr, gg, gb, 0.0],
                depth_threshold: p.depth_threshold,
                normal_threshold: p.normal_threshold,
                pad0: 0.0,
                pad1: 0.0,
            })
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cube's corner is three vertices with three face normals; smoothed, all three point
    /// along the corner's diagonal, and a vertex alone keeps its normal.
    #[test]
    fn smoothing_joins_split_normals_at_shared_positions() {
        let scene = crate::scene::gltf::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/default.glb"),
        )
        .unwrap();
        let smooth = hull_normals(&scene, HullNormals::Smooth);
        let file = hull_normals(&scene, HullNormals::File);
        assert_eq!(smooth.len(), scene.vertices.len());
        // Some vertex of the scene shares its position with a vertex of another normal (the
        // cubes), and after smoothing all vertices at one position agree.
        let split = split_positions(&scene, &file);
        assert!(split > 0, "the default scene has hard-edged meshes");
        for v in &smooth {
            let length = glam::Vec3::from(*v).length();
            assert!((length - 1.0).abs() < 1e-4, "{v:?}");
        }
        let corners = smoothed_cube_corners(&scene, &file, &smooth);
        assert!(corners >= 8, "{corners} cube corners in the default scene");
    }

    /// A position to 1e-5, as the smoothing keys it.
    fn position_key(position: [f32; 3]) -> [i64; 3] {
        position.map(|c| (f64::from(c) * 1e5).round() as i64)
    }

    /// The positions of the whole scene at which vertices of different `file` normals meet.
    fn split_positions(scene: &Scene, file: &[[f32; 3]]) -> usize {
        let mut by_position: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for (i, v) in scene.vertices.iter().enumerate() {
            by_position
                .entry(position_key(v.position))
                .or_default()
                .push(i);
        }
        by_position
            .values()
            .filter(|group| group.iter().any(|&i| file[i] != file[group[0]]))
            .count()
    }

    /// The vertices of `draw`, grouped by position.
    fn draw_groups(scene: &Scene, draw: &crate::scene::Draw) -> HashMap<[i64; 3], Vec<usize>> {
        let first = draw.first_index as usize;
        let mut vertices: Vec<usize> = scene.indices[first..first + draw.index_count as usize]
            .iter()
            .map(|&i| (i as i64 + i64::from(draw.vertex_offset)) as usize)
            .collect();
        vertices.sort_unstable();
        vertices.dedup();
        let mut groups: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for &v in &vertices {
            let key = position_key(scene.vertices[v].position);
            groups.entry(key).or_default().push(v);
        }
        groups
    }

    /// The cube corners of the scene, each checked: within one draw, three vertices at one
    /// position with three different axis normals; smoothed, all three point along the corner's
    /// diagonal (±1, ±1, ±1)/√3. (Grouped per draw as the smoothing is: two draws may share
    /// object-space positions.)
    fn smoothed_cube_corners(scene: &Scene, file: &[[f32; 3]], smooth: &[[f32; 3]]) -> usize {
        let mut corners = 0;
        for draw in &scene.draws {
            for group in draw_groups(scene, draw).values() {
                let axis = |i: usize| file[i].iter().filter(|c| c.abs() > 0.99).count() == 1;
                let distinct = group
                    .iter()
                    .all(|&a| group.iter().filter(|&&b| file[b] == file[a]).count() == 1);
                if group.len() == 3 && group.iter().all(|&i| axis(i)) && distinct {
                    corners += 1;
                    for &i in group {
                        for c in smooth[i] {
                            let expected = 1.0 / 3f32.sqrt();
                            assert!((c.abs() - expected).abs() < 1e-4, "{:?}", smooth[i]);
                        }
                    }
                }
            }
        }
        corners
    }
}
