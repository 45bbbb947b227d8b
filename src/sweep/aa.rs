//! `avance sweep aa`: each anti-aliasing method against a supersampled reference.
//!
//! - **Reference**: the same frame without AA at 4× the width and height (16 samples per pixel on
//!   a 4 × 4 ordered grid), each 4 × 4 block box-filtered in linear light (sRGB-decoded display
//!   values averaged, then encoded again). Bloom, auto exposure and the lens effects are off in
//!   every row and in the reference, so that the error is the edges' alone.
//! - **Edge pixels** ("silhouettes"): pixels where two neighbouring reference sub-samples see
//!   different surfaces: background and geometry, or view depths more than 5 % apart.
//! - **Error**: RMSE of the display values (sRGB-encoded, 0…1, RGB) and mean FLIP, over the
//!   whole image and over the edge pixels.
//! - **Stability**: the mean absolute change between consecutive frames of a static scene with a
//!   static camera, in 8-bit codes (TAA's jitter makes its frames differ; the rest are constant).
//! - **Ghosting**: one object moves (2 % of the scene's extent per frame, for 8 frames, after the
//!   history settled); the RMSE of the last frame against the reference of the final pose over
//!   the pixels the object left or entered (where the references of the first and the last pose
//!   differ).
//! - **Pan**: then the camera turns 0.37 px per frame for 16 frames; the RMSE of the last frame
//!   against the reference of the final view, over the whole image (a history resampled between
//!   texels every frame blurs: TAA's bilinear against its Catmull-Rom history).

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::frame::{Config, DebugView, FrameParams, Renderer};
use crate::passes::fxaa;
use crate::passes::resolve;
use crate::passes::taa;
use crate::reference::shadows::flip_error;
use crate::scene::Scene;
use crate::sweep::passes_ms;
use crate::vk::Context;

/// Sub-samples per axis of the reference.
pub const SUPERSAMPLE: u32 = 4;
/// Frames measured for the GPU time and the stability, after the warm-up or the settling.
const MEASURED_FRAMES: usize = 8;
/// Frames the object moves for the ghosting measure.
const MOVING_FRAMES: usize = 8;
/// Per frame, the moving object's step as a fraction of the scene's bounding-box diagonal.
const STEP_FRACTION: f32 = 0.02;
/// Frames the camera pans for the sharpness-in-motion measure, and its turn per frame in
/// pixels at the centre of the frame: a sub-pixel motion, where a bilinear history blurs.
const PAN_FRAMES: usize = 16;
const PAN_PIXELS: f32 = 0.37;

/// One way of anti-aliasing.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Method {
    /// Samples per pixel of the forward pass (1: none).
    pub msaa: u32,
    pub fxaa: Option<fxaa::Config>,
    pub taa: Option<taa::Config>,
}

impl Method {
    pub const NONE: Method = Method {
        msaa: 1,
        fxaa: None,
        taa: None,
    };

    /// The `--aa` name of the method (with `msaa N` for plain multisampling).
    pub fn name(&self) -> String {
        match (self.taa, self.fxaa.is_some(), self.msaa) {
            (Some(_), _, 1) => "taa".into(),
            (Some(_), _, _) => "msaa-taa".into(),
            (None, true, 1) => "fxaa".into(),
            (None, true, n) => format!("msaa{n}+fxaa"),
            (None, false, 1) => "none".into(),
            (None, false, n) => format!("msaa{n}"),
        }
    }

    fn config(&self, base: &Config) -> Config {
        Config {
            msaa: (self.msaa > 1).then_some(resolve::Config {
                samples: self.msaa,
                resolve: resolve::MsaaResolve::Average,
            }),
            fxaa: self.fxaa,
            taa: self.taa,
            ..*base
        }
    }
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct AaRow {
    pub method: String,
    /// The method and what differs from its defaults.
    pub label: String,
    pub msaa: u32,
    pub fxaa: Option<fxaa::Config>,
    pub taa: Option<taa::Config>,
    /// The whole frame's GPU time (sum of its passes), median.
    pub gpu_ms: Option<f64>,
    /// The frame's GPU time over the no-AA row's (what the method costs).
    pub extra_ms: Option<f64>,
    pub rmse: f64,
    pub flip_mean: f64,
    pub edge_rmse: f64,
    pub edge_flip: f64,
    /// Lower RMSE and lower FLIP than the no-AA row (None when the sweep has none).
    pub beats_off: Option<bool>,
    /// Mean absolute change between consecutive frames, 8-bit codes.
    pub stability: f64,
    pub ghosting_rmse: f64,
    pub pan_rmse: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct AaSweep {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub supersample: u32,
    pub edge_pixels: usize,
    pub ghost_pixels: usize,
    /// The draw that moves for the ghosting measure.
    pub moving: String,
    pub rows: Vec<AaRow>,
}

/// The methods `sweep aa` compares: none; MSAA at each supported count; FXAA at its three
/// presets, and its default on 4× MSAA; TAA at its defaults and with one choice changed each
/// ([`taa_variants`]); MSAA + TAA.
pub fn default_methods(msaa_counts: &[u32]) -> Vec<Method> {
    let mut methods = vec![Method::NONE];
    for &n in msaa_counts.iter().filter(|&&n| n > 1) {
        methods.push(Method {
            msaa: n,
            ..Method::NONE
        });
    }
    let four = msaa_counts.contains(&4);
    for preset in [fxaa::Preset::P10, fxaa::Preset::P12, fxaa::Preset::P39] {
        methods.push(Method {
            fxaa: Some(fxaa::Config { preset }),
            ..Method::NONE
        });
    }
    if four {
        methods.push(Method {
            msaa: 4,
            fxaa: Some(fxaa::Config::default()),
            taa: None,
        });
    }
    for t in taa_variants() {
        methods.push(Method {
            taa: Some(t),
            ..Method::NONE
        });
    }
    if four {
        methods.push(Method {
            msaa: 4,
            taa: Some(taa::Config::default()),
            ..Method::NONE
        });
    }
    methods
}

/// The methods `sweep aa` compares on `device`: [`default_methods`] at the MSAA counts it
/// supports.
pub fn device_methods(device: &crate::vk::Device) -> Vec<Method> {
    default_methods(&crate::frame::supported_msaa(device))
}

/// TAA at its defaults and with one choice changed each: clamp, bilinear history, the other
/// neighbourhood, 16 jitters.
pub fn taa_variants() -> [taa::Config; 5] {
    let d = taa::Config::default();
    let other = match d.neighbourhood {
        taa::Neighbourhood::Cross => taa::Neighbourhood::Box,
        taa::Neighbourhood::Box => taa::Neighbourhood::Cross,
    };
    [
        d,
        taa::Config {
            clip: taa::Clip::Clamp,
            ..d
        },
        taa::Config {
            history: taa::History::Bilinear,
            ..d
        },
        taa::Config {
            neighbourhood: other,
            ..d
        },
        taa::Config {
            jitter_count: 16,
            ..d
        },
    ]
}

/// A row's label: the method and what differs from its defaults.
pub fn label(method: &Method) -> String {
    let mut label = method.name();
    if let Some(f) = method.fxaa {
        label += &format!(
            " {}",
            serde_json::to_value(f.preset)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default()
        );
    }
    if let Some(t) = method.taa {
        let d = taa::Config::default();
        if t.clip != d.clip {
            label += " clamp";
        }
        if t.history != d.history {
            label += " bilinear";
        }
        if t.neighbourhood != d.neighbourhood {
            label += match t.neighbourhood {
                taa::Neighbourhood::Cross => " cross",
                taa::Neighbourhood::Box => " box",
            };
        }
        if t.jitter_count != d.jitter_count {
            label += &format!(" {}jit", t.jitter_count);
        }
    }
    label
}

/// The display image as sRGB-encoded RGB values in 0…1.
fn display_rgb(image: &image::RgbaImage) -> Vec<[f32; 3]> {
    image
        .pixels()
        .map(|p| [p[0], p[1], p[2]].map(|c| f32::from(c) / 255.0))
        .collect()
}

/// The supersampled reference at `base`'s size: one frame at SUPERSAMPLE× the size, without AA,
/// box-filtered in linear light. Also the edge mask from its depth.
pub struct Reference {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<[f32; 3]>,
    pub edges: Vec<bool>,
}

impl Reference {
    /// Renders the reference of `scene` with `transforms` (None: the file's).
    pub fn new(
        context: &Context,
        scene: &Scene,
        base: &Config,
        params: &FrameParams,
        moved: Option<(usize, Mat4)>,
        view: Option<&crate::scene::camera::View>,
    ) -> Result<Reference> {
        let (w, h) = (base.width, base.height);
        let config = Config {
            width: w * SUPERSAMPLE,
            height: h * SUPERSAMPLE,
            debug: Some(DebugView::Depth),
            ..Method::NONE.config(base)
        };
        let mut renderer = Renderer::new(context, scene, config)?;
        renderer.params = *params;
        let mut run = || -> Result<(image::RgbaImage, Vec<f32>)> {
            if let Some((index, transform)) = moved {
                renderer.set_draw_transform(index, transform);
            }
            if let Some(view) = view {
                renderer.set_view(scene, *view);
            }
            renderer.render(context)?;
            renderer.finish(&context.device)?;
            let display = renderer.read_display(&context.device)?;
            let depth = renderer.read_depth(&context.device)?;
            Ok((display, depth))
        };
        let result = run();
        renderer.destroy(&context.device)?;
        let (display, depth) = result?;
        let (rgb, edges) = downsample(&display_rgb(&display), &depth, w, h);
        Ok(Reference {
            width: w,
            height: h,
            rgb,
            edges,
        })
    }
}

/// The supersampled frame `big` (SUPERSAMPLE× `w`×`h`, with its reversed-Z `depth`) as `w`×`h`
/// pixels: each block box-filtered in linear light, and whether it holds an edge (two
/// neighbouring sub-samples on different surfaces).
fn downsample(big: &[[f32; 3]], depth: &[f32], w: u32, h: u32) -> (Vec<[f32; 3]>, Vec<bool>) {
    let s = SUPERSAMPLE;
    let (bw, n) = ((w * s) as usize, (s * s) as f64);
    let mut rgb = Vec::with_capacity((w * h) as usize);
    let mut edges = Vec::with_capacity((w * h) as usize);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let mut sum = [0.0f64; 3];
            let mut edge = false;
            let at = |sx: usize, sy: usize| (y * s as usize + sy) * bw + x * s as usize + sx;
            for sy in 0..s as usize {
                for sx in 0..s as usize {
                    let i = at(sx, sy);
                    for (c, v) in sum.iter_mut().zip(big[i]) {
                        *c += crate::color::srgb_decode(f64::from(v));
                    }
                    // A jump between neighbouring sub-samples, not a steep but smooth
                    // surface (grazing ground spans a wide depth range in one pixel).
                    let right = (sx + 1 < s as usize).then(|| at(sx + 1, sy));
                    let below = (sy + 1 < s as usize).then(|| at(sx, sy + 1));
                    for j in right.into_iter().chain(below) {
                        edge |= discontinuous(depth[i], depth[j]);
                    }
                }
            }
            rgb.push(sum.map(|c| crate::color::srgb_encode(c / n) as f32));
            edges.push(edge);
        }
    }
    (rgb, edges)
}

/// Two neighbouring reversed-Z depths on different surfaces: background (0) against geometry,
/// or view depths more than 5 % apart (reversed-Z depth is proportional to 1 / view depth).
fn discontinuous(a: f32, b: f32) -> bool {
    let (lo, hi) = (a.min(b), a.max(b));
    (lo <= 0.0 && hi > 0.0) || (lo > 0.0 && hi / lo > 1.05)
}

fn rmse(a: &[[f32; 3]], b: &[[f32; 3]], mask: &dyn Fn(usize) -> bool) -> f64 {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (_, (p, q)) in a.iter().zip(b).enumerate().filter(|(i, _)| mask(*i)) {
        for c in 0..3 {
            let d = f64::from(p[c] - q[c]);
            sum += d * d;
        }
        n += 3;
    }
    if n == 0 {
        return 0.0;
    }
    (sum / n as f64).sqrt()
}

fn rgb8(rgb: &[[f32; 3]]) -> Vec<u8> {
    rgb.iter()
        .flat_map(|p| p.map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8))
        .collect()
}

/// The draw that moves for the ghosting measure: the first that is not the largest (the
/// ground, in the project's scenes), by world-space bounding-box diagonal.
pub fn moving_draw(scene: &Scene) -> Option<usize> {
    // Draw bounds are in world space.
    let diagonal = |i: usize| (scene.draws[i].bounds.max - scene.draws[i].bounds.min).length();
    let largest = (0..scene.draws.len()).max_by(|&a, &b| diagonal(a).total_cmp(&diagonal(b)))?;
    (0..scene.draws.len()).find(|&i| i != largest)
}

/// `view` turned about its vertical axis by `pixels` at the centre of a `height`-pixel frame.
pub fn panned(
    view: &crate::scene::camera::View,
    pixels: f32,
    height: u32,
) -> crate::scene::camera::View {
    let angle = match view.ymag {
        // Orthographic: a sideways step of that many pixels instead.
        Some(ymag) => {
            let step = pixels * 2.0 * ymag / height as f32;
            let mut v = *view;
            v.view_from_world =
                Mat4::from_translation(Vec3::new(-step, 0.0, 0.0)) * v.view_from_world;
            return v;
        }
        None => pixels * view.yfov / height as f32,
    };
    let mut v = *view;
    v.view_from_world = Mat4::from_rotation_y(angle) * v.view_from_world;
    v
}

/// The moving draw's transform after `frame` steps.
pub fn moved(scene: &Scene, index: usize, frame: usize) -> Mat4 {
    let step = STEP_FRACTION * (scene.bounds.max - scene.bounds.min).length();
    let offset = Vec3::new(step * frame as f32, 0.0, 0.0);
    Mat4::from_translation(offset) * scene.draws[index].world_from_object
}

/// What one method's frames give: GPU ms, the last static frame, the stability and the last
/// frame of the moving object.
struct Measured {
    gpu_ms: Option<f64>,
    still: Vec<[f32; 3]>,
    stability: f64,
    moving: Vec<[f32; 3]>,
    panned: Vec<[f32; 3]>,
}

/// Runs `method` through the measured phases: settled, static frames (GPU time, stability),
/// the object moving, then the camera panning.
fn run_method(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    method: &Method,
    moving: usize,
) -> Result<Measured> {
    let device = &context.device;
    let mut renderer = Renderer::new(context, scene, method.config(base))?;
    renderer.params = *params;
    let settle = match method.taa {
        Some(_) => taa::SETTLE_FRAMES as usize,
        None => 2,
    };
    let mut run = || -> Result<Measured> {
        for _ in 0..settle {
            renderer.render(context)?;
            renderer.finish(device)?;
        }
        let mut stats = Vec::new();
        let mut frames = Vec::new();
        for _ in 0..MEASURED_FRAMES {
            renderer.render(context)?;
            stats.extend(renderer.finish(device)?);
            frames.push(display_rgb(&renderer.read_display(device)?));
        }
        let stability = mean_change(&frames);
        for frame in 1..=MOVING_FRAMES {
            renderer.set_draw_transform(moving, moved(scene, moving, frame));
            renderer.render(context)?;
            renderer.finish(device)?;
        }
        let moving = display_rgb(&renderer.read_display(device)?);
        let panned = pan(context, scene, &mut renderer, base.height)?;
        Ok(Measured {
            panned,
            gpu_ms: passes_ms(&stats, &|_| true),
            still: frames.pop().expect("measured frames"),
            stability,
            moving,
        })
    };
    let result = run();
    renderer.destroy(device)?;
    result
}

/// The mean absolute change between consecutive `frames`, in 8-bit codes.
fn mean_change(frames: &[Vec<[f32; 3]>]) -> f64 {
    let mut change = 0.0f64;
    for pair in frames.windows(2) {
        let sum: f64 = pair[0]
            .iter()
            .zip(&pair[1])
            .map(|(a, b)| (0..3).map(|c| f64::from((a[c] - b[c]).abs())).sum::<f64>())
            .sum();
        change += sum * 255.0 / (3 * pair[0].len()) as f64;
    }
    change / (frames.len() - 1) as f64
}

/// Turns the renderer's view by PAN_PIXELS a frame for PAN_FRAMES frames (of a `height`-pixel
/// frame); the last frame's display.
fn pan(
    context: &Context,
    scene: &Scene,
    renderer: &mut Renderer,
    height: u32,
) -> Result<Vec<[f32; 3]>> {
    let device = &context.device;
    let start = renderer.view;
    for frame in 1..=PAN_FRAMES {
        let view = panned(&start, PAN_PIXELS * frame as f32, height);
        renderer.set_view(scene, view);
        renderer.render(context)?;
        renderer.finish(device)?;
    }
    Ok(display_rgb(&renderer.read_display(device)?))
}

/// Progress steps of [`sweep_aa`] before its first method: the three references (still, the
/// object moved, the camera panned).
pub const REFERENCE_STEPS: usize = 3;

/// Every method of `methods` on `scene` at `base`'s size; `progress(done, total)` after each.
pub fn sweep_aa(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    methods: &[Method],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<AaSweep> {
    let base = without_aa(base);
    let moving = moving_draw(scene).ok_or_else(|| {
        Error::InvalidArgument(format!(
            "{}: the ghosting measure moves a second draw; the scene has one",
            scene.path.display()
        ))
    })?;
    let total = methods.len() + REFERENCE_STEPS;
    let references = References::new(context, scene, &base, params, moving, &mut |done| {
        progress(done, total)
    })?;
    let mut rows: Vec<AaRow> = Vec::with_capacity(methods.len());
    for method in methods {
        let measured = run_method(context, scene, &base, params, method, moving)?;
        let none_ms = rows.first().and_then(|r| r.gpu_ms);
        rows.push(references.row(method, &measured, none_ms));
        progress(rows.len() + REFERENCE_STEPS, total);
    }
    mark_beats_off(&mut rows);
    let still = &references.still;
    Ok(AaSweep {
        scene: scene.path.display().to_string(),
        width: base.width,
        height: base.height,
        supersample: SUPERSAMPLE,
        edge_pixels: still.edges.iter().filter(|&&e| e).count(),
        ghost_pixels: references.ghost.iter().filter(|&&g| g).count(),
        moving: scene.draws[moving].name.clone(),
        rows,
    })
}

/// The frame the methods are compared on: `base` with one frame in flight and without the
/// effects that would move its pixels (exposure adaptation, bloom, the lens effects, SSAO, a
/// debug view, analysis, every AA).
fn without_aa(base: &Config) -> Config {
    Config {
        frames_in_flight: 1,
        exposure: None,
        bloom: None,
        vignette: None,
        fisheye: None,
        ssao: None,
        debug: None,
        analysis: false,
        msaa: None,
        fxaa: None,
        taa: None,
        ..*base
    }
}

/// The three references every method is measured against, the still one as sRGB8 (for FLIP),
/// and the pixels the moving object left or entered (where the still and the moved references
/// differ).
struct References {
    still: Reference,
    still8: Vec<u8>,
    after: Reference,
    pan: Reference,
    ghost: Vec<bool>,
}

impl References {
    /// Renders the still reference, the reference with draw `moving` at its final pose, and
    /// that pose under the final panned view; `progress(done)` after each.
    fn new(
        context: &Context,
        scene: &Scene,
        base: &Config,
        params: &FrameParams,
        moving: usize,
        progress: &mut dyn FnMut(usize),
    ) -> Result<References> {
        let still = Reference::new(context, scene, base, params, None, None)?;
        progress(1);
        let moved_to = Some((moving, moved(scene, moving, MOVING_FRAMES)));
        let after = Reference::new(context, scene, base, params, moved_to, None)?;
        progress(2);
        // The view every renderer starts with (the scene's camera fitted to the aspect), turned.
        let start = crate::scene::camera::fit(
            scene.camera.as_ref(),
            &scene.bounds,
            base.width as f32 / base.height as f32,
        );
        let end = panned(&start, PAN_PIXELS * PAN_FRAMES as f32, base.height);
        let pan = Reference::new(context, scene, base, params, moved_to, Some(&end))?;
        progress(3);
        let ghost: Vec<bool> = still
            .rgb
            .iter()
            .zip(&after.rgb)
            .map(|(a, b)| (0..3).any(|c| (a[c] - b[c]).abs() > 4.0 / 255.0))
            .collect();
        Ok(References {
            still8: rgb8(&still.rgb),
            still,
            after,
            pan,
            ghost,
        })
    }

    /// The row of `method` from its frames `m`; `none_ms` the no-AA row's GPU time, when it ran
    /// first. `beats_off` is filled once every row is measured.
    fn row(&self, method: &Method, m: &Measured, none_ms: Option<f64>) -> AaRow {
        let still = &self.still;
        let (w, h) = (still.width, still.height);
        let (flip, _) = flip_error(&self.still8, &rgb8(&m.still), w, h);
        let edge_count = still.edges.iter().filter(|&&e| e).count().max(1);
        let edge_flip = flip
            .iter()
            .zip(&still.edges)
            .filter(|(_, &e)| e)
            .map(|(f, _)| f64::from(*f))
            .sum::<f64>()
            / edge_count as f64;
        AaRow {
            method: method.name(),
            label: label(method),
            msaa: method.msaa,
            fxaa: method.fxaa,
            taa: method.taa,
            gpu_ms: m.gpu_ms,
            extra_ms: match (m.gpu_ms, none_ms, *method == Method::NONE) {
                (Some(t), Some(n), false) => Some(t - n),
                (Some(_), _, true) => Some(0.0),
                _ => None,
            },
            rmse: rmse(&still.rgb, &m.still, &|_| true),
            flip_mean: flip.iter().map(|&f| f64::from(f)).sum::<f64>() / flip.len() as f64,
            edge_rmse: rmse(&still.rgb, &m.still, &|i| still.edges[i]),
            edge_flip,
            beats_off: None,
            stability: m.stability,
            ghosting_rmse: rmse(&self.after.rgb, &m.moving, &|i| self.ghost[i]),
            pan_rmse: rmse(&self.pan.rgb, &m.panned, &|_| true),
        }
    }
}

/// Each row's `beats_off` against the no-AA row (None when the sweep has none).
fn mark_beats_off(rows: &mut [AaRow]) {
    let off = rows
        .iter()
        .find(|r| r.msaa <= 1 && r.fxaa.is_none() && r.taa.is_none())
        .map(|r| super::OffError {
            rmse: r.rmse,
            flip_mean: r.flip_mean,
        });
    for row in rows {
        row.beats_off = off.map(|off| super::beats_off(row.rmse, row.flip_mean, off));
    }
}
