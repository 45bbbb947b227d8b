//! What the build pulls in: one version of each crate that handles pixels, so an image is
//! decoded and encoded by one codebase (issue 25: plotters' bitmap encoder built `image` 0.24
//! beside the project's 0.25).

/// The versions of `name` in Cargo.lock.
fn locked_versions(name: &str) -> Vec<String> {
    let lock = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.lock")).unwrap();
    let mut versions = Vec::new();
    let mut lines = lock.lines();
    while let Some(line) = lines.next() {
        if line == format!("name = \"{name}\"") {
            let version = lines.next().unwrap_or_default();
            versions.push(
                version
                    .trim_start_matches("version = ")
                    .trim_matches('"')
                    .to_string(),
            );
        }
    }
    versions
}

#[test]
fn one_image_crate_is_built() {
    let versions = locked_versions("image");
    assert_eq!(
        versions.len(),
        1,
        "image versions in Cargo.lock: {versions:?}"
    );
    assert!(versions[0].starts_with("0.25"), "{versions:?}");
    // The reader itself finds what it looks for.
    assert_eq!(locked_versions("ash").len(), 1);
}
