//! The committed assets are exactly what the generator writes: they are reproducible.

#[test]
fn the_committed_assets_match_the_generator() {
    let dir = std::env::temp_dir().join(format!("avance-assets-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("default.glb");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_gen-assets"))
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let assets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    for name in [
        "default.glb",
        "dense.glb",
        "face-grey.png",
        "materials-lights.glb",
        "shadow-grazing.glb",
        "shadow-thin-box.glb",
        "shadow-offscreen-caster.glb",
        "shadow-point.glb",
        "ssao-corner.glb",
        "ssao-halo.glb",
        "tunnel.glb",
        "tunnel-path.json",
        "lesson-dof.glb",
        "lesson-god-rays.glb",
        "lesson-motion.glb",
        "lesson-aa.glb",
    ] {
        let fresh = std::fs::read(dir.join(name)).unwrap();
        let committed = std::fs::read(assets.join(name)).unwrap();
        assert!(
            fresh == committed,
            "assets/{name} is stale: run `cargo xtask assets`"
        );
    }
}
