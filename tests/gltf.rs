//! glTF loading: the default scene, and hand-made broken files that must give clear errors.

mod common;

use std::path::{Path, PathBuf};

use avance::error::Error;
use avance::scene::{gltf::load, LightKind};

#[test]
fn the_default_scene_loads_with_everything_it_promises() {
    let scene = load(&common::default_scene()).unwrap();
    for name in [
        "ground",
        "sphere",
        "box",
        "torus",
        "textured_box",
        "emissive_orb",
    ] {
        assert!(scene.draw_named(name).is_some(), "no draw named {name}");
    }
    assert_eq!(scene.lights.len(), 1);
    assert_eq!(scene.lights[0].kind, LightKind::Directional);
    assert!(scene.camera.is_some());
    let orb = &scene.materials[scene.draw_named("emissive_orb").unwrap().material];
    assert!(
        orb.emissive.max_element() > 1.0,
        "emissive strength was not applied: {:?}",
        orb.emissive
    );
    let textured = &scene.materials[scene.draw_named("textured_box").unwrap().material];
    let texture = &scene.textures[textured
        .base_color_texture
        .expect("textured_box has a base colour texture")];
    assert!(texture.srgb && texture.width > 0);
    assert!(!scene.bounds.is_empty());
    let size = std::fs::metadata(common::default_scene()).unwrap().len();
    assert!(
        size < 256 * 1024,
        "the default scene should be kilobytes, is {size} bytes"
    );
}

/// A minimal valid glTF: one triangle, 3 positions (36 bytes) and 3 u16 indices (6 bytes), in an
/// external `tri.bin`. The broken variants below each change one thing.
fn triangle_json(bin_length: usize, index_count: usize, extra: &str) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1{extra}}}]}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}},
    {{"bufferView": 1, "componentType": 5123, "count": {index_count}, "type": "SCALAR"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 6}}],
  "buffers": [{{"uri": "tri.bin", "byteLength": {bin_length}}}]{materials}}}"#,
        materials = if extra.is_empty() {
            ""
        } else {
            r#", "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}], "textures": [{"source": 0}], "images": [{"uri": "missing.png"}]"#
        }
    )
}

fn triangle_bin(last_index: u16) -> Vec<u8> {
    let positions: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let mut bytes: Vec<u8> = positions.iter().flat_map(|f| f.to_le_bytes()).collect();
    for index in [0u16, 1, last_index] {
        bytes.extend(index.to_le_bytes());
    }
    bytes
}

/// Writes `json` and `bin` into a fresh folder and returns the .gltf path.
fn write_case(name: &str, json: &str, bin: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("avance-gltf-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("tri.bin"), bin).unwrap();
    let path = dir.join("scene.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

fn error_of(path: &Path) -> String {
    match load(path) {
        Ok(_) => panic!("{} loaded, but it is broken", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_valid_triangle_loads() {
    let path = write_case("valid", &triangle_json(42, 3, ""), &triangle_bin(2));
    let scene = load(&path).unwrap();
    assert_eq!(scene.indices.len(), 3);
    // No NORMAL in the file: flat normals were generated (glTF 2.0 §3.7.2.1).
    assert!(
        scene.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]),
        "{:?}",
        scene.vertices
    );
}

#[test]
fn truncated_json_is_a_clear_error() {
    let json = triangle_json(42, 3, "");
    let path = write_case("truncated", &json[..json.len() / 2], &triangle_bin(2));
    let message = error_of(&path);
    assert!(
        message.contains("scene.gltf") && message.contains("not valid glTF"),
        "{message}"
    );
}

#[test]
fn an_accessor_out_of_range_is_a_clear_error() {
    // 30 indices in a 6-byte buffer view.
    let path = write_case("accessor", &triangle_json(42, 30, ""), &triangle_bin(2));
    let message = error_of(&path);
    assert!(
        message.contains("accessor 1") && message.contains("out of range"),
        "{message}"
    );
}

#[test]
fn an_index_past_the_vertex_count_is_a_clear_error() {
    let path = write_case("index", &triangle_json(42, 3, ""), &triangle_bin(7));
    let message = error_of(&path);
    assert!(
        message.contains("index 7") && message.contains("vertex count 3"),
        "{message}"
    );
}

#[test]
fn a_missing_texture_file_is_a_clear_error() {
    let path = write_case(
        "texture",
        &triangle_json(42, 3, r#", "material": 0"#),
        &triangle_bin(2),
    );
    match load(&path) {
        Err(Error::Io { path, .. }) => assert!(path.ends_with("missing.png"), "{}", path.display()),
        Err(e) => panic!("expected an I/O error naming missing.png, got: {e}"),
        Ok(_) => panic!("loaded despite the missing texture"),
    }
}

#[test]
fn a_short_buffer_is_a_clear_error() {
    let path = write_case("short", &triangle_json(42, 3, ""), &triangle_bin(2)[..20]);
    let message = error_of(&path);
    assert!(
        message.contains("buffer 0 declares 42 bytes but its data has 20"),
        "{message}"
    );
}

#[test]
fn a_missing_scene_file_names_the_path() {
    let message = error_of(Path::new("/nonexistent/avance/scene.glb"));
    assert!(
        message.contains("/nonexistent/avance/scene.glb"),
        "{message}"
    );
}

/// CRC-32 (ISO 3309, as PNG chunks use it).
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A PNG of a few dozen bytes whose header declares `width`×`height` RGBA8 (and holds no pixels).
fn lying_png(width: u32, height: u32) -> Vec<u8> {
    let mut png = vec![0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
    let mut chunk = |kind: &[u8; 4], data: &[u8]| {
        png.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend_from_slice(data);
        png.extend(&body);
        png.extend(crc32(&body).to_be_bytes());
    };
    let mut header = width.to_be_bytes().to_vec();
    header.extend(height.to_be_bytes());
    header.extend([8, 6, 0, 0, 0]);
    chunk(b"IHDR", &header);
    // One IDAT (decoders read up to it for the header's metadata): an empty zlib stream, a
    // final stored block of no bytes and the Adler-32 of nothing.
    chunk(
        b"IDAT",
        &[
            0x78, 0x01, 0x01, 0x00, 0x00, 0xFF, 0xFF, 0x00, 0x00, 0x00, 0x01,
        ],
    );
    chunk(b"IEND", &[]);
    png
}

#[test]
fn an_image_that_declares_a_huge_size_is_refused_from_its_header() {
    let path = write_case(
        "huge",
        &triangle_json(42, 3, r#", "material": 0"#),
        &triangle_bin(2),
    );
    // The material's image is "missing.png": here it exists and lies (20000² RGBA8 = 1.6 GB).
    std::fs::write(path.with_file_name("missing.png"), lying_png(20000, 20000)).unwrap();
    let message = error_of(&path);
    assert!(
        message.contains("20000×20000") && message.contains("refused before decoding"),
        "{message}"
    );
    // A header within the limit goes on to the decoder, which finds no pixels: an image error
    // naming the file, not a refusal.
    std::fs::write(path.with_file_name("missing.png"), lying_png(64, 64)).unwrap();
    let message = error_of(&path);
    assert!(
        message.contains("missing.png") && !message.contains("refused"),
        "{message}"
    );
}

/// A triangle whose POSITION accessor is sparse: vertices 1 and 2 replaced by (2, 0, 0) and
/// (0, 3, 0) over the base view; `sparse_indices` are the replaced vertices (u8).
fn sparse_case(name: &str, sparse_indices: [u8; 2]) -> PathBuf {
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [2,3,0],
     "sparse": {"count": 2, "indices": {"bufferView": 2, "componentType": 5121}, "values": {"bufferView": 3}}},
    {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6},
                  {"buffer": 0, "byteOffset": 42, "byteLength": 2}, {"buffer": 0, "byteOffset": 44, "byteLength": 24}],
  "buffers": [{"uri": "tri.bin", "byteLength": 68}]}"#;
    let mut bin = triangle_bin(2);
    bin.extend(sparse_indices);
    for v in [2.0f32, 0.0, 0.0, 0.0, 3.0, 0.0] {
        bin.extend(v.to_le_bytes());
    }
    write_case(name, json, &bin)
}

#[test]
fn a_sparse_accessor_replaces_its_base_values() {
    let scene = load(&sparse_case("sparse", [1, 2])).unwrap();
    let positions: Vec<[f32; 3]> = scene.vertices.iter().map(|v| v.position).collect();
    assert_eq!(
        positions,
        [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 3.0, 0.0]]
    );
    // Indices out of order would be skipped by the reader: a clear error instead.
    let message = error_of(&sparse_case("sparse-unordered", [2, 1]));
    assert!(
        message.contains("sparse index 1 is 1") && message.contains("increase strictly"),
        "{message}"
    );
}

/// The triangle seen by an orthographic camera at `distance` on +z looking down −z, ymag 1.
fn orthographic_case(name: &str, distance: f32) -> PathBuf {
    let json = triangle_json(42, 3, "").replacen(
        r#""nodes": [{"mesh": 0}]"#,
        &format!(
            r#""nodes": [{{"mesh": 0}}, {{"camera": 0, "translation": [0, 0, {distance}]}}],
  "cameras": [{{"type": "orthographic", "orthographic": {{"xmag": 1, "ymag": 1, "znear": 0.01, "zfar": 1000}}}}]"#
        ),
        1,
    );
    let json = json.replacen(
        r#""scenes": [{"nodes": [0]}]"#,
        r#""scenes": [{"nodes": [0, 1]}]"#,
        1,
    );
    write_case(name, &json, &triangle_bin(2))
}

#[test]
fn an_orthographic_camera_loads_and_renders_the_same_at_any_distance() {
    use avance::frame::{Config, Renderer};
    let context = common::context();
    let mut drawn = Vec::new();
    for distance in [5.0f32, 50.0] {
        let scene = load(&orthographic_case(&format!("ortho-{distance}"), distance)).unwrap();
        let camera = scene
            .camera
            .as_ref()
            .expect("the orthographic camera is kept");
        assert_eq!(camera.ymag, Some(1.0));
        let config = Config {
            width: 64,
            height: 64,
            frames_in_flight: 1,
            analysis: true,
            bloom: None,
            ..Config::default()
        };
        let mut renderer = Renderer::new(&context, &scene, config).unwrap();
        assert_eq!(renderer.view.ymag, Some(1.0));
        renderer.render(&context).unwrap();
        let analysis = renderer.read_analysis(&context.device).unwrap().unwrap();
        drawn.push(analysis.position.iter().filter(|p| p[3] == 1.0).count());
        renderer.destroy(&context.device).unwrap();
    }
    // The view spans [−1, 1]² (ymag 1, square image); the triangle covers an eighth of it,
    // whatever the distance (a perspective camera's coverage would shrink 100-fold).
    let eighth = 64 * 64 / 8;
    for &count in &drawn {
        assert!(
            count.abs_diff(eighth) <= 64,
            "{count} pixels drawn, expected about {eighth}"
        );
    }
    assert!(drawn[0].abs_diff(drawn[1]) <= 2, "{drawn:?}");
    common::finish(context);
}

/// An extension the file requires and avance does not read is an error naming it; one it only
/// uses is drawn without (a warning).
#[test]
fn an_unsupported_required_extension_is_a_clear_error() {
    let json = triangle_json(42, 3, "").replacen(
        r#""asset": {"version": "2.0"},"#,
        r#""asset": {"version": "2.0"}, "extensionsUsed": ["KHR_draco_mesh_compression"],
           "extensionsRequired": ["KHR_draco_mesh_compression"],"#,
        1,
    );
    let message = error_of(&write_case("required", &json, &triangle_bin(2)));
    assert!(
        message.contains("requires KHR_draco_mesh_compression, which avance does not support"),
        "{message}"
    );
    let used = triangle_json(42, 3, "").replacen(
        r#""asset": {"version": "2.0"},"#,
        r#""asset": {"version": "2.0"}, "extensionsUsed": ["KHR_texture_transform"],"#,
        1,
    );
    assert!(load(&write_case("used", &used, &triangle_bin(2))).is_ok());
}

/// What is not a regular file, or is over its kind's size limit, is refused before it is read:
/// the scene itself, an external buffer, an external image (issue 25: `--scene /dev/zero` read
/// forever).
#[test]
fn devices_and_oversized_files_are_refused_before_reading() {
    let message = error_of(Path::new("/dev/zero"));
    assert!(
        message.starts_with("/dev/zero: is not a regular file (a device)"),
        "{message}"
    );
    let json = triangle_json(42, 3, "").replacen(r#""uri": "tri.bin""#, r#""uri": "/dev/zero""#, 1);
    let message = error_of(&write_case("device-buffer", &json, &triangle_bin(2)));
    assert!(
        message.starts_with("/dev/zero: is not a regular file") && message.contains("buffer file"),
        "{message}"
    );
    let json = triangle_json(42, 3, r#", "material": 0"#).replacen("missing.png", "/dev/zero", 1);
    let message = error_of(&write_case("device-image", &json, &triangle_bin(2)));
    assert!(
        message.starts_with("/dev/zero: is not a regular file") && message.contains("image file"),
        "{message}"
    );
    // A sparse buffer one byte over the limit: its size is refused from its metadata, so the
    // test neither writes nor reads 2 GiB.
    let path = write_case("huge-buffer", &triangle_json(42, 3, ""), &triangle_bin(2));
    let bin = path.with_file_name("tri.bin");
    std::fs::File::options()
        .write(true)
        .open(&bin)
        .unwrap()
        .set_len(avance::input::MAX_SCENE_FILE_BYTES + 1)
        .unwrap();
    let message = error_of(&path);
    std::fs::remove_file(&bin).unwrap();
    assert!(
        message.contains(
            "tri.bin: is 2147483649 bytes, over the 2147483648 bytes (2 GiB) a buffer file may have"
        ),
        "{message}"
    );
}

/// The triangle under a node scaled by `scale`, its second vertex at x = `x`, beside (with
/// `with_good`) a second node that draws it at scale 1 with ordinary positions.
fn overflowing_case(name: &str, x: f32, scale: f32, with_good: bool) -> PathBuf {
    // The first triangle's 42 bytes, 2 of padding (a float accessor's view starts on 4 bytes),
    // then the second's positions.
    let mut bin = triangle_bin(2);
    bin.extend_from_slice(&[0, 0]);
    bin.extend_from_slice(&triangle_bin(2)[..36]);
    bin[12..16].copy_from_slice(&x.to_le_bytes());
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": {nodes}}}],
  "nodes": [{{"name": "far", "mesh": 0, "scale": [{scale}, {scale}, {scale}]}}, {{"mesh": 1}}],
  "meshes": [{{"name": "tri", "primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}},
             {{"primitives": [{{"attributes": {{"POSITION": 2}}, "indices": 1}}]}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [{x},1,0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}},
    {{"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 6}},
                  {{"buffer": 0, "byteOffset": 44, "byteLength": 36}}],
  "buffers": [{{"uri": "tri.bin", "byteLength": 80}}]}}"#,
        nodes = if with_good { "[0, 1]" } else { "[0]" }
    );
    write_case(name, &json, &bin)
}

/// A position that overflows to ±Inf after its node's transform (issue 25: a 3e38 vertex scaled
/// by 10 rendered a blank frame and exited 0): that primitive is left out with a warning and the
/// rest is drawn; with nothing else, the file is an error naming the node, the mesh and the vertex.
#[test]
fn positions_that_overflow_after_the_node_transform_are_left_out_or_refused() {
    let fine = load(&overflowing_case("finite", 3.0e37, 10.0, true)).unwrap();
    assert_eq!(fine.draws.len(), 2);
    let rest = load(&overflowing_case("overflow-rest", 3.0e38, 10.0, true)).unwrap();
    assert_eq!(rest.draws.len(), 1, "only the finite node is drawn");
    assert!(rest.bounds.max.is_finite() && rest.bounds.min.is_finite());
    assert!(rest.bounds.max.x <= 1.0, "{:?}", rest.bounds);
    let message = error_of(&overflowing_case("overflow-alone", 3.0e38, 10.0, false));
    assert!(
        message.contains(r#"node "far" (mesh 0 "tri", primitive 0): vertex 1 is at [inf, 0, 0]"#)
            && message.contains("nothing left to draw"),
        "{message}"
    );
}
