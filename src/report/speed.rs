//! The speed report's table (`avance report speed`): what each term of the frame costs, on and
//! off. Every row renders with the copy baseline, so each pass is also stated as a multiple of
//! a copy of the HDR target measured in the same row, beside the wall-clock time per frame
//! (which counts what lavapipe's timestamps miss: its compute dispatches). Rows run without the
//! post chain unless they turn part of it on. Here are the rows, the page's head and a measured
//! row's line; the command (`cli/speed.rs`) measures each row and writes the page.

use std::fmt::Write as _;

use crate::color::tonemap::Operator;
use crate::frame::{Baselines, Config, FrameParams, Toon};
use crate::passes::bloom;
use crate::passes::exposure;
use crate::passes::fisheye;
use crate::passes::resolve::{self, MsaaResolve};
use crate::passes::shadow::ShadowFilter;
use crate::passes::tonemap::DisplayEncoding;
use crate::passes::vignette;

use super::measure::{Feature, WARMUP_FRAMES};
use super::{DeviceReport, PassSummary};

/// One row: a term of the frame and the settings that turn it on (or, `--without`, off).
pub struct Row {
    pub term: &'static str,
    pub flags: &'static str,
    /// The scene's file under `assets/`.
    pub scene: &'static str,
    /// The features stripped from the scene ([`strip`](super::measure::strip)).
    pub without: Vec<Feature>,
    change: fn(&mut Config, &mut FrameParams),
}

impl Row {
    /// The row's settings at `width`×`height`: the copy baseline, no bloom, then the row's
    /// change, with `samples` for its MSAA.
    pub fn settings(&self, width: u32, height: u32, samples: u32) -> (Config, FrameParams) {
        let mut config = Config {
            width,
            height,
            baseline: Baselines::COPY,
            bloom: None,
            ..Config::default()
        };
        let mut params = FrameParams::default();
        (self.change)(&mut config, &mut params);
        if let Some(msaa) = &mut config.msaa {
            msaa.samples = samples;
        }
        (config, params)
    }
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

/// A row of the scene with every material and light feature, `without` some of them.
fn feature_row(term: &'static str, flags: &'static str, without: Vec<Feature>) -> Row {
    Row {
        term,
        flags,
        scene: "materials-lights.glb",
        without,
        change: |_, _| {},
    }
}

/// The rows in the table's order; the MSAA rows only where the device has more than one
/// sample (`samples`, its most).
pub fn rows(samples: u32) -> Vec<Row> {
    let mut rows = default_scene_rows();
    rows.extend(feature_rows());
    rows.extend(post_rows());
    if samples > 1 {
        rows.extend(msaa_rows());
    }
    rows
}

/// The default scene's rows: the default frame, the shadow filters, toon, the tone curves, the
/// hardware encoding.
fn default_scene_rows() -> Vec<Row> {
    vec![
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
    ]
}

/// Every material and light feature, then the same scene without each in turn.
fn feature_rows() -> Vec<Row> {
    vec![
        feature_row(
            "every material and light feature",
            "--scene materials-lights.glb",
            vec![],
        ),
        feature_row(
            "… without normal maps",
            "--without normal-maps",
            vec![Feature::NormalMaps],
        ),
        feature_row(
            "… without emissive textures",
            "--without emissive-textures",
            vec![Feature::EmissiveTextures],
        ),
        feature_row(
            "… without alpha mask",
            "--without alpha-mask",
            vec![Feature::AlphaMask],
        ),
        feature_row(
            "… without double-sided",
            "--without double-sided",
            vec![Feature::DoubleSided],
        ),
        feature_row(
            "… without point and spot lights",
            "--without local-lights",
            vec![Feature::LocalLights],
        ),
    ]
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

/// MSAA with each resolve (the sample count is set from the device, [`Row::settings`]).
fn msaa_rows() -> Vec<Row> {
    vec![
        row("MSAA, average resolve", "--msaa N", |c, _| {
            c.msaa = Some(resolve::Config {
                samples: 0,
                resolve: MsaaResolve::Average,
            })
        }),
        row(
            "MSAA, weighted resolve",
            "--msaa N --msaa-resolve weighted",
            |c, _| {
                c.msaa = Some(resolve::Config {
                    samples: 0,
                    resolve: MsaaResolve::Weighted,
                })
            },
        ),
    ]
}

/// The page's title, what the rows measure and how, on `device`, and the table's head.
pub fn head(width: u32, height: u32, frames: usize, device: &DeviceReport, samples: u32) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# What each term of the frame costs\n");
    let _ = writeln!(
        md,
        "`avance report speed`: {}×{}, {} frames per row after {} warm-up frames, two in flight, \
         on {} ({}, {}). Every row also runs the copy baseline (a fullscreen copy of the HDR \
         target), so each pass is given as a multiple of a copy measured in the same row. Medians \
         of GPU ms from timestamps{}; wall ms is the frame's wall-clock time (two frames in \
         flight: the device's throughput, including compute work the timestamps miss). Rows run \
         with `--bloom off` (no post pass) unless they turn an effect on.\n",
        width,
        height,
        frames,
        WARMUP_FRAMES,
        device.name,
        device.driver,
        device.driver_info,
        if device.device_type == "CPU" {
            "; on a CPU device (lavapipe) these are CPU times"
        } else {
            ""
        }
    );
    let _ = writeln!(md, "MSAA rows use {samples} samples.\n");
    let _ = writeln!(
        md,
        "| term | flags | forward ms | × copy | tonemap ms | × copy | other passes ms | copy ms | wall ms |\n\
         | --- | --- | ---: | ---: | ---: | ---: | --- | ---: | ---: |"
    );
    md
}

/// The table's line of `row`, from its passes' summaries and its wall-clock ms a frame: the
/// forward and tonemap passes in ms and copies, the other passes, the copy, the wall clock.
pub fn line(row: &Row, passes: &[PassSummary], wall_ms: f64) -> String {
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
    let mut md = String::new();
    let _ = writeln!(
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
        other_passes(passes, copy).join(", "),
        copy,
        wall_ms
    );
    md
}

/// The passes besides the forward pass, the tonemap and the copy, each in ms; the bloom's
/// passes summed into one entry, also in copies (of `copy` ms).
fn other_passes(passes: &[PassSummary], copy: f64) -> Vec<String> {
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
    others
}
