//! A bounding volume hierarchy over the scene's world-space triangles, for any-hit shadow rays
//! and closest-hit queries (which triangle a point lies on).
//!
//! Built top-down by splitting at the median centroid along the longest axis of the centroids'
//! box: simple, O(n log n), and good enough for scenes of thousands of triangles; leaves hold up
//! to `LEAF_SIZE` triangles. Rays use the slab test and Möller–Trumbore (1997).

use glam::Vec3;

use crate::scene::Scene;

/// Triangles per leaf: below this a split costs more box tests than it saves triangle tests.
const LEAF_SIZE: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    min: Vec3,
    max: Vec3,
    /// Leaf: first triangle; inner node: index of the left child (the right one follows it).
    first: u32,
    /// Triangles in a leaf; 0 for an inner node.
    count: u32,
}

pub struct Bvh {
    nodes: Vec<Node>,
    triangles: Vec<[Vec3; 3]>,
    /// Each stored triangle's index in the list the BVH was built from.
    ids: Vec<u32>,
}

/// The nearest triangle a ray meets: its index in the list the BVH was built from, the ray
/// parameter, and the barycentric coordinates (u, v) of the hit (weights of vertices 1 and 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub triangle: usize,
    pub t: f32,
    pub u: f32,
    pub v: f32,
}

/// The draws the truths trace: all but alpha-BLEND ones, which cast no shadow and are not in
/// the depth buffer SSAO reads (the renderer leaves them out of both).
fn opaque_draws(scene: &Scene) -> impl Iterator<Item = &crate::scene::Draw> {
    scene
        .draws
        .iter()
        .filter(|d| !scene.materials[d.material].blend)
}

/// Every triangle's three vertex normals, in world space (the cofactor of each draw's
/// transform, normalised), in the order of [`scene_triangles`].
pub fn scene_vertex_normals(scene: &Scene) -> Vec<[Vec3; 3]> {
    let mut normals = Vec::new();
    for draw in opaque_draws(scene) {
        let m = glam::Mat3::from_mat4(draw.world_from_object);
        let cofactor = glam::Mat3::from_cols(
            m.y_axis.cross(m.z_axis),
            m.z_axis.cross(m.x_axis),
            m.x_axis.cross(m.y_axis),
        );
        let indices = &scene.indices
            [draw.first_index as usize..(draw.first_index + draw.index_count) as usize];
        for t in indices.chunks_exact(3) {
            normals.push([0, 1, 2].map(|k| {
                let vertex = &scene.vertices[(draw.vertex_offset + t[k] as i32) as usize];
                (cofactor * Vec3::from(vertex.normal)).normalize_or_zero()
            }));
        }
    }
    normals
}

/// Every triangle of every draw but the alpha-blended ones, in world space.
pub fn scene_triangles(scene: &Scene) -> Vec<[Vec3; 3]> {
    let mut triangles = Vec::new();
    for draw in opaque_draws(scene) {
        let indices = &scene.indices
            [draw.first_index as usize..(draw.first_index + draw.index_count) as usize];
        for t in indices.chunks_exact(3) {
            triangles.push([0, 1, 2].map(|k| {
                let vertex = &scene.vertices[(draw.vertex_offset + t[k] as i32) as usize];
                draw.world_from_object
                    .transform_point3(Vec3::from(vertex.position))
            }));
        }
    }
    triangles
}

impl Bvh {
    pub fn new(triangles: Vec<[Vec3; 3]>) -> Bvh {
        let mut nodes = Vec::with_capacity(2 * triangles.len() / LEAF_SIZE + 1);
        nodes.push(Node {
            min: Vec3::ZERO,
            max: Vec3::ZERO,
            first: 0,
            count: 0,
        });
        let count = triangles.len();
        let mut tagged: Vec<([Vec3; 3], u32)> = triangles
            .into_iter()
            .enumerate()
            .map(|(i, t)| (t, i as u32))
            .collect();
        build(&mut nodes, &mut tagged, 0, 0, count);
        let (triangles, ids) = tagged.into_iter().unzip();
        Bvh {
            nodes,
            triangles,
            ids,
        }
    }

    /// The nearest triangle on the ray `origin + t·direction`, 0 < t < `t_max`.
    pub fn closest(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<Hit> {
        let inverse = direction.recip();
        let mut stack = [0u32; 64];
        let mut top = usize::from(!self.triangles.is_empty());
        let mut best: Option<Hit> = None;
        let mut limit = t_max;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if !slab_hit(node.min, node.max, origin, inverse, limit) {
                continue;
            }
            if node.count > 0 {
                for k in node.first as usize..(node.first + node.count) as usize {
                    if let Some((t, u, v)) = intersect(&self.triangles[k], origin, direction) {
                        if t < limit {
                            limit = t;
                            best = Some(Hit {
                                triangle: self.ids[k] as usize,
                                t,
                                u,
                                v,
                            });
                        }
                    }
                }
            } else if top + 2 <= stack.len() {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
            }
        }
        best
    }

    /// Whether anything lies on the ray `origin + t·direction`, 0 < t < `t_max`.
    pub fn occluded(&self, origin: Vec3, direction: Vec3, t_max: f32) -> bool {
        if self.triangles.is_empty() {
            return false;
        }
        let inverse = direction.recip();
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if !slab_hit(node.min, node.max, origin, inverse, t_max) {
                continue;
            }
            if node.count > 0 {
                let range = node.first as usize..(node.first + node.count) as usize;
                if self.triangles[range]
                    .iter()
                    .any(|t| triangle_hit(t, origin, direction, t_max))
                {
                    return true;
                }
            } else if top + 2 <= stack.len() {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
            }
        }
        false
    }
}

fn bounds(triangles: &[([Vec3; 3], u32)]) -> (Vec3, Vec3) {
    triangles.iter().flat_map(|(t, _)| t).fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

fn build(
    nodes: &mut Vec<Node>,
    triangles: &mut [([Vec3; 3], u32)],
    index: usize,
    first: usize,
    count: usize,
) {
    let (min, max) = bounds(&triangles[first..first + count]);
    if count <= LEAF_SIZE {
        nodes[index] = Node {
            min,
            max,
            first: first as u32,
            count: count as u32,
        };
        return;
    }
    let centroid = |t: &[Vec3; 3]| (t[0] + t[1] + t[2]) / 3.0;
    let (cmin, cmax) = triangles[first..first + count].iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), (t, _)| {
            let c = centroid(t);
            (lo.min(c), hi.max(c))
        },
    );
    let extent = cmax - cmin;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let half = count / 2;
    triangles[first..first + count].select_nth_unstable_by(half, |a, b| {
        centroid(&a.0)[axis].total_cmp(&centroid(&b.0)[axis])
    });
    let left = nodes.len();
    nodes.push(Node {
        min,
        max,
        first: 0,
        count: 0,
    });
    nodes.push(Node {
        min,
        max,
        first: 0,
        count: 0,
    });
    nodes[index] = Node {
        min,
        max,
        first: left as u32,
        count: 0,
    };
    build(nodes, triangles, left, first, half);
    build(nodes, triangles, left + 1, first + half, count - half);
}

fn slab_hit(min: Vec3, max: Vec3, origin: Vec3, inverse: Vec3, t_max: f32) -> bool {
    let t0 = (min - origin) * inverse;
    let t1 = (max - origin) * inverse;
    // NaN (0 × ∞ for rays in a slab's plane) falls out of min/max and keeps the box.
    let near = t0.min(t1).max_element().max(0.0);
    let far = t0.max(t1).min_element().min(t_max);
    near <= far
}

/// Möller–Trumbore: (t, u, v) of a hit at t > 0, on either face.
fn intersect(t: &[Vec3; 3], origin: Vec3, direction: Vec3) -> Option<(f32, f32, f32)> {
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let p = direction.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-20 {
        return None;
    }
    let inverse = 1.0 / det;
    let s = origin - t[0];
    let u = s.dot(p) * inverse;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = direction.dot(q) * inverse;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let distance = e2.dot(q) * inverse;
    (distance > 0.0).then_some((distance, u, v))
}

/// Möller–Trumbore; hits with 0 < t < t_max count, on either face.
fn triangle_hit(t: &[Vec3; 3], origin: Vec3, direction: Vec3, t_max: f32) -> bool {
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let p = direction.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-20 {
        return false;
    }
    let inverse = 1.0 / det;
    let s = origin - t[0];
    let u = s.dot(p) * inverse;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = s.cross(e1);
    let v = direction.dot(q) * inverse;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let distance = e2.dot(q) * inverse;
    distance > 0.0 && distance < t_max
}
