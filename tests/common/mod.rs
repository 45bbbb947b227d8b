//! Shared by the integration tests: a validated context on lavapipe (or whatever device the
//! machine has) whose teardown fails the test on any validation message.

#![allow(dead_code)]

pub mod animated;

use std::path::{Path, PathBuf};
use std::sync::Once;

use avance::vk::{Context, ContextDesc, DeviceSelector};

static ENVIRONMENT: Once = Once::new();

/// The loader and WSI want XDG_RUNTIME_DIR; CI shells may not set it.
fn prepare_environment() {
    ENVIRONMENT.call_once(|| {
        let _ = env_logger::builder()
            .is_test(true)
            .filter_level(log::LevelFilter::Warn)
            .try_init();
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            let dir = std::env::temp_dir().join(format!("avance-xdg-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            // SAFETY: set once, before any test thread creates a Vulkan instance.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        }
    });
}

/// Validation (with synchronization validation) always on; no pipeline cache on disk.
pub fn context() -> Context {
    prepare_environment();
    Context::new(&ContextDesc {
        validation: true,
        device: DeviceSelector::Best,
        pipeline_cache: false,
        instance_extensions: Vec::new(),
        swapchain: false,
    })
    .unwrap_or_else(|e| panic!("creating a validated Vulkan context: {e}"))
}

/// Tears the context down and fails on any validation warning or error.
pub fn finish(context: Context) {
    let report = context.destroy();
    assert!(report.enabled, "validation must be on in tests");
    assert_eq!(
        (report.errors, report.warnings),
        (0, 0),
        "validation messages (see the log)"
    );
}

pub fn default_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/default.glb")
}

/// Fails with how many texels of two images `width` texels wide differ, and where the first
/// is, unless they are equal texel for texel (a compute kernel against its fragment twin).
pub fn assert_same_texels(what: &str, a: &[[f32; 4]], b: &[[f32; 4]], width: usize) {
    assert_eq!(a.len(), b.len(), "{what}: the images differ in size");
    let differing: Vec<usize> = (0..a.len()).filter(|&i| a[i] != b[i]).collect();
    assert!(
        differing.is_empty(),
        "{what}: {} texels differ, the first at {:?}",
        differing.len(),
        differing.first().map(|i| (i % width, i / width))
    );
}

/// Rec. 709 / sRGB relative luminance of linear RGB.
pub fn luminance(rgb: [f32; 4]) -> f32 {
    0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]
}

/// The graph a renderer for `config` builds (its passes and targets), the renderer destroyed.
pub fn graph_report(
    context: &Context,
    scene: &avance::scene::Scene,
    config: avance::frame::Config,
) -> avance::graph::GraphReport {
    let renderer = avance::frame::Renderer::new(context, scene, config).unwrap();
    let report = renderer.graph_report();
    renderer.destroy(&context.device).unwrap();
    report
}
