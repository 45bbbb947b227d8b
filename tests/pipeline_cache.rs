//! The pipeline cache: header checks, and a corrupt file on disk is replaced, never an error.
//! Alone in its test binary because it sets XDG_CACHE_HOME.

mod common;

#[test]
fn a_corrupt_pipeline_cache_is_ignored() {
    let context = common::context();
    let properties = context.device.properties;
    let mut good = vec![0u8; 32];
    good[0..4].copy_from_slice(&32u32.to_le_bytes());
    good[4..8].copy_from_slice(&1u32.to_le_bytes());
    good[8..12].copy_from_slice(&properties.vendor_id.to_le_bytes());
    good[12..16].copy_from_slice(&properties.device_id.to_le_bytes());
    good[16..32].copy_from_slice(&properties.pipeline_cache_uuid);
    assert!(avance::vk::pipeline::header_matches(&good, &properties));
    let mut wrong_uuid = good.clone();
    wrong_uuid[20] ^= 0xff;
    assert!(!avance::vk::pipeline::header_matches(
        &wrong_uuid,
        &properties
    ));
    assert!(!avance::vk::pipeline::header_matches(
        &good[..31],
        &properties
    ));
    assert!(!avance::vk::pipeline::header_matches(
        b"garbage that is not a pipeline cache",
        &properties
    ));

    // A garbage file where the cache lives: creation warns and starts empty, no error.
    let dir = std::env::temp_dir().join(format!("avance-cache-test-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("avance")).unwrap();
    let uuid: String = properties
        .pipeline_cache_uuid
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let file = dir.join("avance").join(format!(
        "pipeline-cache-{:04x}-{:04x}-{uuid}.bin",
        properties.vendor_id, properties.device_id
    ));
    std::fs::write(
        &file,
        b"\x20\0\0\0 this is not a pipeline cache at all, just bytes",
    )
    .unwrap();
    // SAFETY: tests in this binary that read XDG_CACHE_HOME run after this point or not at all.
    unsafe { std::env::set_var("XDG_CACHE_HOME", &dir) };
    let cache = avance::vk::pipeline::PipelineCache::new(&context.device, true)
        .expect("a corrupt cache must not be an error");
    cache.save(&context.device);
    cache.destroy(&context.device);
    let saved = std::fs::read(&file).unwrap();
    assert!(
        avance::vk::pipeline::header_matches(&saved, &properties),
        "the corrupt file was not replaced by a valid cache"
    );
    common::finish(context);
}
