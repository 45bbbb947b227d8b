//! The classic baseline (`bench --baseline classic`): present only when asked for, its image the
//! Lambert shading of the scene (checked against a CPU evaluation of the same light, materials
//! and geometry, ray-traced through the pixels), and refused where it cannot be the yardstick.

mod common;

use glam::{Vec3, Vec4};

use avance::frame::{Baselines, Config, Renderer, ShadowFilter, AMBIENT_RADIANCE};
use avance::passes::resolve::{self, MsaaResolve};
use avance::reference::bvh::{scene_triangles, scene_vertex_normals, Bvh};
use avance::scene::gltf::load;
use avance::scene::Scene;

fn asset(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(name)
}

const WIDTH: u32 = 160;
const HEIGHT: u32 = 90;

fn small(baseline: Baselines) -> Config {
    Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        baseline,
        ..Config::default()
    }
}

/// The dense scene renders clean under validation at a test size, and `--baseline classic`
/// adds exactly its two passes and their targets; without it none of them exist.
#[test]
fn the_classic_passes_exist_only_with_the_baseline() {
    let context = common::context();
    let scene = load(&asset("dense.glb")).unwrap();
    let classic = Baselines {
        copy: false,
        classic: true,
    };
    let names = |baseline| {
        let report = common::graph_report(&context, &scene, small(baseline));
        let passes: Vec<String> = report.passes.iter().map(|p| p.name.clone()).collect();
        let targets: Vec<String> = report.targets.iter().map(|t| t.name.clone()).collect();
        (passes, targets)
    };
    let (passes, targets) = names(classic);
    for pass in ["shadow", "forward", "classic_shadow", "classic"] {
        assert!(passes.iter().any(|p| p == pass), "{pass} in {passes:?}");
    }
    for target in ["classic_shadow_map", "classic_hdr", "classic_depth"] {
        assert!(
            targets.iter().any(|t| t == target),
            "{target} in {targets:?}"
        );
    }
    let (passes, targets) = names(Baselines::NONE);
    assert!(
        !passes.iter().any(|p| p.starts_with("classic")),
        "{passes:?}"
    );
    assert!(
        !targets.iter().any(|t| t.starts_with("classic")),
        "{targets:?}"
    );
    // The frame itself draws the dense scene: something lit in front of the background.
    let mut renderer = Renderer::new(&context, &scene, small(classic)).unwrap();
    renderer.render(&context).unwrap();
    let hdr = renderer.read_hdr(&context.device).unwrap();
    let classic_hdr = renderer.read_classic(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    let lit = |image: &[[f32; 4]]| image.iter().filter(|t| t[0] > 0.05).count();
    assert!(lit(&hdr) > hdr.len() / 4, "forward: {} lit", lit(&hdr));
    assert!(
        lit(&classic_hdr) > hdr.len() / 4,
        "classic: {} lit",
        lit(&classic_hdr)
    );
    common::finish(context);
}

/// What the CPU expects at one pixel: the radiance, or None where the pixel is not a clean test
/// (a textured material, an edge between draws, a shadow boundary, a grazing light).
struct Expected {
    radiance: Vec3,
    shadowed: bool,
    n_dot_l: f32,
}

/// sin 25°: lit pixels whose light is lower over their surface are left out.
const GRAZING_SIN: f32 = 0.4226;

/// Per opaque triangle (the order of [`scene_triangles`]), its material.
fn triangle_materials(scene: &Scene) -> Vec<usize> {
    let mut materials = Vec::new();
    for draw in &scene.draws {
        if scene.materials[draw.material].blend {
            continue;
        }
        materials.extend(std::iter::repeat_n(
            draw.material,
            draw.index_count as usize / 3,
        ));
    }
    materials
}

/// Lambert from the key light times the base colour, plus the constant ambient, with the light's
/// visibility traced through the scene: the textbook frame the classic pass draws, evaluated in
/// f32 on the CPU at the centre of pixel (x, y).
fn expected(
    scene: &Scene,
    bvh: &Bvh,
    normals: &[[Vec3; 3]],
    materials: &[usize],
    view: &avance::scene::camera::View,
    pixel: (u32, u32),
) -> Option<(usize, Expected)> {
    let inverse = view.clip_from_world().inverse();
    // y up in clip space, the first row at the top (ClipY::Up); reversed Z: 1 near, 0 far.
    let ndc_x = (pixel.0 as f32 + 0.5) / WIDTH as f32 * 2.0 - 1.0;
    let ndc_y = 1.0 - (pixel.1 as f32 + 0.5) / HEIGHT as f32 * 2.0;
    let unproject = |z: f32| {
        let p = inverse * Vec4::new(ndc_x, ndc_y, z, 1.0);
        p.truncate() / p.w
    };
    let (near, far) = (unproject(1.0), unproject(0.5));
    let direction = (far - near).normalize();
    let hit = bvh.closest(near, direction, f32::INFINITY)?;
    let material = &scene.materials[materials[hit.triangle]];
    if material.base_color_texture.is_some() {
        return None;
    }
    let [n0, n1, n2] = normals[hit.triangle];
    let normal = (n0 * (1.0 - hit.u - hit.v) + n1 * hit.u + n2 * hit.v).normalize();
    let light = &scene.lights[0];
    let to_light = -light.direction.normalize();
    let n_dot_l = normal.dot(to_light);
    let point = near + direction * hit.t;
    // Off the surface along its normal, so the shadow ray does not hit its own triangle.
    let shadowed = bvh.occluded(point + normal * 1e-3, to_light, f32::INFINITY);
    let visibility = if shadowed { 0.0 } else { 1.0 };
    let base = material.base_color_factor.truncate();
    let irradiance = light.color * light.intensity;
    let direct = irradiance * (n_dot_l.max(0.0) * visibility / std::f32::consts::PI);
    let radiance = base * (direct + AMBIENT_RADIANCE);
    Some((
        materials[hit.triangle],
        Expected {
            radiance,
            shadowed: shadowed || n_dot_l <= 0.0,
            n_dot_l,
        },
    ))
}

/// The classic image is the Lambert shading of the scene: at every clean pixel (its material
/// untextured, its 3×3 neighbourhood on the same material and on the same side of every shadow
/// boundary, the light at least 25° above its surface where lit) the GPU's radiance equals the CPU
/// evaluation within 2 %: half floats keep 11 bits (0.05 %), and the interpolated normal and
/// the one-sample lookup agree with the ray-traced ones away from edges. Lit and shadowed pixels
/// are both checked, so a missing shadow, a wrong light direction, a lost 1/π or ambient term
/// fails.
#[test]
fn the_classic_image_is_the_lambert_shading_of_the_scene() {
    let context = common::context();
    let scene = load(&common::default_scene()).unwrap();
    let config = Config {
        baseline: Baselines {
            copy: false,
            classic: true,
        },
        ..small(Baselines::NONE)
    };
    let mut renderer = Renderer::new(&context, &scene, config).unwrap();
    renderer.params.shadows.filter = ShadowFilter::None;
    renderer.render(&context).unwrap();
    let image = renderer.read_classic(&context.device).unwrap();
    let view = renderer.render_view();
    renderer.destroy(&context.device).unwrap();
    common::finish(context);

    let bvh = Bvh::new(scene_triangles(&scene));
    let normals = scene_vertex_normals(&scene);
    let materials = triangle_materials(&scene);
    let cpu: Vec<Option<(usize, Expected)>> = (0..HEIGHT)
        .flat_map(|y| (0..WIDTH).map(move |x| (x, y)))
        .map(|pixel| expected(&scene, &bvh, &normals, &materials, &view, pixel))
        .collect();
    let at = |x: u32, y: u32| cpu[(y * WIDTH + x) as usize].as_ref();
    let (mut lit, mut shadowed, mut worst) = (0, 0, 0.0f32);
    for y in 1..HEIGHT - 1 {
        for x in 1..WIDTH - 1 {
            let Some(&(material, ref centre)) = at(x, y) else {
                continue;
            };
            let clean = (0..9).all(|k| {
                at(x + k % 3 - 1, y + k / 3 - 1)
                    .is_some_and(|(m, e)| *m == material && e.shadowed == centre.shadowed)
            });
            if !clean {
                continue;
            }
            let texel = image[(y * WIDTH + x) as usize];
            let gpu = Vec3::new(texel[0], texel[1], texel[2]);
            let error = (gpu - centre.radiance).abs().max_element() / centre.radiance.max_element();
            // A grazing light is where the classic bias shows acne: not this test's subject.
            if !centre.shadowed && centre.n_dot_l < GRAZING_SIN {
                continue;
            }
            if centre.shadowed {
                shadowed += 1;
            } else {
                lit += 1;
            }
            worst = worst.max(error);
            assert!(
                error < 0.02,
                "pixel ({x}, {y}): GPU {gpu:?}, CPU {:?} (shadowed: {})",
                centre.radiance,
                centre.shadowed
            );
        }
    }
    assert!(lit > 500 && shadowed > 50, "lit {lit}, shadowed {shadowed}");
    eprintln!("classic vs CPU: {lit} lit and {shadowed} shadowed pixels, worst {worst:.4}");
}

/// Where the classic frame cannot be the yardstick it is refused, with the reason.
#[test]
fn the_classic_baseline_refuses_msaa_and_a_scene_without_a_key_sun() {
    let context = common::context();
    let classic = Baselines {
        copy: false,
        classic: true,
    };
    let samples = *avance::frame::supported_msaa(&context.device)
        .last()
        .unwrap();
    if samples > 1 {
        let scene = load(&common::default_scene()).unwrap();
        let config = Config {
            msaa: Some(resolve::Config {
                samples,
                resolve: MsaaResolve::Average,
            }),
            ..small(classic)
        };
        let error = Renderer::new(&context, &scene, config).err().unwrap();
        assert!(error.to_string().contains("--msaa 1"), "{error}");
    }
    let lamp = load(&asset("shadow-point.glb")).unwrap();
    let error = Renderer::new(&context, &lamp, small(classic))
        .err()
        .unwrap();
    assert!(error.to_string().contains("directional"), "{error}");
    common::finish(context);
}
