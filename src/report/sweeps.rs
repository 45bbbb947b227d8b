//! What each sweep's section of the page shows: its file and command, the facts worth a line,
//! the table's columns, its cost and its error, its default and why the default is what it is.
//! One function a sweep; `sweep_section.rs` writes the section from it.

use serde_json::Value;

use crate::passes;

use super::sweep_section::Sweep;

/// The row of the sweep file `json` that is the sweep `key`'s default (the first matching
/// [`Sweep::defaults`]); None for a key that is not a sweep's or a file without one.
pub(crate) fn default_row<'a>(json: &'a Value, key: &str) -> Option<&'a Value> {
    let defaults = sweep(key)?.defaults;
    json["rows"]
        .as_array()?
        .iter()
        .find(|r| super::sweep_section::matches(r, &defaults))
}

/// The sweep whose section key (and file name) is `key`; None for a key that is not a sweep's.
pub(crate) fn sweep(key: &str) -> Option<Sweep> {
    match key {
        "shadows" => Some(shadows()),
        "ssao" => Some(ssao()),
        "bloom" => Some(bloom()),
        "dof" => Some(dof()),
        "motion-blur" => Some(motion_blur()),
        "god-rays" => Some(god_rays()),
        "god-rays-lesson" => Some(god_rays_lesson()),
        "dof-lesson" => Some(lesson(
            dof(),
            "dof-lesson",
            "Depth of field on its lesson scene",
            "avance sweep dof --scene assets/lesson-dof.glb",
        )),
        "motion-blur-lesson" => Some(lesson(
            motion_blur(),
            "motion-blur-lesson",
            "Motion blur on its lesson scene",
            "avance sweep motion-blur --scene assets/lesson-motion.glb",
        )),
        "aa-lesson" => Some(lesson(
            aa(),
            "aa-lesson",
            "Anti-aliasing on its lesson scene",
            "avance sweep aa --scene assets/lesson-aa.glb",
        )),
        "aa" => Some(aa()),
        _ => None,
    }
}

/// The shadow-map sweep: size × bias × normal offset × filter against the ray-traced truth.
fn shadows() -> Sweep {
    Sweep {
        file: "shadows",
        title: "Shadow maps",
        command: "avance sweep shadows",
        facts: &[
            ("width", "width"),
            ("height", "height"),
            ("receivers", "receiver pixels"),
            ("truly_shadowed", "truly shadowed"),
        ],
        columns: &[
            ("size", "size"),
            ("bias_constant", "bias const"),
            ("bias_slope", "bias slope"),
            ("normal_offset", "normal offset"),
            ("filter", "filter"),
            ("receiver_plane", "receiver plane"),
            ("gpu_ms", "frame GPU ms"),
            ("shadow_ms", "shadow ms"),
            ("acne_pct", "acne %"),
            ("leak_pct", "leak %"),
            ("misclassified_pct", "misclassified %"),
            ("flip_mean", "FLIP"),
        ],
        cost: "gpu_ms",
        error: ("misclassified_pct", "misclassified %"),
        defaults: Value::Null,
        max_rows: 24,
        why: "Against a ray-traced truth of which receiver pixels the key light reaches. The \
              default is the render's (`--shadow-size`, `--shadow-bias`, \
              `--shadow-normal-offset`, `--pcf`), measured by `sweep shadows --at-defaults` \
              (its own row, added below the grid's).",
    }
}

/// The SSAO sweep: estimator × taps × noise × blur × resolution against ray-traced AO.
fn ssao() -> Sweep {
    Sweep {
        file: "ssao",
        title: "Screen-space ambient occlusion",
        command: "avance sweep ssao",
        facts: &[
            ("width", "width"),
            ("height", "height"),
            ("radius", "radius"),
            ("rays", "reference rays a pixel"),
        ],
        columns: &[
            ("method", "method"),
            ("samples", "taps"),
            ("noise", "noise"),
            ("blur", "blur"),
            ("resolution", "resolution"),
            ("gpu_ms", "GPU ms"),
            ("rmse", "RMSE"),
            ("mae", "MAE"),
            ("bias", "bias"),
            ("banding", "banding"),
        ],
        cost: "gpu_ms",
        error: ("rmse", "RMSE"),
        defaults: json(&passes::ssao::Config::default()),
        max_rows: 24,
        why: "Against ray-traced AO over the same radius. The default is the sweep's choice \
              on the default scene: the horizon estimator, rotation noise and the bilateral \
              blur at half resolution.",
    }
}

/// The bloom sweep: mip-chain depth and the course's σ, per resolution, against the exact
/// convolutions.
fn bloom() -> Sweep {
    Sweep {
        file: "bloom",
        title: "Bloom",
        command: "avance sweep bloom",
        facts: &[],
        columns: &[
            ("method", "method"),
            ("width", "width"),
            ("height", "height"),
            ("levels", "levels"),
            ("sigma", "σ"),
            ("gpu_ms", "GPU ms"),
            ("rmse", "RMSE"),
            ("flip_mean", "FLIP"),
            ("energy_ratio", "energy ratio"),
        ],
        cost: "gpu_ms",
        error: ("flip_mean", "FLIP"),
        defaults: serde_json::json!({
            "method": "mip",
            "levels": passes::bloom::DEFAULT_LEVELS,
            "width": 1280,
        }),
        max_rows: 30,
        why: "Each method against the exact convolution it approximates (the mip chain's \
              kernel, the course's Gaussian), so the error is the implementation's, not the \
              look's. The default is the energy-conserving mip chain.",
    }
}

/// The depth-of-field sweep: gather taps and resolution against the thin lens's average.
fn dof() -> Sweep {
    Sweep {
        file: "dof",
        title: "Depth of field",
        command: "avance sweep dof",
        facts: &[
            ("width", "width"),
            ("height", "height"),
            ("subframes", "lens samples in the reference"),
            ("aperture", "aperture (m)"),
        ],
        columns: &[
            ("samples", "taps"),
            ("resolution", "resolution"),
            ("gpu_ms", "GPU ms"),
            ("rmse", "RMSE"),
            ("flip_mean", "FLIP"),
        ],
        cost: "gpu_ms",
        error: ("rmse", "RMSE"),
        defaults: json(&passes::dof::Config::default()),
        max_rows: 30,
        why: "Against the average of pinhole renders over the thin lens's aperture. The row \
              without taps is the sharp frame (no DOF). The default gathers at half \
              resolution, and its composite gathers the discs of 2½ px or less at full \
              resolution, every pixel of the disc a tap: on the DOF lesson's large discs half \
              resolution is both closer to the lens and cheaper than full (its taps cover a \
              disc four times as densely), and on the default scene, whose circles are a few \
              pixels, the two are within a few per cent of each other and both beat the sharp \
              frame in RMSE and FLIP.",
    }
}

/// The motion blur sweep: samples × tile size against the average of sub-frames.
fn motion_blur() -> Sweep {
    Sweep {
        file: "motion-blur",
        title: "Motion blur",
        command: "avance sweep motion-blur",
        facts: &[
            ("width", "width"),
            ("height", "height"),
            ("shutter", "shutter"),
            ("subframes", "sub-frames in the reference"),
        ],
        columns: &[
            ("samples", "samples"),
            ("tile", "tile"),
            ("gpu_ms", "GPU ms"),
            ("rmse", "RMSE"),
            ("flip_mean", "FLIP"),
        ],
        cost: "gpu_ms",
        error: ("rmse", "RMSE"),
        defaults: json(&passes::motion_blur::Config::default()),
        max_rows: 30,
        why: "Against the average of sub-frame renders over the shutter. The row without \
              samples is the unblurred frame.",
    }
}

/// The god rays sweep: samples against ray-marched single scattering.
fn god_rays() -> Sweep {
    Sweep {
        file: "god-rays",
        title: "God rays",
        command: "avance sweep god-rays",
        facts: &[
            ("width", "width"),
            ("height", "height"),
            ("steps", "reference steps"),
        ],
        columns: &[
            ("method", "method"),
            ("samples", "samples"),
            ("resolution", "resolution"),
            ("gpu_ms", "GPU ms"),
            ("rmse", "normalised RMSE"),
            ("flip_mean", "FLIP"),
            ("correlation", "correlation"),
        ],
        cost: "gpu_ms",
        error: ("rmse", "normalised RMSE"),
        defaults: json(&passes::god_rays::Config::default()),
        max_rows: 30,
        why: "Against ray-marched single scattering in the scene's shadow-casting geometry, \
              compared in shape (both normalised: the course's radial blur has no physical \
              scale). `radial` is the course's screen-space blur (GPU Gems 3 ch. 13), `march` \
              single scattering through the key light's shadow map; the default is the march, \
              which every radial row is several times further from the truth than.",
    }
}

/// `sweep` on an effect's lesson scene (tools/gen-assets/src/lessons.rs): the same columns and
/// default, its own file, title and command.
fn lesson(sweep: Sweep, file: &'static str, title: &'static str, command: &'static str) -> Sweep {
    Sweep {
        file,
        title,
        command,
        ..sweep
    }
}

/// The god-ray sweep on its lesson scene (the sun low behind a colonnade, in the scene's own
/// view): where the shafts and their shadows fill the frame.
fn god_rays_lesson() -> Sweep {
    Sweep {
        file: "god-rays-lesson",
        title: "God rays on their lesson scene",
        command: "avance sweep god-rays --scene assets/lesson-god-rays.glb",
        ..god_rays()
    }
}

/// The anti-aliasing sweep: each method against the supersampled reference.
fn aa() -> Sweep {
    Sweep {
        file: "aa",
        title: "Anti-aliasing",
        command: "avance sweep aa",
        facts: &[
            ("width", "width"),
            ("height", "height"),
            ("supersample", "reference supersampling (per axis)"),
            ("edge_pixels", "edge pixels"),
        ],
        columns: &[
            ("label", "method"),
            ("gpu_ms", "frame GPU ms"),
            ("extra_ms", "AA ms"),
            ("rmse", "RMSE"),
            ("flip_mean", "FLIP"),
            ("edge_rmse", "edge RMSE"),
            ("edge_flip", "edge FLIP"),
            ("stability", "flicker (codes)"),
            ("ghosting_rmse", "ghosting"),
            ("pan_rmse", "pan"),
        ],
        cost: "gpu_ms",
        error: ("edge_rmse", "edge RMSE"),
        defaults: serde_json::json!({ "label": "none" }),
        max_rows: 30,
        why: "Against a supersampled reference, on edges above all. The shipped default is \
              no AA (`--aa none`): each method costs and trades something (TAA costs the \
              most and trails behind motion, FXAA blurs texture), so it is the user's \
              choice; the table is what to choose by. TAA's still rows are its still-view \
              accumulation (`--taa-still-samples`); the ghosting and pan columns are the \
              moving-average resolve that motion gets.",
    }
}

/// A default config as JSON, for row matching.
fn json<T: serde::Serialize>(v: &T) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}
