//! Fisheye (`fisheye.frag.glsl`): a post warp of a wider pinhole frame into one of four fisheye
//! mappings (equidistant, equisolid, stereographic, orthographic), `--fisheye MODEL,FOV_DEGREES`
//! with FOV the horizontal field across the output's width.
//!
//! The frame renders the field the warp needs: the renderer widens the camera's projection to
//! the smallest pinhole frame that holds every output direction up to 80° off axis
//! ([`crate::reference::fisheye::MAX_SOURCE_HALF_ANGLE`]). Above that, and at 90° and beyond
//! (fields over 180°: directions behind the camera), one pinhole frame cannot supply the
//! direction and those pixels are black; [`Fisheye::coverage`] says how much of the output is
//! covered. The source has the output's size, so its centre is sampled more coarsely than a
//! pinhole render of the same size (the wide frame spreads its pixels towards the edges).

use ash::vk;

use crate::error::{Error, Result};
use crate::gpu_types::{
    spec, FisheyeConstants, FISHEYE_EQUIDISTANT, FISHEYE_EQUISOLID, FISHEYE_ORTHOGRAPHIC,
    FISHEYE_STEREOGRAPHIC,
};
use crate::graph::{TargetId, TargetTable};
use crate::passes::post::{Input, PostDesc, PostPass, Push};
pub use crate::reference::fisheye::{Fisheye, Model};
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

/// Creation time: the mapping and its horizontal field (degrees).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    #[serde(serialize_with = "model_name")]
    pub model: Model,
    pub fov_degrees: f32,
}

fn model_name<S: serde::Serializer>(model: &Model, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(match model {
        Model::Equidistant => "equidistant",
        Model::Equisolid => "equisolid",
        Model::Stereographic => "stereographic",
        Model::Orthographic => "orthographic",
    })
}

impl Config {
    pub fn fisheye(&self) -> Fisheye {
        Fisheye {
            model: self.model,
            fov: f64::from(self.fov_degrees).to_radians(),
        }
    }

    /// The pinhole source's vertical field for a `width`×`height` output, radians.
    pub fn source_yfov(&self, width: u32, height: u32) -> f32 {
        let tan_x = self.fisheye().source_tan_x(width as usize, height as usize);
        (2.0 * (tan_x * f64::from(height) / f64::from(width)).atan()) as f32
    }
}

pub fn parse_model(text: &str) -> Option<Model> {
    match text {
        "equidistant" => Some(Model::Equidistant),
        "equisolid" => Some(Model::Equisolid),
        "stereographic" => Some(Model::Stereographic),
        "orthographic" => Some(Model::Orthographic),
        _ => None,
    }
}

pub fn check(config: &Config, width: u32) -> Result<()> {
    if !(config.fov_degrees > 0.0 && config.fov_degrees <= 360.0)
        || config.fisheye().focal_px(width as usize).is_none()
    {
        return Err(Error::InvalidArgument(format!(
            "--fisheye {:?},{}: the mapping cannot reach {}° across the width (orthographic: at \
             most 180°, equisolid and equidistant: 360°, stereographic: below 360°)",
            config.model, config.fov_degrees, config.fov_degrees
        )));
    }
    Ok(())
}

/// The shader's constants for a `width`×`height` output.
pub fn constants(config: &Config, width: u32, height: u32) -> FisheyeConstants {
    let fisheye = config.fisheye();
    let tan_x = fisheye.source_tan_x(width as usize, height as usize);
    FisheyeConstants {
        focal_px: fisheye.focal_px(width as usize).unwrap_or(1.0) as f32,
        tan_x: tan_x as f32,
        tan_y: (tan_x * f64::from(height) / f64::from(width)) as f32,
        pad0: 0.0,
    }
}

/// The shader's specialization constant for `model`.
fn model_code(model: Model) -> u32 {
    match model {
        Model::Equidistant => FISHEYE_EQUIDISTANT,
        Model::Equisolid => FISHEYE_EQUISOLID,
        Model::Stereographic => FISHEYE_STEREOGRAPHIC,
        Model::Orthographic => FISHEYE_ORTHOGRAPHIC,
    }
}

pub fn pass(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    config: Config,
    source: TargetId,
    output: TargetId,
) -> Result<PostPass> {
    let cached = std::cell::Cell::new(None);
    let desc = PostDesc {
        name: "fisheye".into(),
        fragment: &shaders::FISHEYE_FRAG,
        specialization: Specialization::new()
            .with(spec::FISHEYE_SPEC_MODEL, model_code(config.model)),
        inputs: vec![Input::filtered(source)],
        output,
        output_mip: None,
        push_bytes: std::mem::size_of::<FisheyeConstants>() as u32,
        constants: Box::new(move |inputs| {
            // The source's field takes a scan of the image: once per size, not per frame.
            let (width, height) = (inputs.extent.width, inputs.extent.height);
            let c = match cached.get() {
                Some((w, h, c)) if (w, h) == (width, height) => c,
                _ => {
                    let c = constants(&config, width, height);
                    cached.set(Some((width, height, c)));
                    c
                }
            };
            Push::of(&c)
        }),
    };
    PostPass::new(device, cache, frame_layout, table, desc)
}
