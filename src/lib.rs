//! avance: a hand-written Vulkan 1.3 renderer on `ash`, for studying explicit-API rendering and
//! the classic advanced shading effects.
//!
//! # Design notes
//!
//! **Ownership.** [`vk::Context`] owns the instance, the device (with gpu-allocator) and the
//! pipeline cache. Every Vulkan wrapper has `new(&Device, …) -> Result<Self>` and
//! `destroy(self, &Device)`: taking `self` makes a double destroy a compile error. A
//! [`frame::Renderer`] owns the uploaded scene ([`gpu_scene::GpuScene`]), the passes, the frame
//! graph with its targets ([`graph::Graph`]) and the per-frame slots ([`slot`]), and destroys them
//! in reverse order after the device is idle.
//!
//! **Frames in flight.** Each slot has its own command pool and buffer, fence, timestamp query
//! pool and shared uniform data (`FrameData`). Recording a slot first waits for that slot's fence
//! (its previous frame), reads its timestamps, and only then rewrites its uniforms: the CPU never
//! touches memory the GPU may still read.
//!
//! **Synchronization.** One queue, submission order, and one batched `vkCmdPipelineBarrier2`
//! before each pass. A pass declares the [`vk::sync::Access`] it needs of each target; the graph
//! tracks every mip level's state across frames and derives each barrier ("last accesses → next
//! access", from one table) with its reason (producer, consumer, hazard), which `RUST_LOG=trace`
//! prints. Uploads end with barriers to their first consumer. Validation (with synchronization
//! validation) runs in every test and fails it on any message.
//!
//! **Passes.** One file per pass under [`passes`], named like its shaders. A pass owns its
//! pipelines, layout and descriptors, specializes them to what the scene and settings use, and
//! records into a command buffer it is given; [`frame`] lists the passes in GPU order and times
//! each one.
//!
//! **Errors.** [`error::Error`] names the Vulkan call, path or feature; the binary prints it on
//! one line and exits non-zero. The whole library returns it, the domain folders too; `anyhow`
//! lives only in the binary (`src/main.rs`, `src/cli/`).
//!
//! **The house.** Below the renderer's core ([`vk`], [`graph`], [`passes`], [`frame`], [`scene`],
//! [`gpu_scene`], [`slot`]) and the CPU truths it is checked against ([`color`], [`reference`]),
//! each thing a command shows is a folder named for what it is: [`sweep`] (the parameter sweeps
//! against their truth, with the grids and poses the CLI runs), [`report`] (the report page, the
//! cost model, the manual's measured tables), [`viewer`] (the window loop, its overlay, scripts
//! and presentation feedback) and [`latency`] (the latency lab, what a run records, the model of
//! the presentation path). The binary's `src/cli/` only parses flags, calls these and prints. No
//! two modules import each other, and no file or function is longer than a reader can hold
//! (`tests/house.rs`).

#![deny(unsafe_op_in_unsafe_fn)]

pub mod color;
pub mod error;
pub mod frame;
pub mod gpu_scene;
pub mod gpu_types;
pub mod graph;
pub mod input;
pub mod latency;
pub mod passes;
pub mod report;
pub mod scene;
pub mod vk;

/// SPIR-V that build.rs compiled from `shaders-glsl/`, embedded in the binary.
pub mod shaders {
    pub struct Spirv {
        /// `NAME.STAGE`, the GLSL file name without `.glsl`.
        pub name: &'static str,
        pub bytes: &'static [u8],
    }
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
pub mod plot;
pub mod reference;
pub mod slot;
pub mod sweep;
pub mod viewer;
