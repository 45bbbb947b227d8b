//! `avance render`: one frame headless, written as PNG (and optionally the HDR buffer as EXR, a
//! debug view, a JSON report); and `avance graph`: the same frame's graph as text, without
//! rendering it.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;

use avance::color::tonemap::Operator;
use avance::frame::{Config, DebugView, FrameParams, FrameStats, Renderer};
use avance::graph::GraphReport;
use avance::report::{DeviceReport, RenderReport, SettingsReport};
use avance::scene::camera_path::CameraPath;
use avance::scene::Scene;
use avance::vk::{Context, Device};

use super::args::{finite_vec3, FrameArgs};
use super::{create_parent, load_scene, write_json};

#[derive(Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    #[arg(long, default_value = "out/render.png")]
    pub out: PathBuf,
    /// Also write a linear HDR image (before exposure) as OpenEXR: what the tonemap reads.
    #[arg(long)]
    pub exr: Option<PathBuf>,
    /// Which HDR image --exr writes: the forward pass's, or the post chain's output (what the
    /// tonemap reads; the forward pass's when no post pass is on).
    #[arg(long, value_enum, default_value_t = ExrStage::Post)]
    pub exr_stage: ExrStage,
    /// Frames to render, the last one written; with --exposure auto they adapt (the first frame
    /// applies its target at once; a single frame is a still, metered directly). With TAA the
    /// first pose is rendered 32 times first, so that a still is the settled history.
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// Scene time of the written frame, seconds: the file's animations are posed there, and
    /// each earlier frame dt before the next (so a still has the velocity of its last dt).
    /// Without it, frame i is at i·dt.
    #[arg(long, value_parser = super::args::finite_f32, allow_negative_numbers = true)]
    pub time: Option<f32>,
    /// Seconds between frames (exposure adaptation, camera path, animation).
    #[arg(long, default_value_t = 1.0 / 60.0, value_parser = super::args::finite_f32)]
    pub dt: f32,
    /// A camera path (JSON, docs/effects/exposure.md, "Camera paths") the frames follow, frame i at time i·dt.
    #[arg(long)]
    pub camera_path: Option<PathBuf>,
    /// Write a JSON report (device, settings, passes, cpu_record_us, graph, validation).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a debug view instead of the final image: the light's depth map, the shadow mask,
    /// the depth buffer, view-space normals, velocity or the AO buffer (with --ssao).
    #[arg(long, value_enum)]
    pub debug: Option<DebugView>,
    /// Move the camera by X,Y,Z (world units) between the warm-up frame and the written one, so
    /// that `--debug velocity` shows camera motion.
    #[arg(long, value_parser = finite_vec3, allow_negative_numbers = true)]
    pub move_camera: Option<glam::Vec3>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ExrStage {
    Forward,
    Post,
}

#[derive(Args)]
pub struct GraphArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    #[arg(long, value_enum)]
    pub debug: Option<DebugView>,
    /// Also write the graph as JSON (the `graph` object of `render --json`).
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// The configuration and parameters of a render: the flags, then what a debug view implies.
fn settings(frame: &FrameArgs, debug: Option<DebugView>, keep_post: bool) -> (Config, FrameParams) {
    let mut config = Config {
        frames_in_flight: 1,
        debug,
        ..frame.config()
    };
    // `--exr` of the post stage reads the post chain's image: keep it an image.
    config.keep_post = keep_post;
    if debug.is_some() {
        // The image written is the debug target itself: the post chain would be wasted work (and
        // would blur the shadow mask, which goes through the display image).
        config.exposure = None;
        config.bloom = None;
        config.vignette = None;
        config.fisheye = None;
    }
    let mut params = frame.params();
    if debug == Some(DebugView::ShadowMask) {
        // The mask is a visibility in [0, 1]: no exposure, no curve (sRGB-encoded in the PNG).
        params.tonemap.operator = Operator::None;
        params.tonemap.exposure_ev = 0.0;
    }
    (config, params)
}

pub fn render(context: &Context, args: &RenderArgs) -> anyhow::Result<()> {
    args.frame.check()?;
    anyhow::ensure!(args.frames >= 1, "--frames must be at least 1");
    anyhow::ensure!(args.dt >= 0.0, "--dt cannot be negative");
    let path = args
        .camera_path
        .as_deref()
        .map(CameraPath::load)
        .transpose()?;
    let scene = load_scene(&args.frame.scene)?;
    let device = &context.device;
    let keep_post = args.exr.is_some() && args.exr_stage == ExrStage::Post;
    let (config, mut params) = settings(&args.frame, args.debug, keep_post);
    params.exposure.dt = Some(args.dt);
    params.exposure.instant = args.frames == 1;
    let mut renderer = Renderer::new(context, &scene, config)?;
    renderer.params = params;
    let result = render_frames(context, &mut renderer, &scene, args, path.as_ref());
    let graph = renderer.graph_report();
    let params = renderer.params;
    renderer.destroy(device)?;
    let (stats, metered) = result?;
    print_table(&stats);
    println!("wrote {}", args.out.display());
    if let Some(path) = &args.json {
        let settings = match &metered {
            Some(state) => SettingsReport::new(&config, &params).metered(&config, &params, state),
            None => SettingsReport::new(&config, &params),
        };
        let report = RenderReport {
            device: DeviceReport::new(context),
            settings,
            scene: scene.path.display().to_string(),
            passes: stats.passes,
            cpu_record_us: stats.cpu_record_us,
            graph,
            validation: context.validation_report(),
        };
        write_json(path, &report)?;
    }
    Ok(())
}

/// The warm-up frames, then `--frames` timed ones along the camera path; writes the image (and
/// the EXR) and returns the last frame's stats with the metered exposure.
fn render_frames(
    context: &Context,
    renderer: &mut Renderer,
    scene: &Scene,
    args: &RenderArgs,
    path: Option<&CameraPath>,
) -> anyhow::Result<(FrameStats, Option<avance::passes::exposure::Metered>)> {
    let device = &context.device;
    let config = *renderer.config();
    // One frame first to warm the driver up: lavapipe (and others) compile pipelines on
    // first use, which would otherwise count as the pass's GPU time. With several frames,
    // the first of them is the warm-up.
    // Scene time of frame i (0: the warm-up): i·dt, or ending at --time on the last.
    let last = args.frames.max(2) - 1;
    let base = args.time.map_or(0.0, |t| t - last as f32 * args.dt);
    let time = |frame: u32| base + frame as f32 * args.dt;
    // With TAA, the history settles on the first pose first (taa::SETTLE_FRAMES frames).
    renderer.animate(&scene, time(0));
    if let Some(path) = &path {
        avance::viewer::follow(renderer, &scene, path, time(0));
    }
    let warm_up = match config.taa {
        Some(_) => avance::passes::taa::SETTLE_FRAMES,
        None => 1,
    };
    for _ in 0..warm_up {
        renderer.render(context)?;
        renderer.finish(device)?;
    }
    if let Some(step) = args.move_camera {
        let view = &mut renderer.view;
        view.position += step;
        view.view_from_world *= glam::Mat4::from_translation(-step);
    }
    let mut stats = None;
    for frame in 1..args.frames.max(2) {
        renderer.animate(&scene, time(frame));
        if let Some(path) = &path {
            avance::viewer::follow(renderer, &scene, path, time(frame));
        }
        renderer.render(context)?;
        stats = renderer.finish(device)?.pop().or(stats);
    }
    let stats = stats.context("the frame produced no stats")?;
    create_parent(&args.out)?;
    write_image(device, renderer, args)?;
    let metered = renderer.read_exposure(device)?;
    if let Some(state) = &metered {
        println!(
            "exposure: {:+.2} EV (target {:+.2}, metered log2 luminance {:.2}; {} texels, {} \
             non-finite)",
            state.ev, state.target_ev, state.scene_ev, state.finite, state.non_finite
        );
    }
    if let Some(exr) = &args.exr {
        let texels = match args.exr_stage {
            ExrStage::Forward => renderer.read_hdr(device)?,
            ExrStage::Post => renderer.read_post(device)?,
        };
        let hdr: Vec<f32> = texels.into_iter().flatten().collect();
        let image = image::Rgba32FImage::from_raw(config.width, config.height, hdr)
            .context("HDR readback size")?;
        create_parent(exr)?;
        image
            .save_with_format(exr, image::ImageFormat::OpenExr)
            .with_context(|| format!("writing {}", exr.display()))?;
    }
    Ok((stats, metered))
}

/// Writes `args.out`: the display image, or the debug view's target read back.
fn write_image(device: &Device, renderer: &mut Renderer, args: &RenderArgs) -> anyhow::Result<()> {
    let (width, height) = (renderer.config().width, renderer.config().height);
    let image: image::DynamicImage = match args.debug {
        Some(DebugView::ShadowMap) => {
            let (size, depth) = renderer.read_shadow_map(device)?.context(
                "--debug shadow-map: no light casts a shadow (is --shadows off, or has the scene \
                 no directional or spot light?)",
            )?;
            shadow_map_image(size, &depth).into()
        }
        Some(DebugView::Depth) => {
            let view = renderer.view;
            depth_image(&view, width, height, &renderer.read_depth(device)?).into()
        }
        Some(DebugView::Normals) => {
            normals_image(width, height, &renderer.read_normals(device)?).into()
        }
        Some(DebugView::Velocity) => {
            velocity_image(width, height, &renderer.read_velocity(device)?).into()
        }
        Some(DebugView::Ao) => {
            let ao = renderer.read_ao(device)?;
            ao_image(ao.width, ao.height, &ao.visibility).into()
        }
        Some(DebugView::ShadowMask) | None => renderer.read_display(device)?.into(),
    };
    image
        .save(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))
}

/// The AO buffer as grey, linear: 255 open, 0 fully occluded (not stretched, so two settings'
/// pictures compare). At its own resolution (half the frame's with `--ssao-resolution half`).
fn ao_image(width: u32, height: u32, ao: &[f32]) -> image::GrayImage {
    let pixels = ao
        .iter()
        .map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect();
    image::GrayImage::from_raw(width, height, pixels).expect("width × height AO values")
}

/// The shadow map as grey: the depths that hold geometry stretched over 0–254 (the far-plane
/// clear value 1.0 stays white), so the depth steps the lesson is about are visible.
fn shadow_map_image(size: u32, depth: &[f32]) -> image::GrayImage {
    let pixels = stretch(depth.iter().map(|&d| (d < 1.0).then_some(d)));
    image::GrayImage::from_raw(size, size, pixels).expect("size × size depths")
}

/// Values stretched over 0–254 between their minimum and maximum; None (nothing there) is 255.
fn stretch(values: impl Iterator<Item = Option<f32>> + Clone) -> Vec<u8> {
    let (lo, hi) = values
        .clone()
        .flatten()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let span = (hi - lo).max(f32::MIN_POSITIVE);
    values
        .map(|v| v.map_or(255, |v| (((v - lo) / span) * 254.0).round() as u8))
        .collect()
}

/// The depth buffer as grey by view distance (reversed-Z made linear through the inverse
/// projection): near dark, far light, nothing drawn (depth 0) white.
fn depth_image(
    view: &avance::scene::camera::View,
    width: u32,
    height: u32,
    depth: &[f32],
) -> image::GrayImage {
    let view_from_clip = view.clip_from_view.inverse();
    let distance = |d: f32| {
        let p = view_from_clip * glam::Vec4::new(0.0, 0.0, d, 1.0);
        -p.z / p.w
    };
    let pixels = stretch(depth.iter().map(|&d| (d > 0.0).then(|| distance(d))));
    image::GrayImage::from_raw(width, height, pixels).expect("width × height depths")
}

/// View-space normals as n · ½ + ½ in RGB; background black.
fn normals_image(width: u32, height: u32, normals: &[[f32; 3]]) -> image::RgbImage {
    let pixels = normals
        .iter()
        .flat_map(|n| match n == &[0.0; 3] {
            true => [0; 3],
            false => n.map(|c| ((c * 0.5 + 0.5) * 255.0).round() as u8),
        })
        .collect();
    image::RgbImage::from_raw(width, height, pixels).expect("width × height normals")
}

/// Velocity as red (x) and green (y) around mid-grey, scaled by the largest motion, which is
/// printed.
fn velocity_image(width: u32, height: u32, velocity: &[[f32; 2]]) -> image::RgbImage {
    let largest = velocity
        .iter()
        .map(|v| v[0].hypot(v[1]))
        .fold(0.0f32, f32::max);
    println!("largest velocity: {largest:.3} pixels");
    let scale = 127.0 / largest.max(f32::MIN_POSITIVE);
    let pixels = velocity
        .iter()
        .flat_map(|v| {
            let c = |x: f32| (128.0 + x * scale).round().clamp(0.0, 255.0) as u8;
            [c(v[0]), c(v[1]), 128]
        })
        .collect();
    image::RgbImage::from_raw(width, height, pixels).expect("width × height velocities")
}

pub fn graph(context: &Context, args: &GraphArgs) -> anyhow::Result<()> {
    let scene: Scene = load_scene(&args.frame.scene)?;
    let (config, _) = settings(&args.frame, args.debug, false);
    let renderer = Renderer::new(context, &scene, config)?;
    let report = renderer.graph_report();
    renderer.destroy(&context.device)?;
    print_graph(&report);
    if let Some(path) = &args.json {
        write_json(path, &report)?;
    }
    Ok(())
}

/// The graph as readable text: each pass with its reads, writes and barriers, then the targets.
pub fn print_graph(report: &GraphReport) {
    println!("passes (GPU order):");
    for (index, pass) in report.passes.iter().enumerate() {
        println!("  {}. {}", index + 1, pass.name);
        if !pass.reads.is_empty() {
            println!("       reads  {}", pass.reads.join(", "));
        }
        if !pass.writes.is_empty() {
            println!("       writes {}", pass.writes.join(", "));
        }
        for barrier in &pass.barriers {
            println!("       barrier: {barrier}");
        }
    }
    println!("targets:");
    let mut total = 0;
    for t in &report.targets {
        total += t.bytes;
        println!(
            "  {:<18} {:<26} {:>5}×{:<5} mips {} samples {} {:>9.2} MiB",
            t.name,
            t.format,
            t.width,
            t.height,
            t.mips,
            t.samples,
            t.bytes as f64 / (1 << 20) as f64
        );
    }
    println!(
        "{} targets, {:.2} MiB; {} barriers a frame",
        report.targets.len(),
        total as f64 / (1 << 20) as f64,
        report.barriers
    );
}

pub fn print_table(stats: &FrameStats) {
    println!("{:<18} {:>10}", "pass", "GPU ms");
    let mut total = 0.0;
    for pass in &stats.passes {
        match pass.gpu_ms {
            Some(ms) => {
                total += ms;
                println!("{:<18} {:>10.3}", pass.name, ms);
            }
            None => println!("{:<18} {:>10}", pass.name, "-"),
        }
    }
    println!("{:<18} {:>10.3}", "total", total);
    println!("CPU record+submit: {:.1} µs", stats.cpu_record_us);
}
