//! Debian's `libshaderc_combined.a` does not contain glslang (see shared/ENVIRONMENT.md), so when
//! shaderc is not built from source we link Debian's glslang and SPIRV-Tools archives ourselves.
//! These link lines propagate to whatever links this crate, including avance's build script.

/// The archives shaderc needs beside `libshaderc_combined.a`, in dependency order.
const DEBIAN_ARCHIVES: &[&str] = &[
    "glslang",
    "MachineIndependent",
    "OSDependent",
    "GenericCodeGen",
    "OGLCompiler",
    "SPIRV",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
    "glslang-default-resource-limits",
    "HLSL",
];

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    if std::env::var_os("CARGO_FEATURE_FROM_SOURCE").is_some() {
        return;
    }
    let dir = std::env::var("SHADERC_LIB_DIR")
        .unwrap_or_else(|_| "/usr/lib/x86_64-linux-gnu".to_string());
    if !std::path::Path::new(&dir).join("libglslang.a").exists() {
        println!(
            "cargo:warning=libglslang.a not found in {dir}: install Debian's glslang-dev and \
             libshaderc-dev (cargo xtask deps), set SHADERC_LIB_DIR, or build with \
             --features shaderc-from-source"
        );
    }
    println!("cargo:rustc-link-search=native={dir}");
    for archive in DEBIAN_ARCHIVES {
        println!("cargo:rustc-link-lib=static={archive}");
    }
    println!("cargo:rustc-link-lib=dylib=stdc++");
}
