//! The frame as a table of contents: the passes in GPU order, each present only when its effect
//! is on ([`Renderer::new`] lists them).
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
//! 4. **dof_coc**, **dof_tiles**, **dof_neighbours**, **dof_gather** — `--dof F,N,FOCUS`: the
//!    thin lens's circle of confusion, the near field's reach, the disc gather into `dof_out`.
//! 4. **motion_blur_tiles**, **motion_blur_neighbours**, **motion_blur** — `--motion-blur S`:
//!    the velocity's tile and neighbourhood maxima, then McGuire's reconstruction into
//!    `motion_blur_out`, which the post chain reads.
//! 4. **god_rays_occlusion**, **god_rays**, **god_rays_composite** — `--god-rays`: GPU Gems 3
//!    ch. 13's radial blur of the sky and sun towards the sun, added into `god_rays_out`.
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
//! The targets are declared once (`declare_targets`); the frame graph allocates those some pass
//! uses, chooses their load/store ops and records every barrier ([`crate::graph`]). Creation-time
//! choices are a [`Config`], each effect's in its own pass file; what may change between frames
//! is [`FrameParams`], read when each frame is recorded.
//!
//! Frames in flight: each slot ([`crate::slot`]) has its own command buffer, fence, timestamp
//! pool and shared uniform data; the targets are shared, which the graph's persistent states make
//! safe on one queue.

use std::cell::RefCell;
use std::rc::Rc;
use std::time::Instant;

use ash::vk;
use glam::{Mat4, Vec2};

use crate::error::{Error, Result};
use crate::gpu_scene::GpuScene;
use crate::gpu_types::MAX_SHADOW_CASTERS;
use crate::graph::{Clear, Graph, GraphReport, TargetDesc, TargetId, TargetTable, Use};
use crate::passes::bloom::{self, BLOOM_FORMAT};
use crate::passes::busy::BusyPass;
use crate::passes::classic::{self, ClassicDesc, ClassicPass, ClassicShadowPass};
use crate::passes::copy::CopyPass;
use crate::passes::dof;
use crate::passes::exposure::{self, ExposurePass, HistogramPass};
use crate::passes::fisheye;
use crate::passes::forward::{
    ForwardDesc, ForwardPass, ForwardTargets, Output, ANALYSIS_FORMAT, DEPTH_CLEAR, DEPTH_FORMAT,
    HDR_FORMAT, NORMALS_FORMAT, VELOCITY_FORMAT,
};
pub use crate::passes::forward::{Toon, AMBIENT_RADIANCE, BACKGROUND_RADIANCE};
use crate::passes::fxaa;
use crate::passes::god_rays;
use crate::passes::motion_blur;
use crate::passes::outline::{self, HullPass};
use crate::passes::overlay::{Overlay, OverlayFrame, OverlayPass};
use crate::passes::prepass::{PrepassPass, PrepassTargets};
use crate::passes::resolve::{self, MsaaResolve, ResolvePass};
use crate::passes::shadow::{self, ShadowPass};
pub use crate::passes::shadow::{DepthBias, ShadowFilter};
use crate::passes::ssao;
use crate::passes::taa::{self, TaaPass};
use crate::passes::tonemap::{self, DisplayEncoding, TonemapPass};
use crate::passes::upload::UploadPass;
use crate::passes::vignette;
use crate::passes::{FrameInputs, Pass, Recording};
use crate::scene::camera::{self, View};
use crate::scene::shadow::{fit_directional, fit_point, fit_spot, ShadowFrustum};
use crate::scene::{LightKind, Scene};
use crate::slot::{frame_data, FrameClock, Slots};
use crate::vk::sync::{foreign_image_barrier, Access, Contents};
use crate::vk::timing::PassTime;
use crate::vk::{Context, Device};

/// What the frame writes instead of (or besides) the shaded image (`--debug`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DebugView {
    /// The light's depth map (read back from the shadow map itself).
    ShadowMap,
    /// The key light's visibility per pixel, 0 (shadowed) to 1 (lit), as the image.
    ShadowMask,
    /// The reversed-Z depth buffer (read back).
    Depth,
    /// View-space normals (read back).
    Normals,
    /// Screen-space velocity in pixels (read back).
    Velocity,
    /// The SSAO passes' output, 1 open to 0 occluded (read back; needs `--ssao`).
    Ao,
}

/// A pass that measures the device rather than drawing (`bench --baseline`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Baseline {
    /// A copy of `hdr` into a same-size image (the `copy` pass): the yardstick of
    /// bandwidth-bound passes.
    Copy,
    /// The textbook shadow-mapping frame (`classic_shadow`, `classic`): the yardstick of the
    /// shadow and forward passes.
    Classic,
}

/// The baselines a frame times (any of them, all, or none).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Baselines {
    pub copy: bool,
    pub classic: bool,
}

impl Baselines {
    pub const NONE: Baselines = Baselines {
        copy: false,
        classic: false,
    };
    pub const COPY: Baselines = Baselines {
        copy: true,
        classic: false,
    };

    pub fn contains(self, baseline: Baseline) -> bool {
        match baseline {
            Baseline::Copy => self.copy,
            Baseline::Classic => self.classic,
        }
    }

    /// In the order of [`Baseline`]'s variants.
    pub fn list(self) -> Vec<Baseline> {
        [Baseline::Copy, Baseline::Classic]
            .into_iter()
            .filter(|&b| self.contains(b))
            .collect()
    }
}

impl From<&[Baseline]> for Baselines {
    fn from(list: &[Baseline]) -> Baselines {
        Baselines {
            copy: list.contains(&Baseline::Copy),
            classic: list.contains(&Baseline::Classic),
        }
    }
}

/// The JSON names the baselines as a list (`["copy", "classic"]`, `[]` without one).
impl serde::Serialize for Baselines {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        self.list().serialize(serializer)
    }
}

/// What a renderer is created for; fixed for its life (a new size goes through
/// [`Renderer::resize`]).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Config {
    pub width: u32,
    pub height: u32,
    pub frames_in_flight: usize,
    /// Shadow maps for the casting lights; None: no light casts.
    pub shadows: Option<shadow::Config>,
    /// Multisampled forward pass; None: one sample.
    pub msaa: Option<resolve::Config>,
    pub encoding: DisplayEncoding,
    pub debug: Option<DebugView>,
    /// Forward also writes world positions and normal + visibility (shadow analysis).
    pub analysis: bool,
    /// Synthetic GPU work per frame, ms (the latency lab's `--gpu-load`).
    pub gpu_load_ms: Option<f32>,
    pub baseline: Baselines,
    /// Auto exposure (the histogram's range); None: the fixed `tonemap.exposure_ev`.
    pub exposure: Option<exposure::Config>,
    pub bloom: Option<bloom::Config>,
    pub vignette: Option<vignette::Mode>,
    pub fisheye: Option<fisheye::Config>,
    /// Screen-space ambient occlusion of the ambient term (with a depth prepass).
    pub ssao: Option<ssao::Config>,
    /// FXAA on the tonemapped image.
    pub fxaa: Option<fxaa::Config>,
    /// Temporal anti-aliasing: jittered frames accumulated into a reprojected history.
    pub taa: Option<taa::Config>,
    /// Outlines: inverted hull (and its glow), Sobel lines.
    pub outline: Option<outline::Config>,
    /// Motion blur from the velocity target (McGuire's reconstruction).
    pub motion_blur: Option<motion_blur::Config>,
    /// Depth of field (a thin lens; the lens itself is `FrameParams::dof`).
    pub dof: Option<dof::Config>,
    /// The key light's shafts (GPU Gems 3 ch. 13).
    pub god_rays: Option<god_rays::Config>,
    /// The frame's `hdr` comes from the host ([`Renderer::set_hdr_input`]) instead of the scene:
    /// no shadow or forward pass.
    pub hdr_input: bool,
    /// Keep the post chain's output as an image the host can read ([`Renderer::read_post`],
    /// `--exr-stage post`). Without it, a bloom composite that only the tonemap reads is folded
    /// into the tonemap.
    pub keep_post: bool,
    /// The viewer's overlay (egui) drawn into `display` by the last pass, `overlay`
    /// ([`Renderer::set_overlay`] gives it each frame's UI).
    pub overlay: bool,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            width: 1280,
            height: 720,
            frames_in_flight: 2,
            shadows: Some(shadow::Config::default()),
            msaa: None,
            encoding: DisplayEncoding::Shader,
            debug: None,
            analysis: false,
            gpu_load_ms: None,
            baseline: Baselines::NONE,
            exposure: None,
            bloom: Some(bloom::Config {
                method: bloom::Method::Mip,
                levels: bloom::DEFAULT_LEVELS,
            }),
            vignette: None,
            fisheye: None,
            ssao: None,
            fxaa: None,
            taa: None,
            outline: None,
            motion_blur: None,
            dof: None,
            god_rays: None,
            hdr_input: false,
            keep_post: false,
            overlay: false,
        }
    }
}

/// Whether the tonemap folds the bloom's composite in (see [`Config::keep_post`]): when nothing
/// but the tonemap (and the vignetting it folds in) reads it.
fn folds_bloom(config: &Config) -> bool {
    config.bloom.is_some() && config.fisheye.is_none() && !config.keep_post
}

/// Whether the tonemap folds the vignetting in: when no fisheye remaps its output and the post
/// image is not kept (one full-resolution pass and image fewer).
fn folds_vignette(config: &Config) -> bool {
    config.vignette.is_some() && config.fisheye.is_none() && !config.keep_post
}

/// What may change from one frame to the next; [`Renderer::params`] is read at each frame's
/// recording. A change that needs another pipeline variant (toon mode, shadow filter, tone curve)
/// creates it on first use.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct FrameParams {
    pub toon: Toon,
    pub shadows: shadow::Params,
    pub tonemap: tonemap::Params,
    pub exposure: exposure::Params,
    pub bloom: bloom::Params,
    pub vignette: vignette::Params,
    pub ssao: ssao::Params,
    pub fxaa: fxaa::Params,
    pub taa: taa::Params,
    pub outline: outline::Params,
    pub motion_blur: motion_blur::Params,
    pub dof: dof::Params,
    pub god_rays: god_rays::Params,
    /// Sub-pixel offset of the projection, pixels: TAA sets it each frame (Halton (2, 3));
    /// 0 otherwise.
    #[serde(skip)]
    pub jitter: Vec2,
}

impl Default for FrameParams {
    fn default() -> FrameParams {
        FrameParams {
            toon: Toon::Off,
            shadows: shadow::Params::default(),
            tonemap: tonemap::Params::default(),
            exposure: exposure::Params::default(),
            bloom: bloom::Params::default(),
            vignette: vignette::Params::default(),
            ssao: ssao::Params::default(),
            fxaa: fxaa::Params::default(),
            taa: taa::Params::default(),
            outline: outline::Params::default(),
            motion_blur: motion_blur::Params::default(),
            dof: dof::Params::default(),
            god_rays: god_rays::Params::default(),
            jitter: Vec2::ZERO,
        }
    }
}

/// The targets of the frame, by name. Declared whether or not a pass uses them; only used ones
/// are allocated.
#[derive(Clone, Debug)]
pub struct FrameTargets {
    pub hdr: TargetId,
    pub depth: TargetId,
    pub normals: TargetId,
    pub velocity: TargetId,
    pub display: TargetId,
    /// World position, normal + visibility, key light's contribution.
    pub analysis: [TargetId; 3],
    /// The multisampled attachments of the forward pass (with `--msaa`).
    pub hdr_msaa: TargetId,
    pub depth_msaa: TargetId,
    pub normals_msaa: TargetId,
    pub velocity_msaa: TargetId,
    /// Where the copy baseline writes.
    pub copy: TargetId,
    /// The classic baseline's map, colour and depth.
    pub classic: classic::Targets,
    pub shadow_maps: Vec<TargetId>,
    /// The auto exposure's buffers.
    pub exposure_histogram: TargetId,
    pub exposure: TargetId,
    pub bloom: bloom::Targets,
    pub vignette: TargetId,
    pub fisheye: TargetId,
    pub ssao: ssao::Targets,
    /// The tonemap's output when FXAA reads it.
    pub ldr: TargetId,
    pub taa: taa::Targets,
    pub outline: outline::Targets,
    pub motion_blur: motion_blur::Targets,
    pub dof: dof::Targets,
    pub god_rays: god_rays::Targets,
}

/// The frame's target table. The forward pass's render targets clear (with MSAA, the
/// multisampled ones; their single-sample twins are resolve targets and need no clear).
/// Edge of a point light's cube faces for `--shadow-size` `size`: half of it (the 3 × 2 atlas
/// of faces then holds 1.5 × size² texels, against size² for a directional or spot map).
pub fn point_face(size: u32) -> u32 {
    (size / 2).max(1)
}

fn declare_targets(config: &Config, casters: &[Caster]) -> (TargetTable, FrameTargets) {
    let mut table = TargetTable::default();
    let msaa = config.msaa.is_some();
    let samples = config.msaa.map_or(vk::SampleCountFlags::TYPE_1, |m| {
        vk::SampleCountFlags::from_raw(m.samples)
    });
    let background = Clear::Color(BACKGROUND_RADIANCE);
    let nothing = Clear::Color([0.0; 4]);
    let single = |name, format, clear: Clear| {
        let desc = TargetDesc::new(name, format);
        match msaa {
            true => desc,
            false => desc.clear(clear),
        }
    };
    let multi = |name, format, clear| TargetDesc::new(name, format).samples(samples).clear(clear);
    let bloom_targets = bloom::declare(&mut table, config.bloom);
    let ssao_targets = ssao::declare(&mut table, config.ssao);
    let taa_targets = taa::declare(&mut table);
    let outline_targets = outline::declare(&mut table);
    let motion_blur_targets = motion_blur::declare(&mut table, config.motion_blur);
    let dof_targets = dof::declare(&mut table, config.dof);
    let god_rays_targets = god_rays::declare(&mut table);
    let classic_targets = classic::declare(
        &mut table,
        config.shadows.map_or(1, |s| s.size),
        HDR_FORMAT,
        DEPTH_FORMAT,
        background,
        Clear::Depth(DEPTH_CLEAR),
    );
    let mut add = |desc| table.add(desc);
    let targets = FrameTargets {
        hdr: add(single("hdr", HDR_FORMAT, background)),
        depth: add(single("depth", DEPTH_FORMAT, Clear::Depth(DEPTH_CLEAR))),
        normals: add(single("normals", NORMALS_FORMAT, nothing)),
        velocity: add(single("velocity", VELOCITY_FORMAT, nothing)),
        display: add(TargetDesc::new("display", config.encoding.display_format())),
        // w = 0 marks "nothing drawn".
        analysis: ["world_position", "normal_visibility", "key_direct"]
            .map(|name| add(TargetDesc::new(name, ANALYSIS_FORMAT).clear(nothing))),
        hdr_msaa: add(multi("hdr_msaa", HDR_FORMAT, background)),
        depth_msaa: add(multi("depth_msaa", DEPTH_FORMAT, Clear::Depth(DEPTH_CLEAR))),
        normals_msaa: add(multi("normals_msaa", NORMALS_FORMAT, nothing)),
        velocity_msaa: add(multi("velocity_msaa", VELOCITY_FORMAT, nothing)),
        copy: add(TargetDesc::new("copy", HDR_FORMAT)),
        classic: classic_targets,
        shadow_maps: Vec::new(),
        exposure_histogram: add(exposure::histogram_target()),
        exposure: add(exposure::state_target()),
        bloom: bloom_targets,
        vignette: add(TargetDesc::new("vignette_out", BLOOM_FORMAT)),
        fisheye: add(TargetDesc::new("fisheye_out", BLOOM_FORMAT)),
        ssao: ssao_targets,
        ldr: add(fxaa::ldr_target()),
        taa: taa_targets,
        outline: outline_targets,
        motion_blur: motion_blur_targets,
        dof: dof_targets,
        god_rays: god_rays_targets,
    };
    let mut targets = targets;
    let size = config.shadows.map_or(0, |s| s.size);
    for (index, caster) in casters.iter().enumerate() {
        let cube = caster.frustum.cube.is_some();
        let target = shadow::map_target(index, size, cube.then(|| point_face(size)));
        targets.shadow_maps.push(table.add(target));
    }
    (table, targets)
}

impl FrameTargets {
    /// What the host reads after a frame under `config`: the display and the HDR image always,
    /// and what `--debug` or the analysis asks for.
    fn exports(&self, config: &Config) -> Vec<TargetId> {
        let mut exports = vec![self.display, self.hdr];
        let post = self.post_output(config);
        if post != self.hdr {
            exports.push(post);
        }
        match config.debug {
            Some(DebugView::ShadowMap) => exports.extend(self.shadow_maps.first()),
            Some(DebugView::Depth) => exports.push(self.depth),
            Some(DebugView::Normals) => exports.push(self.normals),
            Some(DebugView::Velocity) => exports.push(self.velocity),
            Some(DebugView::Ao) => exports.extend(config.ssao.map(|c| self.ssao.output(&c))),
            Some(DebugView::ShadowMask) | None => {}
        }
        if config.analysis {
            exports.extend(self.analysis);
        }
        if config.baseline.copy {
            exports.push(self.copy);
        }
        // With a host-given `hdr` there is no scene pass, the classic ones included.
        if config.baseline.classic && !config.hdr_input {
            exports.push(self.classic.hdr);
        }
        exports
    }

    /// What the tonemap reads: the last post pass's output, or `hdr` without a post pass.
    pub fn post_output(&self, config: &Config) -> TargetId {
        let mut output = self.post_input(config);
        if config.bloom.is_some() && !folds_bloom(config) {
            output = self.bloom.output;
        }
        if config.vignette.is_some() && !folds_vignette(config) {
            output = self.vignette;
        }
        if config.fisheye.is_some() {
            output = self.fisheye;
        }
        output
    }

    /// The scene's image with its outlines: `outline_out`, or `hdr` without outlines.
    pub fn outlined(&self, config: &Config) -> TargetId {
        match config.outline {
            Some(_) => self.outline.output,
            None => self.hdr,
        }
    }

    /// TAA's output, or the outlined scene.
    pub fn antialiased(&self, config: &Config) -> TargetId {
        match config.taa {
            Some(_) => self.taa.output,
            None => self.outlined(config),
        }
    }

    /// The depth of field's output, or the antialiased image.
    pub fn focused(&self, config: &Config) -> TargetId {
        match config.dof {
            Some(_) => self.dof.output,
            None => self.antialiased(config),
        }
    }

    /// The motion-blurred image, or the focused one.
    pub fn blurred(&self, config: &Config) -> TargetId {
        match config.motion_blur {
            Some(_) => self.motion_blur.output,
            None => self.focused(config),
        }
    }

    /// What the post chain starts from: with the god rays added, or the blurred image.
    pub fn post_input(&self, config: &Config) -> TargetId {
        match config.god_rays {
            Some(_) => self.god_rays.output,
            None => self.blurred(config),
        }
    }

    /// The forward pass's outputs: each optional one only when `wanted` (a later pass or the host
    /// reads it); multisampled ones resolved into their single-sample twins.
    fn forward(&self, config: &Config, wanted: &dyn Fn(TargetId) -> bool) -> ForwardTargets {
        let output = |single: TargetId, multi: TargetId| match config.msaa {
            None => Output::single(single),
            Some(_) => Output {
                render: multi,
                resolve: wanted(single).then_some(single),
            },
        };
        let hdr = match config.msaa {
            Some(m) if m.resolve == MsaaResolve::Weighted => Output::single(self.hdr_msaa),
            _ => output(self.hdr, self.hdr_msaa),
        };
        let samples = config.msaa.map_or(vk::SampleCountFlags::TYPE_1, |m| {
            vk::SampleCountFlags::from_raw(m.samples)
        });
        // After a prepass the depth is there to test against, resolved already, and the normals
        // are the prepass's.
        let prepassed = config.ssao.is_some();
        ForwardTargets {
            hdr,
            depth: match prepassed {
                true => Output::single(self.prepass(config).depth.render),
                false => output(self.depth, self.depth_msaa),
            },
            normals: (wanted(self.normals) && !prepassed)
                .then(|| output(self.normals, self.normals_msaa)),
            velocity: wanted(self.velocity).then(|| output(self.velocity, self.velocity_msaa)),
            analysis: config.analysis.then_some(self.analysis),
            samples,
            prepassed,
            ao: config.ssao.map(|c| (self.ssao.output(&c), c.half())),
        }
    }

    /// The depth prepass's outputs: depth and normals, resolved to single-sample for the SSAO
    /// passes under MSAA.
    fn prepass(&self, config: &Config) -> PrepassTargets {
        let (depth, normals, samples) = match config.msaa {
            None => (
                Output::single(self.depth),
                Output::single(self.normals),
                vk::SampleCountFlags::TYPE_1,
            ),
            Some(m) => (
                Output {
                    render: self.depth_msaa,
                    resolve: Some(self.depth),
                },
                Output {
                    render: self.normals_msaa,
                    resolve: Some(self.normals),
                },
                vk::SampleCountFlags::from_raw(m.samples),
            ),
        };
        PrepassTargets {
            depth,
            normals,
            samples,
        }
    }
}

/// The timings of one finished frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameStats {
    pub passes: Vec<PassTime>,
    /// CPU time to record and submit the frame's command buffer, µs.
    pub cpu_record_us: f64,
    /// The device tick of the frame's last timestamp (its end), for calibrated timelines.
    #[serde(skip)]
    pub gpu_end_tick: Option<u64>,
}

/// The analysis outputs read back: one texel per pixel, row-major from the top.
pub struct Analysis {
    pub position: Vec<[f32; 4]>,
    pub normal_visibility: Vec<[f32; 4]>,
    pub key_direct: Vec<[f32; 4]>,
}

/// One light's shadow map: its fitted frustum and which light it serves.
struct Caster {
    frustum: ShadowFrustum,
    light: usize,
}

pub struct Renderer {
    config: Config,
    /// Read at each frame's recording: change freely between frames.
    pub params: FrameParams,
    /// The camera; may move between frames (velocity follows it).
    pub view: View,
    gpu: GpuScene,
    casters: Vec<Caster>,
    targets: FrameTargets,
    /// In GPU order.
    passes: Vec<Box<dyn Pass>>,
    graph: Graph,
    slots: Slots,
    /// Each draw's world transform now and in the last frame submitted.
    transforms: Vec<Mat4>,
    previous_transforms: Vec<Mat4>,
    previous_clip_from_world: Option<Mat4>,
    frame_index: usize,
    started: Instant,
    last_submit: Option<Instant>,
    hdr_input: Option<Vec<[f32; 4]>>,
    /// The fisheye source's vertical field at the current size.
    fisheye_yfov: Option<f32>,
    /// The bloom levels asked for (the chain has fewer when the frame is too small for them).
    requested_bloom_levels: u32,
    /// The viewer's UI state, kept across rebuilds (and while the overlay is off, once made).
    overlay: Option<Rc<RefCell<Overlay>>>,
}

/// The vertical field of the pinhole frame the fisheye warp needs at `config`'s size (a scan of
/// the output's pixels: computed at creation and on resize, not per frame).
fn fisheye_yfov(config: &Config) -> Option<f32> {
    config
        .fisheye
        .map(|f| f.source_yfov(config.width, config.height))
}

/// `view` as the frame renders it: its field replaced by `yfov` (the fisheye's source).
fn render_view(config: &Config, view: &View, yfov: Option<f32>) -> View {
    match yfov {
        Some(yfov) => {
            let aspect = config.width as f32 / config.height as f32;
            camera::with_yfov(view, yfov, aspect)
        }
        None => *view,
    }
}

/// The sample counts the device can render with both colour and depth, as numbers.
pub fn supported_msaa(device: &Device) -> Vec<u32> {
    let limits = &device.properties.limits;
    let counts = limits.framebuffer_color_sample_counts
        & limits.framebuffer_depth_sample_counts
        & limits.sampled_image_color_sample_counts;
    (0..7)
        .map(|bit| 1u32 << bit)
        .filter(|&n| counts.contains(vk::SampleCountFlags::from_raw(n)))
        .collect()
}

fn check_config(device: &Device, config: &Config) -> Result<()> {
    let limit = device.properties.limits.max_image_dimension2_d;
    if config.width == 0 || config.height == 0 || config.width > limit || config.height > limit {
        return Err(Error::InvalidArgument(format!(
            "image size {}×{} is outside 1..={limit} (maxImageDimension2D)",
            config.width, config.height
        )));
    }
    if let Some(shadows) = config.shadows {
        if shadows.size == 0 || shadows.size > limit {
            return Err(Error::InvalidArgument(format!(
                "--shadow-size {} is outside 1..={limit} (maxImageDimension2D)",
                shadows.size
            )));
        }
    }
    if let Some(msaa) = config.msaa {
        let supported = supported_msaa(device);
        if !supported.contains(&msaa.samples) {
            let list: Vec<String> = supported.iter().map(u32::to_string).collect();
            return Err(Error::InvalidArgument(format!(
                "--msaa {}: {} supports {} samples (colour and depth framebuffers, sampled images)",
                msaa.samples,
                device.name(),
                list.join(", ")
            )));
        }
        if config.baseline.classic {
            return Err(Error::InvalidArgument(
                "--baseline classic is the one-sample textbook frame: compare it with --msaa 1"
                    .into(),
            ));
        }
        if config.analysis {
            return Err(Error::InvalidArgument(
                "the shadow analysis outputs are per pixel: they need --msaa 1".into(),
            ));
        }
    }
    if let Some(b) = config.bloom.filter(|b| b.method == bloom::Method::Mip) {
        bloom::check(&b, config.width, config.height)?;
    }
    if let Some(f) = config.fisheye {
        fisheye::check(&f, config.width)?;
    }
    if let Some(s) = config.ssao {
        s.check()?;
    }
    if config.debug == Some(DebugView::Ao) && config.ssao.is_none() {
        return Err(Error::InvalidArgument(
            "--debug ao shows the SSAO passes' output: turn them on with --ssao".into(),
        ));
    }
    if config.hdr_input && config.god_rays.is_some() {
        return Err(Error::InvalidArgument(
            "an HDR input replaces the scene's passes: god rays need the scene's depth".into(),
        ));
    }
    if let Some(g) = config.god_rays {
        if g.samples == 0 || g.samples > 256 {
            return Err(Error::InvalidArgument(format!(
                "--god-rays-samples {}: from 1 to 256",
                g.samples
            )));
        }
    }
    if config.hdr_input && config.dof.is_some() {
        return Err(Error::InvalidArgument(
            "an HDR input replaces the scene's passes: depth of field needs the scene's depth"
                .into(),
        ));
    }
    if let Some(d) = config.dof {
        // The near field's reach is dilated over 3 × 3 tiles of dof::TILE pixels: a larger
        // radius would be cut off at tile edges.
        let largest = dof::TILE as f32;
        if d.samples == 0 || d.samples > 256 || !(d.max_radius >= 1.0 && d.max_radius <= largest) {
            return Err(Error::InvalidArgument(format!(
                "depth of field: {} samples (1 to 256), a largest radius of {} px (1 to {largest})",
                d.samples, d.max_radius
            )));
        }
    }
    if config.hdr_input && config.motion_blur.is_some() {
        return Err(Error::InvalidArgument(
            "an HDR input replaces the scene's passes: motion blur needs the scene's velocity"
                .into(),
        ));
    }
    if let Some(m) = config.motion_blur {
        if m.samples == 0 || m.samples > 64 || m.tile == 0 || m.tile > 64 {
            return Err(Error::InvalidArgument(format!(
                "motion blur: {} samples and a {}-pixel tile; both from 1 to 64",
                m.samples, m.tile
            )));
        }
    }
    if config.hdr_input && config.outline.is_some() {
        return Err(Error::InvalidArgument(
            "an HDR input replaces the scene's passes: outlines need the scene's geometry".into(),
        ));
    }
    if config.hdr_input && config.taa.is_some() {
        return Err(Error::InvalidArgument(
            "an HDR input replaces the scene's passes: TAA needs the scene's velocity and depth"
                .into(),
        ));
    }
    if config.hdr_input && config.ssao.is_some() {
        return Err(Error::InvalidArgument(
            "an HDR input replaces the scene's passes: SSAO needs the scene's depth".into(),
        ));
    }
    if config.hdr_input && (config.msaa.is_some() || config.analysis || config.debug.is_some()) {
        return Err(Error::InvalidArgument(
            "an HDR input replaces the scene's passes: no MSAA, analysis or debug view".into(),
        ));
    }
    Ok(())
}

/// `config` as a renderer runs it: at least one frame slot, one sample is no multisampling, and
/// no more bloom levels than the frame has (a 32×32 frame's chain stops at 1×1).
fn settled(config: Config) -> Config {
    Config {
        frames_in_flight: config.frames_in_flight.max(1),
        msaa: config.msaa.filter(|m| m.samples > 1),
        bloom: config.bloom.map(|b| bloom::Config {
            levels: b.levels.min(bloom::max_levels(config.width, config.height)),
            ..b
        }),
        ..config
    }
}

/// God rays, depth of field and the fisheye need a perspective `view`.
fn check_perspective(config: &Config, view: &View, scene: &Scene) -> Result<()> {
    if view.ymag.is_none() {
        return Ok(());
    }
    let path = scene.path.display();
    let refusal = if config.god_rays.is_some() {
        format!(
            "--god-rays converge on the sun's point at infinity, which an orthographic view of \
             {path} does not have"
        )
    } else if config.dof.is_some() {
        format!("--dof models a lens in front of a pinhole; {path}'s camera is orthographic")
    } else if config.fisheye.is_some() {
        format!("--fisheye warps a pinhole frame; {path}'s camera is orthographic")
    } else {
        return Ok(());
    };
    Err(Error::InvalidArgument(refusal))
}

/// The casting lights of `config` as `view` sees the scene (none for an HDR input).
fn casters_for(scene: &Scene, config: &Config, view: &View) -> Vec<Caster> {
    match config.hdr_input {
        true => Vec::new(),
        false => {
            let view = render_view(config, view, fisheye_yfov(config));
            casters(scene, &view, config.shadows)
        }
    }
}

impl Renderer {
    pub fn new(context: &Context, scene: &Scene, config: Config) -> Result<Renderer> {
        let device = &context.device;
        let requested_bloom_levels = config.bloom.map_or(1, |b| b.levels);
        let config = settled(config);
        check_config(device, &config)?;
        let aspect = config.width as f32 / config.height as f32;
        let view = camera::fit(scene.camera.as_ref(), &scene.bounds, aspect);
        check_perspective(&config, &view, scene)?;
        let casters = casters_for(scene, &config, &view);
        let gpu = GpuScene::upload(device, scene)?;
        let mut slots = match Slots::new(device, config.frames_in_flight) {
            Ok(slots) => slots,
            Err(e) => {
                gpu.destroy(device);
                return Err(e);
            }
        };
        let overlay = match config.overlay {
            true => match Overlay::new(
                device,
                config.encoding.display_format(),
                config.frames_in_flight,
            ) {
                Ok(o) => Some(Rc::new(RefCell::new(o))),
                Err(e) => {
                    slots.destroy(device);
                    gpu.destroy(device);
                    return Err(e);
                }
            },
            false => None,
        };
        let built = build_frame(
            context,
            scene,
            &gpu,
            &config,
            &casters,
            &mut slots,
            overlay.as_ref(),
        );
        let (targets, passes, graph) = match built {
            Ok(frame) => frame,
            Err(e) => {
                slots.destroy(device);
                gpu.destroy(device);
                if let Some(o) = overlay.and_then(|o| Rc::try_unwrap(o).ok()) {
                    o.into_inner().destroy(device);
                }
                return Err(e);
            }
        };
        let transforms: Vec<Mat4> = scene.draws.iter().map(|d| d.world_from_object).collect();
        Ok(Renderer {
            config,
            params: FrameParams::default(),
            view,
            gpu,
            casters,
            targets,
            passes,
            graph,
            slots,
            previous_transforms: transforms.clone(),
            transforms,
            previous_clip_from_world: None,
            frame_index: 0,
            started: Instant::now(),
            last_submit: None,
            hdr_input: None,
            fisheye_yfov: fisheye_yfov(&config),
            requested_bloom_levels,
            overlay,
        })
    }

    /// The UI the `overlay` pass draws in the next frame (nothing without `Config::overlay`).
    pub fn set_overlay(&mut self, frame: OverlayFrame) {
        if let Some(overlay) = self.overlay.as_ref().filter(|_| self.config.overlay) {
            overlay.borrow_mut().set(frame);
        }
    }

    /// A creation-time change (an effect on or off, a method, a sample count, the overlay): the
    /// frame's targets and passes are built anew for `config` at the current size; the scene's
    /// buffers, the pipeline cache, the camera, the parameters and the overlay's textures stay.
    /// On an error the renderer keeps its old frame.
    pub fn reconfigure(&mut self, context: &Context, scene: &Scene, config: Config) -> Result<()> {
        let device = &context.device;
        let requested_bloom_levels = config.bloom.map_or(1, |b| b.levels);
        let config = settled(Config {
            width: self.config.width,
            height: self.config.height,
            frames_in_flight: self.config.frames_in_flight,
            ..config
        });
        check_config(device, &config)?;
        if self.overlay.is_some() {
            // Its UI pipeline was made for the display format.
            if config.encoding != self.config.encoding {
                return Err(Error::InvalidArgument(
                    "the display encoding is fixed for a renderer with an overlay (its UI \
                     pipeline is made for the display format)"
                        .into(),
                ));
            }
        }
        check_perspective(&config, &self.view, scene)?;
        device.wait_idle()?;
        self.finish(device)?;
        if config.overlay && self.overlay.is_none() {
            let overlay = Overlay::new(
                device,
                config.encoding.display_format(),
                config.frames_in_flight,
            )?;
            self.overlay = Some(Rc::new(RefCell::new(overlay)));
        }
        let casters = casters_for(scene, &config, &self.view);
        let old_casters = std::mem::replace(&mut self.casters, casters);
        if let Err(e) = self.rebuild(context, scene, &config) {
            self.casters = old_casters;
            return Err(e);
        }
        self.config = config;
        self.requested_bloom_levels = requested_bloom_levels;
        self.fisheye_yfov = fisheye_yfov(&self.config);
        // Other targets: no history to blend with, no velocity from the old frame.
        self.cut();
        Ok(())
    }

    /// The texels the `upload` pass writes into `hdr` each frame (`Config::hdr_input`): RGBA,
    /// row-major from the top, one per pixel.
    pub fn set_hdr_input(&mut self, texels: Vec<[f32; 4]>) {
        self.hdr_input = Some(texels);
    }

    /// The camera the frame renders with: [`Renderer::view`], its field widened for the fisheye
    /// warp when that is on.
    pub fn render_view(&self) -> View {
        render_view(&self.config, &self.view, self.fisheye_yfov)
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    pub fn targets(&self) -> &FrameTargets {
        &self.targets
    }

    /// The passes and targets of the frame and the barriers of a steady-state frame.
    pub fn graph_report(&self) -> GraphReport {
        self.graph.report()
    }

    /// Moves draw `index` (in the scene's order) to `world_from_object` from the next frame on;
    /// its velocity follows.
    pub fn set_draw_transform(&mut self, index: usize, world_from_object: Mat4) {
        self.transforms[index] = world_from_object;
    }

    /// Poses the scene's animation at `time` seconds: every draw's transform (the velocity then
    /// follows from the last frame's) and, when the file's camera is animated, the camera.
    /// Nothing without an animation.
    pub fn animate(&mut self, scene: &Scene, time: f32) {
        let Some(animation) = &scene.animation else {
            return;
        };
        let pose = animation.pose(time);
        for (transform, posed) in self.transforms.iter_mut().zip(pose.draws) {
            *transform = posed;
        }
        if let (Some(world), Some(camera)) = (pose.camera, &scene.camera) {
            let mut camera = camera.clone();
            camera.world_from_view = world;
            let aspect = self.config.width as f32 / self.config.height as f32;
            let view = camera::fit(Some(&camera), &scene.bounds, aspect);
            self.set_view(scene, view);
        }
    }

    /// A camera cut: the next frame keeps no history (TAA starts over) and no motion from the
    /// last one.
    pub fn cut(&mut self) {
        self.graph.reset_history();
        self.previous_clip_from_world = None;
    }

    /// The key light's fitted shadow frustum, when it casts.
    pub fn shadow_frustum(&self) -> Option<&ShadowFrustum> {
        self.casters
            .first()
            .filter(|c| c.light == 0)
            .map(|c| &c.frustum)
    }

    /// How many lights cast through a shadow map this frame.
    pub fn shadow_caster_count(&self) -> usize {
        self.casters.len()
    }

    /// Records and submits the next frame. Returns the stats of the frame that last used this
    /// slot, which had to finish before its command buffer could be reused.
    pub fn render(&mut self, context: &Context) -> Result<Option<FrameStats>> {
        let (slot, finished) = self.begin_frame(&context.device)?;
        self.submit_frame(context, slot, None)?;
        Ok(finished)
    }

    /// Waits for the next slot's previous frame and returns the slot with that frame's stats.
    /// The slot's per-frame objects (its acquire semaphore, for a window) are free after this.
    pub fn begin_frame(&mut self, device: &Device) -> Result<(usize, Option<FrameStats>)> {
        let slot = self.frame_index % self.slots.slots.len();
        self.frame_index += 1;
        Ok((slot, self.collect(device, slot)?))
    }

    /// Records and submits the frame of `slot` (from [`Renderer::begin_frame`]); with a
    /// `present` target, the display image is blitted into the acquired swapchain image.
    pub fn submit_frame(
        &mut self,
        context: &Context,
        slot: usize,
        present: Option<&PresentTarget>,
    ) -> Result<()> {
        let device = &context.device;
        let start = Instant::now();
        let view = self.render_view();
        if let Some(t) = self.config.taa {
            let samples = self.config.msaa.map_or(1, |m| m.samples);
            self.params.jitter =
                taa::jitter(self.frame_index as u64, t.jitter_count) * taa::jitter_scale(samples);
        }
        self.write_frame_data(slot, start, &view);
        let frusta: Vec<ShadowFrustum> = self.casters.iter().map(|c| c.frustum).collect();
        let extent = self.graph.extent();
        let inputs = FrameInputs {
            view: &view,
            params: &self.params,
            casters: &frusta,
            transforms: &self.transforms,
            previous_transforms: &self.previous_transforms,
            slot,
            extent,
            aspect: extent.width as f32 / extent.height as f32,
            dt: self
                .last_submit
                .map_or(0.0, |t| start.duration_since(t).as_secs_f32()),
            hdr_input: self.hdr_input.as_deref(),
        };
        for pass in &mut self.passes {
            pass.prepare(device, &context.pipeline_cache, &inputs)?;
        }
        let frame = &mut self.slots.slots[slot];
        frame.commands.begin(device)?;
        let cmd = frame.commands.cmd;
        if let Some(timer) = &mut frame.timer {
            timer.reset(device, cmd);
        }
        self.graph.begin_frame();
        for (index, pass) in self.passes.iter().enumerate() {
            self.graph.record_barriers(device, cmd, index);
            device.begin_label(cmd, pass.name());
            let scope = frame
                .timer
                .as_mut()
                .and_then(|t| t.begin(device, cmd, pass.name()));
            pass.record(&Recording {
                device,
                cmd,
                graph: &self.graph,
                pass: index,
                frame_set: frame.set,
                scene: &self.gpu,
                inputs: &inputs,
            });
            if let (Some(timer), Some(scope)) = (&frame.timer, scope) {
                timer.end(device, cmd, scope);
            }
            device.end_label(cmd);
        }
        match present {
            None => frame.commands.submit(device)?,
            Some(target) => {
                present_frame(device, &mut self.graph, self.targets.display, frame, target)?
            }
        }
        frame.in_flight = Some(start.elapsed().as_secs_f64() * 1e6);
        self.previous_clip_from_world = Some(view.clip_from_world());
        self.previous_transforms.clone_from(&self.transforms);
        self.last_submit = Some(start);
        Ok(())
    }

    /// Writes the shared data of the frame recorded in `slot` at `now`.
    fn write_frame_data(&mut self, slot: usize, now: Instant, view: &View) {
        let clock = FrameClock {
            frame_index: self.frame_index as u32,
            time: now.duration_since(self.started).as_secs_f32(),
            dt: self
                .last_submit
                .map_or(0.0, |t| now.duration_since(t).as_secs_f32()),
        };
        let data = frame_data(
            view,
            self.previous_clip_from_world,
            self.params.jitter,
            self.graph.extent(),
            &clock,
        );
        self.slots.slots[slot].write(&data);
    }

    /// New targets (and camera aspect, and fitted key-light frustum) for a new size.
    pub fn resize(
        &mut self,
        context: &Context,
        scene: &Scene,
        width: u32,
        height: u32,
    ) -> Result<()> {
        let device = &context.device;
        device.wait_idle()?;
        self.finish(device)?;
        // The bloom chain has as many levels as asked for, or as the new size holds.
        let bloom = self.config.bloom.map(|b| bloom::Config {
            levels: self
                .requested_bloom_levels
                .min(bloom::max_levels(width, height)),
            ..b
        });
        let config = Config {
            width,
            height,
            bloom,
            ..self.config
        };
        check_config(device, &config)?;
        if config.bloom != self.config.bloom {
            // Another mip count: other targets and passes, so the frame is built anew.
            self.rebuild(context, scene, &config)?;
        } else {
            self.graph.resize(device, vk::Extent2D { width, height })?;
            for pass in &mut self.passes {
                pass.bind(device, &self.graph);
            }
        }
        self.config = config;
        self.fisheye_yfov = fisheye_yfov(&self.config);
        let view = camera::fit(
            scene.camera.as_ref(),
            &scene.bounds,
            width as f32 / height as f32,
        );
        self.set_view(scene, view);
        // The camera jumped: no motion between the last frame and the next.
        self.previous_clip_from_world = None;
        Ok(())
    }

    /// Moves the camera and refits the key light's shadow frustum to what the frame will see
    /// (the fisheye's wider frame included). Assigning [`Renderer::view`] directly keeps the
    /// frustum fitted to the old view.
    pub fn set_view(&mut self, scene: &Scene, view: View) {
        self.view = view;
        let Some(shadows) = self.config.shadows else {
            return;
        };
        let seen = self.render_view();
        for caster in &mut self.casters {
            if caster.light == 0 && !caster.frustum.perspective {
                if let Some(frustum) = fit_directional(
                    &seen,
                    &scene.bounds,
                    scene.lights[0].direction,
                    shadows.size,
                ) {
                    caster.frustum = frustum;
                }
            }
        }
    }

    /// Builds the targets, passes and graph anew for `config` (the device idle), replacing the
    /// old ones; persistent state (the exposure) starts over.
    fn rebuild(&mut self, context: &Context, scene: &Scene, config: &Config) -> Result<()> {
        let device = &context.device;
        for slot in &mut self.slots.slots {
            if let Some(timer) = slot.timer.take() {
                timer.destroy(device);
            }
        }
        let built = build_frame(
            context,
            scene,
            &self.gpu,
            config,
            &self.casters,
            &mut self.slots,
            self.overlay.as_ref(),
        );
        let (targets, passes, graph) = match built {
            Ok(built) => built,
            Err(e) => {
                // The old frame stays: timers sized for its passes again (whatever a partial
                // build made is destroyed first; without timers it still renders, untimed).
                for slot in &mut self.slots.slots {
                    if let Some(timer) = slot.timer.take() {
                        timer.destroy(device);
                    }
                }
                if self
                    .slots
                    .create_timers(device, self.passes.len() as u32)
                    .is_err()
                {
                    for slot in &mut self.slots.slots {
                        if let Some(timer) = slot.timer.take() {
                            timer.destroy(device);
                        }
                    }
                }
                return Err(e);
            }
        };
        let old_passes = std::mem::replace(&mut self.passes, passes);
        let old_graph = std::mem::replace(&mut self.graph, graph);
        old_graph.destroy(device);
        destroy_all(device, old_passes);
        self.targets = targets;
        Ok(())
    }

    /// Waits for `slot`'s frame, if one is in flight, and reads its timings.
    fn collect(&mut self, device: &Device, slot: usize) -> Result<Option<FrameStats>> {
        let slot = &mut self.slots.slots[slot];
        let Some(cpu_record_us) = slot.in_flight.take() else {
            return Ok(None);
        };
        slot.commands.wait(device)?;
        let (passes, gpu_end_tick) = match &slot.timer {
            Some(timer) => (timer.results(device)?, timer.last_tick(device)?),
            None => (vec![], None),
        };
        Ok(Some(FrameStats {
            passes,
            cpu_record_us,
            gpu_end_tick,
        }))
    }

    /// Waits for every frame in flight: (slot, its stats' last GPU tick) of each.
    pub fn finish_slots(&mut self, device: &Device) -> Result<Vec<(usize, Option<u64>)>> {
        let count = self.slots.slots.len();
        let mut done = Vec::new();
        for k in 0..count {
            let slot = (self.frame_index + k) % count;
            if let Some(s) = self.collect(device, slot)? {
                done.push((slot, s.gpu_end_tick));
            }
        }
        Ok(done)
    }

    /// Waits for every frame in flight and returns their stats, oldest first.
    pub fn finish(&mut self, device: &Device) -> Result<Vec<FrameStats>> {
        let count = self.slots.slots.len();
        let mut stats = Vec::new();
        for k in 0..count {
            if let Some(s) = self.collect(device, (self.frame_index + k) % count)? {
                stats.push(s);
            }
        }
        Ok(stats)
    }

    /// Mip 0 of an exported target (the display, hdr, the debug view's, the analysis outputs,
    /// the copy baseline's), tightly packed, after waiting for the frames in flight.
    pub fn read(&mut self, device: &Device, target: TargetId) -> Result<Vec<u8>> {
        self.finish(device)?;
        self.graph.read(device, target)
    }

    /// The tonemapped image as sRGB-encoded RGBA8.
    pub fn read_display(&mut self, device: &Device) -> Result<image::RgbaImage> {
        let bytes = self.read(device, self.targets.display)?;
        let extent = self.graph.extent();
        Ok(
            image::RgbaImage::from_raw(extent.width, extent.height, bytes)
                .expect("readback size matches the image"),
        )
    }

    /// The linear HDR image, RGBA, row-major from the top.
    pub fn read_hdr(&mut self, device: &Device) -> Result<Vec<[f32; 4]>> {
        let bytes = self.read(device, self.targets.hdr)?;
        Ok(halves(&bytes))
    }

    /// The classic baseline's HDR image (`classic_hdr`), RGBA, row-major from the top.
    pub fn read_classic(&mut self, device: &Device) -> Result<Vec<[f32; 4]>> {
        if !self.config.baseline.classic {
            return Err(Error::InvalidArgument(
                "the classic baseline's image needs Config::baseline.classic".into(),
            ));
        }
        let bytes = self.read(device, self.targets.classic.hdr)?;
        Ok(halves(&bytes))
    }

    /// What the tonemap reads: the post chain's output (`hdr` itself without a post pass). With a
    /// bloom folded into the tonemap there is no such image: create the renderer with
    /// `Config::keep_post`.
    pub fn read_post(&mut self, device: &Device) -> Result<Vec<[f32; 4]>> {
        if folds_bloom(&self.config) {
            return Err(Error::InvalidArgument(
                "the bloom's composite is folded into the tonemap: create the renderer with \
                 Config::keep_post to read the post chain's image"
                    .into(),
            ));
        }
        let bytes = self.read(device, self.targets.post_output(&self.config))?;
        Ok(halves(&bytes))
    }

    /// The exposure state after the frames submitted so far (None without auto exposure).
    pub fn read_exposure(&mut self, device: &Device) -> Result<Option<exposure::Metered>> {
        if self.config.exposure.is_none() {
            return Ok(None);
        }
        self.finish(device)?;
        let bytes = self.graph.read_buffer(device, self.targets.exposure)?;
        Ok(Some(exposure::decode_state(&bytes)))
    }

    fn require_debug(&self, view: DebugView) -> Result<()> {
        match self.config.debug == Some(view) {
            true => Ok(()),
            false => Err(Error::InvalidArgument(format!(
                "the renderer was created without debug view {view:?}, which exports that target"
            ))),
        }
    }

    /// The first caster's shadow map (`DebugView::ShadowMap`): (edge, depths row-major from the
    /// top); None when no light casts.
    pub fn read_shadow_map(&mut self, device: &Device) -> Result<Option<(u32, Vec<f32>)>> {
        self.require_debug(DebugView::ShadowMap)?;
        let Some(&map) = self.targets.shadow_maps.first() else {
            return Ok(None);
        };
        let bytes = self.read(device, map)?;
        let size = self.graph.image(map).extent.width;
        Ok(Some((size, f32s(&bytes))))
    }

    /// Reversed-Z depth per pixel (`DebugView::Depth`): 1 at the near plane, 0 where nothing is.
    pub fn read_depth(&mut self, device: &Device) -> Result<Vec<f32>> {
        self.require_debug(DebugView::Depth)?;
        Ok(f32s(&self.read(device, self.targets.depth)?))
    }

    /// View-space normals per pixel (`DebugView::Normals`), decoded and normalised; zero where
    /// nothing is drawn.
    pub fn read_normals(&mut self, device: &Device) -> Result<Vec<[f32; 3]>> {
        self.require_debug(DebugView::Normals)?;
        let bytes = self.read(device, self.targets.normals)?;
        Ok(bytes
            .chunks_exact(4)
            .map(|b| decode_normal(u32::from_le_bytes(b.try_into().unwrap())))
            .collect())
    }

    /// Screen-space velocity per pixel (`DebugView::Velocity`): how many pixels (x right, y down)
    /// the surface seen there moved since the previous frame.
    pub fn read_velocity(&mut self, device: &Device) -> Result<Vec<[f32; 2]>> {
        self.require_debug(DebugView::Velocity)?;
        let bytes = self.read(device, self.targets.velocity)?;
        Ok(bytes
            .chunks_exact(4)
            .map(|t| [0, 1].map(|c| half::f16::from_le_bytes([t[2 * c], t[2 * c + 1]]).to_f32()))
            .collect())
    }

    /// The SSAO passes' output (`DebugView::Ao`): visibility (1 open, 0 occluded) and view
    /// depth per texel, at the passes' resolution (half the frame's, rounded up, at half).
    pub fn read_ao(&mut self, device: &Device) -> Result<ssao::AoImage> {
        self.require_debug(DebugView::Ao)?;
        let config = self
            .config
            .ssao
            .expect("--debug ao is refused without --ssao");
        let target = self.targets.ssao.output(&config);
        let bytes = self.read(device, target)?;
        let extent = self.graph.image(target).extent;
        let channel = |c: usize| -> Vec<f32> {
            bytes
                .chunks_exact(4)
                .map(|t| half::f16::from_le_bytes([t[2 * c], t[2 * c + 1]]).to_f32())
                .collect()
        };
        Ok(ssao::AoImage {
            width: extent.width,
            height: extent.height,
            visibility: channel(0),
            depth: channel(1),
        })
    }

    /// The analysis outputs, when the renderer was created with `analysis`.
    pub fn read_analysis(&mut self, device: &Device) -> Result<Option<Analysis>> {
        if !self.config.analysis {
            return Ok(None);
        }
        let texels = |bytes: Vec<u8>| -> Vec<[f32; 4]> {
            f32s(&bytes)
                .chunks_exact(4)
                .map(|t| [t[0], t[1], t[2], t[3]])
                .collect()
        };
        let [position, normal_visibility, key_direct] = self.targets.analysis;
        Ok(Some(Analysis {
            position: texels(self.read(device, position)?),
            normal_visibility: texels(self.read(device, normal_visibility)?),
            key_direct: texels(self.read(device, key_direct)?),
        }))
    }

    pub fn destroy(self, device: &Device) -> Result<()> {
        device.wait_idle()?;
        self.slots.destroy(device);
        self.graph.destroy(device);
        for pass in self.passes.into_iter().rev() {
            pass.destroy(device);
        }
        if let Some(overlay) = self.overlay.and_then(|o| Rc::try_unwrap(o).ok()) {
            overlay.into_inner().destroy(device);
        }
        self.gpu.destroy(device);
        Ok(())
    }
}

/// RGBA16F texels as f32.
fn halves(bytes: &[u8]) -> Vec<[f32; 4]> {
    bytes
        .chunks_exact(8)
        .map(|texel| {
            let channel =
                |i: usize| half::f16::from_le_bytes([texel[2 * i], texel[2 * i + 1]]).to_f32();
            [channel(0), channel(1), channel(2), channel(3)]
        })
        .collect()
}

fn f32s(bytes: &[u8]) -> Vec<f32> {
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

/// An A2B10G10R10 texel of the normals target (n · ½ + ½ in r, g, b) as a unit vector; zero for
/// the cleared background.
pub fn decode_normal(texel: u32) -> [f32; 3] {
    let channel = |shift: u32| ((texel >> shift) & 0x3ff) as f32 / 1023.0 * 2.0 - 1.0;
    let v = glam::Vec3::new(channel(0), channel(10), channel(20));
    match texel >> 30 {
        0 => [0.0; 3],
        _ => v.normalize_or_zero().to_array(),
    }
}

/// What the passes of a frame are made from.
struct Parts<'a> {
    context: &'a Context,
    scene: &'a Scene,
    gpu: &'a GpuScene,
    config: &'a Config,
    casters: &'a [Caster],
    targets: &'a FrameTargets,
    table: &'a TargetTable,
    frame_layout: vk::DescriptorSetLayout,
}

/// A built frame: its targets, its passes in GPU order, the graph over them.
type BuiltFrame = (FrameTargets, Vec<Box<dyn Pass>>, Graph);

/// The frame's targets, its passes in GPU order and the graph over them, the passes bound to the
/// graph's images and the slots' timers sized for them. On an error, what it made is destroyed.
fn build_frame(
    context: &Context,
    scene: &Scene,
    gpu: &GpuScene,
    config: &Config,
    casters: &[Caster],
    slots: &mut Slots,
    overlay: Option<&Rc<RefCell<Overlay>>>,
) -> Result<BuiltFrame> {
    let device = &context.device;
    let (table, targets) = declare_targets(config, casters);
    let parts = Parts {
        context,
        scene,
        gpu,
        config,
        casters,
        targets: &targets,
        table: &table,
        frame_layout: slots.set_layout,
    };
    let mut passes: Vec<Box<dyn Pass>> = Vec::new();
    let graph = build_passes(&parts, &mut passes)
        .and_then(|()| {
            // The overlay last: over the finished display image, before the present blit.
            if let Some(overlay) = overlay.filter(|_| config.overlay) {
                passes.push(Box::new(OverlayPass::new(overlay.clone(), targets.display)));
            }
            let declarations = passes
                .iter()
                .map(|p| crate::graph::PassDecl {
                    name: p.name().into(),
                    uses: p.uses(),
                })
                .collect();
            let extent = vk::Extent2D {
                width: config.width,
                height: config.height,
            };
            Graph::new(
                device,
                table.clone(),
                declarations,
                targets.exports(config),
                extent,
            )
        })
        .and_then(
            |graph| match slots.create_timers(device, passes.len() as u32) {
                Ok(()) => Ok(graph),
                Err(e) => {
                    graph.destroy(device);
                    Err(e)
                }
            },
        );
    match graph {
        Ok(graph) => {
            for pass in &mut passes {
                pass.bind(device, &graph);
            }
            Ok((targets, passes, graph))
        }
        Err(e) => {
            destroy_all(device, passes);
            Err(e)
        }
    }
}

fn destroy_all(device: &Device, passes: Vec<Box<dyn Pass>>) {
    for pass in passes {
        pass.destroy(device);
    }
}

/// Creates the passes in GPU order into `passes` (the table of contents). The passes after the
/// forward pass are made first, so that the forward pass writes exactly the outputs they read.
fn build_passes(parts: &Parts, passes: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (context, config, targets) = (parts.context, parts.config, parts.targets);
    let device = &context.device;
    if config.hdr_input {
        let extent = vk::Extent2D {
            width: config.width,
            height: config.height,
        };
        let upload = UploadPass::new(device, config.frames_in_flight, targets.hdr, extent)?;
        passes.push(Box::new(upload));
        return passes_after_forward(parts, passes);
    }
    // 1. shadow, one pass per casting light
    for (index, &map) in targets.shadow_maps.iter().enumerate() {
        // A point light's six faces keep both faces of every draw: its cube faces' winding is
        // not the one-face maps' (src/scene/shadow.rs CUBE_FACES).
        let cull = config
            .shadows
            .is_some_and(|s| s.cull == shadow::ShadowCull::Closed)
            && parts.casters[index].frustum.cube.is_none();
        let pass = ShadowPass::new(
            device,
            &context.pipeline_cache,
            parts.frame_layout,
            index,
            map,
            cull,
            parts.scene,
            parts.gpu,
        );
        passes.push(Box::new(pass?));
    }
    // 2. synthetic load (latency lab only)
    if let Some(ms) = config.gpu_load_ms {
        passes.push(Box::new(BusyPass::new(context, f64::from(ms))?));
    }
    // 3. depth prepass and SSAO, before the forward pass that reads the AO
    if let Some(ssao_config) = config.ssao {
        let table = parts.table;
        let prepass = parts.targets.prepass(config);
        let pass = PrepassPass::new(
            device,
            &context.pipeline_cache,
            parts.scene,
            parts.gpu,
            parts.frame_layout,
            prepass,
            table.desc(prepass.depth.render).format,
            table.desc(prepass.normals.render).format,
        );
        passes.push(Box::new(pass?));
        let chain = ssao::passes(
            device,
            &context.pipeline_cache,
            parts.frame_layout,
            table,
            ssao_config,
            targets.ssao,
            targets.depth,
            targets.normals,
        )?;
        passes.extend(chain.into_iter().map(|p| Box::new(p) as Box<dyn Pass>));
    }
    // 4–6, made before the forward pass that feeds them
    let mut after = Vec::new();
    if let Err(e) = passes_after_forward(parts, &mut after) {
        destroy_all(device, after);
        return Err(e);
    }
    // 3. forward, writing what the later passes and the host read
    match forward_pass(parts, &after) {
        Ok(forward) => passes.push(Box::new(forward)),
        Err(e) => {
            destroy_all(device, after);
            return Err(e);
        }
    }
    passes.extend(after);
    Ok(())
}

/// The passes after the forward pass: 4. resolve (weighted MSAA) and the classic baseline,
/// 5. copy (the baseline), 6–9. the post chain, 10. tonemap.
fn passes_after_forward(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets, layout) = (parts.config, parts.targets, parts.frame_layout);
    if config.baseline.classic && !config.hdr_input {
        classic_passes(parts, after)?;
    }
    if let Some(msaa) = config.msaa.filter(|m| m.resolve == MsaaResolve::Weighted) {
        let (source, hdr) = (targets.hdr_msaa, targets.hdr);
        let pass = ResolvePass::new(device, cache, layout, msaa.samples, HDR_FORMAT, source, hdr);
        after.push(Box::new(pass?));
    }
    if let Some(o) = config.outline {
        if o.hull {
            let (mask, depth) = (targets.outline.mask, targets.depth);
            let pass = HullPass::new(device, cache, layout, parts.scene, o, mask, depth);
            after.push(Box::new(pass?));
        }
        let sources = outline::Sources {
            hdr: targets.hdr,
            depth: targets.depth,
            normals: targets.normals,
        };
        let chain = outline::post_passes(
            device,
            cache,
            layout,
            parts.table,
            o,
            targets.outline,
            sources,
        )?;
        after.extend(chain.into_iter().map(|p| Box::new(p) as Box<dyn Pass>));
    }
    if let Some(taa_config) = config.taa {
        let inputs = taa::Inputs {
            hdr: targets.outlined(config),
            velocity: targets.velocity,
            depth: targets.depth,
        };
        let pass = TaaPass::new(device, cache, layout, taa_config, inputs, targets.taa);
        after.push(Box::new(pass?));
    }
    if let Some(d) = config.dof {
        let (colour, depth) = (targets.antialiased(config), targets.depth);
        let chain = dof::passes(
            device,
            cache,
            layout,
            parts.table,
            d,
            targets.dof,
            colour,
            depth,
        )?;
        after.extend(chain.into_iter().map(|p| Box::new(p) as Box<dyn Pass>));
    }
    if let Some(m) = config.motion_blur {
        let sources = motion_blur::Sources {
            colour: targets.focused(config),
            velocity: targets.velocity,
            depth: targets.depth,
        };
        let chain = motion_blur::passes(
            device,
            cache,
            layout,
            parts.table,
            m,
            targets.motion_blur,
            sources,
        )?;
        after.extend(chain.into_iter().map(|p| Box::new(p) as Box<dyn Pass>));
    }
    if let Some(g) = config.god_rays {
        let (colour, depth) = (targets.blurred(config), targets.depth);
        let chain = god_rays::passes(
            device,
            cache,
            layout,
            parts.table,
            g,
            targets.god_rays,
            parts.scene,
            colour,
            depth,
        )?;
        after.extend(chain.into_iter().map(|p| Box::new(p) as Box<dyn Pass>));
    }
    if config.baseline.copy {
        let pass = CopyPass::new(device, cache, layout, HDR_FORMAT, targets.hdr, targets.copy);
        after.push(Box::new(pass?));
    }
    let table = parts.table;
    if let Some(exposure) = config.exposure {
        let (histogram, state) = (targets.exposure_histogram, targets.exposure);
        let source = targets.post_input(config);
        let pass = HistogramPass::new(device, cache, exposure, source, histogram);
        after.push(Box::new(pass?));
        after.push(Box::new(ExposurePass::new(
            device, cache, exposure, histogram, state,
        )?));
    }
    let mut source = targets.post_input(config);
    let fold = folds_bloom(config);
    if let Some(b) = config.bloom {
        let (bloom_targets, composite) = (targets.bloom, !fold);
        let chain = bloom::passes(
            device,
            cache,
            layout,
            table,
            b,
            bloom_targets,
            source,
            composite,
        )?;
        after.extend(chain.into_iter().map(|p| Box::new(p) as Box<dyn Pass>));
        if composite {
            source = targets.bloom.output;
        }
    }
    if let Some(mode) = config.vignette.filter(|_| !folds_vignette(config)) {
        let pass = vignette::pass(device, cache, layout, table, mode, source, targets.vignette);
        after.push(Box::new(pass?));
        source = targets.vignette;
    }
    if let Some(f) = config.fisheye {
        let pass = fisheye::pass(device, cache, layout, table, f, source, targets.fisheye);
        after.push(Box::new(pass?));
        source = targets.fisheye;
    }
    // With FXAA the tonemap writes sRGB-encoded `ldr`, and FXAA the display in its encoding.
    let (encoding, tonemapped) = match config.fxaa {
        Some(_) => (DisplayEncoding::Shader, targets.ldr),
        None => (config.encoding, targets.display),
    };
    let tonemap = TonemapPass::new(
        device,
        layout,
        encoding,
        source,
        tonemapped,
        config.exposure.map(|_| targets.exposure),
        config
            .bloom
            .filter(|_| fold)
            .map(|b| (b.method, bloom::result(b, targets.bloom))),
    );
    let tonemap = tonemap?.with_vignette(config.vignette.filter(|_| folds_vignette(config)));
    let tonemap = match config.fxaa {
        Some(_) => tonemap.with_luma_alpha(),
        None => tonemap,
    };
    after.push(Box::new(tonemap));
    if let Some(f) = config.fxaa {
        let (ldr, display) = (targets.ldr, targets.display);
        let pass = fxaa::pass(
            device,
            cache,
            layout,
            table,
            f,
            config.encoding,
            ldr,
            display,
        );
        after.push(Box::new(pass?));
    }
    Ok(())
}

/// The classic baseline: its shadow pass where the key light casts, then its shading pass.
fn classic_passes(parts: &Parts, after: &mut Vec<Box<dyn Pass>>) -> Result<()> {
    let (device, cache) = (&parts.context.device, &parts.context.pipeline_cache);
    let (config, targets) = (parts.config, parts.targets);
    let caster = parts
        .casters
        .iter()
        .position(|c| c.light == 0 && c.frustum.cube.is_none());
    if let Some(index) = caster {
        let map = targets.classic.shadow_map;
        let pass = ClassicShadowPass::new(device, cache, index, map, parts.scene)?;
        after.push(Box::new(pass));
    }
    let desc = ClassicDesc {
        frames_in_flight: config.frames_in_flight,
        targets: targets.classic,
        caster,
        shadow_size: config.shadows.map_or(1, |s| s.size),
        hdr_format: HDR_FORMAT,
        depth_format: DEPTH_FORMAT,
    };
    let pass = ClassicPass::new(device, parts.scene, parts.gpu, parts.frame_layout, &desc)?;
    after.push(Box::new(pass));
    Ok(())
}

/// 3. The forward pass, with the outputs that `after` (the passes it feeds) or the host read.
fn forward_pass(parts: &Parts, after: &[Box<dyn Pass>]) -> Result<ForwardPass> {
    let (config, targets) = (parts.config, parts.targets);
    let exports = targets.exports(config);
    let reads: Vec<TargetId> = after
        .iter()
        .flat_map(|p| p.uses())
        .filter(|u| u.reads())
        .map(|u| u.target)
        .collect();
    let wanted = |t: TargetId| exports.contains(&t) || reads.contains(&t);
    let formats = |t: TargetId| parts.table.desc(t).format;
    ForwardPass::new(
        &parts.context.device,
        parts.scene,
        parts.gpu,
        parts.frame_layout,
        &ForwardDesc {
            frames_in_flight: config.frames_in_flight,
            targets: targets.forward(config, &wanted),
            shadow_maps: targets
                .shadow_maps
                .iter()
                .zip(parts.casters)
                .map(|(&map, c)| {
                    let point = c.frustum.cube.is_some();
                    (map, c.light, c.frustum.perspective, point)
                })
                .collect(),
            shadow_size: config.shadows.map_or(1, |s| s.size),
            shadow_mask: config.debug == Some(DebugView::ShadowMask),
            formats: &formats,
        },
    )
}

/// A swapchain image to present the frame into: written after `acquired` signals; `rendered`
/// is signalled when the frame is done (the present waits on it).
pub struct PresentTarget {
    pub image: vk::Image,
    pub extent: vk::Extent2D,
    pub acquired: vk::Semaphore,
    pub rendered: vk::Semaphore,
}

/// Ends `frame` with the blit of `display` into the acquired swapchain image and submits it:
/// waiting for the acquire at the blit, signalling the image's present semaphore.
fn present_frame(
    device: &Device,
    graph: &mut Graph,
    display: TargetId,
    frame: &crate::slot::Slot,
    target: &PresentTarget,
) -> Result<()> {
    let cmd = frame.commands.cmd;
    graph.record_use(
        device,
        cmd,
        Use::read(display, Access::TransferRead),
        "present blit",
    );
    record_present_blit(device, cmd, graph.image(display), target);
    frame.commands.submit_with(
        device,
        &[(target.acquired, vk::PipelineStageFlags2::BLIT)],
        &[target.rendered],
    )
}

/// Copies the display image (in TransferRead) into the swapchain image: a blit, which converts
/// RGBA ↔ BGRA and scales if the window changed size under the frame.
fn record_present_blit(
    device: &Device,
    cmd: vk::CommandBuffer,
    display: &crate::vk::image::Image,
    target: &PresentTarget,
) {
    foreign_image_barrier(
        device,
        cmd,
        target.image,
        Access::SwapchainAcquired,
        Access::TransferWrite,
        Contents::Discard,
        "acquired image (semaphore waited at the blit) → blit writes it",
    );
    let layers = vk::ImageSubresourceLayers::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .layer_count(1);
    let corner = |e: vk::Extent2D| vk::Offset3D {
        x: e.width as i32,
        y: e.height as i32,
        z: 1,
    };
    let region = [vk::ImageBlit2::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner(display.extent)])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D::default(), corner(target.extent)])];
    let info = vk::BlitImageInfo2::default()
        .src_image(display.raw)
        .src_image_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
        .dst_image(target.image)
        .dst_image_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
        .regions(&region)
        .filter(vk::Filter::NEAREST);
    // SAFETY: both images are in the layouts the barriers set; the swapchain was created with
    // TRANSFER_DST usage.
    unsafe { device.raw.cmd_blit_image2(cmd, &info) };
    foreign_image_barrier(
        device,
        cmd,
        target.image,
        Access::TransferWrite,
        Access::Present,
        Contents::Keep,
        "blit writes → present (the semaphore makes them visible)",
    );
}

/// The casting lights: the key light if directional (its frustum fitted to the visible
/// receivers), spot lights (frustum = outer cone, depth fitted to the bounds) and point lights
/// (a cube of six faces, near and far fitted to the bounds), at most MAX_SHADOW_CASTERS. None
/// without shadows.
fn casters(scene: &Scene, view: &View, shadows: Option<shadow::Config>) -> Vec<Caster> {
    let Some(shadows) = shadows else {
        return Vec::new();
    };
    let mut fitted = Vec::new();
    for (index, light) in scene.lights.iter().enumerate() {
        let frustum = match light.kind {
            LightKind::Directional if index == 0 => {
                fit_directional(view, &scene.bounds, light.direction, shadows.size)
            }
            LightKind::Spot { outer, .. } => fit_spot(
                light.position,
                light.direction,
                outer,
                &scene.bounds,
                shadows.size,
            ),
            // Faces of half the map size: the 3 × 2 atlas holds 1.5× a map's texels.
            LightKind::Point => fit_point(light.position, &scene.bounds, point_face(shadows.size)),
            _ => None,
        };
        if let Some(frustum) = frustum {
            if fitted.len() == MAX_SHADOW_CASTERS {
                log::warn!(
                    "{}: more than {MAX_SHADOW_CASTERS} lights cast; {} casts no shadow",
                    scene.path.display(),
                    light.name
                );
                continue;
            }
            fitted.push(Caster {
                frustum,
                light: index,
            });
        }
    }
    fitted
}
