//! The HDR chain's flags: exposure, bloom, vignetting and fisheye, the display's encoding and tone curve.

use clap::Args;

use avance::color::tonemap::Operator;
use avance::passes::bloom;
use avance::passes::exposure;
use avance::passes::fisheye;
use avance::passes::tonemap::{self, DisplayEncoding, DEFAULT_EXPOSURE_EV};
use avance::passes::vignette;

use super::parse::{finite_f32, finite_pair};

/// `--exposure`: metered (`auto`) or fixed, in stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExposureArg {
    Auto,
    Fixed(f32),
}

impl std::fmt::Display for ExposureArg {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            ExposureArg::Auto => f.write_str("auto"),
            ExposureArg::Fixed(ev) => write!(f, "{ev}"),
        }
    }
}

fn parse_exposure(text: &str) -> Result<ExposureArg, String> {
    match text {
        "auto" => Ok(ExposureArg::Auto),
        _ => finite_f32(text)
            .map(ExposureArg::Fixed)
            .map_err(|e| format!("{e}: expected 'auto' or stops")),
    }
}

#[derive(Args, Clone, Debug)]
pub struct ExposureArgs {
    /// Exposure: 'auto' (metered from a log-luminance histogram, adapted over frames) or stops
    /// (EV): HDR values are multiplied by 2^EV before the tone curve.
    #[arg(long, default_value_t = ExposureArg::Fixed(DEFAULT_EXPOSURE_EV), allow_negative_numbers = true, value_parser = parse_exposure)]
    pub exposure: ExposureArg,
    /// Stops added to the metered exposure (auto).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = finite_f32)]
    pub exposure_compensation: f32,
    /// MIN,MAX: the metered exposure's clamp, stops (auto).
    #[arg(long, value_parser = finite_pair, allow_hyphen_values = true, default_value = "-12,12")]
    pub exposure_range: (f32, f32),
    /// UP,DOWN: adaptation time constants in seconds, towards a brighter scene (UP: the eye
    /// adapting up to light, fast) and towards a darker one (DOWN: slower). 0 adapts at once.
    #[arg(long, value_parser = finite_pair, default_value = "0.5,2")]
    pub adapt_speed: (f32, f32),
}

impl ExposureArgs {
    pub fn config(&self) -> Option<exposure::Config> {
        (self.exposure == ExposureArg::Auto).then(exposure::Config::default)
    }

    pub fn params(&self) -> exposure::Params {
        exposure::Params {
            compensation: self.exposure_compensation,
            range: self.exposure_range,
            adapt: self.adapt_speed,
            ..exposure::Params::default()
        }
    }

    /// The fixed exposure (auto: the tonemap reads the exposure buffer instead).
    pub fn fixed_ev(&self) -> f32 {
        match self.exposure {
            ExposureArg::Fixed(ev) => ev,
            ExposureArg::Auto => DEFAULT_EXPOSURE_EV,
        }
    }

    pub fn check(&self) -> Result<(), String> {
        let (min, max) = self.exposure_range;
        if min > max {
            return Err(format!("--exposure-range {min},{max}: MIN is above MAX"));
        }
        if self.adapt_speed.0 < 0.0 || self.adapt_speed.1 < 0.0 {
            return Err("--adapt-speed: time constants cannot be negative".into());
        }
        Ok(())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BloomArg {
    Off,
    Course,
    Mip,
}

#[derive(Args, Clone, Debug)]
pub struct BloomArgs {
    /// Bloom: 'mip' (Karis-averaged mip chain, energy-conserving), 'course' (bright pass,
    /// Gaussian at half resolution, added) or 'off'.
    #[arg(long, value_enum, default_value_t = BloomArg::Mip)]
    pub bloom: BloomArg,
    /// Share of the image the mip bloom spreads (default 0.05), or the course's additive
    /// weight (default 0.5).
    #[arg(long, value_parser = finite_f32)]
    pub bloom_intensity: Option<f32>,
    /// The course's bright pass: brightness threshold (linear HDR) and soft knee.
    #[arg(long, default_value_t = bloom::DEFAULT_THRESHOLD, value_parser = finite_f32)]
    pub bloom_threshold: f32,
    #[arg(long, default_value_t = bloom::DEFAULT_KNEE, value_parser = finite_f32)]
    pub bloom_knee: f32,
    /// The course's Gaussian σ, in full-resolution pixels.
    #[arg(long, default_value_t = bloom::DEFAULT_SIGMA, value_parser = finite_f32)]
    pub bloom_sigma: f32,
    /// Levels of the mip chain.
    #[arg(long, default_value_t = bloom::DEFAULT_LEVELS)]
    pub bloom_levels: u32,
}

impl BloomArgs {
    pub fn check(&self) -> Result<(), String> {
        let intensity = self.params().intensity;
        match self.bloom {
            BloomArg::Mip if !(0.0..=1.0).contains(&intensity) => {
                return Err(format!(
                    "--bloom-intensity {intensity}: the mip bloom mixes, from 0 (none) to 1 (all bloom)"
                ))
            }
            BloomArg::Course if intensity < 0.0 => {
                return Err(format!("--bloom-intensity {intensity}: the course's bloom adds; it cannot be negative"))
            }
            _ => {}
        }
        if !(0.0..=bloom::MAX_SIGMA).contains(&self.bloom_sigma) {
            return Err(format!(
                "--bloom-sigma {}: σ is 0..={} pixels (wider than a frame blurs nothing more)",
                self.bloom_sigma,
                bloom::MAX_SIGMA
            ));
        }
        if self.bloom_knee < 0.0 {
            return Err(format!(
                "--bloom-knee {}: the knee cannot be negative",
                self.bloom_knee
            ));
        }
        Ok(())
    }

    pub fn config(&self) -> Option<bloom::Config> {
        let method = match self.bloom {
            BloomArg::Off => return None,
            BloomArg::Course => bloom::Method::Course,
            BloomArg::Mip => bloom::Method::Mip,
        };
        Some(bloom::Config {
            method,
            levels: self.bloom_levels,
        })
    }

    pub fn params(&self) -> bloom::Params {
        let method = self.config().map_or(bloom::Method::Mip, |c| c.method);
        let defaults = bloom::Params::default_for(method);
        bloom::Params {
            intensity: self.bloom_intensity.unwrap_or(defaults.intensity),
            threshold: self.bloom_threshold,
            knee: self.bloom_knee.max(0.0),
            sigma: self.bloom_sigma.max(0.0),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum VignetteArg {
    Off,
    Natural,
    Artistic,
}

#[derive(Args, Clone, Debug)]
pub struct LensArgs {
    /// Vignetting: 'natural' (cos⁴ of the off-axis angle), 'artistic' (radial falloff) or 'off'.
    #[arg(long, value_enum, default_value_t = VignetteArg::Off)]
    pub vignette: VignetteArg,
    /// The artistic falloff: darkening at the edge midpoints, exponent, 1 circular / 0 the
    /// frame's ellipse.
    #[arg(long, default_value_t = vignette::Params::default().intensity, value_parser = finite_f32)]
    pub vignette_intensity: f32,
    #[arg(long, default_value_t = vignette::Params::default().smoothness, value_parser = finite_f32)]
    pub vignette_smoothness: f32,
    #[arg(long, default_value_t = vignette::Params::default().roundness, value_parser = finite_f32)]
    pub vignette_roundness: f32,
    /// Fisheye MODEL,FOV_DEGREES: equidistant, equisolid, stereographic or orthographic, FOV the
    /// horizontal field across the image's width.
    #[arg(long, value_parser = parse_fisheye)]
    pub fisheye: Option<FisheyeArg>,
}

#[derive(Clone, Copy, Debug)]
pub struct FisheyeArg(pub fisheye::Config);

fn parse_fisheye(text: &str) -> Result<FisheyeArg, String> {
    let (model, fov) = text
        .split_once(',')
        .ok_or_else(|| format!("'{text}' is not MODEL,FOV_DEGREES"))?;
    let model = fisheye::parse_model(model).ok_or_else(|| {
        format!("'{model}': the models are equidistant, equisolid, stereographic, orthographic")
    })?;
    let fov_degrees = finite_f32(fov)?;
    if !(fov_degrees > 0.0 && fov_degrees <= 360.0) {
        return Err(format!("{fov_degrees}°: the field must be in (0, 360]"));
    }
    Ok(FisheyeArg(fisheye::Config { model, fov_degrees }))
}

impl LensArgs {
    pub fn vignette(&self) -> Option<vignette::Mode> {
        match self.vignette {
            VignetteArg::Off => None,
            VignetteArg::Natural => Some(vignette::Mode::Natural),
            VignetteArg::Artistic => Some(vignette::Mode::Artistic),
        }
    }

    pub fn params(&self) -> vignette::Params {
        vignette::Params {
            intensity: self.vignette_intensity,
            smoothness: self.vignette_smoothness.max(0.0),
            roundness: self.vignette_roundness.clamp(0.0, 1.0),
        }
    }
}

#[derive(Args, Clone, Debug)]
pub struct DisplayArgs {
    #[arg(long, value_enum, default_value_t = Operator::Hable)]
    pub tonemap: Operator,
    /// Where the sRGB encoding happens: in the shader (UNORM target) or in hardware (_SRGB target).
    #[arg(long, value_enum, default_value_t = DisplayEncoding::Shader)]
    pub encoding: DisplayEncoding,
}

impl DisplayArgs {
    pub fn params(&self, exposure_ev: f32) -> tonemap::Params {
        tonemap::Params {
            operator: self.tonemap,
            exposure_ev,
            ..tonemap::Params::default()
        }
    }
}
