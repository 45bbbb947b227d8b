//! Anti-aliasing flags: MSAA (and its resolve), FXAA, TAA.

use clap::Args;

use avance::passes::fxaa;
use avance::passes::resolve::{self, MsaaResolve};
use avance::passes::taa;

use super::parse::finite_f32;

/// `--aa`: the post-process or temporal anti-aliasing (MSAA is `--msaa N`, and combines).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AaMethod {
    /// No post or temporal AA (`--msaa N` alone still multisamples).
    None,
    /// FXAA 3.11 (quality) on the tonemapped image; with `--msaa N`, on the resolved image.
    Fxaa,
    /// Temporal AA: Halton (2, 3) jitter, velocity reprojection, YCoCg neighbourhood clip.
    Taa,
    /// TXAA-style: MSAA (`--msaa N`, 4 when not given) and the temporal resolve together.
    MsaaTaa,
}

/// Anti-aliasing: multisampling, FXAA, TAA. `--msaa N` and `--aa` combine: `--aa taa --msaa 4`
/// is `--aa msaa-taa`, `--aa fxaa --msaa 4` runs FXAA on the resolved image.
#[derive(Args, Clone, Debug)]
pub struct MsaaArgs {
    /// Samples per pixel of the forward pass (1: no MSAA); `avance info` lists what the device
    /// supports.
    #[arg(long, default_value_t = 1)]
    pub msaa: u32,
    /// How the HDR samples become a pixel: their average, or weighted by 1/(1 + luma).
    #[arg(long, value_enum, default_value_t = MsaaResolve::Average)]
    pub msaa_resolve: MsaaResolve,
    /// Post-process or temporal anti-aliasing.
    #[arg(long, value_enum, default_value_t = AaMethod::None)]
    pub aa: AaMethod,
    /// FXAA: the quality preset (the edge search's steps).
    #[arg(long, value_enum, default_value_t = fxaa::Config::default().preset)]
    pub fxaa_preset: fxaa::Preset,
    /// FXAA: local contrast (× the brightest luma) below which a pixel is not an edge.
    #[arg(long, default_value_t = fxaa::Params::default().edge_threshold, value_parser = finite_f32)]
    pub fxaa_edge_threshold: f32,
    /// FXAA: absolute luma range below which a pixel is not an edge.
    #[arg(long, default_value_t = fxaa::Params::default().edge_min, value_parser = finite_f32)]
    pub fxaa_edge_min: f32,
    /// FXAA: sub-pixel smoothing, 0 (off) to 1.
    #[arg(long, default_value_t = fxaa::Params::default().subpix, value_parser = finite_f32)]
    pub fxaa_subpix: f32,
    /// TAA: the current frame's weight in the history, (0, 1].
    #[arg(long, default_value_t = taa::Params::default().blend, value_parser = finite_f32)]
    pub taa_blend: f32,
    /// TAA: how the history is held to the neighbourhood.
    #[arg(long, value_enum, default_value_t = taa::Config::default().clip)]
    pub taa_clip: taa::Clip,
    /// TAA: how the history is read where the pixel was.
    #[arg(long, value_enum, default_value_t = taa::Config::default().history)]
    pub taa_history: taa::History,
    /// TAA: the neighbours that bound the history's colour.
    #[arg(long, value_enum, default_value_t = taa::Config::default().neighbourhood)]
    pub taa_neighbourhood: taa::Neighbourhood,
    /// TAA variance clip: the box is mean ± GAMMA σ.
    #[arg(long, default_value_t = taa::Params::default().clip_gamma, value_parser = finite_f32)]
    pub taa_gamma: f32,
    /// TAA: frames a still view (nothing but the jitter changing) averages with equal weights,
    /// down to a current-frame weight of 1/N, keeping the history whole (no disocclusion test,
    /// no clip); 1/--taa-blend or less: the classic moving average alone.
    #[arg(long, default_value_t = taa::Params::default().still_samples, value_parser = finite_f32)]
    pub taa_still_samples: f32,
    /// TAA: jitter positions before the Halton sequence repeats.
    #[arg(long, default_value_t = taa::Config::default().jitter_count)]
    pub taa_jitter: u32,
}

impl MsaaArgs {
    /// The samples per pixel: `--msaa`, or 4 for `--aa msaa-taa` without it.
    fn samples(&self) -> u32 {
        match (self.aa, self.msaa) {
            (AaMethod::MsaaTaa, 1) => 4,
            (_, n) => n,
        }
    }

    pub fn config(&self) -> Option<resolve::Config> {
        (self.samples() > 1).then_some(resolve::Config {
            samples: self.samples(),
            resolve: self.msaa_resolve,
        })
    }

    pub fn fxaa(&self) -> Option<fxaa::Config> {
        (self.aa == AaMethod::Fxaa).then_some(fxaa::Config {
            preset: self.fxaa_preset,
        })
    }

    pub fn taa(&self) -> Option<taa::Config> {
        matches!(self.aa, AaMethod::Taa | AaMethod::MsaaTaa).then_some(taa::Config {
            clip: self.taa_clip,
            history: self.taa_history,
            neighbourhood: self.taa_neighbourhood,
            jitter_count: self.taa_jitter,
        })
    }

    pub fn fxaa_params(&self) -> fxaa::Params {
        fxaa::Params {
            edge_threshold: self.fxaa_edge_threshold,
            edge_min: self.fxaa_edge_min,
            subpix: self.fxaa_subpix,
        }
    }

    pub fn taa_params(&self) -> taa::Params {
        taa::Params {
            blend: self.taa_blend,
            clip_gamma: self.taa_gamma,
            still_samples: self.taa_still_samples,
            ..taa::Params::default()
        }
    }

    pub fn check(&self) -> Result<(), String> {
        if !(self.taa_blend > 0.0 && self.taa_blend <= 1.0) {
            return Err(format!(
                "--taa-blend {}: the current frame's weight is in (0, 1]",
                self.taa_blend
            ));
        }
        if self.taa_gamma <= 0.0 {
            return Err(format!("--taa-gamma {}: must be positive", self.taa_gamma));
        }
        if self.taa_still_samples < 1.0 {
            return Err(format!(
                "--taa-still-samples {}: at least 1 frame",
                self.taa_still_samples
            ));
        }
        if self.taa_jitter == 0 {
            return Err("--taa-jitter 0: at least one jitter position".into());
        }
        if !(0.0..=1.0).contains(&self.fxaa_subpix) {
            return Err(format!("--fxaa-subpix {}: from 0 to 1", self.fxaa_subpix));
        }
        if !(self.fxaa_edge_threshold > 0.0 && self.fxaa_edge_min >= 0.0) {
            return Err(format!(
                "--fxaa-edge-threshold {} / --fxaa-edge-min {}: positive / not negative",
                self.fxaa_edge_threshold, self.fxaa_edge_min
            ));
        }
        Ok(())
    }
}
