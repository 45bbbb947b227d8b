//! The flags of the frame, one `#[derive(Args)]` per effect, shared by `render`, `bench`, `graph`
//! and (the ones that apply) `view`. Each turns into its pass's configuration or per-frame
//! parameters; numeric flags reject NaN and ±Inf.

use std::path::PathBuf;

use clap::Args;

use avance::color::tonemap::Operator;
use avance::frame::{Config, FrameParams, Toon};
use avance::passes::bloom;
use avance::passes::dof;
use avance::passes::exposure;
use avance::passes::fisheye;
use avance::passes::fxaa;
use avance::passes::god_rays;
use avance::passes::motion_blur;
use avance::passes::outline;
use avance::passes::resolve::{self, MsaaResolve};
use avance::passes::shadow::{self, DepthBias, ShadowFilter};
use avance::passes::ssao;
use avance::passes::taa;
use avance::passes::tonemap::{self, DisplayEncoding, DEFAULT_EXPOSURE_EV};
use avance::passes::vignette;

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

/// Two finite numbers, A,B.
pub fn finite_pair(text: &str) -> Result<(f32, f32), String> {
    match text.split_once(',') {
        Some((a, b)) => Ok((finite_f32(a)?, finite_f32(b)?)),
        None => Err(format!("'{text}' is not A,B")),
    }
}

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
    /// The largest circle of confusion, pixels of radius (1 to 16: the near field's tile).
    #[arg(long, default_value_t = dof::Config::default().max_radius, value_parser = finite_f32)]
    pub dof_max_radius: f32,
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
    /// The key light's shafts as a radial blur of the sky and the sun towards the sun.
    #[arg(long)]
    pub god_rays: bool,
    /// Samples along each ray (1 to 256).
    #[arg(long, default_value_t = god_rays::Config::default().samples)]
    pub god_rays_samples: u32,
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
        self.god_rays.then_some(god_rays::Config {
            samples: self.god_rays_samples,
        })
    }

    pub fn params(&self) -> god_rays::Params {
        god_rays::Params {
            density: self.god_rays_density,
            weight: self.god_rays_weight,
            decay: self.god_rays_decay,
            exposure: self.god_rays_exposure,
            sun_radius_deg: self.god_rays_sun_radius,
            ..god_rays::Params::default()
        }
    }

    pub fn check(&self) -> Result<(), String> {
        if !(1..=256).contains(&self.god_rays_samples) {
            return Err(format!(
                "--god-rays-samples {}: from 1 to 256",
                self.god_rays_samples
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

/// `--ssao`: off, or the estimator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SsaoArg {
    Off,
    Crysis,
    Hemisphere,
    Horizon,
}

/// Screen-space ambient occlusion (README "SSAO"): it multiplies the ambient term only.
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
