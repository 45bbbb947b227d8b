//! The shadow maps' flags: size, bias, normal offset, filter.

use clap::Args;

use avance::passes::shadow::{self, DepthBias, ShadowFilter};

use super::parse::{finite_f32, Switch};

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
    /// Normal offset, in shadow-map texels at a grazing light (× sin θ, θ between the surface
    /// normal and the light: none where the light falls square on).
    #[arg(long, default_value_t = shadow::DEFAULT_NORMAL_OFFSET, allow_negative_numbers = true, value_parser = finite_f32)]
    pub shadow_normal_offset: f32,
    /// Shadow filter.
    #[arg(long, value_enum, default_value_t = shadow::DEFAULT_SHADOW_FILTER)]
    pub pcf: ShadowFilter,
    /// Receiver-plane depth bias: each filter tap compares at the receiver plane's depth.
    #[arg(long)]
    pub receiver_plane: bool,
    /// Which faces the shadow pass draws: `closed` culls the faces turned away from the light on
    /// closed, outward-wound draws (the same map but at outline texels, about half the rasterised
    /// area); `none` (the default) draws both faces of everything.
    #[arg(long, value_enum, default_value_t = shadow::DEFAULT_SHADOW_CULL)]
    pub shadow_cull: shadow::ShadowCull,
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
            cull: self.shadow_cull,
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
