//! The SSAO sweep: every estimator × samples × noise × blur × resolution on one view, each
//! measured against the ray-traced ambient occlusion of the same pixels
//! ([`crate::reference::ao`], same radius) for error, and timed on the GPU.
//!
//! **Measures** (over the pixels where something is drawn; AO as the forward pass applies it,
//! so a half-resolution row is judged after its depth-aware upsample):
//! - `rmse`, `mae`: root-mean-square and mean absolute difference to the truth;
//! - `bias`: the mean signed difference (> 0: too open);
//! - `banding`: the RMS of the error's structure between 4 and 8 pixels: the error
//!   box-filtered over 4×4 minus the same over 8×8 (both over drawn pixels only). The 4×4 mean
//!   is exactly the rotation noise's tile, so the noise, whose 16 rotations it averages, leaves
//!   little there; the 8×8 mean keeps what varies more slowly than 8 pixels, the estimator's
//!   bias around contacts (R = 0.5 m is about 15 pixels at 320×180 in the default view). What
//!   remains is error that steps within a few pixels and stays: the contours of a kernel that
//!   is the same at every pixel (each of its N samples switching on at its own distance), halos
//!   along silhouettes. It cannot separate those steps from the estimator's own error structure
//!   at the same scale, so a banded and a noisy row of one estimator differ by 10–30 % here,
//!   not by a factor; the pictures in docs/effects/ssao.md show the difference the number summarises.
//!
//! `gpu_ms` is the `ssao` and `ssao_blur` passes' median time; `prepass_ms` the depth prepass's
//! (which SSAO needs and the forward pass's EQUAL test partly pays back).

use crate::error::Result;
use crate::frame::{Analysis, Config, DebugView, FrameParams, Renderer};
use crate::passes::ssao::{self, Blur, Method, Resolution};
use crate::reference::ao::{ray_traced_ao, AoSettings};
use crate::reference::bvh::{scene_triangles, Bvh};
use crate::scene::camera::View;
use crate::scene::Scene;
use crate::vk::Context;

/// Frames timed per row (after one untimed frame that compiles the pipelines).
const TIMED_FRAMES: usize = 5;
/// The banding measure's two box widths, pixels (see the module notes): the rotation tile and
/// twice it.
const BANDING_FINE: usize = 4;
const BANDING_COARSE: usize = 8;

/// The ray-traced AO of one view and each pixel's view depth (None: nothing drawn).
pub struct AoTruth {
    pub width: u32,
    pub height: u32,
    pub ao: Vec<Option<f32>>,
    pub view_depth: Vec<Option<f32>>,
}

impl AoTruth {
    /// Traces `settings.rays` rays per drawn pixel of `analysis` (a frame of `view`).
    pub fn new(
        scene: &Scene,
        analysis: &Analysis,
        view: &View,
        (width, height): (u32, u32),
        settings: &AoSettings,
    ) -> AoTruth {
        let bvh = Bvh::new(scene_triangles(scene));
        let ao = ray_traced_ao(&bvh, analysis, scene.bounds.radius(), settings);
        let view_depth = analysis
            .position
            .iter()
            .map(|p| {
                (p[3] != 0.0).then(|| {
                    let world = glam::Vec3::new(p[0], p[1], p[2]);
                    -view.view_from_world.transform_point3(world).z
                })
            })
            .collect();
        AoTruth {
            width,
            height,
            ao,
            view_depth,
        }
    }

    /// The GPU's AO as the forward pass applies it, per pixel of this view.
    pub fn applied(&self, image: &ssao::AoImage) -> Vec<f32> {
        image.at_frame(self.width, self.height, &self.view_depth)
    }

    /// The error measures of `gpu` (per pixel, as [`AoTruth::applied`] gives) against the truth.
    pub fn error(&self, gpu: &[f32]) -> AoError {
        let (w, h) = (self.width as usize, self.height as usize);
        let error: Vec<Option<f64>> = self
            .ao
            .iter()
            .zip(gpu)
            .map(|(t, &g)| t.map(|t| f64::from(g) - f64::from(t)))
            .collect();
        let drawn: Vec<f64> = error.iter().flatten().copied().collect();
        let n = drawn.len().max(1) as f64;
        let fine = box_mean(&error, w, h, BANDING_FINE);
        let coarse = box_mean(&error, w, h, BANDING_COARSE);
        let structure: Vec<f64> = (0..w * h)
            .filter(|&i| error[i].is_some())
            .filter_map(|i| Some(fine[i]? - coarse[i]?))
            .collect();
        AoError {
            pixels: drawn.len(),
            rmse: (drawn.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
            mae: drawn.iter().map(|e| e.abs()).sum::<f64>() / n,
            bias: drawn.iter().sum::<f64>() / n,
            banding: (structure.iter().map(|e| e * e).sum::<f64>() / structure.len().max(1) as f64)
                .sqrt(),
        }
    }
}

/// The mean of the defined values in the `size`×`size` box around each pixel (None where the
/// box holds none), by summed-area tables.
fn box_mean(values: &[Option<f64>], w: usize, h: usize, size: usize) -> Vec<Option<f64>> {
    let mut sum = vec![0.0f64; (w + 1) * (h + 1)];
    let mut count = vec![0u32; (w + 1) * (h + 1)];
    for y in 0..h {
        for x in 0..w {
            let (v, c) = values[y * w + x].map_or((0.0, 0), |v| (v, 1));
            let i = (y + 1) * (w + 1) + x + 1;
            sum[i] = v + sum[i - 1] + sum[i - (w + 1)] - sum[i - (w + 1) - 1];
            count[i] = c + count[i - 1] + count[i - (w + 1)] - count[i - (w + 1) - 1];
        }
    }
    let half = size / 2;
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (x0, x1) = (x.saturating_sub(half), (x + size - half).min(w));
            let (y0, y1) = (y.saturating_sub(half), (y + size - half).min(h));
            let at = |x: usize, y: usize| y * (w + 1) + x;
            let s = sum[at(x1, y1)] - sum[at(x0, y1)] - sum[at(x1, y0)] + sum[at(x0, y0)];
            let c = count[at(x1, y1)] + count[at(x0, y0)] - count[at(x0, y1)] - count[at(x1, y0)];
            out.push((c > 0).then(|| s / f64::from(c)));
        }
    }
    out
}

/// Error of one setting against the truth.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct AoError {
    pub pixels: usize,
    pub rmse: f64,
    pub mae: f64,
    pub bias: f64,
    pub banding: f64,
}

#[derive(Clone, Debug)]
pub struct SsaoGrid {
    pub methods: Vec<Method>,
    pub samples: Vec<u32>,
    pub noise: Vec<bool>,
    pub blurs: Vec<Blur>,
    pub resolutions: Vec<Resolution>,
    pub rays: u32,
}

impl SsaoGrid {
    pub fn len(&self) -> usize {
        self.methods.len()
            * self.samples.len()
            * self.noise.len()
            * self.blurs.len()
            * self.resolutions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every row's SSAO settings, in the sweep's order: estimator, then samples, noise, blur
    /// and resolution (the last varying fastest).
    pub fn configs(&self) -> Vec<ssao::Config> {
        let mut configs = Vec::with_capacity(self.len());
        for &method in &self.methods {
            for &samples in &self.samples {
                for &noise in &self.noise {
                    for &blur in &self.blurs {
                        for &resolution in &self.resolutions {
                            configs.push(ssao::Config {
                                method,
                                samples,
                                noise,
                                blur,
                                resolution,
                            });
                        }
                    }
                }
            }
        }
        configs
    }
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct SsaoRow {
    pub method: &'static str,
    pub samples: u32,
    pub noise: bool,
    pub blur: &'static str,
    pub resolution: &'static str,
    pub gpu_ms: Option<f64>,
    pub prepass_ms: Option<f64>,
    pub rmse: f64,
    pub mae: f64,
    pub bias: f64,
    pub banding: f64,
    /// Lower RMSE and lower mean absolute error than no AO at all (the sweep's `off`; the AO
    /// buffer has no FLIP of its own, so MAE stands in for it).
    pub beats_off: bool,
}

/// The classic setting the goal is measured against, and the best ≤ 16-sample row.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Goal {
    /// hemisphere, 64 samples, 4×4 noise, box blur, full resolution (the tutorial's setting).
    pub classic: Option<SsaoRow>,
    /// The cheapest row with ≤ 16 samples whose RMSE is at most the classic's.
    pub winner: Option<SsaoRow>,
    /// Whether that row also costs less GPU time than the classic.
    pub met: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct SsaoSweep {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub radius: f32,
    pub rays: u32,
    pub pixels: usize,
    /// The error of SSAO off (a visibility of 1 everywhere) against the same truth.
    pub off: AoError,
    pub rows: Vec<SsaoRow>,
    /// Rows on the Pareto front of (gpu_ms, rmse), by increasing cost.
    pub pareto: Vec<SsaoRow>,
    pub goal: Goal,
}

/// Renders one frame of `config` (+ SSAO `ssao`) and reads its analysis and AO.
fn render_ao(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    ssao_config: ssao::Config,
    frames: usize,
) -> Result<(Renderer, Vec<crate::frame::FrameStats>)> {
    let config = Config {
        frames_in_flight: 1,
        analysis: true,
        msaa: None,
        debug: Some(DebugView::Ao),
        exposure: None,
        bloom: None,
        vignette: None,
        fisheye: None,
        ssao: Some(ssao_config),
        ..*base
    };
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params = *params;
    let mut stats = Vec::new();
    let result = (|| -> Result<()> {
        renderer.render(context)?;
        renderer.finish(&context.device)?;
        for _ in 0..frames {
            stats.extend(renderer.render(context)?);
        }
        stats.extend(renderer.finish(&context.device)?);
        Ok(())
    })();
    match result {
        Ok(()) => Ok((renderer, stats)),
        Err(e) => {
            renderer.destroy(&context.device)?;
            Err(e)
        }
    }
}

/// One SSAO frame of `scene` measured against `truth` (which must be of the same view and
/// size): its error and the frame's renderer, destroyed.
pub fn measure(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    ssao_config: ssao::Config,
    truth: &AoTruth,
) -> Result<(AoError, Vec<f32>)> {
    let (mut renderer, _) = render_ao(context, scene, base, params, ssao_config, 0)?;
    let image = renderer.read_ao(&context.device);
    renderer.destroy(&context.device)?;
    let applied = truth.applied(&image?);
    Ok((truth.error(&applied), applied))
}

/// The truth for `scene`'s view under `base` (one analysis frame with SSAO off).
pub fn truth(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    settings: &AoSettings,
) -> Result<AoTruth> {
    let config = Config {
        frames_in_flight: 1,
        analysis: true,
        msaa: None,
        debug: None,
        exposure: None,
        bloom: None,
        vignette: None,
        fisheye: None,
        ssao: None,
        ..*base
    };
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params = *params;
    let analysis = renderer
        .render(context)
        .and_then(|_| renderer.finish(&context.device))
        .and_then(|_| renderer.read_analysis(&context.device));
    let view = renderer.view;
    renderer.destroy(&context.device)?;
    let analysis = analysis?.expect("created with analysis");
    Ok(AoTruth::new(
        scene,
        &analysis,
        &view,
        (base.width, base.height),
        settings,
    ))
}

fn pass_ms(stats: &[crate::frame::FrameStats], names: &[&str]) -> Option<f64> {
    crate::sweep::passes_ms(stats, &|n| names.contains(&n))
}

/// What a sweep hands back besides its rows: the truth and each row's applied AO, per pixel,
/// for pictures (`sweep ssao --images`).
pub type Images<'a> = &'a mut dyn FnMut(&str, &[Option<f32>]);

/// Every row of `grid` on `scene`'s view under `base`; `progress(done, total)` after each;
/// `images(name, values)` with the truth ("truth") and each row's AO as applied.
pub fn sweep_ssao(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    grid: &SsaoGrid,
    progress: &mut dyn FnMut(usize, usize),
    images: Images,
) -> Result<SsaoSweep> {
    let settings = AoSettings {
        radius: params.ssao.radius,
        rays: grid.rays,
        seed: 1,
    };
    let truth = truth(context, scene, base, params, &settings)?;
    images("truth", &truth.ao);
    // SSAO off: nothing occluded, a visibility of 1 at every pixel.
    let off = truth.error(&vec![1.0; truth.ao.len()]);
    let total = grid.len();
    let mut rows = Vec::with_capacity(total);
    for config in grid.configs() {
        let (mut row, drawn) = measure_row(context, scene, base, params, config, &truth)?;
        row.beats_off = row.rmse < off.rmse && row.mae < off.mae;
        images(&row_name(&config), &drawn);
        rows.push(row);
        progress(rows.len(), total);
    }
    let pareto = pareto(&rows);
    let goal = goal(&rows);
    Ok(SsaoSweep {
        scene: scene.path.display().to_string(),
        width: base.width,
        height: base.height,
        radius: params.ssao.radius,
        rays: grid.rays,
        pixels: truth.ao.iter().flatten().count(),
        off,
        rows,
        pareto,
        goal,
    })
}

/// One row: `config`'s AO timed over the sweep's frames and measured against `truth`
/// (`beats_off` left false for the caller, who has the off row), and the AO as applied at the
/// drawn pixels (None elsewhere).
fn measure_row(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    config: ssao::Config,
    truth: &AoTruth,
) -> Result<(SsaoRow, Vec<Option<f32>>)> {
    let (mut renderer, stats) = render_ao(context, scene, base, params, config, TIMED_FRAMES)?;
    let image = renderer.read_ao(&context.device);
    renderer.destroy(&context.device)?;
    let applied = truth.applied(&image?);
    let error = truth.error(&applied);
    let drawn: Vec<Option<f32>> = truth
        .ao
        .iter()
        .zip(&applied)
        .map(|(t, &a)| t.map(|_| a))
        .collect();
    let row = SsaoRow {
        method: config.method.name(),
        samples: config.samples,
        noise: config.noise,
        blur: config.blur.name(),
        resolution: resolution_name(config.resolution),
        gpu_ms: pass_ms(&stats, &["ssao", "ssao_blur"]),
        prepass_ms: pass_ms(&stats, &["prepass"]),
        rmse: error.rmse,
        mae: error.mae,
        bias: error.bias,
        banding: error.banding,
        beats_off: false,
    };
    Ok((row, drawn))
}

/// The name of a resolution in rows and file names.
fn resolution_name(resolution: Resolution) -> &'static str {
    match resolution {
        Resolution::Full => "full",
        Resolution::Half => "half",
    }
}

/// The pictures of `sweep ssao --images`, from the sweep's `images` callback: each AO as grey
/// (255 open; background black) and, after the first (the truth), each row's difference to the
/// truth (twice the difference around mid-grey: darker where SSAO occludes too much).
pub struct AoPictures {
    width: u32,
    height: u32,
    truth: Option<Vec<Option<f32>>>,
}

impl AoPictures {
    /// Pictures of `width`×`height` pixels.
    pub fn new(width: u32, height: u32) -> AoPictures {
        AoPictures {
            width,
            height,
            truth: None,
        }
    }

    /// The files of one callback, by file name: `NAME.png`, and `NAME-error.png` for every call
    /// after the first (whose values are kept as the truth).
    pub fn of(&mut self, name: &str, values: &[Option<f32>]) -> Vec<(String, image::GrayImage)> {
        let grey = |v: Option<f32>| v.map_or(0, |v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
        let (width, height) = (self.width, self.height);
        let picture = |pixels: Vec<u8>| {
            image::GrayImage::from_raw(width, height, pixels).expect("one value per pixel")
        };
        let mut files = vec![(
            format!("{name}.png"),
            picture(values.iter().map(|&v| grey(v)).collect()),
        )];
        match &self.truth {
            None => self.truth = Some(values.to_vec()),
            Some(t) => {
                let diff = t
                    .iter()
                    .zip(values)
                    .map(|(t, v)| match (t, v) {
                        (Some(t), Some(v)) => {
                            ((v - t) * 2.0 * 127.5 + 127.5).clamp(0.0, 255.0) as u8
                        }
                        _ => 128,
                    })
                    .collect();
                files.push((format!("{name}-error.png"), picture(diff)));
            }
        }
        files
    }
}

/// A row's file-name-safe label: `horizon-16-noise-bilateral-full`.
pub fn row_name(config: &ssao::Config) -> String {
    format!(
        "{}-{}-{}-{}-{}",
        config.method.name(),
        config.samples,
        if config.noise { "noise" } else { "fixed" },
        config.blur.name(),
        resolution_name(config.resolution)
    )
}

/// The rows no other row beats on both GPU time and RMSE, by increasing time.
fn pareto(rows: &[SsaoRow]) -> Vec<SsaoRow> {
    let mut timed: Vec<&SsaoRow> = rows.iter().filter(|r| r.gpu_ms.is_some()).collect();
    let cost = |r: &SsaoRow| r.gpu_ms.unwrap_or(f64::INFINITY);
    timed.sort_by(|a, b| cost(a).total_cmp(&cost(b)).then(a.rmse.total_cmp(&b.rmse)));
    let mut front: Vec<SsaoRow> = Vec::new();
    for row in timed {
        if front.last().is_none_or(|last| row.rmse < last.rmse) {
            front.push(row.clone());
        }
    }
    front
}

fn goal(rows: &[SsaoRow]) -> Goal {
    let classic = rows
        .iter()
        .find(|r| {
            r.method == "hemisphere"
                && r.samples == 64
                && r.noise
                && r.blur == "box"
                && r.resolution == "full"
        })
        .cloned();
    let winner = classic.as_ref().and_then(|c| {
        rows.iter()
            .filter(|r| r.samples <= 16 && r.rmse <= c.rmse)
            .min_by(|a, b| {
                let cost = |r: &SsaoRow| r.gpu_ms.unwrap_or(f64::INFINITY);
                cost(a).total_cmp(&cost(b))
            })
            .cloned()
    });
    let met = match (&classic, &winner) {
        (Some(c), Some(w)) => matches!((w.gpu_ms, c.gpu_ms), (Some(a), Some(b)) if a < b),
        _ => false,
    };
    Goal {
        classic,
        winner,
        met,
    }
}
