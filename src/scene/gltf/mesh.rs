//! Mesh primitives: triangle lists read into the scene's vertex and index buffers, one draw per
//! primitive, every index checked against the vertex count, flat normals where the file has none.

use glam::{Mat4, Vec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use gltf::Semantic;

use crate::error::Result;
use crate::gpu_types::Vertex;
use crate::scene::{Aabb, Draw};

use super::Loader;

impl Loader<'_> {
    /// One triangle-list primitive of a node's mesh as a draw with its own vertices and indices;
    /// other modes, and primitives with a position that is not finite in world space, are
    /// skipped with a warning.
    pub(super) fn primitive(
        &mut self,
        name: &str,
        mesh: &gltf::Mesh,
        primitive: &gltf::Primitive,
        world: Mat4,
    ) -> Result<()> {
        let label = format!("mesh {} primitive {}", mesh.index(), primitive.index());
        if primitive.mode() != Mode::Triangles {
            log::warn!(
                "{}: {label} has mode {:?}; only triangle lists are drawn, skipped",
                self.path.display(),
                primitive.mode()
            );
            return Ok(());
        }
        self.check_attributes(&label, primitive)?;
        let buffers = self.buffers;
        let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let positions: Vec<[f32; 3]> = reader
            .read_positions()
            .map(Iterator::collect)
            .unwrap_or_default();
        let normals: Option<Vec<[f32; 3]>> = reader.read_normals().map(Iterator::collect);
        let uvs: Option<Vec<[f32; 2]>> = reader.read_tex_coords(0).map(|t| t.into_f32().collect());
        let uvs1: Option<Vec<[f32; 2]>> = reader.read_tex_coords(1).map(|t| t.into_f32().collect());
        let tangents: Option<Vec<[f32; 4]>> = reader.read_tangents().map(Iterator::collect);
        if !self.finite_in_world(name, mesh, primitive, world, &positions) {
            return Ok(());
        }
        let count = positions.len();
        let mut indices = self.checked_indices(
            &label,
            reader.read_indices().map(|i| i.into_u32().collect()),
            count,
        )?;
        let mut vertices: Vec<Vertex> = (0..count)
            .map(|i| Vertex {
                position: positions[i],
                normal: normals.as_ref().map_or([0.0; 3], |n| n[i]),
                uv: uvs.as_ref().map_or([0.0; 2], |t| t[i]),
                tangent: tangents.as_ref().map_or([0.0; 4], |t| t[i]),
                uv1: uvs1.as_ref().map_or([0.0; 2], |t| t[i]),
            })
            .collect();
        if normals.is_none() {
            // glTF 2.0 §3.7.2.1: without NORMAL, clients must compute flat normals.
            (vertices, indices) = flat_normals(&vertices, &indices);
        }
        self.push_draw(name, primitive, world, vertices, indices);
        Ok(())
    }

    /// Checks the accessors the primitive is read through: POSITION (required), NORMAL, TANGENT,
    /// TEXCOORD_0 and _1, and the indices.
    fn check_attributes(&self, label: &str, primitive: &gltf::Primitive) -> Result<()> {
        let float = [DataType::F32];
        let position = primitive
            .get(&Semantic::Positions)
            .ok_or_else(|| self.error(format!("{label} has no POSITION")))?;
        self.check_accessor(&position, "POSITION", &float, Dimensions::Vec3)?;
        if let Some(a) = primitive.get(&Semantic::Normals) {
            self.check_accessor(&a, "NORMAL", &float, Dimensions::Vec3)?;
        }
        if let Some(a) = primitive.get(&Semantic::Tangents) {
            self.check_accessor(&a, "TANGENT", &float, Dimensions::Vec4)?;
        }
        for set in 0..2 {
            if let Some(a) = primitive.get(&Semantic::TexCoords(set)) {
                self.check_accessor(
                    &a,
                    &format!("TEXCOORD_{set}"),
                    &[DataType::F32, DataType::U8, DataType::U16],
                    Dimensions::Vec2,
                )?;
            }
        }
        if let Some(a) = primitive.indices() {
            self.check_accessor(
                &a,
                "indices",
                &[DataType::U8, DataType::U16, DataType::U32],
                Dimensions::Scalar,
            )?;
        }
        Ok(())
    }

    /// The primitive's indices as read (0..count without an index accessor), each checked against
    /// the vertex count `count`; a trailing partial triangle is dropped with a warning.
    fn checked_indices(
        &self,
        label: &str,
        read: Option<Vec<u32>>,
        count: usize,
    ) -> Result<Vec<u32>> {
        let mut indices: Vec<u32> = match read {
            Some(i) => i,
            None => (0..count as u32).collect(),
        };
        if let Some((at, &index)) = indices
            .iter()
            .enumerate()
            .find(|(_, &i)| i as usize >= count)
        {
            return Err(self.error(format!(
                "{label}: index {index} (at position {at}) is past the vertex count {count}"
            )));
        }
        if !indices.len().is_multiple_of(3) {
            log::warn!(
                "{}: {label} has {} indices, not a multiple of 3; the last triangle is dropped",
                self.path.display(),
                indices.len()
            );
            indices.truncate(indices.len() / 3 * 3);
        }
        Ok(indices)
    }

    /// Appends the primitive's geometry to the scene's buffers as one draw, with its world-space
    /// bounds and its material (glTF's default, kept last, when it names none).
    fn push_draw(
        &mut self,
        name: &str,
        primitive: &gltf::Primitive,
        world: Mat4,
        vertices: Vec<Vertex>,
        indices: Vec<u32>,
    ) {
        let mut bounds = Aabb::EMPTY;
        for v in &vertices {
            bounds.extend(world.transform_point3(Vec3::from(v.position)));
        }
        let material = primitive
            .material()
            .index()
            .unwrap_or(self.scene.materials.len() - 1);
        self.scene.draws.push(Draw {
            name: name.to_string(),
            first_index: self.scene.indices.len() as u32,
            index_count: indices.len() as u32,
            vertex_offset: self.scene.vertices.len() as i32,
            world_from_object: world,
            material,
            bounds,
        });
        self.scene.vertices.extend(vertices);
        self.scene.indices.extend(indices);
    }

    /// Whether every position of the primitive is finite in world space. A position past f32's
    /// range after the node transforms (or NaN/Inf in the file) would make the frame's bounds,
    /// and so the camera's depth range and the shadow frusta, infinite: nothing would be drawn.
    /// Such a primitive is left out with a warning naming the node, mesh, primitive and the
    /// file's vertex.
    fn finite_in_world(
        &mut self,
        name: &str,
        mesh: &gltf::Mesh,
        primitive: &gltf::Primitive,
        world: Mat4,
        positions: &[[f32; 3]],
    ) -> bool {
        let Some((i, p)) = positions
            .iter()
            .map(|&p| world.transform_point3(Vec3::from(p)))
            .enumerate()
            .find(|(_, p)| !p.is_finite())
        else {
            return true;
        };
        let node = match name.starts_with("node ") {
            true => name.to_string(),
            false => format!("node {name:?}"),
        };
        let mesh_name = mesh.name().map_or(String::new(), |n| format!(" {n:?}"));
        let what = format!(
            "{node} (mesh {}{mesh_name}, primitive {}): vertex {i} is at {p} after the node \
             transforms, not a finite position",
            mesh.index(),
            primitive.index()
        );
        log::warn!(
            "{}: {what}; that primitive is not drawn",
            self.path.display()
        );
        self.non_finite.push(what);
        false
    }
}

/// Un-indexes a triangle list and gives each triangle its face normal.
fn flat_normals(vertices: &[Vertex], indices: &[u32]) -> (Vec<Vertex>, Vec<u32>) {
    let mut flat = Vec::with_capacity(indices.len());
    for triangle in indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(vertices[triangle[k] as usize].position));
        let normal = (b - a).cross(c - a).normalize_or_zero().to_array();
        for &index in triangle {
            flat.push(Vertex {
                normal,
                ..vertices[index as usize]
            });
        }
    }
    let count = flat.len() as u32;
    (flat, (0..count).collect())
}
