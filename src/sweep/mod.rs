//! Parameter sweeps that report error against GPU time. Shadows (here): every combination of map
//! size, depth bias, normal offset and filter, measured against the ray-traced truth. The other
//! effects, one module each: [`aa`], [`bloom`], [`dof`], [`god_rays`], [`motion_blur`],
//! [`ssao`], and the exposure's [`hard_cases`]. Each module holds what its `avance sweep`
//! command runs (grids, poses, lenses, pictures), so that a test can run the same sweep without
//! the command line; the CLI only parses, prints and writes files.

pub mod aa;
pub mod bloom;
pub mod dof;
pub mod god_rays;
pub mod hard_cases;
pub mod motion_blur;
pub mod ssao;

use crate::error::{Error, Result};
use crate::frame::{Analysis, Config, DepthBias, FrameParams, Renderer, ShadowFilter};
use crate::passes::shadow;
use crate::reference::bvh::Bvh;
use crate::reference::shadows::{
    classify, display_rgb8, flip_mean, truth_hdr, truth_visibility, visible_differences,
    Classification, LightRay, Surfaces,
};
use crate::scene::{LightKind, Scene};
use crate::vk::Context;

/// Frames rendered per combination; the GPU time is their median. One more is rendered after a
/// renderer is created and discarded (drivers compile pipelines on first use).
const TIMED_FRAMES: usize = 3;

#[derive(Clone, Debug)]
pub struct ShadowGrid {
    pub sizes: Vec<u32>,
    pub biases: Vec<DepthBias>,
    pub normal_offsets: Vec<f32>,
    pub filters: Vec<ShadowFilter>,
    pub receiver_plane: bool,
}

impl ShadowGrid {
    /// The render defaults alone (`sweep shadows --at-defaults`): the default map size, bias,
    /// normal offset, filter and receiver-plane setting, one row.
    pub fn at_defaults() -> ShadowGrid {
        let p = shadow::Params::default();
        ShadowGrid {
            sizes: vec![shadow::Config::default().size],
            biases: vec![p.bias],
            normal_offsets: vec![p.normal_offset],
            filters: vec![p.filter],
            receiver_plane: p.receiver_plane,
        }
    }

    /// Rows the sweep measures: sizes × biases × normal offsets × filters.
    pub fn len(&self) -> usize {
        self.sizes.len() * self.biases.len() * self.normal_offsets.len() * self.filters.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The first row's frame and shadow settings: `base` with the first map size, and the first
    /// bias, normal offset and filter (the row `--map` draws when the grid has one); None for an
    /// empty grid.
    pub fn first_row(&self, base: &Config) -> Option<(Config, shadow::Params)> {
        let params = shadow::Params {
            bias: *self.biases.first()?,
            normal_offset: *self.normal_offsets.first()?,
            filter: *self.filters.first()?,
            receiver_plane: self.receiver_plane,
        };
        let config = Config {
            shadows: Some(shadow::Config {
                size: *self.sizes.first()?,
                ..base.shadows.unwrap_or_default()
            }),
            ..*base
        };
        Some((config, params))
    }
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct ShadowRow {
    pub size: u32,
    pub bias_constant: f32,
    pub bias_slope: f32,
    pub normal_offset: f32,
    pub filter: &'static str,
    pub receiver_plane: bool,
    /// Shadow pass + forward pass (which does the filtering), median over the timed frames.
    pub gpu_ms: Option<f64>,
    pub shadow_ms: Option<f64>,
    pub acne_pct: f64,
    pub leak_pct: f64,
    pub misclassified_pct: f64,
    pub flip_mean: f64,
    /// Acne inside lit regions (pixels, 8-connected clusters), leaks, and acne at boundaries
    /// ([`Classification`]).
    pub acne_pixels: usize,
    pub acne_clusters: usize,
    pub acne_pixels_raw: usize,
    pub leak_pixels: usize,
    pub edge_pixels: usize,
    /// The filter against no filter: fewer misclassified pixels and lower FLIP than the row
    /// with the same map, bias and offset and `filter` none (false on that row; None where the
    /// sweep has no such row).
    pub beats_off: Option<bool>,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct ShadowSweep {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    /// Receivers and truly shadowed receivers of the view (the same for every row).
    pub receivers: usize,
    pub truly_shadowed: usize,
    pub rows: Vec<ShadowRow>,
    /// Per size, the row with the lowest misclassified_pct.
    pub best: Vec<ShadowRow>,
}

/// What one analysed frame says.
pub struct FrameError {
    pub classification: Classification,
    pub flip_mean: f64,
}

/// The truth of one view: per pixel, None (not a receiver) or whether the key light arrives.
pub struct Truth {
    pub visibility: Vec<Option<bool>>,
}

impl Truth {
    /// Ray-traces the key light's visibility for the pixels of `analysis`: towards a
    /// directional key light, or to a point or spot one.
    pub fn new(scene: &Scene, analysis: &Analysis) -> Result<Truth> {
        let key = scene.lights.first().ok_or_else(|| Error::Scene {
            path: scene.path.clone(),
            message: "the shadow truth needs a key light".into(),
        })?;
        let light = match key.kind {
            LightKind::Directional => LightRay::Direction(-key.direction),
            LightKind::Point | LightKind::Spot { .. } => LightRay::Position(key.position),
        };
        let surfaces = Surfaces::of(scene);
        let bvh = Bvh::new(surfaces.positions.clone());
        let radius = scene.bounds.radius();
        Ok(Truth {
            visibility: truth_visibility(&bvh, analysis, light, radius, Some(&surfaces)),
        })
    }

    /// Classification and FLIP of the renderer's last frame (finished) against this truth.
    pub fn measure(&self, context: &Context, renderer: &mut Renderer) -> Result<FrameError> {
        let device = &context.device;
        let analysis = renderer.read_analysis(device)?.ok_or_else(|| {
            Error::InvalidArgument("the renderer was created without analysis outputs".into())
        })?;
        let hdr = renderer.read_hdr(device)?;
        let truth_image = truth_hdr(&hdr, &analysis, &self.visibility);
        let (width, height) = (renderer.config().width, renderer.config().height);
        let tonemap = renderer.params.tonemap;
        let reference = display_rgb8(&truth_image, tonemap.operator, tonemap.exposure_ev);
        let test = display_rgb8(&hdr, tonemap.operator, tonemap.exposure_ev);
        let visible = visible_differences(&reference, &test);
        let classification = classify(&self.visibility, &analysis, width as usize, Some(&visible));
        Ok(FrameError {
            classification,
            flip_mean: flip_mean(&reference, &test, width, height),
        })
    }
}

/// An effect's error with the effect off, against the same truth as its rows: RMSE and mean FLIP.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct OffError {
    pub rmse: f64,
    pub flip_mean: f64,
}

/// Whether a setting is nearer the truth than leaving the effect off: lower RMSE *and* lower
/// FLIP (issue 23). An effect whose default does not beat off teaches the wrong lesson. The off
/// row itself does not (the comparison is strict).
pub fn beats_off(rmse: f64, flip_mean: f64, off: OffError) -> bool {
    rmse < off.rmse && flip_mean < off.flip_mean
}

pub(crate) fn median(mut values: Vec<f64>) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    Some(values[values.len() / 2])
}

/// The median over frames of the summed GPU ms of the passes `keep` picks (frames without
/// timestamps for them skipped).
pub(crate) fn passes_ms(
    stats: &[crate::frame::FrameStats],
    keep: &dyn Fn(&str) -> bool,
) -> Option<f64> {
    let per_frame: Vec<f64> = stats
        .iter()
        .filter_map(|s| {
            let times: Vec<f64> = s
                .passes
                .iter()
                .filter(|p| keep(&p.name))
                .filter_map(|p| p.gpu_ms)
                .collect();
            (!times.is_empty()).then(|| times.iter().sum())
        })
        .collect();
    median(per_frame)
}

/// The frame an effect's sweep measures on: one frame in flight, and none of the other
/// effects that would move its pixels (exposure adaptation, bloom, the lens effects, AA, the
/// lens and time effects); the post chain's image kept for readback.
pub(crate) fn isolated(base: &Config) -> Config {
    Config {
        frames_in_flight: 1,
        exposure: None,
        bloom: None,
        vignette: None,
        fisheye: None,
        taa: None,
        fxaa: None,
        motion_blur: None,
        dof: None,
        god_rays: None,
        keep_post: true,
        ..*base
    }
}

/// The running mean of HDR images (f64 sums): the references that average renders.
#[derive(Default)]
pub(crate) struct HdrMean {
    sum: Vec<[f64; 4]>,
    count: u32,
}

impl HdrMean {
    pub(crate) fn add(&mut self, image: &[[f32; 4]]) {
        if self.sum.is_empty() {
            self.sum = vec![[0.0; 4]; image.len()];
        }
        for (s, p) in self.sum.iter_mut().zip(image) {
            for c in 0..4 {
                s[c] += f64::from(p[c]);
            }
        }
        self.count += 1;
    }

    pub(crate) fn mean(&self) -> Vec<[f32; 4]> {
        let n = f64::from(self.count.max(1));
        self.sum.iter().map(|s| s.map(|c| (c / n) as f32)).collect()
    }
}

/// Renders `frames` frames and returns the median (shadow + forward, shadow) GPU ms.
fn timed_frames(
    context: &Context,
    renderer: &mut Renderer,
    frames: usize,
) -> Result<(Option<f64>, Option<f64>)> {
    let device = &context.device;
    let mut stats = Vec::new();
    for _ in 0..frames {
        stats.extend(renderer.render(context)?);
    }
    stats.extend(renderer.finish(device)?);
    let pass = |s: &crate::frame::FrameStats, name: &str| {
        s.passes
            .iter()
            .find(|p| p.name == name)
            .and_then(|p| p.gpu_ms)
    };
    let total = stats
        .iter()
        .filter_map(|s| Some(pass(s, "shadow")? + pass(s, "forward")?))
        .collect();
    let shadow = stats.iter().filter_map(|s| pass(s, "shadow")).collect();
    Ok((median(total), median(shadow)))
}

/// Every combination of `grid` on `scene` with `base`'s view and `params`' shading;
/// `progress(done, total)` after each row.
pub fn sweep_shadows(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    grid: &ShadowGrid,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ShadowSweep> {
    let total = grid.len();
    let mut rows = Vec::with_capacity(total);
    let mut truth: Option<Truth> = None;
    let mut receivers = (0, 0);
    for &size in &grid.sizes {
        let mut renderer = Renderer::new(context, scene, analysed_at_size(base, size))?;
        renderer.params = *params;
        renderer.params.shadows.receiver_plane = grid.receiver_plane;
        let result = (|| -> Result<()> {
            timed_frames(context, &mut renderer, 1)?;
            if truth.is_none() {
                truth = Some(truth_of_frame(context, scene, &mut renderer)?);
            }
            let truth = truth.as_ref().unwrap();
            rows_at_size(context, &mut renderer, truth, grid, size, &mut |row, c| {
                receivers = (c.receivers, c.truly_shadowed);
                rows.push(row);
                progress(rows.len(), total);
            })
        })();
        renderer.destroy(&context.device)?;
        result?;
    }
    mark_beats_off(&mut rows);
    let best = best_per_size(&rows, &grid.sizes);
    Ok(ShadowSweep {
        scene: scene.path.display().to_string(),
        width: base.width,
        height: base.height,
        receivers: receivers.0,
        truly_shadowed: receivers.1,
        rows,
        best,
    })
}

/// `base` with the analysis outputs, one frame in flight and a shadow map of `size` texels.
fn analysed_at_size(base: &Config, size: u32) -> Config {
    Config {
        analysis: true,
        frames_in_flight: 1,
        shadows: Some(shadow::Config {
            size,
            ..base.shadows.unwrap_or_default()
        }),
        ..*base
    }
}

/// The truth of the view of the renderer's last frame (finished), from its analysis outputs.
fn truth_of_frame(context: &Context, scene: &Scene, renderer: &mut Renderer) -> Result<Truth> {
    let analysis = renderer
        .read_analysis(&context.device)?
        .expect("created with analysis");
    Truth::new(scene, &analysis)
}

/// Every bias × normal offset × filter of `grid` on `renderer` (created with a map of `size`),
/// measured against `truth`; `row(r, classification)` after each.
fn rows_at_size(
    context: &Context,
    renderer: &mut Renderer,
    truth: &Truth,
    grid: &ShadowGrid,
    size: u32,
    row: &mut dyn FnMut(ShadowRow, &Classification),
) -> Result<()> {
    for &bias in &grid.biases {
        for &normal_offset in &grid.normal_offsets {
            for &filter in &grid.filters {
                renderer.params.shadows.bias = bias;
                renderer.params.shadows.normal_offset = normal_offset;
                renderer.params.shadows.filter = filter;
                let times = timed_frames(context, renderer, TIMED_FRAMES)?;
                let error = truth.measure(context, renderer)?;
                let measured = ShadowRow::new(size, &renderer.params.shadows, times, &error);
                row(measured, &error.classification);
            }
        }
    }
    Ok(())
}

impl ShadowRow {
    /// The row of one setting: the map `size`, the shadow settings, the (shadow + forward,
    /// shadow) GPU ms and the frame's error; `beats_off` is filled once every row is measured.
    fn new(
        size: u32,
        shadows: &shadow::Params,
        (gpu_ms, shadow_ms): (Option<f64>, Option<f64>),
        error: &FrameError,
    ) -> ShadowRow {
        let c = &error.classification;
        ShadowRow {
            size,
            bias_constant: shadows.bias.constant,
            bias_slope: shadows.bias.slope,
            normal_offset: shadows.normal_offset,
            filter: shadows.filter.name(),
            receiver_plane: shadows.receiver_plane,
            gpu_ms,
            shadow_ms,
            acne_pct: c.acne_pct(),
            leak_pct: c.leak_pct(),
            misclassified_pct: c.misclassified_pct(),
            flip_mean: error.flip_mean,
            acne_pixels: c.acne_pixels,
            acne_clusters: c.acne_clusters,
            acne_pixels_raw: c.acne_pixels_raw,
            leak_pixels: c.leak_pixels,
            edge_pixels: c.edge_pixels,
            beats_off: None,
        }
    }
}

/// Each row's `beats_off`: against PCF off, the row with the same map, bias and offset and a
/// single comparison.
fn mark_beats_off(rows: &mut [ShadowRow]) {
    let unfiltered: Vec<Option<(f64, f64)>> = rows
        .iter()
        .map(|r| {
            rows.iter()
                .find(|o| {
                    o.filter == "none"
                        && o.size == r.size
                        && o.bias_constant == r.bias_constant
                        && o.bias_slope == r.bias_slope
                        && o.normal_offset == r.normal_offset
                        && o.receiver_plane == r.receiver_plane
                })
                .map(|o| (o.misclassified_pct, o.flip_mean))
        })
        .collect();
    for (row, off) in rows.iter_mut().zip(unfiltered) {
        row.beats_off = off.map(|(mis, flip)| row.misclassified_pct < mis && row.flip_mean < flip);
    }
}

/// Per size of `sizes`, the row with the lowest misclassified_pct.
fn best_per_size(rows: &[ShadowRow], sizes: &[u32]) -> Vec<ShadowRow> {
    sizes
        .iter()
        .filter_map(|&size| {
            rows.iter()
                .filter(|r| r.size == size)
                .min_by(|a, b| a.misclassified_pct.total_cmp(&b.misclassified_pct))
                .cloned()
        })
        .collect()
}

/// The classification map of one setting (`sweep shadows --map`): `scene` under `base` with the
/// shadow settings `shadows`, each receiver coloured by
/// [`crate::reference::shadows::classification_map`] (lit white, shadowed grey, acne inside lit
/// regions red, at boundaries yellow, leaks blue, no receiver black).
pub fn classification_image(
    context: &Context,
    scene: &Scene,
    base: &Config,
    shadows: &shadow::Params,
) -> Result<image::RgbImage> {
    let config = Config {
        analysis: true,
        frames_in_flight: 1,
        ..*base
    };
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params.shadows = *shadows;
    let analysis = renderer
        .render(context)
        .and_then(|_| renderer.finish(&context.device))
        .and_then(|_| renderer.read_analysis(&context.device));
    renderer.destroy(&context.device)?;
    let analysis = analysis?.expect("created with analysis");
    let truth = Truth::new(scene, &analysis)?;
    let width = base.width as usize;
    let pixels = crate::reference::shadows::classification_map(&truth.visibility, &analysis, width);
    Ok(image::RgbImage::from_raw(base.width, base.height, pixels).expect("one pixel per receiver"))
}

/// An HDR frame of `width`×`height` texels through `tonemap`'s curve, as the sRGB8 picture a
/// sweep's `--images` writes.
pub fn display_image(
    hdr: &[[f32; 4]],
    tonemap: crate::passes::tonemap::Params,
    (width, height): (u32, u32),
) -> image::RgbImage {
    let rgb = display_rgb8(hdr, tonemap.operator, tonemap.exposure_ev);
    image::RgbImage::from_raw(width, height, rgb).expect("one pixel per texel")
}
