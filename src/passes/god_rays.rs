//! God rays (`--god-rays`): the key light's shafts, by one of two methods.
//!
//! **The march** (`--god-rays march`, the default): single scattering along each view ray
//! through the key light's shadow map (include/single_scattering.glsl): from the eye to the
//! pixel's surface (the sky to the far side of the scene's bounds), `samples` dithered steps,
//! each lit where the map sees it, × σ_s × the sun's illuminance × Henyey–Greenstein (g = 0.76,
//! the reference's phase). At full resolution one pass (`god_rays_march`) adds it to the image;
//! at half, `god_rays_march` writes (radiance, view depth) a texel and `god_rays_upsample`
//! blurs and upsamples it with depth into the image. Needs the key light's map ([`Sources::shadow_map`]).
//!
//! **The radial blur** (`--god-rays radial`), GPU Gems 3 chapter 13 (Mitchell, "Volumetric Light
//! Scattering as a Post-Process"): the shafts as a radial blur of an occlusion image towards the
//! light's screen position.
//!
//! 1. `god_rays_occlusion` (half resolution): the sky 1, the sun's disc 1 + `sun_brightness`,
//!    geometry 0.
//! 2. `god_rays` (half resolution): from each texel `samples` steps towards the sun over
//!    `density` of the way, the occlusion summed with `weight` × `decay`ⁱ, × `exposure` (the
//!    chapter's parameters and its values: density 0.84, weight 5.65, decay 1.0, exposure
//!    0.0034; 64 samples here where it takes 100).
//! 3. `god_rays_composite`: the shafts added to the HDR image as the light's colour × its
//!    intensity / π (the radiance of a white surface it lights) × their value.
//!
//! **Off screen and behind.** The sun's screen position is that of its direction at infinity;
//! it may lie off screen, where the rays still converge on it (the occlusion image's edge
//! repeats beyond the screen, as the chapter's clamped texture reads do: a sun just off screen
//! still lights its shafts; a first version that read nothing there darkened the frame's edge
//! nearest the sun).
//! As the sun turns behind the camera the position runs off to infinity; the shafts are scaled
//! by a fade, smoothstep(0, 0.5, cos of the angle between the view axis and the sun), which is 0
//! before that happens: no pop. The march has its own fade ([`march_fade`]). The key light must
//! be directional (a sun).

use ash::vk;
use glam::{Mat4, Vec3, Vec4};

use crate::error::{Error, Result};
use crate::gpu_types::{spec, GodRaysConstants, GodRaysMarchConstants};
use crate::graph::{TargetDesc, TargetId, TargetSize, TargetTable};
use crate::passes::forward::{HDR_FORMAT, VELOCITY_FORMAT};
use crate::passes::post::{Constants, Input, PostDesc, PostPass, Push, Twin};
use crate::passes::tile::Kernel;
use crate::scene::camera::View;
use crate::scene::{Aabb, LightKind, Scene};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

/// How the shafts are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// GPU Gems 3 ch. 13: a radial blur of the sky and the sun towards the sun, in screen space
    /// (the course's method: it cannot see depth).
    Radial,
    /// Single scattering marched along each view ray through the key light's shadow map.
    March,
}

/// Where the march runs: every pixel, or one texel per 2×2 pixels upsampled with depth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Resolution {
    Full,
    Half,
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    pub method: Method,
    /// Radial: samples towards the sun; march: steps along each view ray.
    pub samples: u32,
    /// The march's resolution (the radial blur always runs at half).
    pub resolution: Resolution,
}

/// The march's default steps along each view ray and its resolution, from `sweep god-rays` on
/// lesson-god-rays at 320×180 (2026-12-21, lavapipe): 16 steps at half resolution is within 1 %
/// of the sweep's lowest normalised RMSE (0.127 against 0.126, 64 steps at half) at about half
/// its GPU time, and below every full-resolution row; 8 steps is 3 % worse (docs/REPORT.md,
/// "God rays on their lesson scene", has the run).
pub const MARCH_STEPS: u32 = 16;
pub const MARCH_RESOLUTION: Resolution = Resolution::Half;

/// The default method (bare `--god-rays`): the march. On both swept scenes (docs/REPORT.md, the
/// god-ray sections) every radial row is more than 6× further from the single-scattering truth
/// in normalised RMSE than every march row, and the march's half-resolution rows cost about what
/// the radial blur's do.
pub const DEFAULT_METHOD: Method = Method::March;

impl Default for Config {
    fn default() -> Config {
        Config::default_for(DEFAULT_METHOD)
    }
}

impl Config {
    /// `method`'s defaults: the radial blur's 64 samples at half resolution; the march's
    /// MARCH_STEPS steps at MARCH_RESOLUTION (the sweep's choice, src/sweep/god_rays.rs).
    pub fn default_for(method: Method) -> Config {
        match method {
            Method::Radial => Config {
                method,
                samples: 64,
                resolution: Resolution::Half,
            },
            Method::March => Config::march(MARCH_STEPS, MARCH_RESOLUTION),
        }
    }

    /// The march at `samples` steps, at `resolution`.
    pub fn march(samples: u32, resolution: Resolution) -> Config {
        Config {
            method: Method::March,
            samples,
            resolution,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    pub density: f32,
    pub weight: f32,
    pub decay: f32,
    pub exposure: f32,
    /// The sun disc's angular radius in the occlusion image, degrees.
    pub sun_radius_deg: f32,
    pub sun_brightness: f32,
    /// The march's scattering coefficient σ_s, per metre (a thin haze: a tenth of the sun's
    /// light scattered over 20 m of forward-looking air, with the phase's forward peak).
    pub scattering: f32,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            density: 0.84,
            weight: 5.65,
            decay: 1.0,
            exposure: 0.0034,
            sun_radius_deg: 2.0,
            sun_brightness: 4.0,
            scattering: 0.002,
        }
    }
}

/// Where the sun is on screen: (uv, fade), uv 0…1 with y down (None behind the camera).
pub fn sun_on_screen(view: &View, to_sun: Vec3) -> (glam::Vec2, f32) {
    let in_view = view.view_from_world.transform_vector3(to_sun);
    let fade = smoothstep(0.0, 0.5, -in_view.z);
    let clip = view.clip_from_world() * to_sun.extend(0.0);
    if clip.w <= 1e-6 {
        return (glam::Vec2::splat(0.5), 0.0);
    }
    let ndc = glam::Vec2::new(clip.x, clip.y) / clip.w;
    (glam::Vec2::new(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5), fade)
}

fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[derive(Clone, Copy, Debug)]
pub struct Targets {
    pub occlusion: TargetId,
    pub shafts: TargetId,
    pub output: TargetId,
}

pub fn declare(table: &mut TargetTable) -> Targets {
    let half = TargetSize::Divided(2);
    Targets {
        occlusion: table.add(TargetDesc::new("god_rays_occlusion", VELOCITY_FORMAT).size(half)),
        shafts: table.add(TargetDesc::new("god_rays", VELOCITY_FORMAT).size(half)),
        output: table.add(TargetDesc::new("god_rays_out", HDR_FORMAT)),
    }
}

/// The key light's direction to the sun and the shafts' colour; an error without a directional
/// key light.
pub fn sun(scene: &Scene) -> Result<(Vec3, Vec3)> {
    match scene.lights.first() {
        Some(l) if l.kind == LightKind::Directional => Ok((
            -l.direction.normalize(),
            l.color * l.intensity / std::f32::consts::PI,
        )),
        _ => Err(Error::InvalidArgument(format!(
            "--god-rays: {}'s key light is not directional (a sun)",
            scene.path.display()
        ))),
    }
}

/// What the god-ray passes read: the colour they add to, the frame's depth and (for the march)
/// the key light's shadow map.
#[derive(Clone, Copy, Debug)]
pub struct Sources {
    pub colour: TargetId,
    pub depth: TargetId,
    /// The key light's map, where it casts one (the march needs it).
    pub shadow_map: Option<TargetId>,
}

pub fn passes(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    (config, upsample_kernel): (Config, Kernel),
    targets: Targets,
    scene: &Scene,
    sources: Sources,
) -> Result<Vec<PostPass>> {
    let descs = match config.method {
        Method::Radial => radial_descs(config, targets, scene, sources)?
            .into_iter()
            .map(|desc| (desc, None))
            .collect(),
        Method::March => march_descs(config, targets, scene, sources, upsample_kernel)?,
    };
    crate::passes::post::make_twinned(device, cache, frame_layout, table, descs)
}

/// GPU Gems 3 ch. 13: the occlusion image, the radial blur towards the sun, the composite.
fn radial_descs(
    config: Config,
    targets: Targets,
    scene: &Scene,
    sources: Sources,
) -> Result<Vec<PostDesc<'static>>> {
    let (to_sun, sun_colour) = sun(scene)?;
    let size = std::mem::size_of::<GodRaysConstants>() as u32;
    Ok(vec![
        PostDesc {
            name: "god_rays_occlusion".into(),
            fragment: &shaders::GOD_RAYS_OCCLUSION_FRAG,
            specialization: Specialization::new(),
            inputs: vec![Input::texels(sources.depth)],
            output: targets.occlusion,
            output_mip: None,
            push_bytes: size,
            constants: sun_constants(to_sun, sun_colour),
        },
        PostDesc {
            name: "god_rays".into(),
            fragment: &shaders::GOD_RAYS_FRAG,
            specialization: Specialization::new().with(spec::GOD_RAYS_SPEC_SAMPLES, config.samples),
            inputs: vec![Input::filtered(targets.occlusion)],
            output: targets.shafts,
            output_mip: None,
            push_bytes: size,
            constants: sun_constants(to_sun, sun_colour),
        },
        PostDesc {
            name: "god_rays_composite".into(),
            fragment: &shaders::GOD_RAYS_COMPOSITE_FRAG,
            specialization: Specialization::new(),
            inputs: vec![
                Input::texels(sources.colour),
                Input::filtered(targets.shafts),
            ],
            output: targets.output,
            output_mip: None,
            push_bytes: size,
            constants: sun_constants(to_sun, sun_colour),
        },
    ])
}

/// Single scattering through the key light's shadow map: at full resolution one pass that adds
/// the shafts to the colour; at half resolution the march into `god_rays` (radiance, view depth)
/// and the depth-aware blur and upsample (`god_rays_upsample`) that adds it.
fn march_descs(
    config: Config,
    targets: Targets,
    scene: &Scene,
    sources: Sources,
    upsample_kernel: Kernel,
) -> Result<Vec<(PostDesc<'static>, Option<Twin<'static>>)>> {
    let (to_sun, sun_colour) = sun(scene)?;
    let shadow_map = sources.shadow_map.ok_or_else(|| {
        Error::InvalidArgument(format!(
            "--god-rays march: {}'s key light casts no shadow map (are --shadows off?): the \
             march reads it to know which air the sun lights",
            scene.path.display()
        ))
    })?;
    let size = std::mem::size_of::<GodRaysMarchConstants>() as u32;
    let bounds = scene.bounds;
    let half = config.resolution == Resolution::Half;
    let march = PostDesc {
        name: "god_rays_march".into(),
        fragment: match half {
            true => &shaders::GOD_RAYS_MARCH_HALF_FRAG,
            false => &shaders::GOD_RAYS_MARCH_FRAG,
        },
        specialization: Specialization::new().with(spec::GOD_RAYS_SPEC_SAMPLES, config.samples),
        inputs: match half {
            true => vec![Input::texels(sources.depth), Input::texels(shadow_map)],
            false => vec![
                Input::texels(sources.depth),
                Input::texels(shadow_map),
                Input::texels(sources.colour),
            ],
        },
        output: if half { targets.shafts } else { targets.output },
        output_mip: None,
        push_bytes: size,
        constants: march_constants(to_sun, sun_colour, bounds),
    };
    if !half {
        return Ok(vec![(march, None)]);
    }
    let composite = PostDesc {
        name: "god_rays_upsample".into(),
        fragment: &shaders::GOD_RAYS_UPSAMPLE_FRAG,
        specialization: Specialization::new(),
        inputs: vec![
            Input::texels(sources.colour),
            Input::texels(targets.shafts),
            Input::texels(sources.depth),
        ],
        output: targets.output,
        output_mip: None,
        push_bytes: size,
        constants: march_constants(to_sun, sun_colour, bounds),
    };
    // The upsample has a compute twin (a window of half-resolution texels slid down columns).
    let twin = (upsample_kernel, &shaders::GOD_RAYS_UPSAMPLE_COMP);
    Ok(vec![(march, None), (composite, Some(twin))])
}

/// The march's fade: 1 with the sun less than about 104° from the view axis, falling to 0 at
/// 120° (cos −0.25 … −0.5). Only backscattering is lost: with g = 0.76 the phase 90° or more from
/// the sun is under 1/160 of its forward peak, and it leaves a sun behind the camera adding
/// nothing, to the bit (the radial blur's fade, which must end before the sun's screen position
/// runs off to infinity, starts at 60°).
pub fn march_fade(view: &View, to_sun: Vec3) -> f32 {
    let cos = -view.view_from_world.transform_vector3(to_sun).normalize().z;
    smoothstep(-0.5, -0.25, cos)
}

/// Where the sky's view rays end: the far side of the scene's bounds from the eye (metres), as
/// the reference's rays do.
pub fn march_far(view: &View, bounds: &Aabb) -> f32 {
    bounds
        .corners()
        .iter()
        .map(|c| (*c - view.position).length())
        .fold(0.0f32, f32::max)
}

/// The march's push constants: the key light's map (its orthographic caster, first of the
/// frame's: the key light's when it casts), the sun, the sky's far end, σ_s and the fade.
fn march_constants(to_sun: Vec3, sun_colour: Vec3, bounds: Aabb) -> Constants {
    Box::new(move |inputs: &crate::passes::FrameInputs| {
        let p = &inputs.params.god_rays;
        let fade = march_fade(inputs.view, to_sun);
        let key = inputs
            .casters
            .first()
            .filter(|c| !c.perspective && c.cube.is_none());
        let shadow_from_world = key.map_or(Mat4::IDENTITY, |c| c.light_clip_from_world);
        Push::of(&GodRaysMarchConstants {
            shadow_from_world: shadow_from_world.to_cols_array_2d(),
            to_sun: to_sun.extend(0.0).to_array(),
            color: Vec4::from((sun_colour, 0.0)).to_array(),
            far: march_far(inputs.view, &bounds),
            scattering: p.scattering,
            fade,
            has_map: u32::from(key.is_some()),
        })
    })
}

/// The push constants of the three passes: the sun's direction (towards it, world space) and
/// the shafts' colour, with this frame's view and parameters.
fn sun_constants(to_sun: Vec3, sun_colour: Vec3) -> Constants {
    Box::new(move |inputs: &crate::passes::FrameInputs| {
        let p = &inputs.params.god_rays;
        let (uv, fade) = sun_on_screen(inputs.view, to_sun);
        let sun_view = inputs
            .view
            .view_from_world
            .transform_vector3(to_sun)
            .normalize();
        Push::of(&GodRaysConstants {
            sun_view: sun_view
                .extend(p.sun_radius_deg.to_radians().cos())
                .to_array(),
            color: Vec4::from((sun_colour, 0.0)).to_array(),
            light_uv: uv.to_array(),
            density: p.density,
            weight: p.weight,
            decay: p.decay,
            exposure: p.exposure,
            fade,
            sun_brightness: p.sun_brightness,
        })
    })
}
