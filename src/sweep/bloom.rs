//! `avance sweep bloom`: each bloom setting against the exact convolution it approximates, with
//! its GPU time. The scene's HDR image is rendered once per resolution (no post pass); every row
//! then runs only the bloom chain on exactly those half-float texels (the `upload` pass), so the
//! GPU and the f64 reference ([`crate::reference::bloom`]) see the same input:
//! - mip rows: the mean of N Gaussians of σ_k = √(4^(k+1) − 3/2) px, mixed in at the intensity;
//! - course rows: the bright pass of the full-resolution image blurred by a Gaussian of σ px, added.
//!
//! Error: RMSE of the linear HDR result, RMSE of the tonemapped display values (what the eye
//! gets, in [0, 1]), FLIP of the sRGB images (Hable at the default exposure), and the energy ratio
//! (GPU / input: 1 for an energy-conserving bloom).

use crate::error::Result;
use crate::frame::{Config, FrameParams, Renderer};
use crate::passes::bloom::{self, Method};
use crate::reference::bloom::{reference_course, reference_mip, Image};
use crate::reference::shadows::{display_rgb8, flip_mean};
use crate::scene::Scene;
use crate::vk::Context;

use super::median;

/// Frames timed per row (after two discarded: the first compiles and warms up); the GPU time is
/// their median. Lavapipe's per-frame times swing by ±20 %; seven frames steady the median.
const TIMED_FRAMES: usize = 7;
const DISCARDED_FRAMES: usize = 2;

#[derive(Clone, Debug)]
pub struct BloomGrid {
    /// Frame resolutions.
    pub sizes: Vec<(u32, u32)>,
    /// Mip-chain depths (mip rows).
    pub levels: Vec<u32>,
    /// Gaussian σ in full-resolution pixels (course rows).
    pub sigmas: Vec<f32>,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct BloomRow {
    pub method: &'static str,
    pub width: u32,
    pub height: u32,
    pub levels: Option<u32>,
    pub sigma: Option<f32>,
    pub intensity: f32,
    /// Sum of the bloom passes, median over the timed frames.
    pub gpu_ms: Option<f64>,
    pub rmse: f64,
    pub rmse_display: f64,
    pub flip_mean: f64,
    pub energy_ratio: f64,
    /// The frame without bloom against this row's truth (the same convolution): RMSE, FLIP.
    pub off: super::OffError,
    /// Lower RMSE and lower FLIP than `off` ([`super::beats_off`]).
    pub beats_off: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct BloomSweep {
    pub scene: String,
    pub rows: Vec<BloomRow>,
}

/// The scene's HDR image at `width`×`height`, without any post pass.
fn scene_hdr(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    (width, height): (u32, u32),
) -> Result<Vec<[f32; 4]>> {
    let config = Config {
        width,
        height,
        frames_in_flight: 1,
        exposure: None,
        bloom: None,
        vignette: None,
        fisheye: None,
        ..*base
    };
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params = *params;
    let result = renderer
        .render(context)
        .and_then(|_| renderer.read_hdr(&context.device));
    renderer.destroy(&context.device)?;
    result
}

/// Runs `config`'s bloom chain over `hdr`: (the result, the median GPU ms of its passes).
fn gpu_bloom(
    context: &Context,
    scene: &Scene,
    config: bloom::Config,
    params: &FrameParams,
    hdr: &[[f32; 4]],
    (width, height): (u32, u32),
) -> Result<(Vec<[f32; 4]>, Option<f64>)> {
    let config = Config {
        width,
        height,
        frames_in_flight: 1,
        shadows: None,
        hdr_input: true,
        bloom: Some(config),
        keep_post: true,
        ..Config::default()
    };
    let mut renderer = Renderer::new(context, scene, config)?;
    renderer.params = *params;
    renderer.set_hdr_input(hdr.to_vec());
    let result = (|| {
        let mut stats = Vec::new();
        for _ in 0..TIMED_FRAMES + DISCARDED_FRAMES {
            stats.extend(renderer.render(context)?);
        }
        stats.extend(renderer.finish(&context.device)?);
        let times: Vec<f64> = stats
            .iter()
            .skip(DISCARDED_FRAMES)
            .filter_map(|s| {
                let bloom = s.passes.iter().filter(|p| p.name.starts_with("bloom_"));
                bloom.map(|p| p.gpu_ms).sum::<Option<f64>>()
            })
            .collect();
        Ok((renderer.read_post(&context.device)?, median(times)))
    })();
    renderer.destroy(&context.device)?;
    result
}

fn to_image(texels: &[[f32; 4]], width: u32, height: u32) -> Image {
    let mut image = Image::new(width as usize, height as usize);
    image.texels = texels
        .iter()
        .map(|t| [t[0], t[1], t[2]].map(f64::from))
        .collect();
    image
}

fn to_texels(image: &Image) -> Vec<[f32; 4]> {
    image
        .texels
        .iter()
        .map(|t| [t[0] as f32, t[1] as f32, t[2] as f32, 1.0])
        .collect()
}

/// The row's error measures of `gpu` against `reference`, both over `input`.
fn measure(
    params: &FrameParams,
    input: &Image,
    gpu: &Image,
    reference: &Image,
) -> (f64, f64, f64, f64) {
    let (width, height) = (gpu.width as u32, gpu.height as u32);
    let n = (gpu.texels.len() * 3) as f64;
    let squares = |a: &Image, b: &Image, f: &dyn Fn(f64) -> f64| {
        a.texels
            .iter()
            .zip(&b.texels)
            .flat_map(|(p, q)| (0..3).map(move |c| (f(p[c]) - f(q[c])).powi(2)))
            .sum::<f64>()
    };
    let rmse = (squares(gpu, reference, &|x| x) / n).sqrt();
    let t = params.tonemap;
    let scale = f64::from(t.exposure_ev).exp2();
    let display = |x: f64| crate::color::tonemap::apply(t.operator, x * scale);
    let rmse_display = (squares(gpu, reference, &display) / n).sqrt();
    let (a, b) = (to_texels(reference), to_texels(gpu));
    let reference8 = display_rgb8(&a, t.operator, t.exposure_ev);
    let test8 = display_rgb8(&b, t.operator, t.exposure_ev);
    let flip = flip_mean(&reference8, &test8, width, height);
    let energy = |i: &Image| i.texels.iter().map(|p| p[0] + p[1] + p[2]).sum::<f64>();
    (
        rmse,
        rmse_display,
        flip,
        energy(gpu) / energy(input).max(f64::MIN_POSITIVE),
    )
}

/// Every row of `grid` on `scene`; `progress(done, total)` after each row.
pub fn sweep_bloom(
    context: &Context,
    scene: &Scene,
    base: &Config,
    params: &FrameParams,
    grid: &BloomGrid,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<BloomSweep> {
    let total = grid.sizes.len() * (grid.levels.len() + grid.sigmas.len());
    let mut rows = Vec::with_capacity(total);
    for &size in &grid.sizes {
        let hdr = scene_hdr(context, scene, base, params, size)?;
        let input = to_image(&hdr, size.0, size.1);
        let settings = grid
            .levels
            .iter()
            .map(|&l| (Method::Mip, Some(l), None))
            .chain(grid.sigmas.iter().map(|&s| (Method::Course, None, Some(s))));
        for setting in settings {
            let frame = RowInput {
                hdr: &hdr,
                input: &input,
                size,
            };
            rows.push(bloom_row(context, scene, params, &frame, setting)?);
            progress(rows.len(), total);
        }
    }
    Ok(BloomSweep {
        scene: scene.path.display().to_string(),
        rows,
    })
}

/// One resolution's input to every row: the scene's HDR texels, the same as an f64 image, and
/// the size.
struct RowInput<'a> {
    hdr: &'a [[f32; 4]],
    input: &'a Image,
    size: (u32, u32),
}

/// The row of one setting (method, mip levels, course σ) on `frame`: the GPU's bloom chain over
/// its texels against the reference convolution.
fn bloom_row(
    context: &Context,
    scene: &Scene,
    params: &FrameParams,
    frame: &RowInput,
    (method, levels, sigma): (Method, Option<u32>, Option<f32>),
) -> Result<BloomRow> {
    let size = frame.size;
    let mut p = *params;
    p.bloom = bloom::Params::default_for(method);
    if let Some(sigma) = sigma {
        p.bloom.sigma = sigma;
    }
    let levels = levels.map(|l| l.min(bloom::max_levels(size.0, size.1)));
    let config = bloom::Config {
        method,
        levels: levels.unwrap_or(1),
    };
    let (gpu, gpu_ms) = gpu_bloom(context, scene, config, &p, frame.hdr, size)?;
    let b = &p.bloom;
    let reference = reference_of(frame.input, config, b);
    let gpu = to_image(&gpu, size.0, size.1);
    let (rmse, rmse_display, flip_mean, energy_ratio) = measure(&p, frame.input, &gpu, &reference);
    let (off_rmse, _, off_flip, _) = measure(&p, frame.input, frame.input, &reference);
    let off = super::OffError {
        rmse: off_rmse,
        flip_mean: off_flip,
    };
    Ok(BloomRow {
        method: match method {
            Method::Mip => "mip",
            Method::Course => "course",
        },
        width: size.0,
        height: size.1,
        levels,
        sigma,
        intensity: b.intensity,
        gpu_ms,
        rmse,
        rmse_display,
        flip_mean,
        energy_ratio,
        off,
        beats_off: super::beats_off(rmse, flip_mean, off),
    })
}

/// The f64 convolution `config`'s bloom approximates over `input`, with the settings `b`.
fn reference_of(input: &Image, config: bloom::Config, b: &bloom::Params) -> Image {
    match config.method {
        Method::Mip => reference_mip(input, config.levels as usize, f64::from(b.intensity)),
        Method::Course => reference_course(
            input,
            f64::from(b.threshold),
            f64::from(b.knee),
            f64::from(b.sigma),
            f64::from(b.intensity),
        ),
    }
}

/// The resolutions `sweep bloom` runs unless told otherwise: `width`×`height` and its half
/// (rounded up).
pub fn default_sizes(width: u32, height: u32) -> Vec<(u32, u32)> {
    vec![(width, height), (width.div_ceil(2), height.div_ceil(2))]
}
