//! The frame as a table of contents: the passes in GPU order, each present only when its effect
//! is on (`pass_list.rs` lists them, top to bottom).
//!
//! 1. **shadow**, `shadow[1]`… — one per casting light: the scene's depth into its shadow map.
//! 2. **gpu_load** — synthetic compute work (the latency lab's `--gpu-load`).
//! 3. **prepass**, **ssao**, **ssao_blur** — with `--ssao`: depth and view-space normals of every
//!    draw, the ambient occlusion from them, its blur; the forward pass then tests EQUAL against
//!    the prepass's depth and multiplies its ambient term by the AO.
//! 3. **forward** — the scene into `hdr`, with the outputs later passes or the host read (depth,
//!    view-space normals, velocity, the shadow analysis), multisampled with `--msaa` and resolved
//!    at the end of its rendering.
//! 4. **resolve** — the weighted MSAA resolve (`--msaa-resolve weighted`).
//! 4. **outline_hull**, **outline_glow_h**, **outline_glow_v**, **outline_composite** —
//!    `--outline hull|sobel|both`: the inverted hull's mask, its glow, the lines into
//!    `outline_out` (which TAA and the post chain then read instead of `hdr`).
//! 4. **taa** — `--aa taa|msaa-taa`: the jittered frame blended into its reprojected history;
//!    the post chain reads its output (`taa_out`) instead of `hdr`.
//! 4. **dof_coc**, (**dof_downsample**), **dof_tiles**, **dof_neighbours**, **dof_gather**,
//!    (**dof_composite**) — `--dof F,N,FOCUS`: the thin lens's circle of confusion, at half
//!    resolution (the default) its 2 × 2 blocks, the near field's reach, the disc gather, and at
//!    half resolution the composite that gathers the small discs at full resolution, into
//!    `dof_out`.
//! 4. **motion_blur_tiles**, **motion_blur_neighbours**, **motion_blur** — `--motion-blur S`:
//!    the velocity's tile and neighbourhood maxima, then McGuire's reconstruction into
//!    `motion_blur_out`, which the post chain reads.
//! 4. **god_rays_march** (and at half resolution **god_rays_upsample**) — `--god-rays`
//!    (`march`): single scattering along each view ray through the key light's shadow map, added
//!    into `god_rays_out`; or **god_rays_occlusion**, **god_rays**, **god_rays_composite** —
//!    `--god-rays radial`: GPU Gems 3 ch. 13's radial blur of the sky and sun towards the sun.
//! 4. **classic_shadow**, **classic** — the classic baseline (`bench --baseline classic`): the
//!    textbook shadow-mapping frame (a D16 depth pass, then Lambert + ambient with one lookup or
//!    the frame's PCF) into targets of its own, the yardstick of the shadow and forward passes.
//! 5. **copy** — the copy baseline (`bench --baseline copy`): `hdr` into a same-size image.
//! 6. **exposure_histogram**, **exposure** — auto exposure (`--exposure auto`): the log-luminance
//!    histogram of `hdr`, then the metered, clamped, adapted EV in the persistent `exposure`
//!    buffer.
//! 7. **bloom_…** — `--bloom mip` (`bloom_down[i]`, `bloom_up[i]`, `bloom_composite`) or
//!    `--bloom course` (`bloom_bright`, `bloom_blur_h`, `bloom_blur_v`, `bloom_composite`).
//! 8. **vignette** — `--vignette natural|artistic`.
//! 9. **fisheye** — `--fisheye MODEL,FOV`: the warp of the wider pinhole frame rendered for it.
//! 10. **tonemap** — the post chain's output → `display`: exposure, tone curve, sRGB encoding.
//! 11. **fxaa** — `--aa fxaa`: the tonemap writes `ldr` instead, and FXAA writes `display`.
//!
//! With `Config::hdr_input` an **upload** pass writes `hdr` from host texels instead of passes
//! 1–3, so the post chain can be run on chosen images (the hard cases, references).
//!
//! The targets are declared once (`targets.rs`); the frame graph allocates those some pass
//! uses, chooses their load/store ops and records every barrier ([`crate::graph`]). Creation-time
//! choices are a [`Config`], each effect's in its own pass file; what may change between frames
//! is [`FrameParams`], read when each frame is recorded.
//!
//! Frames in flight: each slot ([`crate::slot`]) has its own command buffer, fence, timestamp
//! pool and shared uniform data; the targets are shared, which the graph's persistent states make
//! safe on one queue.

mod casters;
mod config;
mod pass_list;
mod present;
mod renderer;
mod targets;

pub use crate::passes::forward::{Toon, AMBIENT_RADIANCE, BACKGROUND_RADIANCE};
pub use crate::passes::shadow::{DepthBias, ShadowFilter};
pub use crate::passes::FrameParams;
pub use casters::point_face;
pub use config::{supported_msaa, Baseline, Baselines, Config, DebugView};
pub use present::PresentTarget;
pub use renderer::{decode_normal, Analysis, FrameStats, Renderer};
pub use targets::FrameTargets;
