//! glTF features the default scene does not use, in a scene built here: a data-URI buffer, a
//! point and a spot light, a double-sided material, alpha MASK with a texture, no NORMAL
//! attribute (flat normals generated). Rendered under validation with checks that can fail.

mod common;

use base64::Engine as _;
use glam::Vec3;

use avance::frame::{Config, Renderer};
use avance::scene::camera;
use avance::scene::gltf::load;
use avance::scene::LightKind;

const SIZE: u32 = 128;

/// A 2×2 quad at y = 0 spanning [-2, 2]², wound so that its front faces −y (down): only a
/// double-sided material makes it visible from above.
fn quad_bytes() -> Vec<u8> {
    let positions: [f32; 12] = [
        -2.0, 0.0, -2.0, 2.0, 0.0, -2.0, 2.0, 0.0, 2.0, -2.0, 0.0, 2.0,
    ];
    let uvs: [f32; 8] = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
    let indices: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bytes: Vec<u8> = positions
        .iter()
        .chain(&uvs)
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    bytes
}

/// 2×1 RGBA PNG: left texel opaque white, right texel alpha 0 (cut by MASK).
fn mask_png() -> Vec<u8> {
    let image =
        image::RgbaImage::from_raw(2, 1, vec![255, 255, 255, 255, 255, 255, 255, 0]).unwrap();
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    png
}

fn scene_json(light: &str, masked: bool) -> String {
    scene_json_with(light, masked, "")
}

/// `extra_node`: one more node (JSON, with its leading comma), listed after the camera.
fn scene_json_with(light: &str, masked: bool, extra_node: &str) -> String {
    let b64 = |bytes: &[u8]| base64::engine::general_purpose::STANDARD.encode(bytes);
    let bin = quad_bytes();
    let material = if masked {
        r#"{"doubleSided": true, "alphaMode": "MASK", "alphaCutoff": 0.5,
            "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 1.0}}"#
    } else {
        r#"{"doubleSided": true, "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0}}"#
    };
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "extensionsUsed": ["KHR_lights_punctual"], "scene": 0,
  "scenes": [{{"nodes": [0, 1, 2{extra_index}]}}],
  "nodes": [{{"mesh": 0}},
            {{"name": "lamp", "translation": [0, 1, 0], "rotation": [-0.70710677, 0, 0, 0.70710677], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}},
            {{"camera": 0, "translation": [0, 5, 0], "rotation": [-0.70710677, 0, 0, 0.70710677]}}{extra_node}],
  "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.9, "znear": 0.1}}}}],
  "extensions": {{"KHR_lights_punctual": {{"lights": [{light}]}}}},
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "indices": 2, "material": 0}}]}}],
  "materials": [{material}],
  "textures": [{{"source": 0, "sampler": 0}}],
  "samplers": [{{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}}],
  "images": [{{"uri": "data:image/png;base64,{png}"}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-2, 0, -2], "max": [2, 0, 2]}},
    {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
    {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                  {{"buffer": 0, "byteOffset": 80, "byteLength": 12}}],
  "buffers": [{{"uri": "data:application/octet-stream;base64,{bin}", "byteLength": {len}}}]}}"#,
        extra_index = if extra_node.is_empty() { "" } else { ", 3" },
        png = b64(&mask_png()),
        bin = b64(&bin),
        len = bin.len()
    )
}

struct Rendered {
    hdr: Vec<[f32; 4]>,
    view: camera::View,
}

fn render(json: &str, name: &str) -> Rendered {
    render_shadowed(json, name, true)
}

/// `json` written as a .gltf file of this test process, loaded.
fn scene_of(json: &str, name: &str) -> avance::scene::Scene {
    let path = std::env::temp_dir().join(format!(
        "avance-features-{}-{name}.gltf",
        std::process::id()
    ));
    std::fs::write(&path, json).unwrap();
    load(&path).unwrap()
}

fn render_shadowed(json: &str, name: &str, shadows: bool) -> Rendered {
    let scene = scene_of(json, name);
    let context = common::context();
    let config = Config {
        width: SIZE,
        height: SIZE,
        frames_in_flight: 1,
        shadows: shadows.then(Default::default),
        ..Config::default()
    };
    let mut renderer = Renderer::new(&context, &scene, config).unwrap();
    renderer.render(&context).unwrap();
    renderer.finish(&context.device).unwrap();
    let hdr = renderer.read_hdr(&context.device).unwrap();
    let view = renderer.view;
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
    Rendered { hdr, view }
}

impl Rendered {
    fn at(&self, world: Vec3) -> [f32; 4] {
        let (x, y, _) = self.view.project(world, SIZE, SIZE).unwrap();
        self.hdr[(y as u32 * SIZE + x as u32) as usize]
    }
}

#[test]
fn a_point_light_falls_off_with_distance_on_a_double_sided_quad() {
    let rendered = render(
        &scene_json(r#"{"type": "point", "intensity": 4.0}"#, false),
        "point",
    );
    let below = common::luminance(rendered.at(Vec3::new(0.0, 0.0, 0.0)));
    let corner = common::luminance(rendered.at(Vec3::new(1.7, 0.0, 1.7)));
    // Inverse square and cosine: (1 / 1²) · 1 against (1 / 6.78) · (1 / √6.78) ≈ 0.057.
    assert!(
        below > 8.0 * corner && corner > 0.0,
        "under the lamp {below}, at the corner {corner}"
    );
}

#[test]
fn a_spot_light_lights_inside_its_cone_only() {
    let light = r#"{"type": "spot", "intensity": 4.0, "spot": {"innerConeAngle": 0.3, "outerConeAngle": 0.4}}"#;
    let rendered = render(&scene_json(light, false), "spot");
    let inside = common::luminance(rendered.at(Vec3::new(0.0, 0.0, 0.0)));
    // 1.2 from the axis at distance 1: 50° off axis, outside the 0.4 rad (23°) cone.
    let outside = common::luminance(rendered.at(Vec3::new(1.2, 0.0, 0.0)));
    let ambient_only = inside * 0.05;
    assert!(
        inside > 0.5 && outside < ambient_only,
        "inside {inside}, outside {outside}"
    );
}

#[test]
fn alpha_mask_cuts_where_the_texture_is_transparent() {
    let rendered = render(
        &scene_json(r#"{"type": "point", "intensity": 4.0}"#, true),
        "mask",
    );
    let opaque = rendered.at(Vec3::new(-1.0, 0.0, 0.0));
    let cut = rendered.at(Vec3::new(1.0, 0.0, 0.0));
    let background = avance::frame::BACKGROUND_RADIANCE;
    assert!(
        common::luminance(opaque) > 0.1,
        "the opaque half is missing: {opaque:?}"
    );
    assert!(
        (cut[2] - background[2]).abs() < 1e-3,
        "the transparent half was drawn: {cut:?}"
    );
}

#[test]
fn lights_and_flat_normals_are_read_from_the_file() {
    let path =
        std::env::temp_dir().join(format!("avance-features-{}-load.gltf", std::process::id()));
    std::fs::write(
        &path,
        scene_json(
            r#"{"type": "spot", "intensity": 2.0, "range": 5.0, "spot": {}}"#,
            true,
        ),
    )
    .unwrap();
    let scene = load(&path).unwrap();
    assert!(matches!(scene.lights[0].kind, LightKind::Spot { .. }));
    assert_eq!(scene.lights[0].range, Some(5.0));
    assert!((scene.lights[0].position - Vec3::Y).length() < 1e-6);
    assert!(
        (scene.lights[0].direction - Vec3::NEG_Y).length() < 1e-6,
        "{:?}",
        scene.lights[0].direction
    );
    // The quad's triangles wind towards −y, so the generated flat normals point down.
    assert!(
        scene.vertices.iter().all(|v| v.normal == [0.0, -1.0, 0.0]),
        "{:?}",
        scene.vertices[0].normal
    );
    assert!(scene.materials[0].alpha_cutoff == Some(0.5) && scene.materials[0].double_sided);
}

#[test]
fn a_spot_light_casts_a_shadow() {
    // The same quad, shrunk to 0.2 m and hung halfway between the spot and the floor.
    let occluder = r#", {"mesh": 0, "translation": [0, 0.5, 0], "scale": [0.05, 1, 0.05]}"#;
    let light = r#"{"type": "spot", "intensity": 4.0, "spot": {"innerConeAngle": 0.5, "outerConeAngle": 0.6}}"#;
    let json = scene_json_with(light, false, occluder);
    let (with, without) = (
        render_shadowed(&json, "spot-shadow", true),
        render_shadowed(&json, "spot-no-shadow", false),
    );
    // The occluder spans ±0.1 m at half height: its shadow spans ±0.2 m on the floor, and the
    // camera above sees the floor at 0.16 m past the occluder's edge.
    let in_shadow = Vec3::new(0.16, 0.0, 0.0);
    let lit = Vec3::new(0.4, 0.0, 0.0);
    let ratio = |r: &Rendered| common::luminance(r.at(in_shadow)) / common::luminance(r.at(lit));
    assert!(
        ratio(&with) < 0.3,
        "the spot light's shadow is missing: {}",
        ratio(&with)
    );
    assert!(
        ratio(&without) > 0.8,
        "without shadows both points are lit: {}",
        ratio(&without)
    );
}

/// Three copies of the quad, each with its own material: `nodes` (JSON, node i uses mesh i)
/// and `materials` (three), under a light (JSON) or none.
fn layered_json(nodes: &str, materials: &str, lights: &str) -> String {
    let b64 = |bytes: &[u8]| base64::engine::general_purpose::STANDARD.encode(bytes);
    let bin = quad_bytes();
    let mesh = |m: usize| {
        format!(
            r#"{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "indices": 2, "material": {m}}}]}}"#
        )
    };
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "extensionsUsed": ["KHR_lights_punctual"], "scene": 0,
  "scenes": [{{"nodes": [0, 1, 2, 3{light_index}]}}],
  "nodes": [{nodes}, {{"camera": 0, "translation": [0, 5, 0], "rotation": [-0.70710677, 0, 0, 0.70710677]}}{light_node}],
  "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.9, "znear": 0.1}}}}],
  "extensions": {{"KHR_lights_punctual": {{"lights": [{lights}]}}}},
  "meshes": [{m0}, {m1}, {m2}],
  "materials": [{materials}],
  "textures": [{{"source": 0, "sampler": 0}}],
  "samplers": [{{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}}],
  "images": [{{"uri": "data:image/png;base64,{png}"}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-2, 0, -2], "max": [2, 0, 2]}},
    {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
    {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                  {{"buffer": 0, "byteOffset": 80, "byteLength": 12}}],
  "buffers": [{{"uri": "data:application/octet-stream;base64,{bin}", "byteLength": {len}}}]}}"#,
        light_index = if lights.is_empty() { "" } else { ", 4" },
        light_node = if lights.is_empty() {
            String::new()
        } else {
            // Travelling down and towards −z at 45°: shadows fall 1 m towards −z per metre of
            // height.
            r#", {"name": "sun", "rotation": [-0.38268343, 0, 0, 0.9238795], "extensions": {"KHR_lights_punctual": {"light": 0}}}"#.into()
        },
        m0 = mesh(0),
        m1 = mesh(1),
        m2 = mesh(2),
        png = b64(&mask_png()),
        bin = b64(&bin),
        len = bin.len()
    )
}

/// Alpha BLEND: two half-transparent emissive quads over an emissive floor, listed near first;
/// drawn back to front, the near one composites over the far one ("over", α = ½ each). Base
/// colours are black, so each surface's radiance is its emission exactly.
#[test]
fn blended_primitives_composite_back_to_front_over_the_opaque_ones() {
    let emissive = |rgb: &str, blend: bool| {
        let mode = if blend {
            r#""alphaMode": "BLEND", "#
        } else {
            ""
        };
        format!(
            r#"{{{mode}"doubleSided": true, "emissiveFactor": [{rgb}],
               "pbrMetallicRoughness": {{"baseColorFactor": [0, 0, 0, 0.5], "metallicFactor": 0.0}}}}"#
        )
    };
    let materials = [
        emissive("1, 0, 0", true),
        emissive("0, 1, 0", true),
        emissive("0, 0, 1", false),
    ]
    .join(", ");
    let nodes = r#"{"mesh": 0, "translation": [0.5, 0.4, 0], "scale": [0.5, 1, 0.5]},
                   {"mesh": 1, "translation": [0, 0.2, 0], "scale": [0.5, 1, 0.5]},
                   {"mesh": 2}"#;
    // A light of intensity 0: no default sun, so no specular term on the black surfaces.
    let dark = r#"{"type": "point", "intensity": 0.0}"#;
    let rendered = render(&layered_json(nodes, &materials, dark), "blend");
    let both = rendered.at(Vec3::new(0.1, 0.3, 0.1));
    // floor (0, 0, 1); green over it: (0, ½, ½); red over that: (½, ¼, ¼). Drawn in file order
    // the result would be (¼, ½, ¼).
    let expected = [0.5, 0.25, 0.25];
    for c in 0..3 {
        assert!(
            (both[c] - expected[c]).abs() < 0.01,
            "{both:?}, expected {expected:?}"
        );
    }
    let floor_only = rendered.at(Vec3::new(-1.7, 0.0, 1.7));
    assert!(
        (floor_only[2] - 1.0).abs() < 0.01 && floor_only[0] < 0.01,
        "{floor_only:?}"
    );
}

/// A blended surface's velocity composites over the motion behind it as its radiance does: the
/// two half-transparent quads of the test above over the still floor, the green one moved
/// 0.1 m along x between two frames. Where green alone covers the floor the velocity is ½ of
/// its motion, where the still red quad is over it ¼, on the floor alone 0.
#[test]
fn a_blended_surface_writes_its_velocity_weighted_by_its_coverage() {
    let material = |rgb: &str| {
        format!(
            r#"{{"alphaMode": "BLEND", "doubleSided": true, "emissiveFactor": [{rgb}],
               "pbrMetallicRoughness": {{"baseColorFactor": [0, 0, 0, 0.5], "metallicFactor": 0.0}}}}"#
        )
    };
    let materials = [
        material("1, 0, 0"),
        material("0, 1, 0"),
        r#"{"doubleSided": true}"#.to_string(),
    ]
    .join(", ");
    let nodes = r#"{"mesh": 0, "translation": [0.5, 0.4, 0], "scale": [0.5, 1, 0.5]},
                   {"mesh": 1, "translation": [0, 0.2, 0], "scale": [0.5, 1, 0.5]},
                   {"mesh": 2}"#;
    let dark = r#"{"type": "point", "intensity": 0.0}"#;
    let scene = scene_of(&layered_json(nodes, &materials, dark), "blend-velocity");
    let green = scene
        .draws
        .iter()
        .position(|d| (d.world_from_object.w_axis.y - 0.2).abs() < 1e-6)
        .expect("the green quad");
    let context = common::context();
    let config = Config {
        width: SIZE,
        height: SIZE,
        frames_in_flight: 1,
        debug: Some(avance::frame::DebugView::Velocity),
        ..Config::default()
    };
    let mut renderer = Renderer::new(&context, &scene, config).unwrap();
    let at_file = scene.draws[green].world_from_object;
    for dx in [0.0, 0.1] {
        renderer.set_draw_transform(
            green,
            glam::Mat4::from_translation(Vec3::new(dx, 0.0, 0.0)) * at_file,
        );
        renderer.render(&context).unwrap();
        renderer.finish(&context.device).unwrap();
    }
    let velocity = renderer.read_velocity(&context.device).unwrap();
    let view = renderer.view;
    renderer.destroy(&context.device).unwrap();
    common::finish(context);
    let pixel = |p: Vec3| {
        let (x, y, _) = view.project(p, SIZE, SIZE).unwrap();
        (x, y)
    };
    let at = |p: Vec3| {
        let (x, y) = pixel(p);
        velocity[(y as u32 * SIZE + x as u32) as usize]
    };
    // The green quad's own motion on screen, at the point looked at (moved with it).
    let motion = |p: Vec3| pixel(p).0 - pixel(p - Vec3::new(0.1, 0.0, 0.0)).0;
    let green_only = Vec3::new(-0.8, 0.2, 0.5);
    let both = Vec3::new(0.3, 0.2, 0.5);
    let (v_green, v_both) = (at(green_only), at(both));
    let (m_green, m_both) = (motion(green_only), motion(both));
    assert!(m_green > 1.0, "a visible motion: {m_green} px");
    assert!(
        (v_green[0] - 0.5 * m_green).abs() < 0.1 * m_green && v_green[1].abs() < 0.05,
        "green over the floor: {v_green:?}, half of {m_green} px expected"
    );
    assert!(
        (v_both[0] - 0.25 * m_both).abs() < 0.1 * m_both,
        "red over green over the floor: {v_both:?}, a quarter of {m_both} px expected"
    );
    let floor = at(Vec3::new(-1.7, 0.0, 1.7));
    assert!(floor[0].abs() < 1e-3, "the still floor: {floor:?}");
}

/// Alpha MASK casters cast their cut-out: a quad whose texture is opaque on its −x half and cut
/// on its +x half, 1 m above a lit floor, shadows the floor under its opaque half only.
#[test]
fn an_alpha_mask_caster_casts_the_shadow_of_its_cut_out() {
    let lambert = r#"{"doubleSided": true, "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0}}"#;
    let masked = r#"{"doubleSided": true, "alphaMode": "MASK", "alphaCutoff": 0.5,
        "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 1.0}}"#;
    let materials = [lambert, masked, lambert].join(", ");
    // Mesh 2 (a second floor copy) far away, so that all three meshes exist.
    let nodes = r#"{"mesh": 0},
                   {"mesh": 1, "translation": [0, 1, 0], "scale": [0.25, 1, 0.25]},
                   {"mesh": 2, "translation": [40, 0, 0]}"#;
    let sun = r#"{"type": "directional", "intensity": 3.0}"#;
    let rendered = render(&layered_json(nodes, &materials, sun), "mask-shadow");
    // The occluder spans x, z ∈ [−0.5, 0.5] at y = 1; the 45° sun moves its shadow by −1 m in z.
    let (under_opaque, under_cut) = (Vec3::new(-0.25, 0.0, -1.0), Vec3::new(0.25, 0.0, -1.0));
    let open = Vec3::new(-0.25, 0.0, 1.2);
    let lum = |p| common::luminance(rendered.at(p));
    assert!(
        lum(under_opaque) < 0.3 * lum(open),
        "no shadow under the opaque half: {} against {}",
        lum(under_opaque),
        lum(open)
    );
    assert!(
        lum(under_cut) > 0.8 * lum(open),
        "the cut-out half casts: {} against {}",
        lum(under_cut),
        lum(open)
    );
}

/// 2×1 RGBA PNG: left texel red, right texel green.
fn red_green_png() -> Vec<u8> {
    let image = image::RgbaImage::from_raw(2, 1, vec![255, 0, 0, 255, 0, 255, 0, 255]).unwrap();
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    png
}

/// The quad under the default sun with the red|green texture as its base colour: `texture` is
/// the material's `baseColorTexture` object; TEXCOORD_1 is TEXCOORD_0 mirrored in u.
fn textured_json(texture: &str) -> String {
    let b64 = |bytes: &[u8]| base64::engine::general_purpose::STANDARD.encode(bytes);
    let mut bin = quad_bytes();
    let mirrored: [f32; 8] = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
    bin.extend(mirrored.iter().flat_map(|f| f.to_le_bytes()));
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "extensionsUsed": ["KHR_texture_transform"], "scene": 0,
  "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [{{"mesh": 0}}, {{"camera": 0, "translation": [0, 5, 0], "rotation": [-0.70710677, 0, 0, 0.70710677]}}],
  "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.9, "znear": 0.1}}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 3}}, "indices": 2, "material": 0}}]}}],
  "materials": [{{"doubleSided": true, "pbrMetallicRoughness": {{"baseColorTexture": {texture}, "metallicFactor": 0.0, "roughnessFactor": 1.0}}}}],
  "textures": [{{"source": 0, "sampler": 0}}],
  "samplers": [{{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}}],
  "images": [{{"uri": "data:image/png;base64,{png}"}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-2, 0, -2], "max": [2, 0, 2]}},
    {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
    {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}},
    {{"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC2"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                  {{"buffer": 0, "byteOffset": 80, "byteLength": 12}}, {{"buffer": 0, "byteOffset": 92, "byteLength": 32}}],
  "buffers": [{{"uri": "data:application/octet-stream;base64,{bin}", "byteLength": {len}}}]}}"#,
        png = b64(&red_green_png()),
        bin = b64(&bin),
        len = bin.len()
    )
}

/// Which texel colours the quad at x = −1 (u = ¼) and x = +1 (u = ¾): 'r' or 'g'.
fn sides(texture: &str, name: &str) -> (char, char) {
    let rendered = render(&textured_json(texture), name);
    let colour = |x: f32| {
        let c = rendered.at(Vec3::new(x, 0.0, 0.0));
        if c[0] > 2.0 * c[1] {
            'r'
        } else if c[1] > 2.0 * c[0] {
            'g'
        } else {
            '?'
        }
    };
    (colour(-1.0), colour(1.0))
}

/// KHR_texture_transform moves, rotates and scales a texture's coordinates, and a texture may
/// read TEXCOORD_1: the red|green texture's halves land where each says.
#[test]
fn texture_transforms_and_the_second_uv_set_are_read() {
    assert_eq!(sides(r#"{"index": 0}"#, "uv-plain"), ('r', 'g'));
    // u' = u + ½: both halves sample the green texel (clamped past 1).
    let offset = r#"{"index": 0, "extensions": {"KHR_texture_transform": {"offset": [0.5, 0]}}}"#;
    assert_eq!(sides(offset, "uv-offset"), ('g', 'g'));
    // u' = −u + 1 (scale −1, offset 1): mirrored.
    let mirror = r#"{"index": 0, "extensions": {"KHR_texture_transform": {"offset": [1, 0], "scale": [-1, 1]}}}"#;
    assert_eq!(sides(mirror, "uv-mirror"), ('g', 'r'));
    // A rotation by π about the origin, then the offset (1, 1) back into [0, 1]²: mirrored too.
    let rotated = r#"{"index": 0, "extensions": {"KHR_texture_transform": {"rotation": 3.14159265, "offset": [1, 1]}}}"#;
    assert_eq!(sides(rotated, "uv-rotate"), ('g', 'r'));
    // TEXCOORD_1 is TEXCOORD_0 mirrored; the extension's texCoord overrides the reference's.
    assert_eq!(
        sides(r#"{"index": 0, "texCoord": 1}"#, "uv-set1"),
        ('g', 'r')
    );
    let back =
        r#"{"index": 0, "texCoord": 1, "extensions": {"KHR_texture_transform": {"texCoord": 0}}}"#;
    assert_eq!(sides(back, "uv-set-override"), ('r', 'g'));
}

/// A point light casts through its cube (the six faces in one atlas): the occluder hung halfway
/// between the lamp and the floor shadows the floor under it, with shadows on only; and a
/// second occluder off to the side, seen through another face, casts too.
#[test]
fn a_point_light_casts_a_shadow_through_its_cube() {
    let occluders = r#", {"mesh": 0, "translation": [0, 0.5, 0], "scale": [0.05, 1, 0.05]},
                         {"mesh": 0, "translation": [1.0, 0.5, 0], "scale": [0.05, 1, 0.05]}"#;
    let json = scene_json_with(r#"{"type": "point", "intensity": 4.0}"#, false, occluders)
        .replace(r#""nodes": [0, 1, 2, 3]"#, r#""nodes": [0, 1, 2, 3, 4]"#);
    let (with, without) = (
        render_shadowed(&json, "point-shadow", true),
        render_shadowed(&json, "point-no-shadow", false),
    );
    // Lamp at 1 m, occluders at 0.5 m spanning ±0.1 m: shadows twice as large on the floor,
    // ±0.2 m under the first, and from 1.8 to 2.2 m for the second (x = 1 ± 0.1, doubled).
    let lum = |r: &Rendered, x: f32| common::luminance(r.at(Vec3::new(x, 0.0, 0.0)));
    for (shadowed, lit) in [(0.15, 0.5), (1.95, 1.5)] {
        let (with_ratio, without_ratio) = (
            lum(&with, shadowed) / lum(&with, lit),
            lum(&without, shadowed) / lum(&without, lit),
        );
        assert!(
            with_ratio < 0.3 * without_ratio,
            "no shadow at x = {shadowed}: {with_ratio} with shadows, {without_ratio} without"
        );
    }
}
