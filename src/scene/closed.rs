//! Which draws are closed, outward-wound surfaces: every edge shared by exactly two triangles
//! that run it in opposite directions, and a positive enclosed volume in world space.
//!
//! For such a surface a ray from the light enters through a face turned towards the light before
//! it leaves through one turned away, and the rasteriser's edge rules cover every texel centre
//! of its outline exactly once with the faces turned towards the light. So a depth map drawn with
//! the faces turned away culled holds the same nearest depth as one drawn with both faces, at
//! about half the rasterised area (a plate's bottom face covers as many texels as its top). An
//! open mesh (a quad, a leaf, a fence) keeps both faces: seen from behind, its back faces are all
//! it has to cast with.

use std::collections::HashMap;

use glam::Vec3;

use crate::gpu_types::Vertex;
use crate::scene::Draw;

/// Positions closer than this fraction of the draw's bounds diagonal are one vertex: meshes
/// duplicate vertices along uv seams, and a seam's two copies differ by rounding (a sphere's
/// φ = 0 and φ = 2π). A wrongly welded pair can only make a mesh look open, which costs the
/// culling and nothing else.
const WELD_FRACTION: f32 = 1e-5;

/// Whether `draw` is a closed surface wound outwards in world space (counter-clockwise seen from
/// outside at its transform: a mirroring transform reverses it).
/// `vertices` and `indices` are the scene's, which `draw` indexes.
pub fn closed_outward(vertices: &[Vertex], indices: &[u32], draw: &Draw) -> bool {
    let range = draw.first_index as usize..(draw.first_index + draw.index_count) as usize;
    let Some(indices) = indices.get(range) else {
        return false;
    };
    let positions: Option<Vec<Vec3>> = indices
        .iter()
        .map(|&i| {
            let at = usize::try_from(i64::from(draw.vertex_offset) + i64::from(i)).ok()?;
            Some(Vec3::from(vertices.get(at)?.position))
        })
        .collect();
    let Some(positions) = positions else {
        return false;
    };
    if positions.len() < 12 || !positions.iter().all(|p| p.is_finite()) {
        return false;
    }
    let (min, max) = positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let cell = (max - min).length() * WELD_FRACTION;
    if cell <= 0.0 {
        return false;
    }
    let key = |p: Vec3| ((p - min) / cell).round().as_ivec3().to_array();
    let mut edges: HashMap<([i32; 3], [i32; 3]), i32> = HashMap::new();
    let mut volume = 0.0f64;
    for t in positions.chunks_exact(3) {
        let k = [key(t[0]), key(t[1]), key(t[2])];
        for e in 0..3 {
            *edges.entry((k[e], k[(e + 1) % 3])).or_default() += 1;
        }
        volume += f64::from(t[0].dot(t[1].cross(t[2])));
    }
    let manifold = edges
        .iter()
        .all(|(&(a, b), &count)| edges.get(&(b, a)) == Some(&count));
    let mirrored = glam::Mat3::from_mat4(draw.world_from_object).determinant() < 0.0;
    manifold && (volume > 0.0) != mirrored
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Aabb;
    use glam::Mat4;

    /// Whether one draw over `triangles` at `world_from_object` is closed and outward.
    fn closed(triangles: &[[Vec3; 3]], world_from_object: Mat4) -> bool {
        let vertices: Vec<Vertex> = triangles
            .iter()
            .flatten()
            .map(|p| Vertex {
                position: p.to_array(),
                ..Vertex::default()
            })
            .collect();
        let indices: Vec<u32> = (0..vertices.len() as u32).collect();
        let draw = Draw {
            name: "test".into(),
            first_index: 0,
            index_count: indices.len() as u32,
            vertex_offset: 0,
            world_from_object,
            material: 0,
            bounds: Aabb::EMPTY,
        };
        closed_outward(&vertices, &indices, &draw)
    }

    /// The unit cube's twelve triangles, counter-clockwise from outside.
    fn cube() -> Vec<[Vec3; 3]> {
        let mut triangles = Vec::new();
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let n = Vec3::AXES[axis] * sign;
                let u = Vec3::AXES[(axis + 1) % 3];
                let v = n.cross(u);
                let corner = |s: f32, t: f32| (n + u * s + v * t) * 0.5;
                let (a, b, c, d) = (
                    corner(-1.0, -1.0),
                    corner(1.0, -1.0),
                    corner(1.0, 1.0),
                    corner(-1.0, 1.0),
                );
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
        triangles
    }

    #[test]
    fn a_cube_is_closed_and_outward_and_its_open_or_inverted_forms_are_not() {
        let cube = cube();
        assert!(closed(&cube, Mat4::IDENTITY));
        // One face missing: open.
        assert!(!closed(&cube[..10], Mat4::IDENTITY));
        // Wound inwards: closed, but its faces towards the light are the far ones.
        let inverted: Vec<[Vec3; 3]> = cube.iter().map(|t| [t[0], t[2], t[1]]).collect();
        assert!(!closed(&inverted, Mat4::IDENTITY));
        // A mirroring transform turns the inward winding outward in world space, and back.
        let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        assert!(closed(&inverted, mirror));
        assert!(!closed(&cube, mirror));
        // A seam's duplicated vertex, off by rounding, is still one vertex.
        let mut seamed = cube.clone();
        seamed[0][0] += Vec3::splat(1e-7);
        assert!(closed(&seamed, Mat4::IDENTITY));
    }
}
