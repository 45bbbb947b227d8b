//! The frame's creation-time configuration ([`Config`]), the baselines and debug views a frame
//! may add, and the checks a configuration must pass on a device before anything is created.

use ash::vk;

use crate::error::{Error, Result};
use crate::passes::bloom;
use crate::passes::dof;
use crate::passes::exposure;
use crate::passes::fisheye;
use crate::passes::fxaa;
use crate::passes::god_rays;
use crate::passes::motion_blur;
use crate::passes::outline;
use crate::passes::resolve;
use crate::passes::shadow;
use crate::passes::ssao;
use crate::passes::taa;
use crate::passes::tile::Kernels;
use crate::passes::tonemap::DisplayEncoding;
use crate::passes::vignette;
use crate::scene::camera::{self, View};
use crate::scene::Scene;
use crate::vk::Device;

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
    /// Which kernel each post pass with a compute twin runs.
    pub kernels: Kernels,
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
            kernels: Kernels::default(),
        }
    }
}

/// Whether the tonemap folds the bloom's composite in (see [`Config::keep_post`]): when nothing
/// but the tonemap (and the vignetting it folds in) reads it.
pub(super) fn folds_bloom(config: &Config) -> bool {
    config.bloom.is_some() && config.fisheye.is_none() && !config.keep_post
}

/// Whether the tonemap folds the vignetting in: when no fisheye remaps its output and the post
/// image is not kept (one full-resolution pass and image fewer).
pub(super) fn folds_vignette(config: &Config) -> bool {
    config.vignette.is_some() && config.fisheye.is_none() && !config.keep_post
}

/// The vertical field of the pinhole frame the fisheye warp needs at `config`'s size (a scan of
/// the output's pixels: computed at creation and on resize, not per frame).
pub(super) fn fisheye_yfov(config: &Config) -> Option<f32> {
    config
        .fisheye
        .map(|f| f.source_yfov(config.width, config.height))
}

/// `view` as the frame renders it: its field replaced by `yfov` (the fisheye's source).
pub(super) fn render_view(config: &Config, view: &View, yfov: Option<f32>) -> View {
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

pub(super) fn check_config(device: &Device, config: &Config) -> Result<()> {
    check_sizes(device, config)?;
    check_msaa(device, config)?;
    check_hdr_input(config)?;
    check_post(config)?;
    check_kernels(device, config)?;
    check_lens_and_motion(config)
}

/// A compute kernel's storage output in a format the device can store to: the glow's `R8`
/// (the HDR outputs' RGBA16F is a format every Vulkan device stores to).
fn check_kernels(device: &Device, config: &Config) -> Result<()> {
    let glow = config.outline.is_some_and(|o| o.hull && o.glow.is_some());
    if !glow || config.kernels.outline_glow != crate::passes::tile::Kernel::Compute {
        return Ok(());
    }
    let format = crate::passes::outline::MASK_FORMAT;
    // SAFETY: plain query on the device's physical device.
    let properties = unsafe {
        device
            .instance
            .get_physical_device_format_properties(device.physical, format)
    };
    let storage = vk::FormatFeatureFlags::STORAGE_IMAGE;
    if !properties.optimal_tiling_features.contains(storage) {
        return Err(Error::InvalidArgument(format!(
            "--compute outline_glow stores the glow to {format:?}, which this device cannot use \
             as a storage image; run the glow as fragment passes (leave outline_glow out of \
             --compute)"
        )));
    }
    Ok(())
}

/// The image and the shadow map within the device's largest 2D image.
fn check_sizes(device: &Device, config: &Config) -> Result<()> {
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
    Ok(())
}

/// A sample count the device supports, and none of what needs one sample a pixel.
fn check_msaa(device: &Device, config: &Config) -> Result<()> {
    let Some(msaa) = config.msaa else {
        return Ok(());
    };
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
            "--baseline classic is the one-sample textbook frame: compare it with --msaa 1".into(),
        ));
    }
    if config.analysis {
        return Err(Error::InvalidArgument(
            "the shadow analysis outputs are per pixel: they need --msaa 1".into(),
        ));
    }
    Ok(())
}

/// An HDR input replaces the scene's passes: nothing that needs the scene's depth, velocity or
/// geometry, and no MSAA, analysis or debug view.
fn check_hdr_input(config: &Config) -> Result<()> {
    if !config.hdr_input {
        return Ok(());
    }
    let needs = [
        (config.god_rays.is_some(), "god rays need the scene's depth"),
        (
            config.dof.is_some(),
            "depth of field needs the scene's depth",
        ),
        (
            config.motion_blur.is_some(),
            "motion blur needs the scene's velocity",
        ),
        (
            config.outline.is_some(),
            "outlines need the scene's geometry",
        ),
        (
            config.taa.is_some(),
            "TAA needs the scene's velocity and depth",
        ),
        (config.ssao.is_some(), "SSAO needs the scene's depth"),
        (
            config.msaa.is_some() || config.analysis || config.debug.is_some(),
            "no MSAA, analysis or debug view",
        ),
    ];
    match needs.iter().find(|(on, _)| *on) {
        Some((_, why)) => Err(Error::InvalidArgument(format!(
            "an HDR input replaces the scene's passes: {why}"
        ))),
        None => Ok(()),
    }
}

/// Bloom, fisheye, SSAO and god rays: their own checks, and the AO view needs the AO.
fn check_post(config: &Config) -> Result<()> {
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
    if let Some(g) = config.god_rays {
        if g.samples == 0 || g.samples > 256 {
            return Err(Error::InvalidArgument(format!(
                "--god-rays-samples {}: from 1 to 256",
                g.samples
            )));
        }
    }
    Ok(())
}

/// Depth of field's and motion blur's sample counts and reach.
fn check_lens_and_motion(config: &Config) -> Result<()> {
    if let Some(d) = config.dof {
        // The near field's reach is dilated over 3 × 3 tiles at least as large as the radius
        // (dof::tile_edge).
        let largest = dof::LARGEST_RADIUS;
        let radius = d.max_radius_at(config.height);
        if d.samples == 0 || d.samples > 256 || !(radius >= 1.0 && radius <= largest) {
            return Err(Error::InvalidArgument(format!(
                "depth of field: {} samples (1 to 256), a largest radius of {radius} px (1 to \
                 {largest})",
                d.samples
            )));
        }
    }
    if let Some(m) = config.motion_blur {
        if m.samples == 0 || m.samples > 64 || m.tile == 0 || m.tile > 64 {
            return Err(Error::InvalidArgument(format!(
                "motion blur: {} samples and a {}-pixel tile; both from 1 to 64",
                m.samples, m.tile
            )));
        }
    }
    Ok(())
}

/// `config` as a renderer runs it: at least one frame slot, one sample is no multisampling, and
/// no more bloom levels than the frame has (a 32×32 frame's chain stops at 1×1).
pub(super) fn settled(config: Config) -> Config {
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
pub(super) fn check_perspective(config: &Config, view: &View, scene: &Scene) -> Result<()> {
    if view.ymag.is_none() {
        return Ok(());
    }
    let path = scene.path.display();
    let refusal = if config.god_rays.is_some() {
        format!(
            "--god-rays need a perspective view (the radial blur converges on the sun's point at \
             infinity, the march starts every ray at the eye), which an orthographic view of \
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
