//! What `avance bench --startup` measures: process start to the first finished frame, cold and
//! warm. The parent (the command, `cli/startup.rs`) spawns children of this binary with
//! `--first-frame` and times each from just before its spawn to the [`MARK`] line the child's
//! [`first_frame`] prints; here are that child's side and the report's data types.

use std::io::Write as _;
use std::time::Instant;

use serde::Serialize;

use crate::error::Result;
use crate::frame::{Config, FrameParams, Renderer};
use crate::scene::Scene;
use crate::vk::Context;

use super::{summarize, Summary};

/// The line a `--first-frame` child prints: `first-frame renderer_ms=… frame_ms=…`.
pub const MARK: &str = "first-frame";

/// The child: build the renderer, render one frame, wait for it, print the [`MARK`] line on
/// stdout (the parent's clock stops there), tear down (which saves the pipeline cache for the
/// next, warm, run).
pub fn first_frame(
    context: &Context,
    scene: &Scene,
    config: Config,
    params: FrameParams,
) -> Result<()> {
    let start = Instant::now();
    let mut renderer = Renderer::new(context, scene, config)?;
    let created = start.elapsed();
    renderer.params = params;
    let result = (|| -> Result<()> {
        renderer.render(context)?;
        renderer.finish(&context.device)?;
        Ok(())
    })();
    let framed = start.elapsed() - created;
    if result.is_ok() {
        println!(
            "{MARK} renderer_ms={} frame_ms={}",
            created.as_secs_f64() * 1e3,
            framed.as_secs_f64() * 1e3
        );
        let _ = std::io::stdout().flush();
    }
    renderer.destroy(&context.device)?;
    result
}

/// One timed child.
#[derive(Serialize, Clone, Copy)]
pub struct Sample {
    /// Spawn to the first frame's completion, ms.
    pub total_ms: f64,
    /// Of which: `Renderer::new` (targets, pipelines, the scene's buffers and textures).
    pub renderer_ms: f64,
    /// Of which: recording, submitting and waiting for the first frame.
    pub frame_ms: f64,
    /// The rest: exec, loader, instance, device, the pipeline cache's load, scene parsing.
    pub before_renderer_ms: f64,
}

/// The runs of one state of the caches, and their summaries.
#[derive(Serialize)]
pub struct Phase {
    pub runs: Vec<Sample>,
    pub total_ms: Option<Summary>,
    pub renderer_ms: Option<Summary>,
    pub frame_ms: Option<Summary>,
    pub before_renderer_ms: Option<Summary>,
    /// Bytes in the caches when the timed runs started.
    pub pipeline_cache_bytes: u64,
    pub driver_cache_bytes: u64,
}

impl Phase {
    /// The phase of `samples`, with the bytes its caches held when they started.
    pub fn new(samples: Vec<Sample>, pipeline_cache_bytes: u64, driver_cache_bytes: u64) -> Phase {
        let of = |f: fn(&Sample) -> f64| summarize(&samples.iter().map(f).collect::<Vec<_>>());
        Phase {
            total_ms: of(|s| s.total_ms),
            renderer_ms: of(|s| s.renderer_ms),
            frame_ms: of(|s| s.frame_ms),
            before_renderer_ms: of(|s| s.before_renderer_ms),
            runs: samples,
            pipeline_cache_bytes,
            driver_cache_bytes,
        }
    }
}

/// What `bench --startup --json` writes.
#[derive(Serialize)]
pub struct StartupReport {
    /// The children's arguments.
    pub command: Vec<String>,
    pub cold: Phase,
    pub warm: Phase,
    /// Warm pipeline cache, Mesa's disk cache off: what the Vulkan pipeline cache alone buys.
    pub pipeline_cache_only: Phase,
}
