//! The SSAO flags: estimator, samples, noise, blur, resolution.

use clap::Args;

use avance::passes::ssao;

use super::parse::{finite_f32, Switch};

/// `--ssao`: off, or the estimator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SsaoArg {
    Off,
    Crysis,
    Hemisphere,
    Horizon,
}

/// Screen-space ambient occlusion (docs/effects/ssao.md): it multiplies the ambient term only.
#[derive(Args, Clone, Debug)]
pub struct SsaoArgs {
    /// Ambient occlusion of the ambient term: 'off', 'crysis' (sphere kernel, depth only),
    /// 'hemisphere' (normal-oriented kernel, range check) or 'horizon' (GTAO-like); a bare
    /// --ssao is horizon.
    #[arg(long, value_enum, default_value_t = SsaoArg::Off, num_args = 0..=1,
          default_missing_value = "horizon")]
    pub ssao: SsaoArg,
    /// Depth taps per pixel (horizon: slices × 2 sides × up to 4 steps).
    #[arg(long, default_value_t = ssao::DEFAULT_SAMPLES)]
    pub ssao_samples: u32,
    /// The 4×4 rotation noise that turns banding into noise.
    #[arg(long, value_enum, default_value_t = Switch::On)]
    pub ssao_noise: Switch,
    /// The blur after the estimator: none, box (4×4 mean) or bilateral (depth- and
    /// normal-aware).
    #[arg(long, value_enum, default_value_t = ssao::Blur::Bilateral)]
    pub ssao_blur: ssao::Blur,
    /// Occlusion radius, world units: occluders farther than this do not count.
    #[arg(long, default_value_t = ssao::DEFAULT_RADIUS, value_parser = finite_f32,
          allow_negative_numbers = true)]
    pub ssao_radius: f32,
    /// The estimator's resolution: half (upsampled by depth in the forward pass), or full.
    #[arg(long, value_enum, default_value_t = ssao::Resolution::Half)]
    pub ssao_resolution: ssao::Resolution,
    /// Crysis and hemisphere: how far behind the stored surface a sample must be to count as
    /// occluded, world units.
    #[arg(long, default_value_t = ssao::DEFAULT_BIAS, value_parser = finite_f32,
          allow_negative_numbers = true)]
    pub ssao_bias: f32,
}

impl SsaoArgs {
    pub fn config(&self) -> Option<ssao::Config> {
        let method = match self.ssao {
            SsaoArg::Off => return None,
            SsaoArg::Crysis => ssao::Method::Crysis,
            SsaoArg::Hemisphere => ssao::Method::Hemisphere,
            SsaoArg::Horizon => ssao::Method::Horizon,
        };
        Some(ssao::Config {
            method,
            samples: self.ssao_samples,
            noise: self.ssao_noise == Switch::On,
            blur: self.ssao_blur,
            resolution: self.ssao_resolution,
        })
    }

    pub fn params(&self) -> ssao::Params {
        ssao::Params {
            radius: self.ssao_radius,
            bias: self.ssao_bias,
        }
    }

    pub fn check(&self) -> Result<(), String> {
        if self.ssao_radius <= 0.0 {
            return Err(format!(
                "--ssao-radius {}: the occlusion radius must be positive (world units)",
                self.ssao_radius
            ));
        }
        if self.ssao_bias < 0.0 {
            return Err(format!(
                "--ssao-bias {}: the depth bias cannot be negative",
                self.ssao_bias
            ));
        }
        if self.ssao_samples == 0 || self.ssao_samples > ssao::MAX_SAMPLES {
            return Err(format!(
                "--ssao-samples {}: from 1 to {} depth taps per pixel",
                self.ssao_samples,
                ssao::MAX_SAMPLES
            ));
        }
        Ok(())
    }
}
