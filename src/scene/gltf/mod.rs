//! glTF 2.0 loading (`.gltf` with external files or data URIs, and `.glb`) through the `gltf`
//! crate. Every accessor is checked against its buffer view and buffer before it is read, and
//! every index against the vertex count, so a broken file is an error naming what is wrong.
//!
//! [`load`] walks the node hierarchy with a `Loader`, whose parts each have a file: `uri` (the
//! buffers and the files behind URIs), `accessor` (the checks), `mesh` (primitives into draws),
//! `material`, `texture` (image decoding and samplers) and `animation`.

mod accessor;
mod animation;
mod material;
mod mesh;
mod texture;
mod uri;

use std::collections::HashMap;
use std::path::Path;

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::input;
use crate::scene::animation::Animation;
use crate::scene::{Aabb, Camera, Light, LightKind, Material, SamplerDesc, Scene};

use uri::load_buffers;

/// Node hierarchies deeper than this are treated as cyclic (glTF forbids cycles; a broken file
/// must not overflow the stack).
const MAX_NODE_DEPTH: usize = 256;

/// Loads a `.gltf` or `.glb` file: its meshes, materials, textures, cameras, lights and
/// animation, as one [`Scene`].
pub fn load(path: &Path) -> Result<Scene> {
    let bytes = input::read_file(path, "scene", input::MAX_SCENE_FILE_BYTES)?;
    let gltf = parse(&bytes, path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let buffers = load_buffers(&gltf.document, gltf.blob.as_deref(), base, path)?;
    let mut loader = Loader::new(path, base, &buffers);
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
        .ok_or_else(|| loader.error("the file has no scene".into()))?;
    for node in root.nodes() {
        loader.node(&node, Mat4::IDENTITY, 0)?;
    }
    loader.check_drawable()?;
    let (draw_nodes, camera_node) = (loader.draw_nodes.clone(), loader.camera_node);
    let animation = loader.animation(&gltf.document, draw_nodes, camera_node)?;
    Ok(finish(loader.scene, animation, path))
}

/// The file parsed first without validation, so that an unsupported required extension is our
/// error naming it (the gltf crate's validation refuses it with a message of its own); then
/// validated.
fn parse(bytes: &[u8], path: &Path) -> Result<gltf::Gltf> {
    let scene_error = |message: String| Error::Scene {
        path: path.to_path_buf(),
        message,
    };
    let unvalidated = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| scene_error(format!("not valid glTF: {e}")))?;
    check_extensions(&unvalidated.document, path)?;
    Ok(gltf::Gltf {
        document: gltf::Document::from_json(unvalidated.document.into_json())
            .map_err(|e| scene_error(format!("not valid glTF: {e}")))?,
        blob: unvalidated.blob,
    })
}

/// The loaded scene's bounds (over its animation, when it has one) and its lights in drawing
/// order, logged in one line.
fn finish(mut scene: Scene, animation: Option<Animation>, path: &Path) -> Scene {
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
    scene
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

/// The extensions the loader reads (docs/gltf.md).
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

/// Largest texture edge a scene may declare, texels: 16384, the `maxImageDimension2D` of desktop
/// GPUs and lavapipe (a device with less refuses the texture at upload, naming its limit).
pub const MAX_TEXTURE_DIMENSION: u32 = 16384;
/// Decoded texture memory a scene may take, bytes (RGBA8, summed over its images): 2 GiB, a
/// 16384² texture and then some; a file that asks for more is refused before decoding.
pub const MAX_TEXTURE_BYTES: u64 = 2 << 30;

/// What the loader holds while it walks the file: the file's buffers, the images decoded so far
/// and the scene being filled.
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

impl<'a> Loader<'a> {
    /// A loader of the file at `path` (relative URIs from `base`) with an empty scene.
    fn new(path: &'a Path, base: &'a Path, buffers: &'a [Vec<u8>]) -> Loader<'a> {
        Loader {
            path,
            base,
            buffers,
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
        }
    }
}

impl Loader<'_> {
    fn error(&self, message: String) -> Error {
        Error::Scene {
            path: self.path.to_path_buf(),
            message,
        }
    }

    /// An error when every primitive was left out for a position that is not finite (nothing
    /// would be drawn), naming the first of them.
    fn check_drawable(&self) -> Result<()> {
        if self.scene.draws.is_empty() && !self.non_finite.is_empty() {
            let more = match self.non_finite.len() - 1 {
                0 => String::new(),
                n => format!(" (and {n} more primitives like it)"),
            };
            return Err(self.error(format!(
                "nothing left to draw: {}{more}; scale the node or the mesh down so its positions \
                 stay within f32's range",
                self.non_finite[0]
            )));
        }
        Ok(())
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
}

/// A punctual light (KHR_lights_punctual) at its node's place, pointing down its node's -Z.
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
