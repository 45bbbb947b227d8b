//! God rays (`--god-rays`), GPU Gems 3 chapter 13 (Mitchell, "Volumetric Light Scattering as a
//! Post-Process"): the key light's shafts as a radial blur of an occlusion image towards the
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
//! before that happens: no pop. The key light must be directional (a sun).

use ash::vk;
use glam::{Vec3, Vec4};

use crate::error::{Error, Result};
use crate::gpu_types::{spec, GodRaysConstants};
use crate::graph::{TargetDesc, TargetId, TargetSize, TargetTable};
use crate::passes::forward::{HDR_FORMAT, VELOCITY_FORMAT};
use crate::passes::post::{Constants, Input, PostDesc, PostPass, Push};
use crate::scene::camera::View;
use crate::scene::{LightKind, Scene};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    pub samples: u32,
}

impl Default for Config {
    fn default() -> Config {
        Config { samples: 64 }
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

#[allow(clippy::too_many_arguments)]
pub fn passes(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    config: Config,
    targets: Targets,
    scene: &Scene,
    colour: TargetId,
    depth: TargetId,
) -> Result<Vec<PostPass>> {
    let (to_sun, sun_colour) = sun(scene)?;
    let size = std::mem::size_of::<GodRaysConstants>() as u32;
    let descs = vec![
        PostDesc {
            name: "god_rays_occlusion".into(),
            fragment: &shaders::GOD_RAYS_OCCLUSION_FRAG,
            specialization: Specialization::new(),
            inputs: vec![Input::texels(depth)],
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
            inputs: vec![Input::texels(colour), Input::filtered(targets.shafts)],
            output: targets.output,
            output_mip: None,
            push_bytes: size,
            constants: sun_constants(to_sun, sun_colour),
        },
    ];
    crate::passes::post::make_all(device, cache, frame_layout, table, descs)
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
