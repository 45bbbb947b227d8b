//! The flags of the frame, one `#[derive(Args)]` per effect, shared by `render`, `bench`, `graph`
//! and (the ones that apply) `view`. Each turns into its pass's configuration or per-frame
//! parameters; numeric flags reject NaN and ±Inf.

use std::path::PathBuf;

use clap::Args;

use avance::color::tonemap::Operator;
use avance::frame::{Config, FrameParams, Toon};
use avance::passes::resolve::{self, MsaaResolve};
use avance::passes::shadow::{self, DepthBias, ShadowFilter};
use avance::passes::tonemap::{self, DisplayEncoding, DEFAULT_EXPOSURE_EV};

/// A finite number (NaN and ±Inf are refused with the flag's value named).
pub fn finite_f32(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("'{text}' is not a finite number")),
        Err(_) => Err(format!("'{text}' is not a number")),
    }
}

/// A finite number, in f64.
pub fn finite_f64(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("'{text}' is not a finite number")),
        Err(_) => Err(format!("'{text}' is not a number")),
    }
}

/// Three finite numbers, X,Y,Z.
pub fn finite_vec3(text: &str) -> Result<glam::Vec3, String> {
    let parts: Vec<&str> = text.split(',').collect();
    match parts.as_slice() {
        [x, y, z] => Ok(glam::Vec3::new(
            finite_f32(x)?,
            finite_f32(y)?,
            finite_f32(z)?,
        )),
        _ => Err(format!("'{text}' is not X,Y,Z")),
    }
}

#[derive(Args, Clone, Debug)]
pub struct SceneArgs {
    /// glTF 2.0 scene (.gltf or .glb); the default scene when omitted.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    #[arg(long, default_value_t = 720)]
    pub height: u32,
}

#[derive(Args, Clone, Debug)]
pub struct ToonArgs {
    /// Toon shading: 'course' (the course's four shades), N (N equal bands), or 'off'.
    #[arg(long, default_value = "off")]
    pub toon: Toon,
}

#[derive(Args, Clone, Debug)]
pub struct DisplayArgs {
    #[arg(long, value_enum, default_value_t = Operator::Hable)]
    pub tonemap: Operator,
    /// Exposure in stops (EV): HDR values are multiplied by 2^EV before the tone curve.
    #[arg(long, default_value_t = DEFAULT_EXPOSURE_EV, allow_negative_numbers = true, value_parser = finite_f32)]
    pub exposure: f32,
    /// Where the sRGB encoding happens: in the shader (UNORM target) or in hardware (_SRGB target).
    #[arg(long, value_enum, default_value_t = DisplayEncoding::Shader)]
    pub encoding: DisplayEncoding,
}

impl DisplayArgs {
    pub fn params(&self) -> tonemap::Params {
        tonemap::Params {
            operator: self.tonemap,
            exposure_ev: self.exposure,
            ..tonemap::Params::default()
        }
    }
}

#[derive(Args, Clone, Debug)]
pub struct ShadowArgs {
    /// Shadow maps of the casting lights (the key directional light, spot lights).
    #[arg(long, value_enum, default_value_t = Switch::On)]
    pub shadows: Switch,
    /// Shadow map edge in texels.
    #[arg(long, default_value_t = shadow::DEFAULT_SHADOW_SIZE)]
    pub shadow_size: u32,
    /// Depth bias CONSTANT,SLOPE (vkCmdSetDepthBias units).
    #[arg(long, value_parser = parse_bias, default_value_t = BiasArg(shadow::DEFAULT_SHADOW_BIAS))]
    pub shadow_bias: BiasArg,
    /// Normal offset, in shadow-map texels.
    #[arg(long, default_value_t = shadow::DEFAULT_NORMAL_OFFSET, allow_negative_numbers = true, value_parser = finite_f32)]
    pub shadow_normal_offset: f32,
    /// Shadow filter.
    #[arg(long, value_enum, default_value_t = shadow::DEFAULT_SHADOW_FILTER)]
    pub pcf: ShadowFilter,
    /// Receiver-plane depth bias: each filter tap compares at the receiver plane's depth.
    #[arg(long)]
    pub receiver_plane: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Switch {
    On,
    Off,
}

#[derive(Clone, Copy, Debug)]
pub struct BiasArg(pub DepthBias);

impl std::fmt::Display for BiasArg {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{},{}", self.0.constant, self.0.slope)
    }
}

fn parse_bias(text: &str) -> Result<BiasArg, String> {
    match text.split_once(',') {
        Some((c, s)) => Ok(BiasArg(DepthBias {
            constant: finite_f32(c)?,
            slope: finite_f32(s)?,
        })),
        None => Err(format!("'{text}' is not CONSTANT,SLOPE")),
    }
}

impl ShadowArgs {
    pub fn config(&self) -> Option<shadow::Config> {
        (self.shadows == Switch::On).then_some(shadow::Config {
            size: self.shadow_size,
        })
    }

    pub fn params(&self) -> shadow::Params {
        shadow::Params {
            bias: self.shadow_bias.0,
            normal_offset: self.shadow_normal_offset,
            filter: self.pcf,
            receiver_plane: self.receiver_plane,
        }
    }
}

#[derive(Args, Clone, Debug)]
pub struct MsaaArgs {
    /// Samples per pixel of the forward pass (1: no MSAA); `avance info` lists what the device
    /// supports.
    #[arg(long, default_value_t = 1)]
    pub msaa: u32,
    /// How the HDR samples become a pixel: their average, or weighted by 1/(1 + luma).
    #[arg(long, value_enum, default_value_t = MsaaResolve::Average)]
    pub msaa_resolve: MsaaResolve,
}

impl MsaaArgs {
    pub fn config(&self) -> Option<resolve::Config> {
        (self.msaa > 1).then_some(resolve::Config {
            samples: self.msaa,
            resolve: self.msaa_resolve,
        })
    }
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
}

impl FrameArgs {
    pub fn config(&self) -> Config {
        Config {
            width: self.scene.width,
            height: self.scene.height,
            shadows: self.shadows.config(),
            msaa: self.msaa.config(),
            encoding: self.display.encoding,
            ..Config::default()
        }
    }

    pub fn params(&self) -> FrameParams {
        FrameParams {
            toon: self.toon.toon,
            shadows: self.shadows.params(),
            tonemap: self.display.params(),
            ..FrameParams::default()
        }
    }
}
