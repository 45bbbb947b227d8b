//! The lens and motion flags: depth of field, god rays, motion blur.

use clap::Args;

use avance::passes::dof;
use avance::passes::god_rays;
use avance::passes::motion_blur;

use super::parse::{finite_f32, finite_vec3};

/// `--dof F_MM,F_NUMBER,FOCUS_M`.
pub fn parse_lens(text: &str) -> Result<dof::Params, String> {
    let v = finite_vec3(text).map_err(|_| {
        format!(
            "{text:?}: expected F_MM,F_NUMBER,FOCUS_M (focal length in mm, f-number, focus in m)"
        )
    })?;
    let p = dof::Params {
        focal_mm: v.x,
        f_number: v.y,
        focus_m: v.z,
    };
    p.check().map_err(|e| e.to_string())?;
    Ok(p)
}

/// Depth of field through a thin lens.
#[derive(Args, Clone, Debug)]
pub struct DofArgs {
    /// A thin lens: focal length (mm, on a 24 mm-high sensor; the field of view is unchanged),
    /// f-number and focus distance (m).
    #[arg(long, value_parser = parse_lens)]
    pub dof: Option<dof::Params>,
    /// Taps of the disc gather (1 to 256).
    #[arg(long, default_value_t = dof::Config::default().samples)]
    pub dof_samples: u32,
    /// The largest circle of confusion, pixels of radius (1 to 64; above 16 the near field's
    /// tiles grow with it). Default: 16 px up to 180 lines, the same share of the height above
    /// in 8-px steps (32 px at 360, 64 at 720).
    #[arg(long, value_parser = finite_f32)]
    pub dof_max_radius: Option<f32>,
    /// Where the gather runs: full resolution, or half and composited with the sharp frame.
    #[arg(long, value_enum, default_value_t = dof::Config::default().resolution)]
    pub dof_resolution: dof::Resolution,
}

impl DofArgs {
    pub fn config(&self) -> Option<dof::Config> {
        self.dof.map(|_| dof::Config {
            samples: self.dof_samples,
            max_radius: self.dof_max_radius,
            resolution: self.dof_resolution,
        })
    }

    pub fn params(&self) -> dof::Params {
        self.dof.unwrap_or_default()
    }
}

/// God rays: the key light's shafts (GPU Gems 3 ch. 13).
#[derive(Args, Clone, Debug)]
pub struct GodRaysArgs {
    /// The key light's shafts: `radial`, the course's screen-space blur towards the sun (GPU
    /// Gems 3 ch. 13), or `march`, single scattering marched through the key light's shadow
    /// map; bare `--god-rays` is the march (the sweep's choice: docs/effects/god-rays.md).
    #[arg(long, value_enum, num_args = 0..=1, require_equals = false,
          default_missing_value = "march")]
    pub god_rays: Option<god_rays::Method>,
    /// Samples along each ray: towards the sun (radial) or along the view ray (march); 1 to 256.
    #[arg(long)]
    pub god_rays_samples: Option<u32>,
    /// Where the march runs: every pixel, or a texel per 2×2 pixels upsampled with depth.
    #[arg(long, value_enum)]
    pub god_rays_resolution: Option<god_rays::Resolution>,
    /// The march's scattering coefficient, per metre.
    #[arg(long, default_value_t = god_rays::Params::default().scattering, value_parser = finite_f32)]
    pub god_rays_scattering: f32,
    /// The march's reach, a fraction of the way from the pixel to the sun.
    #[arg(long, default_value_t = god_rays::Params::default().density, value_parser = finite_f32)]
    pub god_rays_density: f32,
    #[arg(long, default_value_t = god_rays::Params::default().weight, value_parser = finite_f32)]
    pub god_rays_weight: f32,
    /// Each sample's weight falls by this factor per step.
    #[arg(long, default_value_t = god_rays::Params::default().decay, value_parser = finite_f32)]
    pub god_rays_decay: f32,
    #[arg(long, default_value_t = god_rays::Params::default().exposure, value_parser = finite_f32)]
    pub god_rays_exposure: f32,
    /// The sun disc's angular radius in the occlusion image, degrees.
    #[arg(long, default_value_t = god_rays::Params::default().sun_radius_deg, value_parser = finite_f32)]
    pub god_rays_sun_radius: f32,
}

impl GodRaysArgs {
    pub fn config(&self) -> Option<god_rays::Config> {
        let method = self.god_rays?;
        let defaults = god_rays::Config::default_for(method);
        Some(god_rays::Config {
            method,
            samples: self.god_rays_samples.unwrap_or(defaults.samples),
            resolution: self.god_rays_resolution.unwrap_or(defaults.resolution),
        })
    }

    pub fn params(&self) -> god_rays::Params {
        god_rays::Params {
            density: self.god_rays_density,
            weight: self.god_rays_weight,
            decay: self.god_rays_decay,
            exposure: self.god_rays_exposure,
            sun_radius_deg: self.god_rays_sun_radius,
            scattering: self.god_rays_scattering,
            ..god_rays::Params::default()
        }
    }

    pub fn check(&self) -> Result<(), String> {
        if let Some(samples) = self.god_rays_samples.filter(|s| !(1..=256).contains(s)) {
            return Err(format!("--god-rays-samples {samples}: from 1 to 256"));
        }
        if !(self.god_rays_scattering >= 0.0) {
            return Err(format!(
                "--god-rays-scattering {}: a coefficient per metre, not negative",
                self.god_rays_scattering
            ));
        }
        if !(self.god_rays_density > 0.0 && self.god_rays_decay > 0.0 && self.god_rays_decay <= 1.0)
        {
            return Err(
                "--god-rays-density must be positive and --god-rays-decay in (0, 1]".into(),
            );
        }
        if !(self.god_rays_sun_radius > 0.0 && self.god_rays_sun_radius < 90.0) {
            return Err(format!(
                "--god-rays-sun-radius {}: degrees in (0, 90)",
                self.god_rays_sun_radius
            ));
        }
        Ok(())
    }
}

/// Motion blur from the velocity target.
#[derive(Args, Clone, Debug)]
pub struct MotionBlurArgs {
    /// Motion blur with this shutter, a fraction of the frame interval (0.5: a 180° shutter).
    #[arg(long, value_parser = finite_f32)]
    pub motion_blur: Option<f32>,
    /// Taps along the dominant motion (1 to 64).
    #[arg(long, default_value_t = motion_blur::Config::default().samples)]
    pub motion_blur_samples: u32,
    /// Tile edge, pixels: also the longest blur radius (1 to 64).
    #[arg(long, default_value_t = motion_blur::Config::default().tile)]
    pub motion_blur_tile: u32,
}

impl MotionBlurArgs {
    pub fn config(&self) -> Option<motion_blur::Config> {
        self.motion_blur.map(|_| motion_blur::Config {
            samples: self.motion_blur_samples,
            tile: self.motion_blur_tile,
        })
    }

    pub fn params(&self) -> motion_blur::Params {
        motion_blur::Params {
            shutter: self
                .motion_blur
                .unwrap_or(motion_blur::Params::default().shutter),
            ..motion_blur::Params::default()
        }
    }

    pub fn check(&self) -> Result<(), String> {
        if let Some(s) = self.motion_blur {
            if !(s > 0.0 && s <= 1.0) {
                return Err(format!(
                    "--motion-blur {s}: the shutter is a fraction of the frame interval, in (0, 1]"
                ));
            }
        }
        if !(1..=64).contains(&self.motion_blur_samples) {
            return Err(format!(
                "--motion-blur-samples {}: from 1 to 64",
                self.motion_blur_samples
            ));
        }
        if !(1..=64).contains(&self.motion_blur_tile) {
            return Err(format!(
                "--motion-blur-tile {}: from 1 to 64 pixels",
                self.motion_blur_tile
            ));
        }
        Ok(())
    }
}
