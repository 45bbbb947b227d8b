//! The scene's draws as every pass that draws the scene records them (the forward pass, the
//! depth prepass, the shadow passes, the outlines, the classic baseline): the vertex layout, each
//! draw's material bits and constants, and the recording of one draw.

use ash::vk;
use glam::{Mat4, Vec3};

use crate::gpu_types::{
    binding, DrawConstants, Vertex, MATERIAL_ALPHA_MASK, MATERIAL_BASE_COLOR_TEXTURE,
    MATERIAL_BLEND, MATERIAL_DOUBLE_SIDED, MATERIAL_EMISSIVE_TEXTURE, MATERIAL_NORMAL_TEXTURE,
};
use crate::passes::Recording;
use crate::scene::{Material, Scene};
use crate::vk::buffer::as_bytes;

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
fn material_code(material: &Material) -> u32 {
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

/// Draw `draw_index`'s constants from its material (the transform is set at each recording).
fn draw_constants(material: &Material, draw_index: u32) -> DrawConstants {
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
