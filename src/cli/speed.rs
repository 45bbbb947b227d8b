//! `avance report speed`: what each term of the frame costs, on and off, in one run: every row
//! renders with the copy baseline, so each pass is also stated as a multiple of a copy of the
//! HDR target measured in the same row, and the wall-clock time per frame (which counts what
//! lavapipe's timestamps miss: its compute dispatches). Rows run without the post chain unless
//! they turn part of it on. Writes a markdown table (docs/speed-report.md).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Args;

use avance::color::tonemap::Operator;
use avance::frame::{Baselines, Config, FrameParams, Toon};
use avance::passes::bloom;
use avance::passes::exposure;
use avance::passes::fisheye;
use avance::passes::resolve::{self, MsaaResolve};
use avance::passes::shadow::ShadowFilter;
use avance::passes::tonemap::DisplayEncoding;
use avance::passes::vignette;
use avance::report::{summarize_passes, DeviceReport};
use avance::vk::Context;

use super::bench::{measure_wall, strip, Feature};

#[derive(Args)]
pub struct SpeedArgs {
    #[arg(long, default_value = "docs/speed-report.md")]
    out: PathBuf,
    #[arg(long, default_value_t = 1280)]
    width: u32,
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Frames measured per row (after the warm-up).
    #[arg(long, default_value_t = 30)]
    frames: usize,
}

/// One row: a term of the frame and the settings that turn it on (or, `--without`, off).
struct Row {
    term: &'static str,
    flags: &'static str,
    scene: &'static str,
    without: Vec<Feature>,
    change: fn(&mut Config, &mut FrameParams),
}

/// A row of the default scene: `change` turns its term on.
fn row(term: &'static str, flags: &'static str, change: fn(&mut Config, &mut FrameParams)) -> Row {
    Row {
        term,
        flags,
        scene: "default.glb",
        without: Vec::new(),
        change,
    }
}

fn rows(samples: u32) -> Vec<Row> {
    let features = |term, flags, without: Vec<Feature>| Row {
        term,
        flags,
        scene: "materials-lights.glb",
        without,
        change: |_, _| {},
    };
    let mut rows = vec![
        row("default (1 caster, no filter, Hable)", "", |_, _| {}),
        row("no shadow caster", "--shadows off", |c, _| c.shadows = None),
        row("PCF 3×3", "--pcf 3x3", |_, p| {
            p.shadows.filter = ShadowFilter::Pcf3x3
        }),
        row("PCF 5×5", "--pcf 5x5", |_, p| {
            p.shadows.filter = ShadowFilter::Pcf5x5
        }),
        row("Poisson 16", "--pcf poisson16", |_, p| {
            p.shadows.filter = ShadowFilter::Poisson16
        }),
        row(
            "receiver plane (PCF 3×3)",
            "--pcf 3x3 --receiver-plane",
            |_, p| {
                p.shadows.filter = ShadowFilter::Pcf3x3;
                p.shadows.receiver_plane = true;
            },
        ),
        row("toon, the course's", "--toon course", |_, p| {
            p.toon = Toon::Course
        }),
        row("toon, 4 bands", "--toon 4", |_, p| p.toon = Toon::Bands(4)),
        row("tone curve: none", "--tonemap none", |_, p| {
            p.tonemap.operator = Operator::None
        }),
        row("tone curve: ACES", "--tonemap aces", |_, p| {
            p.tonemap.operator = Operator::Aces
        }),
        row("tone curve: AgX", "--tonemap agx", |_, p| {
            p.tonemap.operator = Operator::Agx
        }),
        row("hardware sRGB encoding", "--encoding hardware", |c, _| {
            c.encoding = DisplayEncoding::Hardware
        }),
        features(
            "every material and light feature",
            "--scene materials-lights.glb",
            vec![],
        ),
        features(
            "… without normal maps",
            "--without normal-maps",
            vec![Feature::NormalMaps],
        ),
        features(
            "… without emissive textures",
            "--without emissive-textures",
            vec![Feature::EmissiveTextures],
        ),
        features(
            "… without alpha mask",
            "--without alpha-mask",
            vec![Feature::AlphaMask],
        ),
        features(
            "… without double-sided",
            "--without double-sided",
            vec![Feature::DoubleSided],
        ),
        features(
            "… without point and spot lights",
            "--without local-lights",
            vec![Feature::LocalLights],
        ),
    ];
    rows.extend(post_rows());
    if samples > 1 {
        rows.push(row("MSAA, average resolve", "--msaa N", |c, _| {
            c.msaa = Some(resolve::Config {
                samples: 0,
                resolve: MsaaResolve::Average,
            })
        }));
        rows.push(row(
            "MSAA, weighted resolve",
            "--msaa N --msaa-resolve weighted",
            |c, _| {
                c.msaa = Some(resolve::Config {
                    samples: 0,
                    resolve: MsaaResolve::Weighted,
                })
            },
        ));
    }
    rows
}

/// The post chain's rows: each effect on its own over the same frame.
fn post_rows() -> Vec<Row> {
    vec![
        row("mip bloom (the default frame)", "--bloom mip", |c, _| {
            c.bloom = Config::default().bloom
        }),
        row("the course's bloom", "--bloom course", |c, p| {
            c.bloom = Some(bloom::Config {
                method: bloom::Method::Course,
                levels: 1,
            });
            p.bloom = bloom::Params::default_for(bloom::Method::Course);
        }),
        row("auto exposure", "--exposure auto", |c, _| {
            c.exposure = Some(exposure::Config::default())
        }),
        row("natural vignetting", "--vignette natural", |c, _| {
            c.vignette = Some(vignette::Mode::Natural)
        }),
        row("fisheye", "--fisheye equisolid,160", |c, _| {
            c.fisheye = Some(fisheye::Config {
                model: fisheye::Model::Equisolid,
                fov_degrees: 160.0,
            })
        }),
    ]
}

pub fn speed_report(args: &SpeedArgs, context: &Context) -> anyhow::Result<()> {
    anyhow::ensure!(args.frames > 0, "--frames must be at least 1");
    let samples = *avance::frame::supported_msaa(&context.device)
        .last()
        .unwrap_or(&1);
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let device = DeviceReport::new(context);
    let mut md = String::new();
    writeln!(md, "# What each term of the frame costs\n")?;
    writeln!(
        md,
        "`avance report speed`: {}×{}, {} frames per row after {} warm-up frames, two in flight, \
         on {} ({}, {}). Every row also runs the copy baseline (a fullscreen copy of the HDR \
         target), so each pass is given as a multiple of a copy measured in the same row. Medians \
         of GPU ms from timestamps{}; wall ms is the frame's wall-clock time (two frames in \
         flight: the device's throughput, including compute work the timestamps miss). Rows run \
         with `--bloom off` (no post pass) unless they turn an effect on.\n",
        args.width,
        args.height,
        args.frames,
        super::bench::WARMUP_FRAMES,
        device.name,
        device.driver,
        device.driver_info,
        if device.device_type == "CPU" {
            "; on a CPU device (lavapipe) these are CPU times"
        } else {
            ""
        }
    )?;
    writeln!(md, "MSAA rows use {samples} samples.\n")?;
    writeln!(
        md,
        "| term | flags | forward ms | × copy | tonemap ms | × copy | other passes ms | copy ms | wall ms |\n\
         | --- | --- | ---: | ---: | ---: | ---: | --- | ---: | ---: |"
    )?;
    let rows = rows(samples);
    let bar = indicatif::ProgressBar::new(rows.len() as u64);
    for row in &rows {
        let mut scene = avance::scene::gltf::load(&assets.join(row.scene))?;
        for &feature in &row.without {
            strip(&mut scene, feature);
        }
        let mut config = Config {
            width: args.width,
            height: args.height,
            baseline: Baselines::COPY,
            bloom: None,
            ..Config::default()
        };
        let mut params = FrameParams::default();
        (row.change)(&mut config, &mut params);
        if let Some(msaa) = &mut config.msaa {
            msaa.samples = samples;
        }
        let (frames, wall_ms) = measure_wall(context, &scene, config, params, args.frames)
            .with_context(|| format!("row {:?}", row.term))?;
        let passes = summarize_passes(&frames);
        let median = |name: &str| {
            passes
                .iter()
                .find(|p| p.name == name)
                .and_then(|p| p.gpu_ms)
                .map(|s| s.median)
        };
        let copy = median("copy").unwrap_or(f64::NAN);
        let ms = |v: Option<f64>| v.map_or("—".into(), |v| format!("{v:.2}"));
        let ratio = |v: Option<f64>| v.map_or("—".into(), |v| format!("{:.2}", v / copy));
        let mut others: Vec<String> = passes
            .iter()
            .filter(|p| !["forward", "tonemap", "copy"].contains(&p.name.as_str()))
            .filter(|p| !p.name.starts_with("bloom_"))
            .filter_map(|p| Some(format!("{} {:.2}", p.name, p.gpu_ms?.median)))
            .collect();
        let bloom: Vec<f64> = passes
            .iter()
            .filter(|p| p.name.starts_with("bloom_"))
            .filter_map(|p| Some(p.gpu_ms?.median))
            .collect();
        if !bloom.is_empty() {
            let sum: f64 = bloom.iter().sum();
            others.push(format!(
                "bloom ({} passes) {sum:.2} = {:.2}× copy",
                bloom.len(),
                sum / copy
            ));
        }
        writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.1} |",
            row.term,
            match row.flags {
                "" => "—".to_string(),
                flags => format!("`{flags}`"),
            },
            ms(median("forward")),
            ratio(median("forward")),
            ms(median("tonemap")),
            ratio(median("tonemap")),
            others.join(", "),
            copy,
            wall_ms
        )?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    print!("{md}");
    super::create_parent(&args.out)?;
    std::fs::write(&args.out, &md).with_context(|| format!("writing {}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}
