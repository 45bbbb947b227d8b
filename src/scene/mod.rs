//! Scenes: what the renderer draws, independent of Vulkan. Loaded from glTF 2.0 ([`gltf`]); the
//! camera and its fitted depth range are in [`camera`].

pub mod animation;
pub mod camera;
pub mod camera_path;
pub mod closed;
pub mod gltf;
pub mod orbit;
pub mod shadow;

use std::path::PathBuf;

use glam::{Mat4, Vec3, Vec4};

use crate::gpu_types::Vertex;

/// Axis-aligned box in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    pub fn extend(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Radius of the bounding sphere around `center`.
    pub fn radius(&self) -> f32 {
        (self.max - self.min).length() * 0.5
    }

    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
}

/// How a sampler filters and wraps (glTF sampler, defaults when absent).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplerDesc {
    pub mag_linear: bool,
    pub min_linear: bool,
    /// None: no mipmapping (glTF NEAREST / LINEAR minification).
    pub mipmap_linear: Option<bool>,
    pub wrap_u: Wrap,
    pub wrap_v: Wrap,
}

impl SamplerDesc {
    /// A full-screen pass's sampler: no mips, clamped to the edges, bilinear or nearest.
    pub fn clamped(linear: bool) -> SamplerDesc {
        SamplerDesc {
            mag_linear: linear,
            min_linear: linear,
            mipmap_linear: None,
            wrap_u: Wrap::ClampToEdge,
            wrap_v: Wrap::ClampToEdge,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrap {
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

/// Decoded RGBA8 pixels of one texture, with the colour space its use implies.
pub struct Texture {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
    /// Colour data (base colour, emissive), stored in an `_SRGB` format so that sampling
    /// decodes to linear; false for data textures (normal maps).
    pub srgb: bool,
    pub sampler: SamplerDesc,
}

/// Which texture coordinates a texture reads and how they are transformed
/// (`KHR_texture_transform`): uv' = T · R · S · uv, T the offset, R the rotation (radians,
/// counter-clockwise as the extension defines it), S the scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvMap {
    /// TEXCOORD_0 or TEXCOORD_1.
    pub set: u32,
    pub offset: glam::Vec2,
    pub rotation: f32,
    pub scale: glam::Vec2,
}

impl Default for UvMap {
    fn default() -> UvMap {
        UvMap {
            set: 0,
            offset: glam::Vec2::ZERO,
            rotation: 0.0,
            scale: glam::Vec2::ONE,
        }
    }
}

impl UvMap {
    /// The two rows of the affine 2×3 matrix T · R · S (the extension's matrix, row-major).
    pub fn rows(&self) -> [[f32; 3]; 2] {
        let (sin, cos) = self.rotation.sin_cos();
        let (sx, sy) = (self.scale.x, self.scale.y);
        [
            [cos * sx, sin * sy, self.offset.x],
            [-sin * sx, cos * sy, self.offset.y],
        ]
    }

    /// `uv` (of this map's set) transformed.
    pub fn apply(&self, uv: glam::Vec2) -> glam::Vec2 {
        let [a, b] = self.rows();
        glam::Vec2::new(
            a[0] * uv.x + a[1] * uv.y + a[2],
            b[0] * uv.x + b[1] * uv.y + b[2],
        )
    }
}

#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    pub base_color_factor: Vec4,
    pub base_color_texture: Option<usize>,
    /// Emissive factor × `KHR_materials_emissive_strength` (linear, may exceed 1).
    pub emissive: Vec3,
    pub emissive_texture: Option<usize>,
    pub normal_texture: Option<usize>,
    pub normal_scale: f32,
    pub metallic: f32,
    pub roughness: f32,
    /// The texture coordinates each texture reads.
    pub base_color_uv: UvMap,
    pub emissive_uv: UvMap,
    pub normal_uv: UvMap,
    /// Some(cutoff) for alpha mode MASK.
    pub alpha_cutoff: Option<f32>,
    /// Alpha mode BLEND: drawn after the opaque draws, back to front, blended over them
    /// without writing depth; it casts no shadow and is left out of the depth prepass.
    pub blend: bool,
    pub double_sided: bool,
}

impl Default for Material {
    /// glTF 2.0's default material (§3.9.1): white, metallic 1, roughness 1.
    fn default() -> Material {
        Material {
            name: "default".into(),
            base_color_factor: Vec4::splat(1.0),
            base_color_texture: None,
            emissive: Vec3::ZERO,
            emissive_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            metallic: 1.0,
            roughness: 1.0,
            base_color_uv: UvMap::default(),
            emissive_uv: UvMap::default(),
            normal_uv: UvMap::default(),
            alpha_cutoff: None,
            blend: false,
            double_sided: false,
        }
    }
}

/// One draw: a primitive of a mesh instanced by a node.
#[derive(Clone, Debug)]
pub struct Draw {
    /// The node's name (or `mesh N`), for timing labels and tests.
    pub name: String,
    pub first_index: u32,
    pub index_count: u32,
    pub vertex_offset: i32,
    pub world_from_object: Mat4,
    pub material: usize,
    /// World space, at `world_from_object`.
    pub bounds: Aabb,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    Directional,
    Point,
    /// Cone angles in radians from the axis.
    Spot {
        inner: f32,
        outer: f32,
    },
}

#[derive(Clone, Debug)]
pub struct Light {
    pub name: String,
    pub kind: LightKind,
    pub color: Vec3,
    /// Lux for directional lights, candela for point and spot lights (KHR_lights_punctual).
    pub intensity: f32,
    pub position: Vec3,
    /// World-space direction the light travels (the node's −Z).
    pub direction: Vec3,
    pub range: Option<f32>,
}

/// A perspective camera from the file.
#[derive(Clone, Debug)]
pub struct Camera {
    pub name: String,
    pub world_from_view: Mat4,
    /// Vertical field of view, radians (perspective cameras).
    pub yfov: f32,
    pub aspect_ratio: Option<f32>,
    /// An orthographic camera's half height in view units (glTF `ymag`); None: perspective.
    /// Its half width follows the image's aspect ratio, as a perspective camera's does.
    pub ymag: Option<f32>,
}

pub struct Scene {
    pub path: PathBuf,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub draws: Vec<Draw>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    /// The key light (toon shading, later the shadow caster) is first.
    pub lights: Vec<Light>,
    pub camera: Option<Camera>,
    /// Every usable camera of the file in document order (the first is `camera`).
    pub cameras: Vec<Camera>,
    /// Every draw at rest, and with an animation every pose it takes (see [`animation`]).
    pub bounds: Aabb,
    /// The file's animations; None without any (nothing is evaluated per frame then).
    pub animation: Option<animation::Animation>,
}

/// The sun that a scene without lights gets: from above and to the side, in lux.
pub const DEFAULT_SUN_LUX: f32 = 3.0;

impl Scene {
    pub fn draw_named(&self, name: &str) -> Option<&Draw> {
        self.draws.iter().find(|d| d.name == name)
    }

    /// Puts the key light first: the first directional light, else the first light. Adds the
    /// default sun when the scene has none.
    pub(crate) fn order_lights(&mut self) {
        if self.lights.is_empty() {
            self.lights.push(Light {
                name: "default_sun".into(),
                kind: LightKind::Directional,
                color: Vec3::ONE,
                intensity: DEFAULT_SUN_LUX,
                position: Vec3::ZERO,
                direction: Vec3::new(-0.4, -1.0, -0.3).normalize(),
                range: None,
            });
        }
        if let Some(key) = self
            .lights
            .iter()
            .position(|l| l.kind == LightKind::Directional)
        {
            self.lights[..=key].rotate_right(1);
        }
    }
}
