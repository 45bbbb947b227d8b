//! Build-time GLSL → SPIR-V compilation for avance's `build.rs`.
//!
//! Kept in its own crate so that the link lines for Debian's glslang archives (see this crate's
//! build script) reach the build-script binary that uses shaderc.

use std::path::{Path, PathBuf};

/// The shader stages avance uses, read from the second extension of `NAME.STAGE.glsl`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Vertex,
    Fragment,
    Compute,
}

impl Stage {
    pub fn from_file_name(name: &str) -> Option<Stage> {
        let stem = name.strip_suffix(".glsl")?;
        match stem.rsplit('.').next()? {
            "vert" => Some(Stage::Vertex),
            "frag" => Some(Stage::Fragment),
            "comp" => Some(Stage::Compute),
            _ => None,
        }
    }

    fn kind(self) -> shaderc::ShaderKind {
        match self {
            Stage::Vertex => shaderc::ShaderKind::Vertex,
            Stage::Fragment => shaderc::ShaderKind::Fragment,
            Stage::Compute => shaderc::ShaderKind::Compute,
        }
    }
}

/// One compiler for all shaders of a build.
pub struct Compiler {
    compiler: shaderc::Compiler,
    include_root: PathBuf,
    optimize: bool,
}

impl Compiler {
    /// `include_root` is the folder that `#include "include/…"` paths are resolved against.
    pub fn new(include_root: &Path, optimize: bool) -> Result<Compiler, String> {
        let compiler = shaderc::Compiler::new().map_err(|e| format!("shaderc: {e}"))?;
        Ok(Compiler {
            compiler,
            include_root: include_root.to_path_buf(),
            optimize,
        })
    }

    /// Compiles one file; on failure the message holds glslang's `file:line: error` lines.
    /// Returns the SPIR-V words and every file that was included (for `rerun-if-changed`).
    pub fn compile(&self, path: &Path, stage: Stage) -> Result<(Vec<u32>, Vec<PathBuf>), String> {
        let source = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let included = std::cell::RefCell::new(Vec::new());
        let root = self.include_root.clone();
        let mut options = shaderc::CompileOptions::new().map_err(|e| format!("shaderc: {e}"))?;
        options.set_target_env(
            shaderc::TargetEnv::Vulkan,
            shaderc::EnvVersion::Vulkan1_3 as u32,
        );
        options.set_source_language(shaderc::SourceLanguage::GLSL);
        options.set_warnings_as_errors();
        if self.optimize {
            options.set_optimization_level(shaderc::OptimizationLevel::Performance);
        } else {
            options.set_optimization_level(shaderc::OptimizationLevel::Zero);
            options.set_generate_debug_info();
        }
        options.set_include_callback(|name, _kind, from, _depth| {
            let file = root.join(name);
            let content = std::fs::read_to_string(&file)
                .map_err(|e| format!("{from}: cannot include {name} ({}): {e}", file.display()))?;
            included.borrow_mut().push(file.clone());
            Ok(shaderc::ResolvedInclude {
                resolved_name: file.display().to_string(),
                content,
            })
        });
        let name = path.display().to_string();
        let artifact = self
            .compiler
            .compile_into_spirv(&source, stage.kind(), &name, "main", Some(&options))
            .map_err(|e| e.to_string())?;
        drop(options);
        Ok((artifact.as_binary().to_vec(), included.into_inner()))
    }
}
