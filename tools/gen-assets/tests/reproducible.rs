//! The committed default scene is exactly what the generator writes: the asset is reproducible.

#[test]
fn the_committed_default_scene_matches_the_generator() {
    let out = std::env::temp_dir().join(format!("avance-default-{}.glb", std::process::id()));
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_gen-assets"))
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let committed =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/default.glb");
    let fresh = std::fs::read(&out).unwrap();
    assert!(
        fresh == std::fs::read(&committed).unwrap(),
        "assets/default.glb is stale: run `cargo xtask assets`"
    );
}
