//! MSAA against exact answers: an unlit emissive triangle of radiance E over the background B,
//! so that a pixel with k of its N samples covered must resolve to the mean B + k/N (E − B) (plain
//! average) or to the 1/(1 + luma)-weighted mean of those samples (weighted resolve). Interior
//! pixels match the single-sample render within f16 rounding. Counts the device does not support
//! are an error that lists the ones it does.

mod common;

use base64::Engine as _;

use avance::frame::{supported_msaa, Config, Renderer};
use avance::passes::resolve::{self, MsaaResolve};
use avance::scene::gltf::load;

const WIDTH: u32 = 160;
const HEIGHT: u32 = 90;
/// The triangle's emitted radiance: bright enough that a plain average of one covered sample
/// in four is still far above 1 (the aliasing the weighted resolve removes).
const EMISSION: f32 = 8.0;

/// One triangle with slanted edges facing a camera at z = 3, black, metallic (so no diffuse,
/// specular or ambient term), emitting EMISSION: its radiance is exactly EMISSION everywhere.
fn scene_json() -> String {
    let positions: [f32; 9] = [-1.0, -0.9, 0.0, 1.1, -0.5, 0.0, -0.3, 0.95, 0.0];
    let indices: [u16; 3] = [0, 1, 2];
    let mut bytes: Vec<u8> = positions.iter().flat_map(|f| f.to_le_bytes()).collect();
    bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let data = base64::engine::general_purpose::STANDARD.encode(&bytes);
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "extensionsUsed": ["KHR_materials_emissive_strength"], "scene": 0,
  "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [{{"mesh": 0}}, {{"camera": 0, "translation": [0, 0, 3]}}],
  "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.8, "znear": 0.1}}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 1.0}},
                  "emissiveFactor": [1, 1, 1],
                  "extensions": {{"KHR_materials_emissive_strength": {{"emissiveStrength": {EMISSION}}}}}}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [-1, -0.9, 0], "max": [1.1, 0.95, 0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 6}}],
  "buffers": [{{"uri": "data:application/octet-stream;base64,{data}", "byteLength": {len}}}]}}"#,
        len = bytes.len()
    )
}

fn scene_path() -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("avance-msaa-{}.gltf", std::process::id()));
    std::fs::write(&path, scene_json()).unwrap();
    path
}

/// The HDR image (rgb) of the triangle with `msaa`.
fn render(context: &avance::vk::Context, msaa: Option<resolve::Config>) -> Vec<[f32; 3]> {
    let scene = load(&scene_path()).unwrap();
    let config = Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        shadows: None,
        msaa,
        ..Config::default()
    };
    let mut renderer = Renderer::new(context, &scene, config).unwrap();
    renderer.render(context).unwrap();
    let hdr = renderer.read_hdr(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    hdr.iter().map(|p| [p[0], p[1], p[2]]).collect()
}

fn luminance(c: [f32; 3]) -> f64 {
    0.212639 * f64::from(c[0]) + 0.715169 * f64::from(c[1]) + 0.072192 * f64::from(c[2])
}

/// f16 keeps 11 significant bits: one rounding is within 2⁻¹¹ relative; allow two.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 2f64.powi(-10) * a.abs().max(b.abs()) + 1e-6
}

/// The value a pixel with `k` of `n` samples on the triangle resolves to.
fn expected(resolve: MsaaResolve, k: u32, n: u32, e: [f32; 3], b: [f32; 3]) -> [f64; 3] {
    let (k, n) = (f64::from(k), f64::from(n));
    let (we, wb) = match resolve {
        MsaaResolve::Average => (1.0, 1.0),
        MsaaResolve::Weighted => (1.0 / (1.0 + luminance(e)), 1.0 / (1.0 + luminance(b))),
    };
    std::array::from_fn(|c| {
        (k * we * f64::from(e[c]) + (n - k) * wb * f64::from(b[c])) / (k * we + (n - k) * wb)
    })
}

#[test]
fn silhouettes_take_the_exact_mixes_and_interiors_match_one_sample() {
    let context = common::context();
    let samples = *supported_msaa(&context.device).last().unwrap();
    if samples == 1 {
        eprintln!("{}: no multisampling to test", context.device.name());
        common::finish(context);
        return;
    }
    let single = render(&context, None);
    // The single-sample image holds two values only: the background and the emission.
    let background = single[0];
    let triangle = single
        .iter()
        .copied()
        .find(|p| p[0] > 1.0)
        .expect("the triangle is in view");
    assert!(
        close(f64::from(triangle[0]), f64::from(EMISSION)),
        "{triangle:?}"
    );
    for p in &single {
        assert!(
            *p == background || *p == triangle,
            "a 1× pixel mixes: {p:?}"
        );
    }
    // A pixel whose 3×3 neighbourhood is one surface in the 1× image: no edge crosses it.
    let at = |x: i64, y: i64| single[(y * WIDTH as i64 + x) as usize];
    let interior = |x: i64, y: i64| {
        (1..WIDTH as i64 - 1).contains(&x)
            && (1..HEIGHT as i64 - 1).contains(&y)
            && (-1..=1).all(|dy| (-1..=1).all(|dx| at(x + dx, y + dy) == at(x, y)))
    };
    for resolve in [MsaaResolve::Average, MsaaResolve::Weighted] {
        let multi = render(&context, Some(resolve::Config { samples, resolve }));
        let candidates: Vec<[f64; 3]> = (0..=samples)
            .map(|k| expected(resolve, k, samples, triangle, background))
            .collect();
        let mut mixed = 0;
        for y in 0..HEIGHT as i64 {
            for x in 0..WIDTH as i64 {
                let i = (y * WIDTH as i64 + x) as usize;
                let p = multi[i];
                if interior(x, y) {
                    let q = single[i];
                    assert!(
                        (0..3).all(|c| close(f64::from(p[c]), f64::from(q[c]))),
                        "{resolve:?}: interior pixel ({x}, {y}) is {p:?}, 1× {q:?}"
                    );
                } else {
                    let k = candidates
                        .iter()
                        .position(|e| (0..3).all(|c| close(f64::from(p[c]), e[c])));
                    let Some(k) = k else {
                        panic!(
                            "{resolve:?}: edge pixel ({x}, {y}) is {p:?}, none of {candidates:?}"
                        )
                    };
                    mixed += usize::from(k > 0 && k < samples as usize);
                }
            }
        }
        // Three slanted edges across a 160×90 frame cross well over a hundred pixels.
        assert!(
            mixed > 100,
            "{resolve:?}: only {mixed} silhouette pixels take a mix"
        );
        let one_covered = candidates[1][0];
        // One covered sample of N: the average keeps E/N (2 for E = 8 and 4 samples, still
        // white after tonemapping); the weights 1/(1 + luma) bring it below 1 for any N > 1.
        match resolve {
            MsaaResolve::Average => assert!(one_covered > 1.0, "{one_covered}"),
            MsaaResolve::Weighted => assert!(one_covered < 1.0, "{one_covered}"),
        }
    }
    common::finish(context);
}

#[test]
fn an_unsupported_sample_count_is_an_error_listing_the_supported_ones() {
    let context = common::context();
    let supported = supported_msaa(&context.device);
    let unsupported = (2..=64).find(|n| !supported.contains(n)).unwrap();
    let scene = load(&scene_path()).unwrap();
    let config = Config {
        width: 32,
        height: 32,
        msaa: Some(resolve::Config {
            samples: unsupported,
            resolve: MsaaResolve::Average,
        }),
        ..Config::default()
    };
    let error = match Renderer::new(&context, &scene, config) {
        Ok(renderer) => {
            renderer.destroy(&context.device).unwrap();
            panic!("--msaa {unsupported} was accepted")
        }
        Err(e) => e.to_string(),
    };
    let list: Vec<String> = supported.iter().map(u32::to_string).collect();
    assert!(
        error.contains(&format!("--msaa {unsupported}")) && error.contains(&list.join(", ")),
        "{error}"
    );
    common::finish(context);
}
