//! A small animated glTF for the tests: a camera at (0, 0, 5) looking down −z at a unit
//! triangle whose node an animation translates (and optionally the camera), written as a .gltf
//! with its buffer in a data URI.

use std::path::PathBuf;

use base64::Engine as _;

/// How the test file's animation is made.
pub struct Spec<'a> {
    /// Key times and translations of the triangle's node.
    pub times: &'a [f32],
    pub values: &'a [[f32; 3]],
    pub interpolation: &'a str,
    /// Give the animated node a matrix instead of TRS (forbidden).
    pub matrix: bool,
    /// The channel's target node (1 = the triangle; an index past the nodes is invalid).
    pub target: usize,
    /// Also move the camera by this over the animation.
    pub camera_to: Option<[f32; 3]>,
    /// A sun straight ahead, behind the triangle (its light travels towards the camera).
    pub sun_ahead: bool,
    /// The property the triangle's channel animates (its values stay VEC3).
    pub path: &'a str,
}

impl Default for Spec<'_> {
    fn default() -> Self {
        Spec {
            times: &[0.0, 2.0],
            values: &[[-5.0, 0.0, 0.0], [5.0, 0.0, 0.0]],
            interpolation: "LINEAR",
            matrix: false,
            target: 1,
            camera_to: None,
            sun_ahead: false,
            path: "translation",
        }
    }
}

fn f32s(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// A camera at (0, 0, 5) looking down −z at a unit triangle in the z = 0 plane, whose node the
/// animation translates; written as a .gltf with its buffer in a data URI.
pub fn write(name: &str, spec: &Spec) -> PathBuf {
    let positions = f32s(&[-0.5, -0.5, 0.0, 0.5, -0.5, 0.0, 0.0, 0.5, 0.0]);
    let normals = f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let indices: Vec<u8> = [0u32, 1, 2].iter().flat_map(|i| i.to_le_bytes()).collect();
    let times = f32s(spec.times);
    let values = f32s(&spec.values.iter().flatten().copied().collect::<Vec<f32>>());
    let camera_values = f32s(&[
        0.0,
        0.0,
        5.0,
        spec.camera_to.map_or(0.0, |c| c[0]),
        spec.camera_to.map_or(0.0, |c| c[1]),
        spec.camera_to.map_or(5.0, |c| c[2]),
    ]);
    let camera_times = f32s(&[0.0, 2.0]);
    let mut buffer = Vec::new();
    let mut views = Vec::new();
    for part in [
        &positions,
        &normals,
        &indices,
        &times,
        &values,
        &camera_times,
        &camera_values,
    ] {
        views.push(
            serde_json::json!({"buffer": 0, "byteOffset": buffer.len(), "byteLength": part.len()}),
        );
        buffer.extend_from_slice(part);
    }
    let value_count = spec.values.len();
    let mut triangle = serde_json::json!({"name": "triangle", "mesh": 0});
    if spec.matrix {
        triangle["matrix"] = serde_json::json!([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    }
    let mut channels =
        vec![serde_json::json!({"sampler": 0, "target": {"node": spec.target, "path": spec.path}})];
    let mut samplers =
        vec![serde_json::json!({"input": 3, "output": 4, "interpolation": spec.interpolation})];
    if spec.camera_to.is_some() {
        channels
            .push(serde_json::json!({"sampler": 1, "target": {"node": 0, "path": "translation"}}));
        samplers.push(serde_json::json!({"input": 5, "output": 6, "interpolation": "LINEAR"}));
    }
    let mut gltf = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "camera", "camera": 0, "translation": [0.0, 0.0, 5.0]},
            triangle,
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100.0}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [-0.5, -0.5, 0.0], "max": [0.5, 0.5, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": 3, "type": "SCALAR"},
            {"bufferView": 3, "componentType": 5126, "count": spec.times.len(), "type": "SCALAR",
             "min": [spec.times.first().copied().unwrap_or(0.0)], "max": [spec.times.last().copied().unwrap_or(0.0)]},
            {"bufferView": 4, "componentType": 5126, "count": value_count, "type": "VEC3"},
            {"bufferView": 5, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [2.0]},
            {"bufferView": 6, "componentType": 5126, "count": 2, "type": "VEC3"},
        ],
        "bufferViews": views,
        "buffers": [{"byteLength": buffer.len(), "uri": format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&buffer)
        )}],
        "animations": [{"name": "slide", "channels": channels, "samplers": samplers}],
    });
    if spec.sun_ahead {
        gltf["extensionsUsed"] = serde_json::json!(["KHR_lights_punctual"]);
        gltf["extensions"] = serde_json::json!({"KHR_lights_punctual": {"lights": [
            {"type": "directional", "color": [1.0, 0.95, 0.8], "intensity": 3.0}]}});
        gltf["nodes"].as_array_mut().unwrap().push(
            serde_json::json!({"name": "sun", "rotation": [0.0, 1.0, 0.0, 0.0],
                "extensions": {"KHR_lights_punctual": {"light": 0}}}),
        );
        gltf["scenes"][0]["nodes"] = serde_json::json!([0, 1, 2]);
    }
    let dir = std::env::temp_dir().join(format!("avance-animation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, serde_json::to_vec_pretty(&gltf).unwrap()).unwrap();
    path
}

/// The triangle's left edge spread along the middle row of a `width`-wide HDR image: from the
/// last pixel within 5 % of the background to the first within 5 % of the triangle, pixels.
pub fn spread(hdr: &[[f32; 4]], width: u32, height: u32) -> f32 {
    let (w, row) = (width as usize, (height / 2) as usize);
    let line: Vec<f32> = (0..w).map(|x| hdr[row * w + x][1]).collect();
    let (lo, hi) = (line[0], line[w / 2]);
    assert!(
        hi > lo + 0.05,
        "the middle of the row is on the triangle: {lo} {hi}"
    );
    let level = |f: f32| lo + f * (hi - lo);
    let start = line[..w / 2]
        .iter()
        .rposition(|&v| v <= level(0.05))
        .unwrap();
    let end = (start..w).find(|&x| line[x] >= level(0.95)).unwrap();
    (end - start) as f32
}
