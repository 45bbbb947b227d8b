//! Writes `assets/default.glb` and `assets/face-grey.png`. The scene: a ground plane, a sphere, a box, a torus, an sRGB-textured box,
//! an emissive orb far above 1.0 in HDR, a directional sun (KHR_lights_punctual) and a camera.
//! Also the shadow lesson scenes and `assets/materials-lights.glb`, which uses every feature the
//! forward pass specializes on (normal map, emissive texture, alpha mask, double-sided, point and
//! spot lights), for the benchmarks of what each costs.
//! And `assets/tunnel.glb` with its camera path `assets/tunnel-path.json`, for auto exposure: a
//! dark corridor whose exit opens onto a sunlit ground and a bright sky, walked through in 8 s.
//! And `assets/dense.glb`, the dense scene of issue 22 (like for like with the classic
//! shadow-mapping example, for benchmarking the forward and shadow passes): six smooth, closed
//! figures of 6–12k triangles each, about 54k in all, on a plate under a sun that shadows them.
//! And the effects' lesson scenes, `assets/lesson-*.glb` (`lessons.rs`).
//! Run with `cargo xtask assets`; the output is byte-for-byte reproducible.

mod lessons;

use std::f32::consts::{FRAC_PI_2, PI, TAU};
use std::path::PathBuf;

use glam::{Mat4, Quat, Vec2, Vec3};
use serde_json::{json, Value};

/// A mesh as the generator builds it: positions, normals, uvs, triangle indices.
#[derive(Default)]
struct Mesh {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u16>,
}

impl Mesh {
    fn vertex(&mut self, p: Vec3, n: Vec3, uv: [f32; 2]) -> u16 {
        self.positions.push(p.to_array());
        self.normals.push(n.to_array());
        self.uvs.push(uv);
        (self.positions.len() - 1) as u16
    }
}

/// UV sphere: `segments` around, `rings` from pole to pole.
fn sphere(radius: f32, segments: u32, rings: u32) -> Mesh {
    let mut m = Mesh::default();
    for ring in 0..=rings {
        let v = ring as f32 / rings as f32;
        let theta = v * PI;
        for segment in 0..=segments {
            let u = segment as f32 / segments as f32;
            let phi = u * TAU;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            );
            m.vertex(n * radius, n, [u, v]);
        }
    }
    grid_indices(&mut m, segments, rings);
    m
}

/// Torus in the xz plane (lying flat).
fn torus(major: f32, minor: f32, segments: u32, sides: u32) -> Mesh {
    let mut m = Mesh::default();
    for side in 0..=sides {
        let v = side as f32 / sides as f32;
        // ψ runs downwards from the outer equator (as the sphere's θ does), so that the grid's
        // triangles are counter-clockwise seen from outside: an upward ψ wound them inwards and
        // back-face culling showed the tube's far inner side.
        let psi = -v * TAU;
        for segment in 0..=segments {
            let u = segment as f32 / segments as f32;
            let phi = u * TAU;
            let ring = Vec3::new(phi.cos(), 0.0, -phi.sin());
            let n = ring * psi.cos() + Vec3::Y * psi.sin();
            m.vertex(ring * major + n * minor, n, [u, v]);
        }
    }
    grid_indices(&mut m, segments, sides);
    m
}

/// Two triangles per quad of a (columns+1) × (rows+1) vertex grid, counter-clockwise from outside.
fn grid_indices(m: &mut Mesh, columns: u32, rows: u32) {
    let stride = columns + 1;
    for row in 0..rows {
        for column in 0..columns {
            let a = (row * stride + column) as u16;
            let b = a + 1;
            let c = a + stride as u16;
            let d = c + 1;
            m.indices.extend([a, c, b, b, c, d]);
        }
    }
}

/// Axis-aligned box centred on the origin, 4 vertices per face.
fn cuboid(size: Vec3) -> Mesh {
    let mut m = Mesh::default();
    let h = size * 0.5;
    for axis in [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::NEG_Z,
    ] {
        let up = if axis.y.abs() > 0.5 { Vec3::Z } else { Vec3::Y };
        let right = up.cross(axis);
        let base = m.positions.len() as u16;
        for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = (axis + right * s + up * t) * h;
            m.vertex(p, axis, [(s + 1.0) * 0.5, (1.0 - t) * 0.5]);
        }
        m.indices
            .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

/// A profile for `lathe`, from top to bottom: points (distance from the axis, height), each with
/// its outward normal in that same plane.
struct Profile(Vec<(Vec2, Vec2)>);

impl Profile {
    fn start(point: Vec2, normal: Vec2) -> Self {
        Profile(vec![(point, normal)])
    }

    /// A straight piece from the last point to `to` in `steps`, every point with `normal`.
    fn line(mut self, to: Vec2, normal: Vec2, steps: u32) -> Self {
        let from = self.0.last().expect("a profile starts with a point").0;
        for step in 1..=steps {
            self.0
                .push((from.lerp(to, step as f32 / steps as f32), normal));
        }
        self
    }

    /// A circular piece about `centre` in `steps`, from angle `from` to `to` (radians from the
    /// outward radial axis towards +y); it starts at the last point.
    fn arc(mut self, centre: Vec2, radius: f32, from: f32, to: f32, steps: u32) -> Self {
        for step in 1..=steps {
            let angle = from + (to - from) * step as f32 / steps as f32;
            let normal = Vec2::new(angle.cos(), angle.sin());
            self.0.push((centre + normal * radius, normal));
        }
        self
    }
}

/// Surface of revolution about +y: `profile` turned `segments` times around. Its rows run from
/// top to bottom as the sphere's rings do, so `grid_indices` winds it counter-clockwise from
/// outside; v follows the profile's length.
fn lathe(profile: &Profile, segments: u32) -> Mesh {
    let mut m = Mesh::default();
    let mut lengths = vec![0.0];
    for pair in profile.0.windows(2) {
        lengths.push(lengths[lengths.len() - 1] + pair[0].0.distance(pair[1].0));
    }
    let total = lengths[lengths.len() - 1];
    for (&(point, normal), length) in profile.0.iter().zip(&lengths) {
        for segment in 0..=segments {
            let u = segment as f32 / segments as f32;
            let phi = u * TAU;
            let around = Vec3::new(phi.cos(), 0.0, -phi.sin());
            let n = around * normal.x + Vec3::Y * normal.y;
            m.vertex(
                around * point.x + Vec3::Y * point.y,
                n.normalize(),
                [u, length / total],
            );
        }
    }
    grid_indices(&mut m, segments, profile.0.len() as u32 - 1);
    m
}

/// Capsule standing on its axis (+y), centred on the origin: a cylinder of `radius` and straight
/// `length` between two hemispheres of `cap_rings` rings each, `body_rows` rows between them.
fn capsule(radius: f32, length: f32, segments: u32, cap_rings: u32, body_rows: u32) -> Mesh {
    let half = length * 0.5;
    let profile = Profile::start(Vec2::new(0.0, half + radius), Vec2::Y)
        .arc(Vec2::new(0.0, half), radius, FRAC_PI_2, 0.0, cap_rings)
        .line(Vec2::new(radius, -half), Vec2::X, body_rows)
        .arc(Vec2::new(0.0, -half), radius, 0.0, -FRAC_PI_2, cap_rings);
    lathe(&profile, segments)
}

/// Pillar standing on its axis (+y) from y = 0 to `height`: a cylinder of `radius` with flat caps,
/// its two rims rounded over `fillet` so that its normals are smooth everywhere.
fn pillar(radius: f32, height: f32, fillet: f32, segments: u32) -> Mesh {
    // Rows of each piece: a cap, a rounded rim (15° a row), the side (its normals are constant
    // along it, but 20 rows keep its triangles from being 2 m slivers: 11 cm a row at 2.4 m).
    const CAP_ROWS: u32 = 6;
    const RIM_ROWS: u32 = 6;
    const SIDE_ROWS: u32 = 20;
    let inner = radius - fillet;
    let profile = Profile::start(Vec2::new(0.0, height), Vec2::Y)
        .line(Vec2::new(inner, height), Vec2::Y, CAP_ROWS)
        .arc(
            Vec2::new(inner, height - fillet),
            fillet,
            FRAC_PI_2,
            0.0,
            RIM_ROWS,
        )
        .line(Vec2::new(radius, fillet), Vec2::X, SIDE_ROWS)
        .arc(Vec2::new(inner, fillet), fillet, 0.0, -FRAC_PI_2, RIM_ROWS)
        .line(Vec2::ZERO, Vec2::NEG_Y, CAP_ROWS);
    lathe(&profile, segments)
}

/// A tube of `radius` swept along a closed curve, `segments` along it and `sides` around.
/// `curve(t)` gives the point and the unit tangent for t in [0, 2π). The frame: the tangent, the
/// point's direction from the origin made perpendicular to it (the curves here wind around the
/// origin, never towards it, so it never degenerates), and their cross product. The frame is
/// periodic, so the tube closes on itself.
fn tube(curve: impl Fn(f32) -> (Vec3, Vec3), radius: f32, segments: u32, sides: u32) -> Mesh {
    let frames: Vec<(Vec3, Vec3, Vec3)> = (0..segments)
        .map(|segment| {
            let (point, tangent) = curve(segment as f32 / segments as f32 * TAU);
            let outward = (point - tangent * point.dot(tangent)).normalize();
            (point, outward, tangent.cross(outward))
        })
        .collect();
    let mut m = Mesh::default();
    for side in 0..=sides {
        let v = side as f32 / sides as f32;
        // ψ from the outward axis towards tangent × outward: with the segments along the tube as
        // columns this winds the grid counter-clockwise from outside (as the torus's downward ψ).
        let psi = v * TAU;
        for segment in 0..=segments {
            let u = segment as f32 / segments as f32;
            // The last column repeats the first frame exactly: the seam closes without a crack.
            let (point, outward, binormal) = frames[(segment % segments) as usize];
            let n = outward * psi.cos() + binormal * psi.sin();
            m.vertex(point + n * radius, n, [u, v]);
        }
    }
    grid_indices(&mut m, segments, sides);
    m
}

/// (p, q) torus knot lying in the xz plane as a tube of `radius`: its curve winds `p` times
/// around the y axis and `q` times around the circle of radius `major`, at distance `minor`.
fn torus_knot(
    (p, q): (u32, u32),
    (major, minor): (f32, f32),
    radius: f32,
    segments: u32,
    sides: u32,
) -> Mesh {
    let (p, q) = (p as f32, q as f32);
    let curve = |t: f32| {
        let (along, around) = (p * t, q * t);
        let reach = major + minor * around.cos();
        let reach_rate = -minor * q * around.sin();
        let point = Vec3::new(
            reach * along.cos(),
            minor * around.sin(),
            -reach * along.sin(),
        );
        let tangent = Vec3::new(
            reach_rate * along.cos() - reach * p * along.sin(),
            minor * q * around.cos(),
            -reach_rate * along.sin() - reach * p * along.cos(),
        );
        (point, tangent.normalize())
    };
    tube(curve, radius, segments, sides)
}

/// The blob's sine lobes over the unit direction n: wave vector k, amplitude a (a fraction of the
/// radius), phase φ; the radius is r (1 + Σ a sin(k · n + φ)). Amplitudes about 0.1 with |k| ≈ 4
/// keep the slopes gentle (under 45°) and the lobes a few per side.
const BLOB_LOBES: [(Vec3, f32, f32); 3] = [
    (Vec3::new(3.0, 1.0, 0.5), 0.1, 0.0),
    (Vec3::new(-0.8, 3.5, 1.5), 0.08, 1.3),
    (Vec3::new(1.2, -0.6, 4.0), 0.06, 2.6),
];

/// A sphere of `radius` displaced along its directions by the smooth sine lobes of `BLOB_LOBES`,
/// `segments` × `rings` as `sphere`. Its normals are the displaced surface's own: the gradient of
/// |x| − ρ(x/|x|), ρ the displaced radius, which is n − (∇ρ − (∇ρ · n) n) / ρ on the surface.
fn blob(radius: f32, segments: u32, rings: u32) -> Mesh {
    let mut m = sphere(1.0, segments, rings);
    for (position, normal) in m.positions.iter_mut().zip(&mut m.normals) {
        let direction = Vec3::from(*normal);
        let (mut reach, mut gradient) = (radius, Vec3::ZERO);
        for (wave, amplitude, phase) in BLOB_LOBES {
            let angle = wave.dot(direction) + phase;
            reach += radius * amplitude * angle.sin();
            gradient += wave * (radius * amplitude * angle.cos());
        }
        let tangential = gradient - direction * gradient.dot(direction);
        *position = (direction * reach).to_array();
        *normal = (direction - tangential / reach).normalize().to_array();
    }
    m
}

/// 64×64 sRGB checkerboard, 8 checks a side: the texture that shows the sRGB decode.
fn checker_png() -> Vec<u8> {
    const SIZE: u32 = 64;
    const CHECK: u32 = 8;
    let image = image::RgbaImage::from_fn(SIZE, SIZE, |x, y| {
        if (x / CHECK + y / CHECK).is_multiple_of(2) {
            image::Rgba([230, 200, 60, 255])
        } else {
            image::Rgba([40, 40, 90, 255])
        }
    });
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("PNG encoding to memory");
    png
}

/// 128×128 tangent-space normal map of round bumps (RGB = n · ½ + ½, linear data).
fn bumps_png() -> Vec<u8> {
    const SIZE: u32 = 128;
    const CELL: f32 = 16.0;
    let image = image::RgbaImage::from_fn(SIZE, SIZE, |x, y| {
        // A hemisphere of radius 0.45 cells in every cell: its slope tilts the normal.
        let cell = |c: u32| (c as f32 + 0.5) / CELL % 1.0 - 0.5;
        let (dx, dy) = (cell(x), cell(y));
        let r2 = (dx * dx + dy * dy) / (0.45 * 0.45);
        let n = if r2 < 1.0 {
            Vec3::new(dx, dy, 0.45 * (1.0 - r2).sqrt()).normalize()
        } else {
            Vec3::Z
        };
        let c = |v: f32| ((v * 0.5 + 0.5) * 255.0).round() as u8;
        image::Rgba([c(n.x), c(n.y), c(n.z), 255])
    });
    png_bytes(&image)
}

/// 64×64 sRGB stripes for an emissive texture: warm bands over dark ones.
fn stripes_png() -> Vec<u8> {
    let image = image::RgbaImage::from_fn(64, 64, |x, _| match (x / 8) % 2 {
        0 => image::Rgba([255, 180, 90, 255]),
        _ => image::Rgba([30, 20, 10, 255]),
    });
    png_bytes(&image)
}

/// 64×64 fence: opaque bars, transparent (alpha 0) holes, for alpha MASK.
fn fence_png() -> Vec<u8> {
    let image = image::RgbaImage::from_fn(64, 64, |x, y| {
        let bar = x % 16 < 4 || y % 16 < 4;
        image::Rgba([200, 190, 170, if bar { 255 } else { 0 }])
    });
    png_bytes(&image)
}

fn png_bytes(image: &image::RgbaImage) -> Vec<u8> {
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("PNG encoding to memory");
    png
}

/// A single-sided quad in the xy plane facing +z, uv from the top left.
fn quad(width: f32, height: f32) -> Mesh {
    let mut m = Mesh::default();
    for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        let p = Vec3::new(s * width * 0.5, t * height * 0.5, 0.0);
        m.vertex(p, Vec3::Z, [(s + 1.0) * 0.5, (1.0 - t) * 0.5]);
    }
    m.indices.extend([0, 1, 2, 0, 2, 3]);
    m
}

/// Accumulates the binary chunk and the JSON arrays that describe it.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut view =
            json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(target) = target {
            view["target"] = json!(target);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(view);
        self.views.len() - 1
    }

    fn accessor(
        &mut self,
        bytes: &[u8],
        component: u32,
        count: usize,
        kind: &str,
        target: u32,
        bounds: Option<(Vec3, Vec3)>,
    ) -> usize {
        let view = self.view(bytes, Some(target));
        let mut accessor =
            json!({"bufferView": view, "componentType": component, "count": count, "type": kind});
        if let Some((min, max)) = bounds {
            accessor["min"] = json!(min.to_array());
            accessor["max"] = json!(max.to_array());
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn mesh(&mut self, name: &str, mesh: &Mesh, material: usize) -> usize {
        const FLOAT: u32 = 5126;
        const UNSIGNED_SHORT: u32 = 5123;
        const ARRAY_BUFFER: u32 = 34962;
        const ELEMENT_ARRAY_BUFFER: u32 = 34963;
        let floats = |values: &[f32]| {
            values
                .iter()
                .flat_map(|f| f.to_le_bytes())
                .collect::<Vec<u8>>()
        };
        let min = mesh
            .positions
            .iter()
            .fold(Vec3::splat(f32::MAX), |a, p| a.min(Vec3::from(*p)));
        let max = mesh
            .positions
            .iter()
            .fold(Vec3::splat(f32::MIN), |a, p| a.max(Vec3::from(*p)));
        let count = mesh.positions.len();
        let position = self.accessor(
            &floats(mesh.positions.as_flattened()),
            FLOAT,
            count,
            "VEC3",
            ARRAY_BUFFER,
            Some((min, max)),
        );
        let normal = self.accessor(
            &floats(mesh.normals.as_flattened()),
            FLOAT,
            count,
            "VEC3",
            ARRAY_BUFFER,
            None,
        );
        let uv = self.accessor(
            &floats(mesh.uvs.as_flattened()),
            FLOAT,
            count,
            "VEC2",
            ARRAY_BUFFER,
            None,
        );
        let index_bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let indices = self.accessor(
            &index_bytes,
            UNSIGNED_SHORT,
            mesh.indices.len(),
            "SCALAR",
            ELEMENT_ARRAY_BUFFER,
            None,
        );
        self.meshes.push(json!({
            "name": name,
            "primitives": [{
                "attributes": {"POSITION": position, "NORMAL": normal, "TEXCOORD_0": uv},
                "indices": indices,
                "material": material,
            }]
        }));
        self.meshes.len() - 1
    }
}

fn material(name: &str, base: [f32; 4], metallic: f32, roughness: f32) -> Value {
    json!({"name": name, "pbrMetallicRoughness": {"baseColorFactor": base, "metallicFactor": metallic, "roughnessFactor": roughness}})
}

fn node(name: &str, mesh: usize, translation: Vec3, rotation: Quat) -> Value {
    json!({"name": name, "mesh": mesh, "translation": translation.to_array(), "rotation": rotation.to_array()})
}

/// Rotation that turns a node's −Z (the glTF camera and light axis) towards `direction`.
fn facing(direction: Vec3) -> Quat {
    let view = Mat4::look_to_rh(Vec3::ZERO, direction.normalize(), Vec3::Y);
    Quat::from_mat4(&view.inverse())
}

/// A 128×128 grey "photocopy" of a face for `avance colorize`: white paper, a shaded head lit
/// from the upper left, darker hair, eyes and mouth. Grey levels below 0.9 are face.
fn face_grey_png() -> Vec<u8> {
    const SIZE: u32 = 128;
    let image = image::GrayImage::from_fn(SIZE, SIZE, |x, y| {
        let p = glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
        let head = (p - glam::Vec2::new(64.0, 68.0)) / glam::Vec2::new(40.0, 50.0);
        let r2 = head.length_squared();
        if r2 > 1.0 {
            return image::Luma([255]);
        }
        // A sphere's normal under the head's outline, lit from the upper left.
        let normal = Vec3::new(head.x, -head.y, (1.0 - r2).max(0.0).sqrt());
        let light = Vec3::new(-0.5, 0.6, 0.62).normalize();
        let mut grey = 0.12 + 0.7 * normal.dot(light).max(0.0);
        let feature = |c: glam::Vec2, r: glam::Vec2| ((p - c) / r).length_squared() < 1.0;
        if head.y < -0.55 {
            grey *= 0.45; // hair
        }
        let eyes = [glam::Vec2::new(50.0, 60.0), glam::Vec2::new(78.0, 60.0)];
        if eyes.iter().any(|&c| feature(c, glam::Vec2::new(6.0, 4.0))) {
            grey = 0.08;
        }
        if feature(glam::Vec2::new(64.0, 92.0), glam::Vec2::new(14.0, 4.0)) {
            grey = 0.2; // mouth
        }
        image::Luma([(grey.clamp(0.0, 0.88) * 255.0).round() as u8])
    });
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("PNG encoding to memory");
    png
}

fn main() {
    let out = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("assets/default.glb"));
    let face = out.with_file_name("face-grey.png");
    std::fs::write(&face, face_grey_png()).unwrap_or_else(|e| panic!("{}: {e}", face.display()));
    println!(
        "wrote {} (grey test image for `avance colorize`)",
        face.display()
    );
    let mut b = Builder::default();
    // Materials (linear factors). The sphere wears the course's toon colour (1, 0.5, 0.5).
    let materials = vec![
        material("ground", [0.5, 0.5, 0.5, 1.0], 0.0, 0.9),
        material("course_pink", [1.0, 0.5, 0.5, 1.0], 0.0, 0.4),
        material("blue_plastic", [0.2, 0.35, 0.9, 1.0], 0.0, 0.3),
        material("green_plastic", [0.25, 0.7, 0.3, 1.0], 0.0, 0.35),
        json!({"name": "checker", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 0.6}}),
        // Emission 20 × (1, 0.6, 0.2): far above 1.0, so tone mapping has something to compress.
        json!({"name": "ember", "pbrMetallicRoughness": {"baseColorFactor": [0.05, 0.05, 0.05, 1.0], "metallicFactor": 0.0},
               "emissiveFactor": [1.0, 0.6, 0.2], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 20.0}}}),
    ];
    let ground = b.mesh("ground", &cuboid(Vec3::new(12.0, 0.1, 12.0)), 0);
    let sphere_mesh = b.mesh("sphere", &sphere(1.0, 32, 16), 1);
    let box_mesh = b.mesh("box", &cuboid(Vec3::splat(1.4)), 2);
    let torus_mesh = b.mesh("torus", &torus(0.8, 0.3, 32, 16), 3);
    let textured = b.mesh("textured_box", &cuboid(Vec3::splat(1.0)), 4);
    let orb = b.mesh("emissive_orb", &sphere(0.35, 16, 8), 5);
    let png = checker_png();
    let image_view = b.view(&png, None);

    let y = |degrees: f32| Quat::from_rotation_y(degrees.to_radians());
    let nodes = vec![
        node("ground", ground, Vec3::new(0.0, -0.05, 0.0), Quat::IDENTITY),
        node(
            "sphere",
            sphere_mesh,
            Vec3::new(-2.0, 1.0, 0.0),
            Quat::IDENTITY,
        ),
        node("box", box_mesh, Vec3::new(1.6, 0.7, -1.6), y(30.0)),
        node(
            "torus",
            torus_mesh,
            Vec3::new(2.2, 0.3, 1.5),
            Quat::IDENTITY,
        ),
        node(
            "textured_box",
            textured,
            Vec3::new(-0.4, 0.5, 2.2),
            y(-20.0),
        ),
        node(
            "emissive_orb",
            orb,
            Vec3::new(0.2, 1.7, 0.3),
            Quat::IDENTITY,
        ),
        // The sun travels right, down and away from the camera: the lit sides face the camera.
        json!({"name": "sun", "rotation": facing(Vec3::new(0.3, -0.7, -0.65)).to_array(), "extensions": {"KHR_lights_punctual": {"light": 0}}}),
        json!({"name": "camera", "camera": 0, "translation": [4.6, 3.4, 6.8],
               "rotation": facing(Vec3::new(0.0, 0.5, 0.0) - Vec3::new(4.6, 3.4, 6.8)).to_array()}),
    ];
    let gltf = json!({
        "asset": {"version": "2.0", "generator": "avance tools/gen-assets"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"name": "default", "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": b.meshes,
        "materials": materials,
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}],
        "images": [{"name": "checker", "bufferView": image_view, "mimeType": "image/png"}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}],
        "extensions": {"KHR_lights_punctual": {"lights": [{"name": "sun", "type": "directional", "color": [1.0, 0.96, 0.9], "intensity": 3.0}]}},
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    let glb = glb(&serde_json::to_vec(&gltf).unwrap(), &b.bin);
    if let Some(parent) = out.parent() {
        std::fs::create_dir_all(parent).unwrap_or_else(|e| panic!("{}: {e}", parent.display()));
    }
    std::fs::write(&out, &glb).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
    println!("wrote {} ({} bytes)", out.display(), glb.len());
    let path = out.with_file_name("materials-lights.glb");
    let bytes = materials_lights_scene();
    std::fs::write(&path, &bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    println!("wrote {} ({} bytes)", path.display(), bytes.len());
    let tunnel = [
        ("tunnel.glb", tunnel_scene()),
        ("tunnel-path.json", tunnel_path()),
    ];
    let lessons = shadow_lesson_scenes()
        .into_iter()
        .chain(ssao_lesson_scenes())
        .chain(lessons::lesson_scenes());
    for (name, bytes) in lessons.chain(tunnel) {
        let path = out.with_file_name(name);
        std::fs::write(&path, &bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        println!("wrote {} ({} bytes)", path.display(), bytes.len());
    }
    let (bytes, triangles) = dense_scene();
    let path = out.with_file_name("dense.glb");
    std::fs::write(&path, &bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    println!(
        "wrote {} ({} bytes, {triangles} triangles)",
        path.display(),
        bytes.len()
    );
}

/// The default scene's layout with every feature the forward pass specializes on: a
/// normal-mapped ground (no TANGENT attribute: the shader builds a cotangent frame), an orb with
/// an emissive texture, an alpha-masked fence, a double-sided leaf seen from behind, and a point
/// and a spot light beside the sun (the spot light casts).
fn materials_lights_scene() -> Vec<u8> {
    let mut b = Builder::default();
    let textures = [bumps_png(), stripes_png(), fence_png()].map(|png| b.view(&png, None));
    let materials = vec![
        json!({"name": "bumpy_ground", "normalTexture": {"index": 0, "scale": 1.0},
               "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}}),
        material("course_pink", [1.0, 0.5, 0.5, 1.0], 0.0, 0.4),
        json!({"name": "striped_ember", "pbrMetallicRoughness": {"baseColorFactor": [0.05, 0.05, 0.05, 1.0], "metallicFactor": 0.0},
               "emissiveTexture": {"index": 1}, "emissiveFactor": [1.0, 1.0, 1.0],
               "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 8.0}}}),
        json!({"name": "fence", "alphaMode": "MASK", "alphaCutoff": 0.5,
               "pbrMetallicRoughness": {"baseColorTexture": {"index": 2}, "metallicFactor": 0.0, "roughnessFactor": 0.7}}),
        json!({"name": "leaf", "doubleSided": true,
               "pbrMetallicRoughness": {"baseColorFactor": [0.3, 0.7, 0.2, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6}}),
        material("blue_plastic", [0.2, 0.35, 0.9, 1.0], 0.0, 0.3),
    ];
    let ground = b.mesh("ground", &cuboid(Vec3::new(12.0, 0.1, 12.0)), 0);
    let sphere_mesh = b.mesh("sphere", &sphere(1.0, 32, 16), 1);
    let orb = b.mesh("striped_orb", &sphere(0.6, 32, 16), 2);
    let fence = b.mesh("fence", &quad(3.0, 1.5), 3);
    let leaf = b.mesh("leaf", &quad(1.2, 1.2), 4);
    let box_mesh = b.mesh("box", &cuboid(Vec3::splat(1.4)), 5);
    let y = |degrees: f32| Quat::from_rotation_y(degrees.to_radians());
    let nodes = vec![
        node("ground", ground, Vec3::new(0.0, -0.05, 0.0), Quat::IDENTITY),
        node(
            "sphere",
            sphere_mesh,
            Vec3::new(-2.0, 1.0, 0.0),
            Quat::IDENTITY,
        ),
        node("striped_orb", orb, Vec3::new(0.6, 1.2, 0.2), Quat::IDENTITY),
        node("fence", fence, Vec3::new(0.3, 0.75, 2.6), y(10.0)),
        // Turned away from the camera: only its back face is seen.
        node("leaf", leaf, Vec3::new(2.6, 1.0, 1.2), y(200.0)),
        node("box", box_mesh, Vec3::new(1.6, 0.7, -1.6), y(30.0)),
        json!({"name": "sun", "rotation": facing(Vec3::new(0.3, -0.7, -0.65)).to_array(), "extensions": {"KHR_lights_punctual": {"light": 0}}}),
        json!({"name": "lamp", "translation": [-1.0, 2.5, 2.0], "extensions": {"KHR_lights_punctual": {"light": 1}}}),
        json!({"name": "spot", "translation": [2.0, 4.0, 0.5], "rotation": facing(Vec3::new(-0.3, -1.0, -0.2)).to_array(),
               "extensions": {"KHR_lights_punctual": {"light": 2}}}),
        json!({"name": "camera", "camera": 0, "translation": [4.6, 3.4, 6.8],
               "rotation": facing(Vec3::new(0.0, 0.5, 0.0) - Vec3::new(4.6, 3.4, 6.8)).to_array()}),
    ];
    let gltf = json!({
        "asset": {"version": "2.0", "generator": "avance tools/gen-assets"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"name": "materials-lights", "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": b.meshes,
        "materials": materials,
        "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}, {"source": 2, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}],
        "images": [
            {"name": "bumps", "bufferView": textures[0], "mimeType": "image/png"},
            {"name": "stripes", "bufferView": textures[1], "mimeType": "image/png"},
            {"name": "fence", "bufferView": textures[2], "mimeType": "image/png"}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "sun", "type": "directional", "color": [1.0, 0.96, 0.9], "intensity": 3.0},
            {"name": "lamp", "type": "point", "color": [1.0, 0.8, 0.6], "intensity": 15.0, "range": 8.0},
            {"name": "spot", "type": "spot", "color": [0.7, 0.8, 1.0], "intensity": 60.0,
             "spot": {"innerConeAngle": 0.25, "outerConeAngle": 0.45}}]}},
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    glb(&serde_json::to_vec(&gltf).unwrap(), &b.bin)
}

/// One untextured object of a lesson scene: mesh, material, position.
struct Object {
    name: &'static str,
    mesh: Mesh,
    material: usize,
    translation: Vec3,
}

/// A scene with a ground plane, objects, a sun travelling along `sun` and a camera at `eye`
/// looking at `target` with vertical field of view `yfov` (radians).
fn lesson_scene(objects: Vec<Object>, sun: Vec3, eye: Vec3, target: Vec3, yfov: f32) -> Vec<u8> {
    let light = json!({"name": "sun", "type": "directional", "intensity": 3.0});
    let node = json!({"name": "sun", "rotation": facing(sun).to_array(), "extensions": {"KHR_lights_punctual": {"light": 0}}});
    lesson_scene_lit(objects, (node, light), eye, target, yfov)
}

/// A lesson scene lit by one light: its node and its KHR_lights_punctual entry.
fn lesson_scene_lit(
    objects: Vec<Object>,
    (light_node, light): (Value, Value),
    eye: Vec3,
    target: Vec3,
    yfov: f32,
) -> Vec<u8> {
    let mut b = Builder::default();
    let materials = vec![
        material("ground", [0.5, 0.5, 0.5, 1.0], 0.0, 0.9),
        material("course_pink", [1.0, 0.5, 0.5, 1.0], 0.0, 0.5),
        material("blue_plastic", [0.2, 0.35, 0.9, 1.0], 0.0, 0.5),
    ];
    let mut nodes = Vec::new();
    let ground = b.mesh("ground", &cuboid(Vec3::new(24.0, 0.1, 24.0)), 0);
    nodes.push(node(
        "ground",
        ground,
        Vec3::new(0.0, -0.05, 0.0),
        Quat::IDENTITY,
    ));
    for object in &objects {
        let mesh = b.mesh(object.name, &object.mesh, object.material);
        nodes.push(node(object.name, mesh, object.translation, Quat::IDENTITY));
    }
    nodes.push(light_node);
    nodes.push(json!({"name": "camera", "camera": 0, "translation": eye.to_array(), "rotation": facing(target - eye).to_array()}));
    let gltf = json!({
        "asset": {"version": "2.0", "generator": "avance tools/gen-assets"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": b.meshes,
        "materials": materials,
        "cameras": [{"type": "perspective", "perspective": {"yfov": yfov, "znear": 0.1}}],
        "extensions": {"KHR_lights_punctual": {"lights": [light]}},
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    glb(&serde_json::to_vec(&gltf).unwrap(), &b.bin)
}

/// A point lamp 2.5 m above the ground among a box, a sphere and a pillar: their shadows fall
/// outwards through several faces of its cube map (below the lamp, and to the sides).
fn point_lesson_scene() -> Vec<u8> {
    let lamp = json!({"name": "lamp", "translation": [0.0, 2.5, 0.0], "extensions": {"KHR_lights_punctual": {"light": 0}}});
    let light = json!({"name": "lamp", "type": "point", "intensity": 25.0});
    lesson_scene_lit(
        vec![
            Object {
                name: "box",
                mesh: cuboid(Vec3::splat(1.0)),
                material: 2,
                translation: Vec3::new(1.3, 0.5, 0.2),
            },
            Object {
                name: "sphere",
                mesh: sphere(0.5, 24, 12),
                material: 1,
                translation: Vec3::new(-1.3, 0.5, 0.6),
            },
            Object {
                name: "pillar",
                mesh: cuboid(Vec3::new(0.25, 1.8, 0.25)),
                material: 2,
                translation: Vec3::new(0.2, 0.9, -1.4),
            },
        ],
        (lamp, light),
        Vec3::new(3.5, 4.5, 5.5),
        Vec3::new(0.0, 0.3, 0.0),
        0.8,
    )
}

/// The scenes of the shadow lesson (issue: bias, acne, peter panning, fitted frusta).
fn shadow_lesson_scenes() -> Vec<(&'static str, Vec<u8>)> {
    let degrees = |d: f32| d.to_radians();
    // A sun 4° above the horizon: nearly every ground texel is at a grazing angle, where acne is worst.
    let grazing_sun = Vec3::new(degrees(4.0).cos(), -degrees(4.0).sin(), 0.25);
    let grazing = lesson_scene(
        vec![
            Object {
                name: "box",
                mesh: cuboid(Vec3::splat(1.0)),
                material: 2,
                translation: Vec3::new(0.0, 0.5, 0.0),
            },
            Object {
                name: "sphere",
                mesh: sphere(0.5, 24, 12),
                material: 1,
                translation: Vec3::new(-2.0, 0.5, 1.5),
            },
        ],
        grazing_sun,
        Vec3::new(-5.0, 3.0, 6.0),
        Vec3::new(0.5, 0.0, 0.0),
        0.8,
    );
    // A 4 cm thick wall standing on the ground, the sun 35° high across it: its shadow must start
    // at its base, so a bias that detaches it (peter panning) shows as a lit gap there.
    let thin = lesson_scene(
        vec![Object {
            name: "thin_box",
            mesh: cuboid(Vec3::new(1.5, 1.0, 0.04)),
            material: 1,
            translation: Vec3::new(0.0, 0.5, 0.0),
        }],
        Vec3::new(0.0, -degrees(35.0).sin(), degrees(35.0).cos()),
        Vec3::new(1.6, 0.9, 2.4),
        Vec3::new(0.0, 0.15, 0.6),
        0.7,
    );
    // A 4 m tower outside the camera's view (to the left) with the sun 30° high behind it: its
    // shadow reaches into the view, so the light frustum must include casters the camera cannot see.
    let offscreen = lesson_scene(
        vec![
            Object {
                name: "tower",
                mesh: cuboid(Vec3::new(0.6, 4.0, 0.6)),
                material: 2,
                translation: Vec3::new(-6.5, 2.0, 0.0),
            },
            Object {
                name: "sphere",
                mesh: sphere(0.4, 24, 12),
                material: 1,
                translation: Vec3::new(1.5, 0.4, 1.0),
            },
        ],
        Vec3::new(degrees(30.0).cos(), -degrees(30.0).sin(), 0.0),
        Vec3::new(0.5, 2.5, 5.0),
        Vec3::new(0.5, 0.0, 0.0),
        0.6,
    );
    vec![
        ("shadow-grazing.glb", grazing),
        ("shadow-thin-box.glb", thin),
        ("shadow-offscreen-caster.glb", offscreen),
        ("shadow-point.glb", point_lesson_scene()),
    ]
}

/// The scenes of the SSAO tests (at the default radius of 0.5 m).
fn ssao_lesson_scenes() -> Vec<(&'static str, Vec<u8>)> {
    // Two 2 m walls meeting the ground at a corner (x = z = −1.9 on their inner faces), seen
    // from the open side: the corner, the wall–ground creases and, in front, ground more than
    // 2 m from any wall.
    let corner = lesson_scene(
        vec![
            Object {
                name: "back_wall",
                mesh: cuboid(Vec3::new(4.0, 2.0, 0.2)),
                material: 2,
                translation: Vec3::new(0.0, 1.0, -2.0),
            },
            Object {
                name: "side_wall",
                mesh: cuboid(Vec3::new(0.2, 2.0, 4.0)),
                material: 1,
                translation: Vec3::new(-2.0, 1.0, 0.0),
            },
        ],
        Vec3::new(0.4, -0.8, -0.45),
        Vec3::new(2.6, 2.4, 3.2),
        Vec3::new(-0.8, 0.4, -0.8),
        0.9,
    );
    // A sphere of radius 0.6 floating 3.9 m in front of a wall, 1 m above the ground: every
    // depth discontinuity around it is far deeper than the radius, so the wall behind it must
    // stay open (no halo).
    let halo = lesson_scene(
        vec![
            Object {
                name: "wall",
                mesh: cuboid(Vec3::new(10.0, 6.0, 0.2)),
                material: 2,
                translation: Vec3::new(0.0, 3.0, -3.0),
            },
            Object {
                name: "sphere",
                mesh: sphere(0.6, 32, 16),
                material: 1,
                translation: Vec3::new(0.0, 1.6, 1.0),
            },
        ],
        Vec3::new(0.3, -0.8, -0.5),
        Vec3::new(0.0, 1.8, 5.0),
        Vec3::new(0.0, 1.8, -3.0),
        0.7,
    );
    vec![("ssao-corner.glb", corner), ("ssao-halo.glb", halo)]
}

/// The dense scene's plate, metres: 14 × 0.3 × 14, its top face at y = 0. A thickness (not a
/// plane) so that it is closed and single-sided too, and wide enough to hold every shadow.
const DENSE_PLATE: Vec3 = Vec3::new(14.0, 0.3, 14.0);
/// The centre of the dense scene's group of figures, metres: the camera looks at it, 1 m above
/// the plate (about the figures' mid-height).
const DENSE_CENTRE: Vec3 = Vec3::new(0.0, 1.0, 0.0);
/// The dense scene's camera: distance from the group's centre (metres), elevation above the
/// horizontal (degrees), vertical field of view (degrees). From 12.5 m the group of figures
/// spans about a third of a 16:9 frame's width and the plate most of its lower half.
const DENSE_CAMERA: (f32, f32, f32) = (12.5, 25.0, 60.0);
/// The way the dense scene's sun travels: right, down (53° above the horizon) and away from the
/// camera, so the lit sides face the camera and the shadows fall behind the figures and to their
/// right, on the plate in view (each 1.5 m long behind a 2 m figure).
const DENSE_SUN: Vec3 = Vec3::new(0.4, -0.8, -0.45);
/// The dense scene's sun, lux (as the default scene's).
const DENSE_SUN_LUX: f32 = 3.0;

/// One figure of the dense scene: it stands on the plate at `place` (x, z), turned by `rotation`.
struct Figure {
    name: &'static str,
    mesh: Mesh,
    material: usize,
    place: (f32, f32),
    rotation: Quat,
}

impl Figure {
    /// Its node's translation: at `place`, raised so that its lowest vertex touches the plate.
    fn translation(&self) -> Vec3 {
        let bottom = self
            .mesh
            .positions
            .iter()
            .map(|p| (self.rotation * Vec3::from(*p)).y)
            .fold(f32::MAX, f32::min);
        // 0 − bottom, not −bottom: a figure already standing at 0 would be written at −0.0.
        Vec3::new(self.place.0, 0.0 - bottom, self.place.1)
    }
}

/// The dense scene's six figures, each 2–2.4 m at its largest and 6–12k triangles (sphere 9,216,
/// blob 10,816, pillar 7,040, torus 8,192, torus knot 12,288, capsule 6,144), in a cluster within
/// ±3.3 m of the centre: a front row of two and, staggered behind, four, so that each is seen.
fn dense_figures() -> Vec<Figure> {
    let turn = |degrees: f32| Quat::from_rotation_y(degrees.to_radians());
    // The torus and the knot are built lying in the xz plane: stood on edge, they face the camera.
    let upright = Quat::from_rotation_x(FRAC_PI_2);
    vec![
        Figure {
            name: "sphere",
            mesh: sphere(1.0, 96, 48),
            material: 1,
            place: (-1.5, 1.6),
            rotation: Quat::IDENTITY,
        },
        Figure {
            name: "blob",
            mesh: blob(0.95, 104, 52),
            material: 3,
            place: (1.6, 1.5),
            rotation: Quat::IDENTITY,
        },
        Figure {
            name: "pillar",
            mesh: pillar(0.5, 2.4, 0.08, 80),
            material: 5,
            place: (-3.3, -0.6),
            rotation: Quat::IDENTITY,
        },
        Figure {
            name: "torus",
            mesh: torus(0.75, 0.3, 128, 32),
            material: 2,
            place: (3.1, -0.8),
            rotation: turn(-30.0) * upright,
        },
        Figure {
            name: "torus_knot",
            mesh: torus_knot((2, 3), (0.7, 0.3), 0.2, 256, 24),
            material: 4,
            place: (-1.1, -2.4),
            rotation: turn(20.0) * upright,
        },
        Figure {
            name: "capsule",
            mesh: capsule(0.5, 1.2, 64, 20, 8),
            material: 6,
            place: (1.3, -2.6),
            rotation: Quat::IDENTITY,
        },
    ]
}

/// `assets/dense.glb`, the dense scene of issue 22, for benchmarking the forward and shadow
/// passes like for like with the classic shadow-mapping example: about 54k triangles (53,708 with
/// the plate's 12) of six smooth, closed, single-sided figures (a sphere, a blob, a pillar, a
/// torus, a torus knot and a capsule, 6–12k triangles each), standing on a grey plate, under a
/// sun that casts their shadows onto it, and a 60° camera looking down at them from 25°.
/// Returns the GLB and its triangle count.
fn dense_scene() -> (Vec<u8>, usize) {
    let mut b = Builder::default();
    let materials = vec![
        material("plate", [0.5, 0.5, 0.5, 1.0], 0.0, 0.6),
        material("course_pink", [1.0, 0.5, 0.5, 1.0], 0.0, 0.4),
        material("blue_plastic", [0.2, 0.35, 0.9, 1.0], 0.0, 0.5),
        material("green_plastic", [0.25, 0.7, 0.3, 1.0], 0.0, 0.45),
        material("amber", [0.9, 0.55, 0.15, 1.0], 0.0, 0.5),
        material("ivory", [0.8, 0.78, 0.7, 1.0], 0.0, 0.6),
        material("violet", [0.55, 0.3, 0.8, 1.0], 0.0, 0.5),
    ];
    let plate = cuboid(DENSE_PLATE);
    let mut triangles = plate.indices.len() / 3;
    let plate_mesh = b.mesh("plate", &plate, 0);
    let mut nodes = vec![node(
        "plate",
        plate_mesh,
        Vec3::new(0.0, -DENSE_PLATE.y * 0.5, 0.0),
        Quat::IDENTITY,
    )];
    for figure in &dense_figures() {
        triangles += figure.mesh.indices.len() / 3;
        let mesh = b.mesh(figure.name, &figure.mesh, figure.material);
        nodes.push(node(
            figure.name,
            mesh,
            figure.translation(),
            figure.rotation,
        ));
    }
    let (distance, elevation, yfov) = DENSE_CAMERA;
    let up = elevation.to_radians();
    let eye = DENSE_CENTRE + Vec3::new(0.0, up.sin(), up.cos()) * distance;
    nodes.push(json!({"name": "sun", "rotation": facing(DENSE_SUN).to_array(), "extensions": {"KHR_lights_punctual": {"light": 0}}}));
    nodes.push(json!({"name": "camera", "camera": 0, "translation": eye.to_array(), "rotation": facing(DENSE_CENTRE - eye).to_array()}));
    let gltf = json!({
        "asset": {"version": "2.0", "generator": "avance tools/gen-assets"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "scene": 0,
        "scenes": [{"name": "dense", "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": b.meshes,
        "materials": materials,
        "cameras": [{"type": "perspective", "perspective": {"yfov": yfov.to_radians(), "znear": 0.1}}],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "sun", "type": "directional", "color": [1.0, 0.96, 0.9], "intensity": DENSE_SUN_LUX}]}},
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    (glb(&serde_json::to_vec(&gltf).unwrap(), &b.bin), triangles)
}

/// Inside width of the tunnel, metres (x from −1.25 to 1.25).
const TUNNEL_WIDTH: f32 = 2.5;
/// Inside height of the tunnel, metres (floor at y = 0).
const TUNNEL_HEIGHT: f32 = 3.0;
/// Length of the tunnel, metres: closed at z = 0, open onto the outside at z = −24.
const TUNNEL_LENGTH: f32 = 24.0;
/// Thickness of the tunnel's walls, floor and ceiling, metres.
const TUNNEL_WALL: f32 = 0.3;
/// Width (x) and length (z, from the exit onwards) of the sunlit ground outside, metres.
const OUTSIDE_GROUND: [f32; 2] = [80.0, 36.0];
/// Width and height of the sky backdrop, metres; it stands at the far end of the outside ground.
const SKY_SIZE: [f32; 2] = [100.0, 40.0];
/// Linear emissive colour of the sky backdrop.
const SKY_COLOR: [f32; 3] = [0.6, 0.75, 1.0];
/// KHR_materials_emissive_strength of the sky: radiance ≈ 1.1, about 7 EV above the ≈ 0.01
/// inside the tunnel and 2–3 EV above the sunlit ground (≈ 0.2), roughly the ratio of a clear
/// sky to sunlit grass; a sky 40× the ground would meter the outside to the sky alone and leave
/// the ground black.
const SKY_STRENGTH: f32 = 1.5;
/// The sun: lux, degrees above the horizon, degrees of its travel off +x towards −z. It crosses
/// the tunnel from the side, away from the exit, so the walls and roof keep it out.
const TUNNEL_SUN: (f32, f32, f32) = (3.0, 35.0, 20.0);
/// The dim lamp 0.4 m under the ceiling halfway down the tunnel: candela, range in metres.
const TUNNEL_LAMP: (f32, f32) = (4.0, 10.0);
/// Eye height above the floor, metres.
const EYE_HEIGHT: f32 = 1.6;
/// The camera's start, metres along z: 1 m inside the tunnel's closed end.
const WALK_START_Z: f32 = -1.0;
/// Walking pace, metres per second, and walking time, seconds: 26 m, to 3 m past the exit.
const WALK: (f32, f32) = (3.25, 8.0);
/// Seconds the path then stands still outside.
const WALK_HOLD: f32 = 2.0;
/// How far ahead of the eye the camera looks, metres.
const LOOK_AHEAD: f32 = 10.0;
/// Vertical field of view of the tunnel camera and its path, degrees.
const TUNNEL_YFOV_DEGREES: f32 = 60.0;

/// The tunnel's slabs (boxes seen from inside: their inner faces face the corridor), the
/// sunlit ground beyond the exit and the sky backdrop facing the tunnel.
fn tunnel_objects() -> Vec<Object> {
    let (w, h, l, t) = (TUNNEL_WIDTH, TUNNEL_HEIGHT, TUNNEL_LENGTH, TUNNEL_WALL);
    let (side, middle) = ((w + t) * 0.5, -l * 0.5);
    let [ground_width, ground_length] = OUTSIDE_GROUND;
    let (slab, wall) = (Vec3::new(w + 2.0 * t, t, l), Vec3::new(t, h, l));
    let (end, ground) = (
        Vec3::new(w, h, t),
        Vec3::new(ground_width, 0.1, ground_length),
    );
    let outside = Vec3::new(0.0, -0.05, -l - ground_length * 0.5);
    // Name, size, material, centre.
    let slabs = [
        ("floor", slab, 1, Vec3::new(0.0, -t * 0.5, middle)),
        ("ceiling", slab, 0, Vec3::new(0.0, h + t * 0.5, middle)),
        ("left_wall", wall, 0, Vec3::new(-side, h * 0.5, middle)),
        ("right_wall", wall, 0, Vec3::new(side, h * 0.5, middle)),
        ("end_wall", end, 0, Vec3::new(0.0, h * 0.5, t * 0.5)),
        ("outside_ground", ground, 2, outside),
    ];
    let mut objects: Vec<Object> = slabs
        .into_iter()
        .map(|(name, size, material, translation)| Object {
            name,
            mesh: cuboid(size),
            material,
            translation,
        })
        .collect();
    // Its bottom edge 1 m below the ground, so no gap shows at the horizon.
    let [sky_width, sky_height] = SKY_SIZE;
    objects.push(Object {
        name: "sky",
        mesh: quad(sky_width, sky_height),
        material: 3,
        translation: Vec3::new(0.0, sky_height * 0.5 - 1.0, -l - ground_length),
    });
    objects
}

/// `assets/tunnel.glb`: a dark corridor whose far end opens onto a sunlit ground and a bright
/// sky, and a camera inside looking at the exit, for auto exposure (dark, dazzled, adjusting).
fn tunnel_scene() -> Vec<u8> {
    let mut b = Builder::default();
    let sky = json!({"name": "sky", "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
                     "emissiveFactor": SKY_COLOR, "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": SKY_STRENGTH}}});
    let materials = vec![
        material("tunnel_concrete", [0.35, 0.35, 0.33, 1.0], 0.0, 0.9),
        material("tunnel_floor", [0.25, 0.25, 0.25, 1.0], 0.0, 0.95),
        material("sunlit_ground", [0.4, 0.45, 0.3, 1.0], 0.0, 0.9),
        sky,
    ];
    let mut nodes = Vec::new();
    for object in &tunnel_objects() {
        let mesh = b.mesh(object.name, &object.mesh, object.material);
        nodes.push(node(object.name, mesh, object.translation, Quat::IDENTITY));
    }
    let (lux, elevation, azimuth) = TUNNEL_SUN;
    let (up, round) = (elevation.to_radians(), azimuth.to_radians());
    let sun = Vec3::new(round.cos(), 0.0, -round.sin()) * up.cos() - Vec3::Y * up.sin();
    let (candela, range) = TUNNEL_LAMP;
    let lamp = Vec3::new(0.0, TUNNEL_HEIGHT - 0.4, -TUNNEL_LENGTH * 0.5);
    let (eye, target) = tunnel_eye(0.0);
    nodes.push(json!({"name": "sun", "rotation": facing(sun).to_array(), "extensions": {"KHR_lights_punctual": {"light": 0}}}));
    nodes.push(json!({"name": "lamp", "translation": lamp.to_array(), "extensions": {"KHR_lights_punctual": {"light": 1}}}));
    nodes.push(json!({"name": "camera", "camera": 0, "translation": eye.to_array(), "rotation": facing(target - eye).to_array()}));
    let gltf = json!({
        "asset": {"version": "2.0", "generator": "avance tools/gen-assets"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"name": "tunnel", "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": b.meshes,
        "materials": materials,
        "cameras": [{"type": "perspective", "perspective": {"yfov": TUNNEL_YFOV_DEGREES.to_radians(), "znear": 0.1}}],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "sun", "type": "directional", "color": [1.0, 0.96, 0.9], "intensity": lux},
            {"name": "lamp", "type": "point", "color": [1.0, 0.85, 0.65], "intensity": candela, "range": range}]}},
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    glb(&serde_json::to_vec(&gltf).unwrap(), &b.bin)
}

/// The walk's eye and target `seconds` after the start: down the tunnel's axis at walking pace,
/// looking straight ahead, then standing still outside.
fn tunnel_eye(seconds: f32) -> (Vec3, Vec3) {
    let (pace, walk) = WALK;
    let eye = Vec3::new(0.0, EYE_HEIGHT, WALK_START_Z - pace * seconds.min(walk));
    (eye, eye - Vec3::Z * LOOK_AHEAD)
}

/// `v` as f64s that print as the f32s' shortest decimals (1.6, not 1.600000023841858).
fn decimal(v: Vec3) -> [f64; 3] {
    v.to_array().map(|x| x.to_string().parse().unwrap())
}

/// `assets/tunnel-path.json`: the camera path through the tunnel, a key a second (eye and target
/// are interpolated linearly between keys), pretty-printed.
fn tunnel_path() -> Vec<u8> {
    let (_, walk) = WALK;
    let seconds = (walk + WALK_HOLD) as u32;
    let keys: Vec<Value> = (0..=seconds)
        .filter(|&s| s as f32 <= walk || s == seconds)
        .map(|s| {
            let (eye, target) = tunnel_eye(s as f32);
            json!({"time": s as f32, "eye": decimal(eye), "target": decimal(target)})
        })
        .collect();
    let path = json!({"format": "avance camera path 1", "yfov_degrees": TUNNEL_YFOV_DEGREES, "keys": keys});
    let mut text = serde_json::to_string_pretty(&path).unwrap();
    text.push('\n');
    text.into_bytes()
}

/// The GLB container (glTF 2.0 §4.4): header, JSON chunk padded with spaces, BIN chunk with zeros.
fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |len: usize| (4 - len % 4) % 4;
    let json_len = json.len() + pad(json.len());
    let bin_len = bin.len() + pad(bin.len());
    let total = 12 + 8 + json_len + 8 + bin_len;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json);
    out.extend(std::iter::repeat_n(b' ', pad(json.len())));
    out.extend_from_slice(&(bin_len as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out.extend(std::iter::repeat_n(0u8, pad(bin.len())));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// The mesh's triangles over welded vertices (positions equal to 0.1 mm: the uv seams'
    /// duplicates and the poles become one), less those that weld to a point or a line.
    fn welded_triangles(mesh: &Mesh) -> Vec<[usize; 3]> {
        let mut ids = BTreeMap::new();
        let weld: Vec<usize> = mesh
            .positions
            .iter()
            .map(|p| {
                let key = p.map(|x| (x * 1e4).round() as i64);
                let next = ids.len();
                *ids.entry(key).or_insert(next)
            })
            .collect();
        mesh.indices
            .chunks(3)
            .map(|t| [0, 1, 2].map(|k| weld[t[k] as usize]))
            .filter(|[a, b, c]| a != b && b != c && c != a)
            .collect()
    }

    #[test]
    fn the_dense_figures_are_closed() {
        for figure in dense_figures() {
            // Closed and consistently wound: every directed edge once, and its reverse once.
            let mut edges = BTreeMap::new();
            for [a, b, c] in welded_triangles(&figure.mesh) {
                for edge in [(a, b), (b, c), (c, a)] {
                    *edges.entry(edge).or_insert(0) += 1;
                }
            }
            for (&(a, b), &count) in &edges {
                assert_eq!(
                    count, 1,
                    "{}: edge {a}–{b} is used {count} times",
                    figure.name
                );
                assert_eq!(
                    edges.get(&(b, a)),
                    Some(&1),
                    "{}: edge {a}–{b} is open",
                    figure.name
                );
            }
        }
    }

    #[test]
    fn the_dense_figures_face_outwards_with_smooth_normals() {
        for figure in dense_figures() {
            let mesh = &figure.mesh;
            let mut volume = 0.0;
            for t in mesh.indices.chunks(3) {
                let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(mesh.positions[t[k] as usize]));
                volume += a.dot(b.cross(c)) / 6.0;
                if [a - b, b - c, c - a]
                    .iter()
                    .any(|edge| edge.length() < 1e-4)
                {
                    continue; // a pole's degenerate triangle (its two pole vertices weld)
                }
                let face = (b - a).cross(c - a);
                // Counter-clockwise from outside, and every vertex normal within 25° of the face.
                for k in t {
                    let normal = Vec3::from(mesh.normals[*k as usize]);
                    assert!(
                        face.normalize().dot(normal) > 0.9,
                        "{}: triangle {t:?} is wound inwards or its normals are not the surface's",
                        figure.name
                    );
                }
            }
            assert!(volume > 0.0, "{}: inside out", figure.name);
        }
    }

    #[test]
    fn the_dense_scene_has_about_54k_triangles_in_figures_of_5_to_15k() {
        let mut total = 12; // the plate
        for figure in dense_figures() {
            let triangles = figure.mesh.indices.len() / 3;
            assert!(
                (5_000..=15_000).contains(&triangles),
                "{}: {triangles} triangles",
                figure.name
            );
            assert!(figure.mesh.positions.len() < 65_536, "u16 indices");
            total += triangles;
        }
        assert!((52_000..=56_000).contains(&total), "{total} triangles");
        assert_eq!(dense_scene().1, total);
    }
}
