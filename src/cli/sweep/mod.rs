//! `avance sweep …`: error against GPU time over settings, one file per sweep (its flags and a
//! thin command: check the flags, call [`avance::sweep`], print the table, write the JSON rows,
//! the Pareto plot and the pictures), and what they share here: the progress bar, the list
//! flags' parser, the table cells, the plot with its front and the `--images` folder.

mod aa;
mod bloom;
mod dof;
mod god_rays;
mod motion_blur;
mod shadows;
mod ssao;

pub use aa::{aa, SweepAaArgs};
pub use bloom::{bloom, SweepBloomArgs};
pub use dof::{dof, SweepDofArgs};
pub use god_rays::{god_rays, SweepGodRaysArgs};
pub use motion_blur::{motion_blur, SweepMotionBlurArgs};
pub use shadows::{shadows, SweepShadowArgs};
pub use ssao::{ssao, SweepSsaoArgs};

use std::path::Path;

use anyhow::Context as _;

use avance::plot::{self, Axis, Panel, Series, Style};

/// The values of a list flag (`--sizes 512,1024`): `text` split at `separator`, each item
/// trimmed and parsed; an error naming the flag (`what`) for a bad item or an empty list.
fn list<T>(
    text: &str,
    separator: char,
    what: &str,
    parse: impl Fn(&str) -> Option<T>,
) -> anyhow::Result<Vec<T>> {
    let values: Vec<T> = text
        .split(separator)
        .map(|item| parse(item.trim()).with_context(|| format!("{what}: '{item}' is not valid")))
        .collect::<anyhow::Result<_>>()?;
    anyhow::ensure!(!values.is_empty(), "{what}: the list is empty");
    Ok(values)
}

/// A sweep's progress bar over `total` rows.
fn progress_bar(total: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} rows, {elapsed} (eta {eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// A table cell for a GPU time: two decimals, `-` without timestamps.
fn ms(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.2}"))
}

/// A table cell for a yes/no column.
fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// The points no other point beats on both cost (x) and error (y), by increasing cost.
fn pareto_front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in sorted {
        if front.last().is_none_or(|last| p.1 < last.1) {
            front.push(p);
        }
    }
    front
}

/// Plots `series` (error against GPU ms) with their Pareto front, both axes from 0.
fn plot_with_front(
    path: &Path,
    mut series: Vec<Series>,
    title: &str,
    (x_label, y_label): (&str, &str),
) -> anyhow::Result<()> {
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .collect();
    anyhow::ensure!(
        !all.is_empty(),
        "--plot: no row has a GPU time (device without timestamps)"
    );
    series.push(Series {
        name: "Pareto front".into(),
        points: pareto_front(&all),
        style: Style::Line,
    });
    let x1 = all.iter().fold(0.0f64, |hi, p| hi.max(p.0));
    let y1 = all.iter().fold(0.0f64, |hi, p| hi.max(p.1));
    plot::panels(
        path,
        &[Panel {
            title,
            x_label,
            y_label,
            x: Axis::Linear(0.0, x1 * 1.05),
            y: (0.0, y1 * 1.05),
            series: &series,
        }],
    )?;
    println!("wrote {}", path.display());
    Ok(())
}

/// A sweep's `--images DIR` (None: no pictures): files written into the folder as the sweep
/// hands them over, the first failure kept for after the sweep (its callback cannot return one).
struct ImageFiles<'a> {
    dir: Option<&'a Path>,
    failed: Option<anyhow::Error>,
}

impl<'a> ImageFiles<'a> {
    /// Creates the folder (and its parents) when there is one.
    fn new(dir: Option<&'a Path>) -> anyhow::Result<ImageFiles<'a>> {
        if let Some(dir) = dir {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        Ok(ImageFiles { dir, failed: None })
    }

    /// Whether pictures are wanted (a folder was given).
    fn wanted(&self) -> bool {
        self.dir.is_some()
    }

    /// Writes the folder's `file` through `save` (nothing without a folder).
    fn save(&mut self, file: &str, save: impl FnOnce(&Path) -> image::ImageResult<()>) {
        let Some(dir) = self.dir else { return };
        let path = dir.join(file);
        let saved = save(path.as_path()).with_context(|| format!("writing {}", path.display()));
        if let Err(e) = saved {
            self.failed.get_or_insert(e);
        }
    }

    /// The first failure, if any.
    fn finish(self) -> anyhow::Result<()> {
        self.failed.map_or(Ok(()), Err)
    }
}

/// A sweep's `--images DIR` of HDR frames: each written as `NAME.png` through the frame's tone
/// curve ([`avance::sweep::display_image`]).
struct FrameImages<'a> {
    files: ImageFiles<'a>,
    tonemap: avance::passes::tonemap::Params,
    size: (u32, u32),
}

impl<'a> FrameImages<'a> {
    fn new(
        dir: Option<&'a Path>,
        tonemap: avance::passes::tonemap::Params,
        size: (u32, u32),
    ) -> anyhow::Result<FrameImages<'a>> {
        Ok(FrameImages {
            files: ImageFiles::new(dir)?,
            tonemap,
            size,
        })
    }

    fn save(&mut self, name: &str, hdr: &[[f32; 4]]) {
        if !self.files.wanted() {
            return;
        }
        let picture = avance::sweep::display_image(hdr, self.tonemap, self.size);
        self.files
            .save(&format!("{name}.png"), |path| picture.save(path));
    }

    fn finish(self) -> anyhow::Result<()> {
        self.files.finish()
    }
}
