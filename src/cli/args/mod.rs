//! The flags of the frame, one `#[derive(Args)]` per effect, shared by `render`, `bench`, `graph`
//! and (the ones that apply) `view`. Each turns into its pass's configuration or per-frame
//! parameters; numeric flags reject NaN and ±Inf.

mod aa;
mod ambient_occlusion;
mod hdr;
mod lens;
mod outlines;
mod parse;
mod shadows;

use std::path::PathBuf;

use clap::Args;

use avance::frame::{Config, FrameParams, Toon};
use avance::passes::tile::Kernels;

pub use aa::*;
pub use ambient_occlusion::*;
pub use hdr::*;
pub use lens::*;
pub use outlines::*;
pub use parse::*;
pub use shadows::*;

#[derive(Args, Clone, Debug)]
pub struct SceneArgs {
    /// glTF 2.0 scene (.gltf or .glb); the default scene when omitted.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Post passes to run as compute kernels over shared-memory tiles instead of fragment
    /// shaders: 'default' (the faster on this project's machine), 'all', 'none', or a
    /// comma-separated list of pass names (outline_composite, outline_glow, taa, dof_composite,
    /// god_rays_upsample).
    #[arg(long, default_value = "default", value_parser = Kernels::parse)]
    pub compute: Kernels,
}

#[derive(Args, Clone, Debug)]
pub struct ToonArgs {
    /// Toon shading: 'course' (the course's four shades), N (N equal bands), or 'off'.
    #[arg(long, default_value = "off")]
    pub toon: Toon,
}

/// Every flag of the frame: the scene, the size and each effect's.
#[derive(Args, Clone, Debug)]
pub struct FrameArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub toon: ToonArgs,
    #[command(flatten)]
    pub display: DisplayArgs,
    #[command(flatten)]
    pub shadows: ShadowArgs,
    #[command(flatten)]
    pub msaa: MsaaArgs,
    #[command(flatten)]
    pub exposure: ExposureArgs,
    #[command(flatten)]
    pub bloom: BloomArgs,
    #[command(flatten)]
    pub lens: LensArgs,
    #[command(flatten)]
    pub ssao: SsaoArgs,
    #[command(flatten)]
    pub outline: OutlineArgs,
    #[command(flatten)]
    pub motion_blur: MotionBlurArgs,
    #[command(flatten)]
    pub dof: DofArgs,
    #[command(flatten)]
    pub god_rays: GodRaysArgs,
}

impl FrameArgs {
    pub fn config(&self) -> Config {
        Config {
            width: self.scene.width,
            height: self.scene.height,
            shadows: self.shadows.config(),
            msaa: self.msaa.config(),
            encoding: self.display.encoding,
            exposure: self.exposure.config(),
            bloom: self.bloom.config(),
            vignette: self.lens.vignette(),
            fisheye: self.lens.fisheye.map(|f| f.0),
            ssao: self.ssao.config(),
            fxaa: self.msaa.fxaa(),
            taa: self.msaa.taa(),
            outline: self.outline.config(),
            motion_blur: self.motion_blur.config(),
            dof: self.dof.config(),
            god_rays: self.god_rays.config(),
            kernels: self.scene.compute,
            ..Config::default()
        }
    }

    pub fn params(&self) -> FrameParams {
        FrameParams {
            toon: self.toon.toon,
            shadows: self.shadows.params(),
            tonemap: self.display.params(self.exposure.fixed_ev()),
            exposure: self.exposure.params(),
            bloom: self.bloom.params(),
            vignette: self.lens.params(),
            ssao: self.ssao.params(),
            fxaa: self.msaa.fxaa_params(),
            taa: self.msaa.taa_params(),
            outline: self.outline.params(),
            motion_blur: self.motion_blur.params(),
            dof: self.dof.params(),
            god_rays: self.god_rays.params(),
            ..FrameParams::default()
        }
    }

    /// Checks what clap cannot (orderings between flags, ranges that depend on a mode).
    pub fn check(&self) -> anyhow::Result<()> {
        self.exposure.check().map_err(anyhow::Error::msg)?;
        self.bloom.check().map_err(anyhow::Error::msg)?;
        self.ssao.check().map_err(anyhow::Error::msg)?;
        self.msaa.check().map_err(anyhow::Error::msg)?;
        self.outline.check().map_err(anyhow::Error::msg)?;
        self.motion_blur.check().map_err(anyhow::Error::msg)?;
        self.god_rays.check().map_err(anyhow::Error::msg)?;
        anyhow::ensure!(
            self.lens.vignette_smoothness > 0.0,
            "--vignette-smoothness {}: the falloff's exponent must be positive",
            self.lens.vignette_smoothness
        );
        Ok(())
    }
}
