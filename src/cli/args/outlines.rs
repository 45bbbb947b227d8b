//! The outlines' flags: inverted hull, Sobel, glow.

use clap::Args;

use avance::passes::outline;

use super::parse::{finite_f32, finite_vec3};

/// Outlines: the inverted hull (with its glow) and Sobel lines on depth and normals.
#[derive(Args, Clone, Debug)]
pub struct OutlineArgs {
    /// Which outlines: the inverted hull, Sobel lines on depth and normals, or both.
    #[arg(long, value_enum, default_value_t = outline::Mode::Off)]
    pub outline: outline::Mode,
    /// The hull's width in pixels, the same at any distance.
    #[arg(long, default_value_t = outline::Params::default().width, allow_negative_numbers = true, value_parser = finite_f32)]
    pub outline_width: f32,
    /// The hull's width in world units instead (thinner with distance).
    #[arg(long, value_parser = finite_f32)]
    pub outline_width_world: Option<f32>,
    /// The lines' colour, linear radiance R,G,B (black stays black through any tone curve).
    #[arg(long, value_parser = finite_vec3, default_value = "0,0,0")]
    pub outline_color: glam::Vec3,
    /// Blur the hull's mask by RADIUS pixels and add it around the outline as light.
    #[arg(long)]
    pub outline_glow: Option<u32>,
    /// The glow's radiance R,G,B at full strength.
    #[arg(long, value_parser = finite_vec3, default_value = "2,2,2")]
    pub outline_glow_color: glam::Vec3,
    /// The normals the hull is pushed along: smoothed (closed at hard edges) or the file's.
    #[arg(long, value_enum, default_value_t = outline::HullNormals::Smooth)]
    pub outline_normals: outline::HullNormals,
    /// Sobel: a depth step of this fraction of the pixel's depth is a line.
    #[arg(long, default_value_t = outline::Params::default().depth_threshold, value_parser = finite_f32)]
    pub outline_depth_threshold: f32,
    /// Sobel: a normal change |Δn| above this is a line (0.4 ≈ 23°).
    #[arg(long, default_value_t = outline::Params::default().normal_threshold, value_parser = finite_f32)]
    pub outline_normal_threshold: f32,
}

impl OutlineArgs {
    pub fn config(&self) -> Option<outline::Config> {
        let (hull, sobel) = match self.outline {
            outline::Mode::Off => return None,
            outline::Mode::Hull => (true, false),
            outline::Mode::Sobel => (false, true),
            outline::Mode::Both => (true, true),
        };
        Some(outline::Config {
            hull,
            sobel,
            glow: self.outline_glow.filter(|&r| r > 0),
            pixels: self.outline_width_world.is_none(),
            normals: self.outline_normals,
        })
    }

    pub fn params(&self) -> outline::Params {
        outline::Params {
            width: self.outline_width_world.unwrap_or(self.outline_width),
            color: self.outline_color.to_array(),
            glow_color: self.outline_glow_color.to_array(),
            depth_threshold: self.outline_depth_threshold,
            normal_threshold: self.outline_normal_threshold,
        }
    }

    pub fn check(&self) -> Result<(), String> {
        let width = self.outline_width_world.unwrap_or(self.outline_width);
        if width < 0.0 {
            return Err(format!("--outline-width {width}: cannot be negative"));
        }
        if self.outline_glow.is_some()
            && !matches!(self.outline, outline::Mode::Hull | outline::Mode::Both)
        {
            return Err(
                "--outline-glow blurs the hull's mask: it needs --outline hull or both".into(),
            );
        }
        if self.outline_glow.is_some_and(|r| r > 64) {
            return Err("--outline-glow: at most 64 pixels".into());
        }
        if self.outline_depth_threshold <= 0.0 || self.outline_normal_threshold <= 0.0 {
            return Err(
                "--outline-depth-threshold and --outline-normal-threshold must be positive".into(),
            );
        }
        Ok(())
    }
}
