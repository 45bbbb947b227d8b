//! The exposure's hard cases, measured: chosen HDR frames (black, one firefly, non-finite
//! texels, the roadmap's corpus) uploaded into `hdr` and run through the auto exposure alone
//! and through the whole post chain, with what each left: the metered and adapted EV, the
//! texels the meter counted and excluded, non-finite or negative texels in the post chain's
//! output, and black pixels on the display.
//!
//! The same cases are asserted in `tests/post.rs`; here they are numbers for the report.

use crate::error::Result;
use crate::frame::{Config, FrameParams, Renderer};
use crate::passes::{bloom, exposure, fisheye, vignette};
use crate::scene::Scene;
use crate::vk::Context;

/// The dim background of the hard frames (a dark room: far from either end of the range).
const DARK: f32 = 0.01;

#[derive(Clone, Debug, serde::Serialize)]
pub struct HardCaseRow {
    /// Which frame.
    pub case: &'static str,
    /// Which passes: `exposure` (the meter and the tonemap), `post` (exposure, mip bloom,
    /// natural vignetting, a 150° equisolid fisheye), `course` (exposure and the course's
    /// bloom).
    pub chain: &'static str,
    /// The adapted exposure after two frames of this case (dt 0.1 s), stops.
    pub ev: f32,
    /// What the meter asked for, stops.
    pub target_ev: f32,
    /// `target_ev` minus the dark frame's (same chain): how far the case moved the meter.
    pub shift_ev: f32,
    /// Texels the meter binned and excluded in the last frame.
    pub finite: u32,
    pub non_finite: u32,
    /// Non-finite or negative texels in the post chain's output (None: the chain keeps none).
    pub post_bad: Option<usize>,
    /// Pixels of the display image that are black (0, 0, 0).
    pub display_black: usize,
    pub pixels: usize,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct HardCaseSweep {
    pub width: u32,
    pub height: u32,
    /// The meter's clamp, stops.
    pub ev_range: (f32, f32),
    pub rows: Vec<HardCaseRow>,
}

/// The roadmap's hard-case values, tiled over a dark frame on a 4-pixel checker of thirds.
pub const CORPUS: [f32; 12] = [
    0.0,
    -0.0,
    1e-7,
    6e-8,
    65504.0,
    65520.0,
    1e30,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::NAN,
    -3.0,
    1e6,
];

fn frame(case: &str, width: u32, height: u32) -> Vec<[f32; 4]> {
    let count = (width * height) as usize;
    let dark = [DARK, DARK, DARK, 1.0];
    let mut texels = vec![dark; count];
    match case {
        "dark" => {}
        "black" => texels.fill([0.0, 0.0, 0.0, 1.0]),
        "firefly" => texels[count / 2 + width as usize / 2] = [1e6, 1e6, 1e6, 1.0],
        "non-finite" => {
            for (i, v) in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30]
                .into_iter()
                .enumerate()
            {
                texels[(i * 97 + 13) % count] = [v, 0.5, 0.5, 1.0];
            }
        }
        "corpus" => {
            for (i, t) in texels.iter_mut().enumerate() {
                let (x, y) = (i as u32 % width, i as u32 / width);
                if (x / 4 + y / 4) % 3 == 0 {
                    let v = CORPUS[(i / 3) % CORPUS.len()];
                    *t = [v, 0.2, v, 1.0];
                }
            }
        }
        _ => unreachable!("no hard case {case}"),
    }
    texels
}

pub const CASES: [&str; 5] = ["dark", "black", "firefly", "non-finite", "corpus"];
pub const CHAINS: [&str; 3] = ["exposure", "post", "course"];

fn config_of(chain: &str, width: u32, height: u32) -> Config {
    let mut config = Config {
        width,
        height,
        frames_in_flight: 1,
        hdr_input: true,
        shadows: None,
        bloom: None,
        keep_post: true,
        exposure: Some(exposure::Config::default()),
        ..Config::default()
    };
    match chain {
        "exposure" => config.keep_post = false,
        "post" => {
            config.bloom = Some(bloom::Config {
                method: bloom::Method::Mip,
                levels: 5,
            });
            config.vignette = Some(vignette::Mode::Natural);
            config.fisheye = Some(fisheye::Config {
                model: fisheye::Model::Equisolid,
                fov_degrees: 150.0,
            });
        }
        "course" => {
            config.bloom = Some(bloom::Config {
                method: bloom::Method::Course,
                levels: 1,
            })
        }
        _ => unreachable!("no chain {chain}"),
    }
    config
}

/// Every case through every chain at `width`×`height`, two frames each (dt 0.1 s).
pub fn sweep_hard_cases(
    context: &Context,
    scene: &Scene,
    width: u32,
    height: u32,
    mut progress: impl FnMut(),
) -> Result<HardCaseSweep> {
    let mut rows = Vec::new();
    for chain in CHAINS {
        let mut dark_target = None;
        for case in CASES {
            let config = config_of(chain, width, height);
            let mut renderer = Renderer::new(context, scene, config)?;
            let result = measure_case(
                context,
                &mut renderer,
                &config,
                (case, chain),
                &mut dark_target,
            );
            renderer.destroy(&context.device)?;
            rows.push(result?);
            progress();
        }
    }
    Ok(HardCaseSweep {
        width,
        height,
        ev_range: FrameParams::default().exposure.range,
        rows,
    })
}

/// One case's frame through `renderer`'s chain (created with `config`), two frames: what the
/// meter and the post chain left. `dark_target` is the chain's dark frame's metered EV (set by
/// the first case, the dark frame itself).
fn measure_case(
    context: &Context,
    renderer: &mut Renderer,
    config: &Config,
    (case, chain): (&'static str, &'static str),
    dark_target: &mut Option<f32>,
) -> Result<HardCaseRow> {
    let (width, height) = (config.width, config.height);
    let params = FrameParams::default();
    renderer.params = FrameParams {
        bloom: match config.bloom {
            Some(b) => bloom::Params::default_for(b.method),
            None => params.bloom,
        },
        ..params
    };
    let texels = frame(case, width, height);
    for _ in 0..2 {
        renderer.set_hdr_input(texels.clone());
        renderer.params.exposure.dt = Some(0.1);
        renderer.render(context)?;
    }
    renderer.finish(&context.device)?;
    let metered = renderer
        .read_exposure(&context.device)?
        .expect("the chain meters");
    let post_bad = match config.keep_post {
        true => Some(
            renderer
                .read_post(&context.device)?
                .iter()
                .filter(|t| t[..3].iter().any(|c| !c.is_finite() || *c < 0.0))
                .count(),
        ),
        false => None,
    };
    let display = renderer.read_display(&context.device)?;
    let display_black = display.pixels().filter(|p| p.0[..3] == [0, 0, 0]).count();
    let dark = *dark_target.get_or_insert(metered.target_ev);
    Ok(HardCaseRow {
        case,
        chain,
        ev: metered.ev,
        target_ev: metered.target_ev,
        shift_ev: metered.target_ev - dark,
        finite: metered.finite,
        non_finite: metered.non_finite,
        post_bad,
        display_black,
        pixels: (width * height) as usize,
    })
}
