//! The effects' lesson scenes (issue 23): one scene per effect where the effect is what the
//! picture is about, each with its camera and, where it moves, its animation.
//! - `lesson-dof.glb`: a row of checkered boxes receding from 1 m to 30 m, a small bright
//!   emissive spot beside each (they should open into discs out of focus); the scene's centre,
//!   where the DOF sweep focuses by default, is the middle of the row.
//! - `lesson-god-rays.glb`: a sun 8° above the horizon behind a colonnade of nine pillars under a
//!   lintel, the camera facing it across open ground: shafts and their shadows fill the frame.
//! - `lesson-motion.glb`: a spinning torus, a box sliding to and fro, a sphere rolling across,
//!   and a camera that pans, on a 4 s loop.
//! - `lesson-aa.glb`: thin, high-contrast geometry: taut wires, a fence of thin bars and a
//!   grating of slats seen at a grazing angle, the grating turning slowly.

use std::f32::consts::TAU;

use glam::{Quat, Vec3};
use serde_json::{json, Value};

use super::{checker_png, cuboid, facing, glb, material, sphere, torus, Builder, Mesh};

/// glTF component type FLOAT.
const FLOAT: u32 = 5126;

/// How a piece (or the camera) moves: keys (seconds, value) of one TRS property, LINEAR.
enum Keys {
    Translation(Vec<(f32, Vec3)>),
    Rotation(Vec<(f32, Quat)>),
}

/// One node of a lesson scene: its mesh and material, where it stands, and how it moves.
struct Piece {
    name: &'static str,
    mesh: Mesh,
    material: usize,
    translation: Vec3,
    rotation: Quat,
    keys: Vec<Keys>,
}

impl Piece {
    fn still(name: &'static str, mesh: Mesh, material: usize, translation: Vec3) -> Piece {
        Piece {
            name,
            mesh,
            material,
            translation,
            rotation: Quat::IDENTITY,
            keys: Vec::new(),
        }
    }
}

/// A lesson scene: materials (the first the ground's, a checker texture available as texture
/// 0), pieces, a directional sun travelling along `sun` with `intensity` lux, and a camera at
/// `eye` looking at `target` (its own keys, if it moves).
struct Lesson {
    materials: Vec<Value>,
    pieces: Vec<Piece>,
    sun: Vec3,
    intensity: f32,
    eye: Vec3,
    target: Vec3,
    yfov: f32,
    camera_keys: Vec<Keys>,
}

/// `n` rotations about `axis` through whole turns of `turns` over `period` seconds (n + 1 keys,
/// so that no two keys are half a turn apart and the slerp takes the intended way).
fn turning(axis: Vec3, turns: f32, period: f32, steps: u32) -> Keys {
    Keys::Rotation(
        (0..=steps)
            .map(|k| {
                let t = k as f32 / steps as f32;
                (t * period, Quat::from_axis_angle(axis, t * turns * TAU))
            })
            .collect(),
    )
}

/// A back-and-forth between `a` and `b` over `period` seconds (a, b, a).
fn to_and_fro(a: Vec3, b: Vec3, period: f32) -> Keys {
    Keys::Translation(vec![(0.0, a), (0.5 * period, b), (period, a)])
}

fn floats(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

impl Builder {
    /// An accessor of animation data (no buffer-view target): `count` elements of `kind`.
    fn data(
        &mut self,
        bytes: &[u8],
        count: usize,
        kind: &str,
        min_max: Option<(f32, f32)>,
    ) -> usize {
        let view = self.view(bytes, None);
        let mut accessor =
            json!({"bufferView": view, "componentType": FLOAT, "count": count, "type": kind});
        if let Some((min, max)) = min_max {
            accessor["min"] = json!([min]);
            accessor["max"] = json!([max]);
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// The sampler and channel of one node's keys.
    fn channel(
        &mut self,
        node: usize,
        keys: &Keys,
        samplers: &mut Vec<Value>,
        channels: &mut Vec<Value>,
    ) {
        let (times, path, values, kind, count): (Vec<f32>, &str, Vec<u8>, &str, usize) = match keys
        {
            Keys::Translation(k) => (
                k.iter().map(|(t, _)| *t).collect(),
                "translation",
                floats(k.iter().flat_map(|(_, v)| v.to_array())),
                "VEC3",
                k.len(),
            ),
            Keys::Rotation(k) => (
                k.iter().map(|(t, _)| *t).collect(),
                "rotation",
                floats(k.iter().flat_map(|(_, q)| q.to_array())),
                "VEC4",
                k.len(),
            ),
        };
        let range = (times[0], times[times.len() - 1]);
        let input = self.data(&floats(times), count, "SCALAR", Some(range));
        let output = self.data(&values, count, kind, None);
        samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
        channels
            .push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": path}}));
    }
}

fn write(lesson: Lesson) -> Vec<u8> {
    let mut b = Builder::default();
    let checker = b.view(&checker_png(), None);
    let (mut nodes, mut samplers, mut channels) = (Vec::new(), Vec::new(), Vec::new());
    for piece in &lesson.pieces {
        let mesh = b.mesh(piece.name, &piece.mesh, piece.material);
        nodes.push(
            json!({"name": piece.name, "mesh": mesh, "translation": piece.translation.to_array(),
                          "rotation": piece.rotation.to_array()}),
        );
        for keys in &piece.keys {
            b.channel(nodes.len() - 1, keys, &mut samplers, &mut channels);
        }
    }
    nodes.push(
        json!({"name": "sun", "rotation": facing(lesson.sun).to_array(),
                      "extensions": {"KHR_lights_punctual": {"light": 0}}}),
    );
    let eye_rotation = facing(lesson.target - lesson.eye);
    nodes.push(
        json!({"name": "camera", "camera": 0, "translation": lesson.eye.to_array(),
                      "rotation": eye_rotation.to_array()}),
    );
    for keys in &lesson.camera_keys {
        b.channel(nodes.len() - 1, keys, &mut samplers, &mut channels);
    }
    let mut gltf = json!({
        "asset": {"version": "2.0", "generator": "avance tools/gen-assets"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": b.meshes,
        "materials": lesson.materials,
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}],
        "images": [{"name": "checker", "bufferView": checker, "mimeType": "image/png"}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": lesson.yfov, "znear": 0.1}}],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "sun", "type": "directional", "color": [1.0, 0.96, 0.9], "intensity": lesson.intensity}]}},
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    if !channels.is_empty() {
        gltf["animations"] =
            json!([{"name": "lesson", "samplers": samplers, "channels": channels}]);
    }
    glb(&serde_json::to_vec(&gltf).unwrap(), &b.bin)
}

fn emissive(name: &str, strength: f32) -> Value {
    json!({"name": name, "pbrMetallicRoughness": {"baseColorFactor": [0.05, 0.05, 0.05, 1.0], "metallicFactor": 0.0},
           "emissiveFactor": [1.0, 0.85, 0.6], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": strength}}})
}

/// The ground of a lesson: `size` (x, z) metres, 0.1 thick, its top at y = 0, centred at `centre`.
fn ground(size: (f32, f32), centre: Vec3) -> Piece {
    Piece::still(
        "ground",
        cuboid(Vec3::new(size.0, 0.1, size.1)),
        0,
        centre - Vec3::Y * 0.05,
    )
}

/// Distances of the depth-of-field row, metres from the camera: 1 to 30, a factor of about 1.63
/// apart, so that every octave of depth has a box.
const DOF_DISTANCES: [f32; 8] = [1.0, 1.6, 2.7, 4.3, 7.0, 11.5, 18.5, 30.0];

/// `lesson-dof.glb`.
fn dof() -> Lesson {
    // Low over the ground (25 cm), so that the nearest box, 1 m away, is in view.
    let eye = Vec3::new(0.0, 0.25, 0.0);
    let mut pieces = vec![ground((16.0, 34.0), Vec3::new(0.0, 0.0, -16.0))];
    const NAMES: [(&str, &str); 8] = [
        ("box_1m", "spot_1m"),
        ("box_1.6m", "spot_1.6m"),
        ("box_2.7m", "spot_2.7m"),
        ("box_4.3m", "spot_4.3m"),
        ("box_7m", "spot_7m"),
        ("box_11.5m", "spot_11.5m"),
        ("box_18.5m", "spot_18.5m"),
        ("box_30m", "spot_30m"),
    ];
    for (k, &d) in DOF_DISTANCES.iter().enumerate() {
        // Each box subtends about the same angle (7 % of its distance, 4° of the 34° field),
        // alternating sides of the view axis, so that none hides the ones behind it; its spot
        // floats beside it, 2 % of the distance across.
        let side = if k % 2 == 0 { -1.0 } else { 1.0 };
        let size = 0.07 * d;
        let at = Vec3::new(side * 0.1 * d, 0.5 * size, -d);
        pieces.push(Piece::still(NAMES[k].0, cuboid(Vec3::splat(size)), 1, at));
        let spot = at + Vec3::new(-side * 0.9 * size, 0.6 * size, 0.0);
        pieces.push(Piece::still(NAMES[k].1, sphere(0.01 * d, 12, 6), 2, spot));
    }
    Lesson {
        materials: vec![
            material("ground", [0.35, 0.35, 0.35, 1.0], 0.0, 0.9),
            json!({"name": "checker", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 0.6}}),
            emissive("spot", 60.0),
        ],
        pieces,
        sun: Vec3::new(0.4, -0.8, -0.45),
        intensity: 3.0,
        eye,
        target: eye + Vec3::new(0.0, -0.05, -1.0),
        yfov: 0.6,
        camera_keys: Vec::new(),
    }
}

/// `lesson-god-rays.glb`.
fn god_rays() -> Lesson {
    let elevation = 8f32.to_radians();
    // The light travels towards the camera (+z), 8° downwards: the sun sits low ahead of it.
    let sun = Vec3::new(0.0, -elevation.sin(), elevation.cos());
    let mut pieces = vec![ground((40.0, 40.0), Vec3::new(0.0, 0.0, -6.0))];
    const PILLARS: [&str; 9] = [
        "pillar_0", "pillar_1", "pillar_2", "pillar_3", "pillar_4", "pillar_5", "pillar_6",
        "pillar_7", "pillar_8",
    ];
    for (k, name) in PILLARS.iter().enumerate() {
        let x = (k as f32 - 4.0) * 1.3;
        pieces.push(Piece::still(
            name,
            cuboid(Vec3::new(0.45, 6.0, 0.45)),
            1,
            Vec3::new(x, 3.0, 0.0),
        ));
    }
    pieces.push(Piece::still(
        "lintel",
        cuboid(Vec3::new(11.4, 0.6, 0.7)),
        1,
        Vec3::new(0.0, 6.3, 0.0),
    ));
    Lesson {
        materials: vec![
            material("ground", [0.4, 0.38, 0.35, 1.0], 0.0, 0.9),
            material("stone", [0.55, 0.5, 0.45, 1.0], 0.0, 0.8),
        ],
        pieces,
        sun,
        intensity: 3.0,
        eye: Vec3::new(0.0, 1.6, 9.0),
        // Towards the sun, a little above the horizon: the colonnade fills the view.
        target: Vec3::new(0.0, 3.1, -1.0),
        yfov: 0.9,
        camera_keys: Vec::new(),
    }
}

/// `lesson-motion.glb`: every motion on one 4 s loop.
fn motion() -> Lesson {
    const LOOP: f32 = 4.0;
    let eye = Vec3::new(0.0, 3.0, 8.0);
    let target = Vec3::new(0.0, 0.6, 0.0);
    let mut torus_piece = Piece::still(
        "spinning_torus",
        torus(0.8, 0.3, 48, 24),
        1,
        Vec3::new(-2.2, 1.2, 0.0),
    );
    // Standing on edge, spinning about the vertical once a second.
    torus_piece.rotation = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    torus_piece.keys.push(Keys::Rotation(
        (0..=16)
            .map(|k| {
                let t = k as f32 / 16.0;
                let spin = Quat::from_rotation_y(t * 4.0 * TAU);
                (
                    t * LOOP,
                    spin * Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
                )
            })
            .collect(),
    ));
    let mut slider = Piece::still(
        "sliding_box",
        cuboid(Vec3::splat(0.9)),
        2,
        Vec3::new(1.0, 0.45, -1.0),
    );
    slider.keys.push(to_and_fro(
        Vec3::new(0.2, 0.45, -1.2),
        Vec3::new(3.2, 0.45, -0.4),
        LOOP,
    ));
    // The ball rolls 2πr a turn: 3 m across in the loop, 0.5 m radius, about 0.95 turns.
    let mut ball = Piece::still(
        "rolling_sphere",
        sphere(0.5, 32, 16),
        1,
        Vec3::new(-1.5, 0.5, 2.0),
    );
    ball.keys.push(Keys::Translation(vec![
        (0.0, Vec3::new(-1.5, 0.5, 2.0)),
        (LOOP, Vec3::new(1.5, 0.5, 2.0)),
    ]));
    ball.keys
        .push(turning(Vec3::NEG_Z, 3.0 / (TAU * 0.5), LOOP, 8));
    // The camera pans 12° left and back.
    let start = facing(target - eye);
    let pan = |degrees: f32| Quat::from_rotation_y(degrees.to_radians()) * start;
    let camera = Keys::Rotation(vec![
        (0.0, pan(-6.0)),
        (0.5 * LOOP, pan(6.0)),
        (LOOP, pan(-6.0)),
    ]);
    Lesson {
        materials: vec![
            json!({"name": "ground", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 0.9}}),
            material("course_pink", [1.0, 0.5, 0.5, 1.0], 0.0, 0.4),
            material("blue_plastic", [0.2, 0.35, 0.9, 1.0], 0.0, 0.3),
        ],
        pieces: {
            let mut p = vec![ground((14.0, 14.0), Vec3::ZERO)];
            p.extend([torus_piece, slider, ball]);
            p
        },
        sun: Vec3::new(0.3, -0.7, -0.65),
        intensity: 3.0,
        eye,
        target,
        yfov: 0.7,
        camera_keys: vec![camera],
    }
}

/// `lesson-aa.glb`.
fn aa() -> Lesson {
    let mut pieces = vec![ground((16.0, 16.0), Vec3::ZERO)];
    // Three taut wires, 1.5 cm thick, slanting across the view at different heights.
    const WIRES: [&str; 3] = ["wire_0", "wire_1", "wire_2"];
    for (k, name) in WIRES.iter().enumerate() {
        let mut wire = Piece::still(
            name,
            cuboid(Vec3::new(9.0, 0.015, 0.015)),
            1,
            Vec3::new(0.0, 2.2 + 0.45 * k as f32, -1.5),
        );
        wire.rotation = Quat::from_rotation_z((4.0 + 5.0 * k as f32).to_radians());
        pieces.push(wire);
    }
    // A fence of 3 cm bars, 12 cm apart, receding at a grazing angle to the view.
    const BARS: [&str; 24] = [
        "bar_00", "bar_01", "bar_02", "bar_03", "bar_04", "bar_05", "bar_06", "bar_07", "bar_08",
        "bar_09", "bar_10", "bar_11", "bar_12", "bar_13", "bar_14", "bar_15", "bar_16", "bar_17",
        "bar_18", "bar_19", "bar_20", "bar_21", "bar_22", "bar_23",
    ];
    for (k, name) in BARS.iter().enumerate() {
        let z = 1.5 - 0.12 * k as f32 * 2.5;
        pieces.push(Piece::still(
            name,
            cuboid(Vec3::new(0.03, 1.2, 0.03)),
            1,
            Vec3::new(-2.6, 0.6, z),
        ));
    }
    // A grating of 2 cm slats 8 cm apart in a frame, turning slowly about the vertical (±20°
    // over 8 s): its lines sweep through the sampling grid.
    let mut slats = Mesh::default();
    for k in 0..20 {
        let mut slat = cuboid(Vec3::new(1.8, 0.02, 0.02));
        let y = -0.76 + 0.08 * k as f32;
        let base = slats.positions.len() as u16;
        for p in &mut slat.positions {
            p[1] += y;
        }
        slats.positions.extend(slat.positions);
        slats.normals.extend(slat.normals);
        slats.uvs.extend(slat.uvs);
        slats.indices.extend(slat.indices.iter().map(|i| i + base));
    }
    let mut grating = Piece::still("grating", slats, 1, Vec3::new(1.6, 1.0, 0.0));
    let yaw = |degrees: f32| Quat::from_rotation_y((60.0 + degrees).to_radians());
    grating.rotation = yaw(0.0);
    grating.keys.push(Keys::Rotation(vec![
        (0.0, yaw(-20.0)),
        (4.0, yaw(20.0)),
        (8.0, yaw(-20.0)),
    ]));
    pieces.push(grating);
    Lesson {
        materials: vec![
            material("dark_ground", [0.04, 0.04, 0.05, 1.0], 0.0, 0.9),
            material("white", [0.9, 0.9, 0.9, 1.0], 0.0, 0.5),
        ],
        pieces,
        sun: Vec3::new(-0.3, -0.8, -0.5),
        intensity: 3.0,
        eye: Vec3::new(0.0, 1.6, 5.5),
        target: Vec3::new(0.0, 1.3, 0.0),
        yfov: 0.8,
        camera_keys: Vec::new(),
    }
}

/// Every lesson scene, by file name.
pub fn lesson_scenes() -> Vec<(&'static str, Vec<u8>)> {
    vec![
        ("lesson-dof.glb", write(dof())),
        ("lesson-god-rays.glb", write(god_rays())),
        ("lesson-motion.glb", write(motion())),
        ("lesson-aa.glb", write(aa())),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lesson_scenes_are_reproducible() {
        assert!(lesson_scenes() == lesson_scenes());
    }

    /// The DOF row spans 1 to 30 m, and its middle is the scene's centre, where the sweep focuses.
    #[test]
    fn the_dof_row_recedes_from_1_to_30_metres() {
        let lesson = dof();
        let depths: Vec<f32> = lesson
            .pieces
            .iter()
            .skip(1)
            .map(|p| -p.translation.z)
            .collect();
        let (near, far) = depths
            .iter()
            .fold((f32::MAX, 0.0f32), |(a, b), &d| (a.min(d), b.max(d)));
        assert!(
            (0.9..=1.1).contains(&near) && (29.0..=31.0).contains(&far),
            "{near} … {far}"
        );
    }

    /// The sun is ahead of the god-rays camera and low: it shines towards the camera through
    /// the colonnade.
    #[test]
    fn the_god_rays_sun_faces_the_camera_through_the_colonnade() {
        let lesson = god_rays();
        let view = (lesson.target - lesson.eye).normalize();
        let to_sun = -lesson.sun.normalize();
        assert!(view.dot(to_sun) > 0.95, "{}", view.dot(to_sun));
        assert!(to_sun.y > 0.0 && to_sun.y < 0.2);
        // The pillars stand between the camera and the sun.
        assert!(lesson
            .pieces
            .iter()
            .any(|p| p.name.starts_with("pillar") && p.translation.z < lesson.eye.z));
    }
}
