//! Depth of field (`--dof F_MM,F_NUMBER,FOCUS_M`), a thin lens of focal length f and f-number N
//! focused at distance F, on a 24 mm-high sensor (full frame). The camera's field of view stays
//! what the scene or the flags set; the focal length only sizes the aperture and so the circle
//! of confusion. A thin lens's circle on the sensor has diameter c = (f / N) · f · |z − F| /
//! (z (F − f)); in the image that is c / 24 mm of its height. The frame is rendered through a
//! pinhole with the scene's field, so the lens is modelled as the aperture that gives that
//! circle at this field: a point at depth z seen from an eye moved by a over the lens (and the
//! image sheared to keep the focus plane fixed) moves a · |1/F − 1/z| · (H/2) / tan(yfov/2)
//! pixels, which equals c's radius for
//!   a = f² · F · tan(yfov/2) / (N · 24 mm · (F − f)),
//! the physical f / 2N when the field is the one f gives on that sensor. The reference renders
//! exactly that lens (`src/sweep/dof.rs`).
//!
//! Passes: `dof_coc` (colour + signed radius), at half resolution `dof_downsample` (2 × 2
//! blocks weighted towards their defocused pixels), `dof_tiles` and `dof_neighbours` (the
//! largest near-field radius around each tile: a blurred foreground spreads over sharp pixels),
//! `dof_gather` (the disc gather that scatters, near and far fields apart, composited: every
//! pixel of a disc up to 2½ px, a spiral of taps beyond) and at half resolution
//! `dof_composite` (discs up to 2½ px gathered at full resolution, the half-resolution gather
//! upsampled beyond).

use ash::vk;

use crate::error::{Error, Result};
use crate::gpu_types::{spec, DofConstants};
use crate::graph::{TargetDesc, TargetId, TargetSize, TargetTable};
use crate::passes::forward::{HDR_FORMAT, VELOCITY_FORMAT};
use crate::passes::post::{Constants, Input, PostDesc, PostPass, Push};
use crate::passes::tile::Kernel;
use crate::scene::camera::View;
use crate::shaders;
use crate::vk::pipeline::{PipelineCache, Specialization};
use crate::vk::Device;

/// The sensor's height, metres (full frame).
pub const SENSOR_HEIGHT_M: f64 = 0.024;
/// The near-field dilation's tile edge, pixels, at least: a larger largest radius takes tiles
/// as large as it ([`tile_edge`]).
pub const TILE: u32 = 16;
/// The largest `max_radius` a frame takes, pixels.
pub const LARGEST_RADIUS: f32 = 64.0;
/// The default largest radius: [`TILE`] pixels on a frame of this height or less, and about the
/// same share of the height above it (32 px at 360 lines, 64 at 720), so that a lens blurs a
/// scene alike at every size.
pub const DEFAULT_RADIUS_HEIGHT: u32 = 180;
/// The default largest radius moves in steps of this many pixels, so that resizing a window
/// rebuilds the passes only when a step is crossed (every 90 lines).
pub const DEFAULT_RADIUS_STEP: f32 = 8.0;

/// The near-field tiles' edge for a largest radius of `max_radius` pixels: the 3 × 3 tiles
/// around a pixel must reach as far as the largest disc, so the edge is at least the radius,
/// and even, so that the half-resolution gather's tiles (half the edge) cover the same pixels.
pub fn tile_edge(max_radius: f32) -> u32 {
    TILE.max((max_radius.ceil() as u32).next_multiple_of(2))
}

/// The default largest radius on a frame `height` pixels high ([`DEFAULT_RADIUS_HEIGHT`],
/// rounded down to a [`DEFAULT_RADIUS_STEP`]).
pub fn default_max_radius(height: u32) -> f32 {
    let share = TILE as f32 / DEFAULT_RADIUS_HEIGHT as f32 * height as f32;
    let stepped = (share / DEFAULT_RADIUS_STEP).floor() * DEFAULT_RADIUS_STEP;
    stepped.clamp(TILE as f32, LARGEST_RADIUS)
}

/// Where the gather runs. Half is the default: on the DOF lesson it is nearer the lens than
/// full resolution (its 32 taps cover a disc four times as densely), and the discs it cannot
/// draw (up to 2½ px) are gathered at full resolution by its composite.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Resolution {
    Full,
    /// The gather at half resolution, then `dof_composite` gathers the small discs at full
    /// resolution and blends the half-resolution gather with the sharp frame elsewhere, by each
    /// pixel's own radius (and the near field's coverage).
    Half,
}

/// Creation-time settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Config {
    /// Taps over the disc.
    pub samples: u32,
    /// The largest circle of confusion, pixels of radius (at most [`LARGEST_RADIUS`]); larger
    /// ones are clamped. None: [`default_max_radius`] of the frame's height.
    pub max_radius: Option<f32>,
    pub resolution: Resolution,
}

impl Config {
    /// The largest radius on a frame `height` pixels high.
    pub fn max_radius_at(&self, height: u32) -> f32 {
        self.max_radius
            .unwrap_or_else(|| default_max_radius(height))
    }
}

impl Default for Config {
    fn default() -> Config {
        Config {
            samples: 32,
            max_radius: None,
            resolution: Resolution::Half,
        }
    }
}

/// The lens (per frame).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    pub focal_mm: f32,
    pub f_number: f32,
    /// Focus distance, metres (= world units) from the eye along the view axis.
    pub focus_m: f32,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            focal_mm: 50.0,
            f_number: 2.0,
            focus_m: 8.0,
        }
    }
}

impl Params {
    pub fn check(&self) -> Result<()> {
        let f = f64::from(self.focal_mm) * 1e-3;
        if !(self.focal_mm > 0.0 && self.f_number > 0.0 && f64::from(self.focus_m) > f) {
            return Err(Error::InvalidArgument(format!(
                "--dof {},{},{}: the focal length and f-number must be positive and the focus \
                 farther than the focal length",
                self.focal_mm, self.f_number, self.focus_m
            )));
        }
        Ok(())
    }

    /// The aperture radius (world units) that gives the thin lens's circle of confusion at a
    /// vertical field of `yfov` (module docs).
    pub fn aperture(&self, yfov: f32) -> f64 {
        let f = f64::from(self.focal_mm) * 1e-3;
        let focus = f64::from(self.focus_m);
        f * f * focus * (f64::from(yfov) * 0.5).tan()
            / (f64::from(self.f_number) * SENSOR_HEIGHT_M * (focus - f))
    }

    /// The signed radius in pixels of a point at view depth `z` on a `height`-pixel image
    /// (f64 twin of `dof_coc.frag.glsl`, unclamped).
    pub fn radius(&self, view: &View, height: u32, z: f64) -> f64 {
        let a = self.aperture(view.yfov);
        let scale = f64::from(height) * 0.5 / (f64::from(view.yfov) * 0.5).tan();
        a * (1.0 / f64::from(self.focus_m) - 1.0 / z) * scale
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Targets {
    /// Colour and signed radius at full resolution.
    pub coc: TargetId,
    /// The same at half resolution, where the gather runs there (`coc` otherwise).
    pub coc_gathered: TargetId,
    pub tiles: TargetId,
    pub neighbours: TargetId,
    /// The gather's output: the result at full resolution, the half-resolution blur otherwise.
    pub gathered: TargetId,
    pub output: TargetId,
}

/// The targets of `config` on a frame `height` pixels high.
pub fn declare(table: &mut TargetTable, config: Option<Config>, height: u32) -> Targets {
    let edge = config.map_or(TILE, |c| tile_edge(c.max_radius_at(height)));
    let tiles = TargetSize::Divided(edge);
    let half = config.is_some_and(|c| c.resolution == Resolution::Half);
    let size = match half {
        true => TargetSize::Divided(2),
        false => TargetSize::Full,
    };
    let coc = table.add(TargetDesc::new("dof_coc", HDR_FORMAT));
    let coc_gathered = match half {
        true => table.add(TargetDesc::new("dof_downsample", HDR_FORMAT).size(size)),
        false => coc,
    };
    let gathered = table.add(TargetDesc::new("dof_gather", HDR_FORMAT).size(size));
    let output = match half {
        true => table.add(TargetDesc::new("dof_out", HDR_FORMAT)),
        false => gathered,
    };
    Targets {
        coc,
        coc_gathered,
        tiles: table.add(TargetDesc::new("dof_tiles", VELOCITY_FORMAT).size(tiles)),
        neighbours: table.add(TargetDesc::new("dof_neighbours", VELOCITY_FORMAT).size(tiles)),
        gathered,
        output,
    }
}

#[allow(clippy::too_many_arguments)]
pub fn passes(
    device: &Device,
    cache: &PipelineCache,
    frame_layout: vk::DescriptorSetLayout,
    table: &TargetTable,
    (config, height, kernel): (Config, u32, Kernel),
    targets: Targets,
    colour: TargetId,
    depth: TargetId,
) -> Result<Vec<PostPass>> {
    let half = config.resolution == Resolution::Half;
    // At half resolution the gather, its tiles and its radii count half-resolution pixels; the
    // full-resolution passes (the composite) count full ones.
    let scale = if half { 0.5f32 } else { 1.0 };
    let max_radius = config.max_radius_at(height);
    let tile = (tile_edge(max_radius) as f32 * scale) as i32;
    // dof_coc computes full-resolution radii and dof_downsample halves them.
    let full = move || lens_constants(max_radius, tile, 1.0);
    let own = move || lens_constants(max_radius, tile, scale);
    let mut descs = vec![circle_of_confusion(colour, depth, targets, full())];
    if half {
        descs.push(downsample(targets));
    }
    descs.extend(near_field(targets, own()));
    descs.push(gather(config.samples, half, targets, own()));
    let mut descs: Vec<_> = descs.into_iter().map(|desc| (desc, None)).collect();
    if half {
        let twin = (kernel, &shaders::DOF_COMPOSITE_COMP);
        descs.push((composite(targets, full()), Some(twin)));
    }
    crate::passes::post::make_twinned(device, cache, frame_layout, table, descs)
}

/// The push constants of every DoF pass: the lens, and the radii in pixels of `scale` × the
/// frame's resolution (`max_radius` in full-resolution pixels, `tile` already scaled).
fn lens_constants(max_radius: f32, tile: i32, scale: f32) -> Constants {
    Box::new(move |inputs: &crate::passes::FrameInputs| {
        let p = &inputs.params.dof;
        let yfov = inputs.view.yfov;
        Push::of(&DofConstants {
            aperture: p.aperture(yfov) as f32,
            focus: p.focus_m,
            pixels_per_tan: inputs.extent.height as f32 * 0.5 / (yfov * 0.5).tan() * scale,
            max_radius: max_radius * scale,
            tile,
            pad0: 0.0,
            pad1: 0.0,
            pad2: 0.0,
        })
    })
}

const PUSH: u32 = std::mem::size_of::<DofConstants>() as u32;

/// `dof_coc`: the colour with each pixel's signed radius (negative in front of the focus).
fn circle_of_confusion(
    colour: TargetId,
    depth: TargetId,
    targets: Targets,
    constants: Constants,
) -> PostDesc<'static> {
    PostDesc {
        name: "dof_coc".into(),
        fragment: &shaders::DOF_COC_FRAG,
        specialization: Specialization::new(),
        inputs: vec![Input::texels(colour), Input::texels(depth)],
        output: targets.coc,
        output_mip: None,
        push_bytes: PUSH,
        constants,
    }
}

/// `dof_downsample` (half resolution only): each 2 × 2 block's colour and radius, weighted
/// towards its defocused pixels.
fn downsample(targets: Targets) -> PostDesc<'static> {
    PostDesc {
        name: "dof_downsample".into(),
        fragment: &shaders::DOF_DOWNSAMPLE_FRAG,
        specialization: Specialization::new(),
        inputs: vec![Input::texels(targets.coc)],
        output: targets.coc_gathered,
        output_mip: None,
        push_bytes: 0,
        constants: Box::new(|_| Push::none()),
    }
}

/// `dof_tiles` and `dof_neighbours`: the largest near-field radius of each tile, then of its
/// 3 × 3 neighbourhood.
fn near_field(targets: Targets, constants: Constants) -> [PostDesc<'static>; 2] {
    [
        PostDesc {
            name: "dof_tiles".into(),
            fragment: &shaders::DOF_TILES_FRAG,
            specialization: Specialization::new(),
            inputs: vec![Input::texels(targets.coc_gathered)],
            output: targets.tiles,
            output_mip: None,
            push_bytes: PUSH,
            constants,
        },
        PostDesc {
            // The 3 × 3 tile maximum (the motion blur's vector maximum: (radius, 0) here).
            name: "dof_neighbours".into(),
            fragment: &shaders::MOTION_BLUR_NEIGHBOURS_FRAG,
            specialization: Specialization::new(),
            inputs: vec![Input::texels(targets.tiles)],
            output: targets.neighbours,
            output_mip: None,
            push_bytes: 0,
            constants: Box::new(|_| Push::none()),
        },
    ]
}

/// `dof_gather`: `samples` taps over the disc, near and far fields apart, composited.
fn gather(samples: u32, half: bool, targets: Targets, constants: Constants) -> PostDesc<'static> {
    PostDesc {
        name: "dof_gather".into(),
        fragment: &shaders::DOF_GATHER_FRAG,
        specialization: Specialization::new()
            .with(spec::DOF_SPEC_SAMPLES, samples)
            .with(spec::DOF_SPEC_HALF, u32::from(half)),
        inputs: vec![
            Input::texels(targets.coc_gathered),
            Input::texels(targets.neighbours),
        ],
        output: targets.gathered,
        output_mip: None,
        push_bytes: PUSH,
        constants,
    }
}

/// `dof_composite` (half resolution only): small discs gathered at full resolution, the
/// half-resolution gather blended with the sharp frame by each pixel's own radius elsewhere.
fn composite(targets: Targets, constants: Constants) -> PostDesc<'static> {
    PostDesc {
        name: "dof_composite".into(),
        fragment: &shaders::DOF_COMPOSITE_FRAG,
        specialization: Specialization::new(),
        inputs: vec![
            Input::texels(targets.coc),
            Input::texels(targets.gathered),
            Input::texels(targets.coc_gathered),
            Input::texels(targets.neighbours),
        ],
        output: targets.output,
        output_mip: None,
        push_bytes: PUSH,
        constants,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_radius_is_a_share_of_the_height_within_its_bounds() {
        assert_eq!(default_max_radius(90), 16.0);
        assert_eq!(default_max_radius(180), 16.0);
        assert_eq!(default_max_radius(360), 32.0);
        assert_eq!(default_max_radius(720), 64.0);
        assert_eq!(default_max_radius(2160), LARGEST_RADIUS);
        assert_eq!(default_max_radius(270), 24.0);
        assert_eq!(default_max_radius(300), 24.0);
        assert_eq!(default_max_radius(540), 48.0);
        assert_eq!(tile_edge(16.0), 16);
        assert_eq!(tile_edge(20.5), 22);
        assert_eq!(tile_edge(19.0), 20);
        assert_eq!(tile_edge(4.0), TILE);
        let fixed = Config {
            max_radius: Some(8.0),
            ..Config::default()
        };
        assert_eq!(fixed.max_radius_at(720), 8.0);
    }
}
