//! PNG charts with plotters: tone curves, sweeps (error against GPU time), distributions. Text is
//! drawn with DejaVu Sans from the system (Debian's fonts-dejavu-core).

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};

/// Where Debian installs DejaVu Sans.
const FONT_PATHS: [&str; 2] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

fn register_font() -> Result<()> {
    static REGISTERED: std::sync::OnceLock<std::result::Result<(), String>> =
        std::sync::OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let bytes = FONT_PATHS
                .iter()
                .find_map(|p| std::fs::read(p).ok())
                .ok_or_else(|| {
                    format!(
                        "no DejaVuSans.ttf in {FONT_PATHS:?}: `apt-get install fonts-dejavu-core`"
                    )
                })?;
            // plotters keeps the font for the life of the process.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
                .map_err(|_| "DejaVuSans.ttf is not a usable font".to_string())
        })
        .clone()
        .map_err(Error::InvalidArgument)
}

/// One named data set: points (x, y), drawn as a polyline or as dots.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Points,
}

/// Horizontal axis of a panel.
#[derive(Clone, Copy)]
pub enum Axis {
    Linear(f64, f64),
    Log(f64, f64),
}

pub struct Panel<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x: Axis,
    pub y: (f64, f64),
    pub series: &'a [Series],
}

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::InvalidArgument(format!("{}: plotting failed: {e}", path.display()))
}

/// Side-by-side panels, each 600×450 pixels, into one PNG.
pub fn panels(path: &Path, panels: &[Panel]) -> Result<()> {
    register_font()?;
    let (width, height) = (600 * panels.len() as u32, 450);
    // Drawn into an RGB buffer and encoded by the project's `image` (plotters' own encoder would
    // build a second, older `image`).
    let mut rgb = vec![0u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
        let areas = root.split_evenly((1, panels.len()));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel).map_err(|e| plot_error(path, e))?;
        }
        root.present().map_err(|e| plot_error(path, e))?;
    }
    let image = image::RgbImage::from_raw(width, height, rgb).expect("width × height RGB pixels");
    image.save(path).map_err(|source| Error::Image {
        path: path.to_path_buf(),
        source,
    })
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn draw_panel(area: &Area, panel: &Panel) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(panel.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50);
    let (y0, y1) = panel.y;
    match panel.x {
        Axis::Linear(x0, x1) => {
            let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label)
                .y_desc(panel.y_label)
                .draw()?;
            draw_series(&mut chart, panel.series)?;
        }
        Axis::Log(x0, x1) => {
            let mut chart = builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label)
                .y_desc(panel.y_label)
                .draw()?;
            draw_series(&mut chart, panel.series)?;
        }
    }
    Ok(())
}

fn draw_series<'a, 'b: 'a, X: plotters::coord::ranged1d::Ranged<ValueType = f64>>(
    chart: &mut ChartContext<
        'a,
        BitMapBackend<'b>,
        Cartesian2d<X, plotters::coord::types::RangedCoordf64>,
    >,
    series: &[Series],
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    for (i, s) in series.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let drawn = match s.style {
            Style::Line => chart.draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(2),
            ))?,
            Style::Points => {
                chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, color.filled())))?
            }
        };
        drawn.label(s.name.clone()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
        });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    Ok(())
}
