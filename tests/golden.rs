//! Golden images: small renders (160×90) of each scene × effect setting against the PNGs
//! committed under `tests/golden/`, compared with NVIDIA ꟻLIP. A case fails when the mean FLIP
//! exceeds `MAX_MEAN_FLIP` or its 99th percentile exceeds `MAX_P99_FLIP`; the new render and the
//! FLIP error map are then written to `target/golden/` for a look.
//!
//! **Thresholds.** lavapipe renders these frames bit for bit the same from run to run (FLIP 0 on
//! this machine); what may differ on another machine is the rounding of a different SIMD path
//! or LLVM version: a code or two on a few edge pixels, a mean FLIP of the order of 1e-4. A real
//! change shows more: a missing pass or a changed default moves the mean by 1e-2 and more, and a
//! handful of acne specks or a shifted shadow edge moves the 99th percentile of a 14 400-pixel
//! frame (144 pixels) above 0.1. So: mean ≤ 0.002, p99 ≤ 0.05.
//!
//! **Blessing** (`cargo xtask bless`, which runs this test with `AVANCE_BLESS=1`) rewrites every
//! golden image from the current renders. Legitimate only when a change is meant to alter the
//! image (a fixed bug, a new default, a new effect's cases), with the commit saying which cases
//! moved and why; never to make a failure go away without knowing what moved.

mod common;

use std::path::{Path, PathBuf};

use avance::frame::{Config, FrameParams, Renderer, Toon};
use avance::passes::{bloom, exposure, fisheye, fxaa, outline, resolve, ssao, taa, vignette};
use avance::reference::shadows::flip_error;
use avance::scene::gltf::load;

const WIDTH: u32 = 160;
const HEIGHT: u32 = 90;
const MAX_MEAN_FLIP: f64 = 0.002;
const MAX_P99_FLIP: f64 = 0.05;

struct Case {
    name: &'static str,
    scene: &'static str,
    setup: fn(&mut Config, &mut FrameParams),
}

fn nothing(_: &mut Config, _: &mut FrameParams) {}

const CASES: &[Case] = &[
    Case {
        name: "default",
        scene: "default.glb",
        setup: nothing,
    },
    Case {
        name: "default-toon-course",
        scene: "default.glb",
        setup: |_, p| p.toon = Toon::Course,
    },
    Case {
        name: "default-msaa4",
        scene: "default.glb",
        setup: |c, _| {
            c.msaa = Some(resolve::Config {
                samples: 4,
                resolve: resolve::MsaaResolve::Average,
            })
        },
    },
    Case {
        name: "default-ssao",
        scene: "default.glb",
        setup: |c, _| c.ssao = Some(ssao::Config::default()),
    },
    Case {
        name: "default-course-bloom-vignette-fisheye",
        scene: "default.glb",
        setup: |c, p| {
            c.bloom = Some(bloom::Config {
                method: bloom::Method::Course,
                levels: 1,
            });
            p.bloom = bloom::Params::default_for(bloom::Method::Course);
            c.vignette = Some(vignette::Mode::Natural);
            c.fisheye = Some(fisheye::Config {
                model: avance::reference::fisheye::Model::Equisolid,
                fov_degrees: 140.0,
            });
        },
    },
    Case {
        name: "default-no-shadows-no-bloom",
        scene: "default.glb",
        setup: |c, _| {
            c.shadows = None;
            c.bloom = None;
        },
    },
    Case {
        name: "materials-lights",
        scene: "materials-lights.glb",
        setup: nothing,
    },
    Case {
        name: "shadow-grazing",
        scene: "shadow-grazing.glb",
        setup: nothing,
    },
    Case {
        name: "shadow-thin-box",
        scene: "shadow-thin-box.glb",
        setup: nothing,
    },
    Case {
        name: "shadow-offscreen-caster",
        scene: "shadow-offscreen-caster.glb",
        setup: nothing,
    },
    Case {
        name: "shadow-point",
        scene: "shadow-point.glb",
        setup: nothing,
    },
    Case {
        name: "tunnel-auto-exposure",
        scene: "tunnel.glb",
        setup: |c, p| {
            c.exposure = Some(exposure::Config::default());
            p.exposure.instant = true;
        },
    },
    Case {
        name: "ssao-corner-hemisphere",
        scene: "ssao-corner.glb",
        setup: |c, _| {
            c.ssao = Some(ssao::Config {
                method: ssao::Method::Hemisphere,
                ..ssao::Config::default()
            })
        },
    },
    Case {
        name: "default-fxaa",
        scene: "default.glb",
        setup: |c, _| c.fxaa = Some(fxaa::Config::default()),
    },
    Case {
        name: "default-taa",
        scene: "default.glb",
        setup: |c, _| c.taa = Some(taa::Config::default()),
    },
    Case {
        name: "default-toon-course-outlines-glow",
        scene: "default.glb",
        setup: |c, p| {
            p.toon = Toon::Course;
            c.outline = Some(outline::Config {
                hull: true,
                sobel: true,
                glow: Some(4),
                pixels: true,
                normals: outline::HullNormals::Smooth,
            });
        },
    },
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// The display image of `case`, RGB8.
fn render(context: &avance::vk::Context, case: &Case) -> Vec<u8> {
    let scene = load(&root().join("assets").join(case.scene)).unwrap();
    let mut config = Config {
        width: WIDTH,
        height: HEIGHT,
        frames_in_flight: 1,
        ..Config::default()
    };
    let mut params = FrameParams::default();
    (case.setup)(&mut config, &mut params);
    let mut renderer = Renderer::new(context, &scene, config).unwrap();
    renderer.params = params;
    // TAA's still is its settled history.
    let frames = match config.taa {
        Some(_) => taa::SETTLE_FRAMES,
        None => 1,
    };
    for _ in 0..frames {
        renderer.render(context).unwrap();
        renderer.finish(&context.device).unwrap();
    }
    let image = renderer.read_display(&context.device).unwrap();
    renderer.destroy(&context.device).unwrap();
    image.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect()
}

fn save(path: &Path, rgb: Vec<u8>) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    image::RgbImage::from_raw(WIDTH, HEIGHT, rgb)
        .unwrap()
        .save(path)
        .unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
}

#[test]
fn every_case_matches_its_golden_image() {
    let context = common::context();
    let bless = std::env::var_os("AVANCE_BLESS").is_some();
    let (golden, out) = (root().join("tests/golden"), root().join("target/golden"));
    let mut failures = Vec::new();
    for case in CASES {
        let rgb = render(&context, case);
        let path = golden.join(format!("{}.png", case.name));
        if bless {
            save(&path, rgb);
            eprintln!("blessed {}", path.display());
            continue;
        }
        let Ok(reference) = image::open(&path) else {
            failures.push(format!(
                "{}: no golden image at {} (run `cargo xtask bless`)",
                case.name,
                path.display()
            ));
            continue;
        };
        let reference = reference.to_rgb8().into_raw();
        let (error, picture) = flip_error(&reference, &rgb, WIDTH, HEIGHT);
        let mean = error.iter().map(|&e| f64::from(e)).sum::<f64>() / error.len() as f64;
        let mut sorted = error.clone();
        sorted.sort_by(f32::total_cmp);
        let p99 = f64::from(sorted[(sorted.len() * 99) / 100]);
        if mean > MAX_MEAN_FLIP || p99 > MAX_P99_FLIP {
            let new = out.join(format!("{}.png", case.name));
            save(&new, rgb);
            save(&out.join(format!("{}-flip.png", case.name)), picture);
            failures.push(format!(
                "{}: FLIP mean {mean:.5} (≤ {MAX_MEAN_FLIP}), p99 {p99:.4} (≤ {MAX_P99_FLIP}); \
                 the render and its error map are in {}",
                case.name,
                out.display()
            ));
        }
    }
    common::finish(context);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
