//! glTF 2.0 loading (`.gltf` with external files or data URIs, and `.glb`) through the `gltf`
//! crate. Every accessor is checked against its buffer view and buffer before it is read, and
//! every index against the vertex count, so a broken file is an error naming what is wrong.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Mat4, Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use gltf::Semantic;

use crate::error::{Error, Result};
use crate::gpu_types::Vertex;
use crate::input;
use crate::scene::animation::Animation;
use crate::scene::{
    Aabb, Camera, Draw, Light, LightKind, Material, SamplerDesc, Scene, Texture, UvMap, Wrap,
};

/// Node hierarchies deeper than this are treated as cyclic (glTF forbids cycles; a broken file
/// must not overflow the stack).
const MAX_NODE_DEPTH: usize = 256;

pub fn load(path: &Path) -> Result<Scene> {
    let scene_error = |message: String| Error::Scene {
        path: path.to_path_buf(),
        message,
    };
    let bytes = input::read_file(path, "scene", input::MAX_SCENE_FILE_BYTES)?;
    // Parsed first without validation, so that an unsupported required extension is our error
    // naming it (the gltf crate's validation refuses it with a message of its own); then
    // validated.
    let unvalidated = gltf::Gltf::from_slice_without_validation(&bytes)
        .map_err(|e| scene_error(format!("not valid glTF: {e}")))?;
    check_extensions(&unvalidated.document, path)?;
    let gltf = gltf::Gltf {
        document: gltf::Document::from_json(unvalidated.document.into_json())
            .map_err(|e| scene_error(format!("not valid glTF: {e}")))?,
        blob: unvalidated.blob,
    };
    let base = path.parent().unwrap_or(Path::new("."));
    let buffers = load_buffers(&gltf.document, gltf.blob.as_deref(), base, path)?;
    let mut loader = Loader {
        path,
        base,
        buffers: &buffers,
        images: HashMap::new(),
        decoded_bytes: 0,
        texture_slots: HashMap::new(),
        scene: Scene {
            path: path.to_path_buf(),
            vertices: Vec::new(),
            indices: Vec::new(),
            draws: Vec::new(),
            materials: Vec::new(),
            textures: Vec::new(),
            lights: Vec::new(),
            camera: None,
            cameras: Vec::new(),
            bounds: Aabb::EMPTY,
            animation: None,
        },
        draw_nodes: Vec::new(),
        camera_node: None,
        non_finite: Vec::new(),
    };
    for material in gltf.document.materials() {
        let converted = loader.material(&material)?;
        loader.scene.materials.push(converted);
    }
    // Primitives without a material use glTF's default material, kept last.
    loader.scene.materials.push(Material::default());
    let root = gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next())
        .ok_or_else(|| scene_error("the file has no scene".into()))?;
    for node in root.nodes() {
        loader.node(&node, Mat4::IDENTITY, 0)?;
    }
    if loader.scene.draws.is_empty() && !loader.non_finite.is_empty() {
        let more = match loader.non_finite.len() - 1 {
            0 => String::new(),
            n => format!(" (and {n} more primitives like it)"),
        };
        return Err(scene_error(format!(
            "nothing left to draw: {}{more}; scale the node or the mesh down so its positions \
             stay within f32's range",
            loader.non_finite[0]
        )));
    }
    let (draw_nodes, camera_node) = (loader.draw_nodes.clone(), loader.camera_node);
    let animation = animation(&gltf.document, &loader, draw_nodes, camera_node)?;
    let mut scene = loader.scene;
    scene.bounds = scene
        .draws
        .iter()
        .fold(Aabb::EMPTY, |b, d| b.union(&d.bounds));
    if let Some(a) = &animation {
        scene.bounds = animated_bounds(&scene, a);
    }
    scene.animation = animation;
    scene.order_lights();
    log::info!(
        "{}: {} draws, {} vertices, {} triangles, {} textures, {} lights",
        path.display(),
        scene.draws.len(),
        scene.vertices.len(),
        scene.indices.len() / 3,
        scene.textures.len(),
        scene.lights.len()
    );
    Ok(scene)
}

/// The file's animation channels with its node hierarchy, or None when it has no animation (or
/// only channels this renderer does not play). Errors name the animation and the channel.
fn animation(
    document: &gltf::Document,
    loader: &Loader,
    draw_nodes: Vec<usize>,
    camera_node: Option<usize>,
) -> Result<Option<Animation>> {
    use crate::scene::animation::{Channel, Interpolation, Node, Property};
    use gltf::animation::util::ReadOutputs;
    let (buffers, path) = (loader.buffers, loader.path);
    let error = |message: String| Error::Scene {
        path: path.to_path_buf(),
        message,
    };
    let mut channels = Vec::new();
    for animation in document.animations() {
        let name = animation.name().map_or_else(
            || format!("animation {}", animation.index()),
            |n| format!("animation {n:?}"),
        );
        for channel in animation.channels() {
            let what = format!("{name} channel {}", channel.index());
            let target = channel.target();
            // The gltf crate does not validate a channel's target node (its `node()` would
            // panic on a bad index): checked here.
            let node_index = document.as_json().animations[animation.index()].channels
                [channel.index()]
            .target
            .node
            .value();
            if node_index >= document.nodes().len() {
                return Err(error(format!(
                    "{what} targets node {node_index}, but the file has {} nodes",
                    document.nodes().len()
                )));
            }
            let node = target.node();
            let property = match target.property() {
                gltf::animation::Property::Translation => Property::Translation,
                gltf::animation::Property::Rotation => Property::Rotation,
                gltf::animation::Property::Scale => Property::Scale,
                gltf::animation::Property::MorphTargetWeights => {
                    log::warn!(
                        "{}: {what} animates morph-target weights, which are not supported; skipped",
                        path.display()
                    );
                    continue;
                }
            };
            if matches!(node.transform(), gltf::scene::Transform::Matrix { .. }) {
                return Err(error(format!(
                    "{what} animates node {}, which has a matrix (glTF 2.0 §3.11: an animated \
                     node has translation, rotation and scale only)",
                    node.index()
                )));
            }
            let interpolation = match channel.sampler().interpolation() {
                gltf::animation::Interpolation::Linear => Interpolation::Linear,
                gltf::animation::Interpolation::Step => Interpolation::Step,
                gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
            };
            // The accessors' types, shapes and ranges first: the gltf crate's readers assert on
            // a wrong shape and would panic on one out of range.
            let (input, output) = (channel.sampler().input(), channel.sampler().output());
            for (accessor, part) in [(&input, "key times"), (&output, "values")] {
                if accessor.count() == 0 {
                    return Err(error(format!("{what}: its {part} accessor is empty")));
                }
            }
            loader.check_accessor(
                &input,
                &format!("{what} key times"),
                &[DataType::F32],
                Dimensions::Scalar,
            )?;
            let (types, dimensions): (&[DataType], Dimensions) = match property {
                Property::Rotation => (
                    &[
                        DataType::F32,
                        DataType::I8,
                        DataType::U8,
                        DataType::I16,
                        DataType::U16,
                    ],
                    Dimensions::Vec4,
                ),
                _ => (&[DataType::F32], Dimensions::Vec3),
            };
            loader.check_accessor(&output, &format!("{what} values"), types, dimensions)?;
            let reader = channel.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
            let times: Vec<f32> = reader
                .read_inputs()
                .ok_or_else(|| error(format!("{what}: its key times cannot be read")))?
                .collect();
            let values: Vec<Vec4> = match reader
                .read_outputs()
                .ok_or_else(|| error(format!("{what}: its values cannot be read")))?
            {
                ReadOutputs::Translations(v) | ReadOutputs::Scales(v) => {
                    v.map(|t| Vec3::from(t).extend(0.0)).collect()
                }
                ReadOutputs::Rotations(r) => r.into_f32().map(Vec4::from).collect(),
                ReadOutputs::MorphTargetWeights(_) => continue,
            };
            let channel = Channel {
                node: node.index(),
                property,
                interpolation,
                times,
                values,
            };
            channel.check(&what).map_err(error)?;
            channels.push(channel);
        }
    }
    if channels.is_empty() {
        return Ok(None);
    }
    let mut nodes: Vec<Node> = document
        .nodes()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            Node {
                parent: None,
                translation: Vec3::from(t),
                rotation: glam::Quat::from_array(r),
                scale: Vec3::from(s),
                matrix: Mat4::from_cols_array_2d(&n.transform().matrix()),
            }
        })
        .collect();
    for n in document.nodes() {
        for child in n.children() {
            nodes[child.index()].parent = Some(n.index());
        }
    }
    let duration = channels
        .iter()
        .filter_map(|c| c.times.last().copied())
        .fold(0.0, f32::max);
    Ok(Some(Animation {
        nodes,
        draw_nodes,
        camera_node,
        channels,
        duration,
    }))
}

/// The scene's bounds over its animation: every draw's box, moved from its rest pose to each
/// pose of [`Animation::bound_times`], and the rest boxes.
fn animated_bounds(scene: &Scene, animation: &Animation) -> Aabb {
    let mut bounds = scene
        .draws
        .iter()
        .fold(Aabb::EMPTY, |b, d| b.union(&d.bounds));
    let rest_inverse: Vec<Mat4> = scene
        .draws
        .iter()
        .map(|d| d.world_from_object.inverse())
        .collect();
    for time in animation.bound_times() {
        let pose = animation.pose(time);
        for ((draw, world), inverse) in scene.draws.iter().zip(&pose.draws).zip(&rest_inverse) {
            let moved = *world * *inverse;
            let (lo, hi) = (draw.bounds.min, draw.bounds.max);
            for corner in 0..8 {
                let c = Vec3::new(
                    if corner & 1 == 0 { lo.x } else { hi.x },
                    if corner & 2 == 0 { lo.y } else { hi.y },
                    if corner & 4 == 0 { lo.z } else { hi.z },
                );
                let p = moved.transform_point3(c);
                if p.is_finite() {
                    bounds.extend(p);
                }
            }
        }
    }
    bounds
}

/// The extensions the loader reads (README, "glTF support").
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_texture_transform",
];

/// A required extension the loader does not read is an error (the file says it cannot be drawn
/// without it); a used one is a warning naming what is ignored.
fn check_extensions(document: &gltf::Document, path: &Path) -> Result<()> {
    let unsupported = |name: &&str| !SUPPORTED_EXTENSIONS.contains(name);
    let required: Vec<&str> = document.extensions_required().filter(unsupported).collect();
    if !required.is_empty() {
        return Err(Error::Scene {
            path: path.to_path_buf(),
            message: format!(
                "requires {}, which avance does not support (supported: {})",
                required.join(", "),
                SUPPORTED_EXTENSIONS.join(", ")
            ),
        });
    }
    for name in document.extensions_used().filter(unsupported) {
        log::warn!(
            "{}: uses {name}, which avance ignores (drawn without it)",
            path.display()
        );
    }
    Ok(())
}

fn load_buffers(
    document: &gltf::Document,
    blob: Option<&[u8]>,
    base: &Path,
    path: &Path,
) -> Result<Vec<Vec<u8>>> {
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .ok_or_else(|| Error::Scene {
                    path: path.to_path_buf(),
                    message: format!(
                        "buffer {} refers to the GLB binary chunk, which is missing",
                        buffer.index()
                    ),
                })?
                .to_vec(),
            gltf::buffer::Source::Uri(uri) => read_uri(uri, base, path, UriKind::Buffer)?,
        };
        if data.len() < buffer.length() {
            return Err(Error::Scene {
                path: path.to_path_buf(),
                message: format!(
                    "buffer {} declares {} bytes but its data has {}",
                    buffer.index(),
                    buffer.length(),
                    data.len()
                ),
            });
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// What a URI of the file holds, for its file's size limit.
#[derive(Clone, Copy)]
enum UriKind {
    Buffer,
    Image,
}

/// Reads a `data:` URI or a file relative to the glTF file (a regular file under its kind's
/// size limit, [`input::read_file`]).
fn read_uri(uri: &str, base: &Path, path: &Path, kind: UriKind) -> Result<Vec<u8>> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest.split_once(',').unwrap_or(("", rest));
        if !header.ends_with(";base64") {
            return Err(Error::Scene {
                path: path.to_path_buf(),
                message: "a data URI that is not base64 is not supported".into(),
            });
        }
        return base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| Error::Scene {
                path: path.to_path_buf(),
                message: format!("bad base64 in a data URI: {e}"),
            });
    }
    let file = base.join(percent_decode(uri));
    match kind {
        UriKind::Buffer => input::read_file(&file, "buffer", input::MAX_SCENE_FILE_BYTES),
        UriKind::Image => input::read_file(&file, "image", input::MAX_IMAGE_FILE_BYTES),
    }
}

fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (bytes[i], hex) {
            (b'%', Some(value)) => {
                out.push(value);
                i += 3;
            }
            (byte, _) => {
                out.push(byte);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Largest texture edge a scene may declare, texels: 16384, the `maxImageDimension2D` of desktop
/// GPUs and lavapipe (a device with less refuses the texture at upload, naming its limit).
pub const MAX_TEXTURE_DIMENSION: u32 = 16384;
/// Decoded texture memory a scene may take, bytes (RGBA8, summed over its images): 2 GiB, a
/// 16384² texture and then some; a file that asks for more is refused before decoding.
pub const MAX_TEXTURE_BYTES: u64 = 2 << 30;

struct Loader<'a> {
    path: &'a Path,
    base: &'a Path,
    buffers: &'a [Vec<u8>],
    /// Decoded images by glTF image index.
    images: HashMap<usize, image::RgbaImage>,
    /// RGBA8 bytes the images decoded so far take (against [`MAX_TEXTURE_BYTES`]).
    decoded_bytes: u64,
    /// (image, sRGB?, sampler) → index into `scene.textures`.
    texture_slots: HashMap<(usize, bool, SamplerDesc), usize>,
    scene: Scene,
    /// Per draw, the glTF node that instances it; the node of the camera used.
    draw_nodes: Vec<usize>,
    camera_node: Option<usize>,
    /// The primitives left out because a position is not finite in world space, described.
    non_finite: Vec<String>,
}

impl Loader<'_> {
    fn error(&self, message: String) -> Error {
        Error::Scene {
            path: self.path.to_path_buf(),
            message,
        }
    }

    fn node(&mut self, node: &gltf::Node, parent: Mat4, depth: usize) -> Result<()> {
        if depth > MAX_NODE_DEPTH {
            return Err(self.error(format!(
                "node {} is nested deeper than {MAX_NODE_DEPTH} levels (a cycle?)",
                node.index()
            )));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        let name = node
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("node {}", node.index()));
        if let Some(mesh) = node.mesh() {
            for primitive in mesh.primitives() {
                self.primitive(&name, &mesh, &primitive, world)?;
            }
            self.draw_nodes.resize(self.scene.draws.len(), node.index());
        }
        if let Some(camera) = node.camera() {
            let had = self.scene.camera.is_some();
            self.camera(&name, &camera, world);
            if !had && self.scene.camera.is_some() {
                self.camera_node = Some(node.index());
            }
        }
        if let Some(light) = node.light() {
            self.scene.lights.push(light_from(&name, &light, world));
        }
        for child in node.children() {
            self.node(&child, world, depth + 1)?;
        }
        Ok(())
    }

    /// Every usable camera goes to `cameras`; the first is the one the frame uses.
    fn camera(&mut self, name: &str, camera: &gltf::Camera, world: Mat4) {
        let made = match camera.projection() {
            gltf::camera::Projection::Perspective(p) => Camera {
                name: name.to_string(),
                world_from_view: world,
                yfov: p.yfov(),
                aspect_ratio: p.aspect_ratio(),
                ymag: None,
            },
            gltf::camera::Projection::Orthographic(o) => {
                if !(o.ymag().is_finite() && o.ymag() > 0.0) {
                    log::warn!(
                        "{}: orthographic camera {name} has ymag {}; skipped",
                        self.path.display(),
                        o.ymag()
                    );
                    return;
                }
                Camera {
                    name: name.to_string(),
                    world_from_view: world,
                    yfov: 0.0,
                    aspect_ratio: Some(o.xmag() / o.ymag()),
                    ymag: Some(o.ymag()),
                }
            }
        };
        if self.scene.camera.is_none() {
            self.scene.camera = Some(made.clone());
        }
        self.scene.cameras.push(made);
    }

    /// Checks that `accessor` has the expected type and lies inside its buffer view and buffer;
    /// a sparse accessor (glTF 2.0 §3.6.2.3) also needs its indices and values in range and its
    /// indices strictly increasing and below its count (the reader would silently skip others).
    fn check_accessor(
        &self,
        accessor: &gltf::Accessor,
        what: &str,
        types: &[DataType],
        dimensions: Dimensions,
    ) -> Result<()> {
        let index = accessor.index();
        if accessor.dimensions() != dimensions || !types.contains(&accessor.data_type()) {
            return Err(self.error(format!(
                "accessor {index} ({what}) is {:?} {:?}; expected {dimensions:?} of {types:?}",
                accessor.dimensions(),
                accessor.data_type()
            )));
        }
        if let Some(sparse) = accessor.sparse() {
            return self.check_sparse(accessor, &sparse, what);
        }
        let view = accessor
            .view()
            .ok_or_else(|| self.error(format!("accessor {index} ({what}) has no buffer view")))?;
        let (offset, count, element) = (accessor.offset(), accessor.count(), accessor.size());
        self.check_range(
            &view,
            offset,
            count,
            element,
            &format!("accessor {index} ({what})"),
        )
    }

    /// Checks that `count` elements of `element` bytes from `offset` lie inside `view`, and
    /// `view` inside its buffer.
    fn check_range(
        &self,
        view: &gltf::buffer::View,
        offset: usize,
        count: usize,
        element: usize,
        what: &str,
    ) -> Result<()> {
        let stride = view.stride().unwrap_or(element);
        let needed = match count {
            0 => 0,
            count => offset + stride * (count - 1) + element,
        };
        if needed > view.length() {
            return Err(self.error(format!(
                "{what} is out of range: it needs {needed} bytes of buffer view {}, which has {}",
                view.index(),
                view.length()
            )));
        }
        let buffer_length = self.buffers[view.buffer().index()].len();
        if view.offset() + view.length() > buffer_length {
            return Err(self.error(format!(
                "buffer view {} ends at byte {}, past the end of buffer {} ({buffer_length} bytes)",
                view.index(),
                view.offset() + view.length(),
                view.buffer().index()
            )));
        }
        Ok(())
    }

    /// A sparse accessor: its base view (optional: zeros without one), its indices and values in
    /// range, its indices strictly increasing and below its count.
    fn check_sparse(
        &self,
        accessor: &gltf::Accessor,
        sparse: &gltf::accessor::sparse::Sparse,
        what: &str,
    ) -> Result<()> {
        let index = accessor.index();
        let name = format!("accessor {index} ({what})");
        let (count, element) = (accessor.count(), accessor.size());
        if let Some(view) = accessor.view() {
            self.check_range(&view, accessor.offset(), count, element, &name)?;
        }
        let (indices, values) = (sparse.indices(), sparse.values());
        let index_size = indices.index_type().size();
        let (indices_view, values_view) = (indices.view(), values.view());
        let what_indices = format!("{name}'s sparse indices");
        self.check_range(
            &indices_view,
            indices.offset(),
            sparse.count(),
            index_size,
            &what_indices,
        )?;
        let what_values = format!("{name}'s sparse values");
        self.check_range(
            &values_view,
            values.offset(),
            sparse.count(),
            element,
            &what_values,
        )?;
        let data = &self.buffers[indices_view.buffer().index()];
        let start = indices_view.offset() + indices.offset();
        let mut previous: Option<usize> = None;
        for k in 0..sparse.count() {
            let at = start + k * index_size;
            let value = match index_size {
                1 => usize::from(data[at]),
                2 => usize::from(u16::from_le_bytes([data[at], data[at + 1]])),
                _ => u32::from_le_bytes(data[at..at + 4].try_into().unwrap()) as usize,
            };
            if value >= count || previous.is_some_and(|p| value <= p) {
                return Err(self.error(format!(
                    "{name}: sparse index {k} is {value}; sparse indices must increase strictly \
                     and stay below the accessor's count {count}"
                )));
            }
            previous = Some(value);
        }
        Ok(())
    }

    fn primitive(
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
        let mut indices: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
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
        Ok(())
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

    fn material(&mut self, material: &gltf::Material) -> Result<Material> {
        let pbr = material.pbr_metallic_roughness();
        let name = material
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("material {}", material.index().unwrap_or(0)));
        let (mut base_color_uv, mut emissive_uv, mut normal_uv) = Default::default();
        let base_color_texture = match pbr.base_color_texture() {
            Some(info) => {
                base_color_uv = self.uv_map(&name, "baseColorTexture", &info);
                Some(self.texture(&info.texture(), true)?)
            }
            None => None,
        };
        let emissive_texture = match material.emissive_texture() {
            Some(info) => {
                emissive_uv = self.uv_map(&name, "emissiveTexture", &info);
                Some(self.texture(&info.texture(), true)?)
            }
            None => None,
        };
        let (normal_texture, normal_scale) = match material.normal_texture() {
            Some(info) => {
                let transform = info.extension_value("KHR_texture_transform");
                normal_uv = self.parsed_uv_map(&name, "normalTexture", info.tex_coord(), transform);
                (Some(self.texture(&info.texture(), false)?), info.scale())
            }
            None => (None, 1.0),
        };
        let alpha_cutoff = match material.alpha_mode() {
            gltf::material::AlphaMode::Opaque => None,
            gltf::material::AlphaMode::Mask => Some(material.alpha_cutoff().unwrap_or(0.5)),
            gltf::material::AlphaMode::Blend => None,
        };
        let blend = material.alpha_mode() == gltf::material::AlphaMode::Blend;
        let strength = material.emissive_strength().unwrap_or(1.0);
        Ok(Material {
            name,
            base_color_factor: Vec4::from(pbr.base_color_factor()),
            base_color_texture,
            emissive: Vec3::from(material.emissive_factor()) * strength,
            emissive_texture,
            normal_texture,
            normal_scale,
            base_color_uv,
            emissive_uv,
            normal_uv,
            metallic: pbr.metallic_factor(),
            roughness: pbr.roughness_factor(),
            alpha_cutoff,
            blend,
            double_sided: material.double_sided(),
        })
    }

    /// The coordinates a texture reference reads: its set, then `KHR_texture_transform`.
    fn uv_map(&self, material: &str, what: &str, info: &gltf::texture::Info) -> UvMap {
        let mut map = self.uv_set(material, what, info.tex_coord());
        if let Some(t) = info.texture_transform() {
            map.offset = Vec2::from(t.offset());
            map.rotation = t.rotation();
            map.scale = Vec2::from(t.scale());
            if let Some(set) = t.tex_coord() {
                map.set = self.uv_set(material, what, set).set;
            }
        }
        map
    }

    /// The same from the extension's JSON (the normal texture, whose transform the gltf crate
    /// does not parse): offset, rotation, scale and texCoord, each optional.
    fn parsed_uv_map(
        &self,
        material: &str,
        what: &str,
        tex_coord: u32,
        transform: Option<&serde_json::Value>,
    ) -> UvMap {
        let mut map = self.uv_set(material, what, tex_coord);
        let Some(t) = transform else { return map };
        let pair = |key: &str, default: Vec2| {
            t.get(key)
                .and_then(|v| v.as_array())
                .and_then(|a| {
                    Some(Vec2::new(
                        a.first()?.as_f64()? as f32,
                        a.get(1)?.as_f64()? as f32,
                    ))
                })
                .unwrap_or(default)
        };
        map.offset = pair("offset", Vec2::ZERO);
        map.scale = pair("scale", Vec2::ONE);
        map.rotation = t.get("rotation").and_then(|v| v.as_f64()).unwrap_or(0.0) as f32;
        if let Some(set) = t.get("texCoord").and_then(|v| v.as_u64()) {
            map.set = self.uv_set(material, what, set as u32).set;
        }
        map
    }

    /// TEXCOORD_0 or _1; a higher set is read as TEXCOORD_0 with a warning.
    fn uv_set(&self, material: &str, what: &str, set: u32) -> UvMap {
        if set > 1 {
            log::warn!(
                "{}: material {material}'s {what} uses TEXCOORD_{set}; avance reads TEXCOORD_0 and _1, so it samples TEXCOORD_0",
                self.path.display()
            );
        }
        UvMap {
            set: if set <= 1 { set } else { 0 },
            ..UvMap::default()
        }
    }

    fn texture(&mut self, texture: &gltf::Texture, srgb: bool) -> Result<usize> {
        let image_index = texture.source().index();
        let sampler = sampler_from(&texture.sampler());
        if let Some(&slot) = self.texture_slots.get(&(image_index, srgb, sampler)) {
            return Ok(slot);
        }
        if !self.images.contains_key(&image_index) {
            let decoded = self.decode_image(&texture.source())?;
            self.images.insert(image_index, decoded);
        }
        let image = &self.images[&image_index];
        let slot = self.scene.textures.len();
        self.scene.textures.push(Texture {
            name: texture
                .source()
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("image {image_index}")),
            width: image.width(),
            height: image.height(),
            pixels: image.as_raw().clone(),
            srgb,
            sampler,
        });
        self.texture_slots
            .insert((image_index, srgb, sampler), slot);
        Ok(slot)
    }

    fn decode_image(&mut self, image: &gltf::Image) -> Result<image::RgbaImage> {
        let (bytes, origin): (Vec<u8>, PathBuf) = match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = &self.buffers[view.buffer().index()];
                let end = view.offset() + view.length();
                let bytes = buffer.get(view.offset()..end).ok_or_else(|| {
                    self.error(format!(
                        "image {} lies outside buffer {}",
                        image.index(),
                        view.buffer().index()
                    ))
                })?;
                (
                    bytes.to_vec(),
                    PathBuf::from(format!("{}#images[{}]", self.path.display(), image.index())),
                )
            }
            gltf::image::Source::Uri { uri, .. } => {
                let origin = if uri.starts_with("data:") {
                    PathBuf::from(format!("{}#images[{}]", self.path.display(), image.index()))
                } else {
                    self.base.join(percent_decode(uri))
                };
                (read_uri(uri, self.base, self.path, UriKind::Image)?, origin)
            }
        };
        let (width, height) = self.checked_size(image, &bytes, &origin)?;
        let mut reader = image_reader(&bytes, &origin)?;
        // The decoder is held to what the header said (a body larger than its header is an
        // error, not an allocation).
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(width);
        limits.max_image_height = Some(height);
        limits.max_alloc = Some(u64::from(width) * u64::from(height) * 16 + (1 << 20));
        reader.limits(limits);
        let decoded = reader.decode().map_err(|source| Error::Image {
            path: origin,
            source,
        })?;
        self.decoded_bytes += u64::from(width) * u64::from(height) * 4;
        Ok(decoded.to_rgba8())
    }

    /// The image's size from its header alone, refused (before any decode or allocation) when
    /// an edge exceeds [`MAX_TEXTURE_DIMENSION`] or the scene's images would exceed
    /// [`MAX_TEXTURE_BYTES`].
    fn checked_size(&self, image: &gltf::Image, bytes: &[u8], origin: &Path) -> Result<(u32, u32)> {
        let (width, height) = image_reader(bytes, origin)?
            .into_dimensions()
            .map_err(|source| Error::Image {
                path: origin.to_path_buf(),
                source,
            })?;
        if width > MAX_TEXTURE_DIMENSION || height > MAX_TEXTURE_DIMENSION {
            return Err(self.error(format!(
                "image {} ({}) declares {width}×{height} texels, over the {MAX_TEXTURE_DIMENSION} \
                 a texture edge may have: refused before decoding (resize the image)",
                image.index(),
                origin.display()
            )));
        }
        let bytes_needed = u64::from(width) * u64::from(height) * 4;
        if self.decoded_bytes + bytes_needed > MAX_TEXTURE_BYTES {
            return Err(self.error(format!(
                "image {} ({}) declares {width}×{height} texels: with the images before it, the \
                 scene's textures would take {} MiB, over the {} MiB budget (MAX_TEXTURE_BYTES): \
                 refused before decoding",
                image.index(),
                origin.display(),
                (self.decoded_bytes + bytes_needed) >> 20,
                MAX_TEXTURE_BYTES >> 20
            )));
        }
        Ok((width, height))
    }
}

/// A reader of an encoded image, its format guessed from its first bytes.
fn image_reader<'b>(
    bytes: &'b [u8],
    origin: &Path,
) -> Result<image::ImageReader<std::io::Cursor<&'b [u8]>>> {
    image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|source| Error::Io {
            path: origin.to_path_buf(),
            source,
        })
}

fn light_from(name: &str, light: &gltf::khr_lights_punctual::Light, world: Mat4) -> Light {
    let kind = match light.kind() {
        gltf::khr_lights_punctual::Kind::Directional => LightKind::Directional,
        gltf::khr_lights_punctual::Kind::Point => LightKind::Point,
        gltf::khr_lights_punctual::Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => LightKind::Spot {
            inner: inner_cone_angle,
            outer: outer_cone_angle,
        },
    };
    Light {
        name: light.name().unwrap_or(name).to_string(),
        kind,
        color: Vec3::from(light.color()),
        intensity: light.intensity(),
        position: world.transform_point3(Vec3::ZERO),
        direction: world
            .transform_vector3(Vec3::NEG_Z)
            .normalize_or(Vec3::NEG_Y),
        range: light.range(),
    }
}

fn sampler_from(sampler: &gltf::texture::Sampler) -> SamplerDesc {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |mode| match mode {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    // Absent filters: linear with linear mipmaps, the usual reading of "implementation-defined".
    let (min_linear, mipmap_linear) = match sampler.min_filter() {
        Some(MinFilter::Nearest) => (false, None),
        Some(MinFilter::Linear) => (true, None),
        Some(MinFilter::NearestMipmapNearest) => (false, Some(false)),
        Some(MinFilter::LinearMipmapNearest) => (true, Some(false)),
        Some(MinFilter::NearestMipmapLinear) => (false, Some(true)),
        Some(MinFilter::LinearMipmapLinear) | None => (true, Some(true)),
    };
    SamplerDesc {
        mag_linear: sampler.mag_filter() != Some(MagFilter::Nearest),
        min_linear,
        mipmap_linear,
        wrap_u: wrap(sampler.wrap_s()),
        wrap_v: wrap(sampler.wrap_t()),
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
