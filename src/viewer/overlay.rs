//! The viewer's overlay: a panel per effect (its switch and its parameters), the presentation,
//! the camera, and a per-pass GPU time graph of the last seconds. Every widget reads the frame
//! as it is (the renderer's config and parameters) and writes a frame flag into [`Settings`]:
//! the view parses them as the command line would, rebuilding the frame only for a
//! creation-time change. What the panel asks beyond the frame comes back as script actions.

use std::collections::VecDeque;
use std::time::Instant;

// The names the command line gives the frame's enums, which derive it (as `color::Space` names
// itself): a combo writes the same word the flag takes.
use clap::ValueEnum;
use egui::{Color32, ComboBox, Slider, Ui};

use crate::frame::{Config, FrameParams, Toon};
use crate::passes::{dof, fxaa, god_rays, outline, shadow, ssao, taa};
use crate::vk::swapchain::PresentMode;

use super::script::Action;
use super::settings::Settings;

/// Seconds of GPU times the graph shows.
pub const HISTORY_SECONDS: f64 = 5.0;

/// Per-pass GPU ms of the last frames, for the graph.
#[derive(Default)]
pub struct History {
    frames: VecDeque<(Instant, Vec<(String, f64)>)>,
}

impl History {
    pub fn push(&mut self, stats: &crate::frame::FrameStats) {
        let now = Instant::now();
        let passes: Vec<(String, f64)> = stats
            .passes
            .iter()
            .filter_map(|p| Some((p.name.clone(), p.gpu_ms?)))
            .collect();
        // A frame without timings (the first after a rebuild) is no point on the graph.
        if !passes.is_empty() {
            self.frames.push_back((now, passes));
        }
        while let Some((t, _)) = self.frames.front() {
            if now.duration_since(*t).as_secs_f64() <= HISTORY_SECONDS {
                break;
            }
            self.frames.pop_front();
        }
    }

    /// The passes of the latest frame, most expensive first, with their latest ms.
    fn latest(&self) -> Vec<(String, f64)> {
        let mut passes = self.frames.back().map(|f| f.1.clone()).unwrap_or_default();
        passes.sort_by(|a, b| b.1.total_cmp(&a.1));
        passes
    }
}

/// What the panel shows besides the frame's flags.
pub struct Status<'a> {
    pub config: &'a Config,
    pub params: &'a FrameParams,
    pub present_mode: PresentMode,
    pub images: usize,
    /// Swapchain images asked for (the driver may give more).
    pub images_asked: u32,
    pub fps: f64,
    pub history: &'a History,
    /// The last flag change the parser refused, shown until the next change.
    pub refused: Option<&'a str>,
    pub camera: String,
    pub cameras: usize,
}

fn name<T: ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

/// A combo over a value enum, writing `--flag NAME` on a change.
fn choose<T: ValueEnum + PartialEq>(
    ui: &mut Ui,
    s: &mut Settings,
    flag: &str,
    label: &str,
    now: T,
) {
    ComboBox::from_label(label)
        .selected_text(name(&now))
        .show_ui(ui, |ui| {
            for v in T::value_variants() {
                if ui.selectable_label(*v == now, name(v)).clicked() && *v != now {
                    let _ = s.set(flag, &[&name(v)]);
                }
            }
        });
}

/// A combo over fixed words (an effect's off and its modes).
fn words(ui: &mut Ui, s: &mut Settings, flag: &str, label: &str, now: &str, all: &[&str]) {
    ComboBox::from_label(label)
        .selected_text(now)
        .show_ui(ui, |ui| {
            for &w in all {
                if ui.selectable_label(w == now, w).clicked() && w != now {
                    let _ = s.set(flag, &[w]);
                }
            }
        });
}

/// A slider over `range`, writing `--flag VALUE` on a change (a float or a count).
fn slide<T: egui::emath::Numeric + std::fmt::Display>(
    ui: &mut Ui,
    s: &mut Settings,
    flag: &str,
    label: &str,
    now: T,
    range: (T, T),
) {
    let mut v = now;
    if ui
        .add(Slider::new(&mut v, range.0..=range.1).text(label))
        .changed()
    {
        let _ = s.set(flag, &[&v.to_string()]);
    }
}

/// A switch: `on` writes `on_words` (empty: a bare flag), off writes `off_words`.
fn switch(
    ui: &mut Ui,
    s: &mut Settings,
    flag: &str,
    label: &str,
    on: bool,
    on_words: &[&str],
    off_words: &[&str],
) {
    let mut v = on;
    if ui.checkbox(&mut v, label).changed() {
        match (v, off_words.is_empty()) {
            (true, _) => {
                let _ = s.set(flag, on_words);
            }
            (false, true) => s.unset(flag),
            (false, false) => {
                let _ = s.set(flag, off_words);
            }
        }
    }
}

/// The whole overlay for one frame; returns what it asks of the view.
pub fn panel(ctx: &egui::Context, s: &mut Settings, st: &Status) -> Vec<Action> {
    let mut actions = Vec::new();
    egui::Window::new("avance")
        .default_pos([8.0, 8.0])
        .default_width(300.0)
        .resizable(true)
        .show(ctx, |ui| {
            egui::ScrollArea::vertical()
                .max_height(ctx.content_rect().height() - 60.0)
                .show(ui, |ui| {
                    frame_panel(ui, st, &mut actions);
                    camera_panel(ui, st, &mut actions);
                    effect_panels(ui, s, st.config, st.params);
                    flags_panel(ui, s, st);
                });
        });
    actions
}

/// A collapsing section per effect, in the order of the frame's flags.
fn effect_panels(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    ui.collapsing("Tonemap", |ui| tonemap_panel(ui, s, c, p));
    ui.collapsing("Auto exposure", |ui| exposure_panel(ui, s, c, p));
    ui.collapsing("Toon", |ui| toon_panel(ui, s, p));
    ui.collapsing("Shadows", |ui| shadows_panel(ui, s, c, p));
    ui.collapsing("SSAO", |ui| ssao_panel(ui, s, c, p));
    ui.collapsing("Bloom", |ui| bloom_panel(ui, s, c, p));
    ui.collapsing("Vignette and fisheye", |ui| lens_panel(ui, s, c, p));
    ui.collapsing("Anti-aliasing", |ui| aa_panel(ui, s, c, p));
    ui.collapsing("Outlines", |ui| outline_panel(ui, s, c, p));
    ui.collapsing("Motion blur", |ui| motion_blur_panel(ui, s, c, p));
    ui.collapsing("Depth of field", |ui| dof_panel(ui, s, c, p));
    ui.collapsing("God rays", |ui| god_rays_panel(ui, s, c, p));
}

/// The last refusal, and the flags that draw this frame offline.
fn flags_panel(ui: &mut Ui, s: &Settings, st: &Status) {
    if let Some(e) = st.refused {
        ui.colored_label(Color32::LIGHT_RED, e);
    }
    ui.separator();
    ui.label("The frame's flags (`avance render` with these draws it):");
    ui.monospace(if s.command_line().is_empty() {
        "(the defaults)".to_string()
    } else {
        s.command_line()
    });
}

fn tonemap_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    use crate::color::tonemap::Operator;
    choose::<Operator>(ui, s, "tonemap", "operator", p.tonemap.operator);
    match c.exposure {
        None => slide(
            ui,
            s,
            "exposure",
            "exposure EV",
            p.tonemap.exposure_ev,
            (-6.0, 8.0),
        ),
        Some(_) => slide(
            ui,
            s,
            "exposure-compensation",
            "compensation EV",
            p.exposure.compensation,
            (-4.0, 4.0),
        ),
    }
}

fn exposure_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    let auto = c.exposure.is_some();
    let ev = format!("{}", p.tonemap.exposure_ev);
    switch(
        ui,
        s,
        "exposure",
        "metered (histogram)",
        auto,
        &["auto"],
        &[&ev],
    );
    if auto {
        ui.label(format!(
            "range {:?} EV, adapt {:?} s",
            p.exposure.range, p.exposure.adapt
        ));
    }
}

fn toon_panel(ui: &mut Ui, s: &mut Settings, p: &FrameParams) {
    let now = match p.toon {
        Toon::Off => "off".to_string(),
        Toon::Course => "course".to_string(),
        Toon::Bands(n) => n.to_string(),
    };
    words(
        ui,
        s,
        "toon",
        "shading",
        &now,
        &["off", "course", "2", "3", "4", "5", "8"],
    );
}

fn shadows_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    switch(
        ui,
        s,
        "shadows",
        "shadow maps",
        c.shadows.is_some(),
        &["on"],
        &["off"],
    );
    let Some(sh) = c.shadows else {
        return;
    };
    words(
        ui,
        s,
        "shadow-size",
        "map size",
        &sh.size.to_string(),
        &["512", "1024", "2048", "4096"],
    );
    let bias = p.shadows.bias;
    let mut constant = bias.constant;
    let mut slope = bias.slope;
    let a = ui
        .add(Slider::new(&mut constant, 0.0..=2000.0).text("bias constant"))
        .changed();
    let b = ui
        .add(Slider::new(&mut slope, 0.0..=16.0).text("bias slope"))
        .changed();
    if a || b {
        let _ = s.set("shadow-bias", &[&format!("{constant},{slope}")]);
    }
    slide(
        ui,
        s,
        "shadow-normal-offset",
        "normal offset (texels)",
        p.shadows.normal_offset,
        (0.0, 4.0),
    );
    choose::<shadow::ShadowFilter>(ui, s, "pcf", "filter", p.shadows.filter);
    switch(
        ui,
        s,
        "receiver-plane",
        "receiver-plane bias",
        p.shadows.receiver_plane,
        &[],
        &[],
    );
}

fn ssao_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    let now = c.ssao.map_or("off".to_string(), |a| name(&a.method));
    words(
        ui,
        s,
        "ssao",
        "estimator",
        &now,
        &["off", "crysis", "hemisphere", "horizon"],
    );
    let Some(a) = c.ssao else {
        return;
    };
    words(
        ui,
        s,
        "ssao-samples",
        "taps",
        &a.samples.to_string(),
        &["4", "8", "16", "32", "64"],
    );
    switch(
        ui,
        s,
        "ssao-noise",
        "rotation noise",
        a.noise,
        &["on"],
        &["off"],
    );
    choose::<ssao::Blur>(ui, s, "ssao-blur", "blur", a.blur);
    choose::<ssao::Resolution>(ui, s, "ssao-resolution", "resolution", a.resolution);
    slide(ui, s, "ssao-radius", "radius", p.ssao.radius, (0.05, 4.0));
    slide(ui, s, "ssao-bias", "bias", p.ssao.bias, (0.0, 0.2));
}

fn bloom_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    let now = c.bloom.map_or("off".to_string(), |b| name(&b.method));
    words(ui, s, "bloom", "method", &now, &["off", "mip", "course"]);
    let Some(b) = c.bloom else {
        return;
    };
    slide(
        ui,
        s,
        "bloom-intensity",
        "intensity",
        p.bloom.intensity,
        (0.0, 1.0),
    );
    slide(
        ui,
        s,
        "bloom-threshold",
        "threshold",
        p.bloom.threshold,
        (0.0, 8.0),
    );
    if b.method == crate::passes::bloom::Method::Mip {
        slide(ui, s, "bloom-levels", "levels", b.levels, (1, 8));
    } else {
        slide(ui, s, "bloom-sigma", "σ (px)", p.bloom.sigma, (1.0, 48.0));
    }
}

/// The vignette and the fisheye: the lens's two effects.
fn lens_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    let now = c.vignette.map_or("off".to_string(), |m| name(&m));
    words(
        ui,
        s,
        "vignette",
        "vignette",
        &now,
        &["off", "natural", "artistic"],
    );
    if c.vignette.is_some() {
        slide(
            ui,
            s,
            "vignette-intensity",
            "intensity",
            p.vignette.intensity,
            (0.0, 2.0),
        );
        slide(
            ui,
            s,
            "vignette-smoothness",
            "smoothness",
            p.vignette.smoothness,
            (0.05, 4.0),
        );
    }
    fisheye_widgets(ui, s, c);
}

fn fisheye_widgets(ui: &mut Ui, s: &mut Settings, c: &Config) {
    let mut fisheye = c.fisheye.is_some();
    if ui.checkbox(&mut fisheye, "fisheye (equisolid)").changed() {
        match fisheye {
            true => {
                let _ = s.set("fisheye", &["equisolid,150"]);
            }
            false => s.unset("fisheye"),
        }
    }
    if let Some(f) = c.fisheye {
        let mut fov = f.fov_degrees;
        if ui
            .add(Slider::new(&mut fov, 30.0..=360.0).text("field (°)"))
            .changed()
        {
            let model = format!("{:?}", f.model).to_lowercase();
            let _ = s.set("fisheye", &[&format!("{model},{fov}")]);
        }
    }
}

fn aa_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    let samples = c.msaa.map_or(1, |m| m.samples);
    let now = match (c.taa.is_some(), c.fxaa.is_some(), samples > 1) {
        (true, _, true) => "msaa-taa",
        (true, _, false) => "taa",
        (false, true, _) => "fxaa",
        _ => "none",
    };
    words(
        ui,
        s,
        "aa",
        "method",
        now,
        &["none", "fxaa", "taa", "msaa-taa"],
    );
    words(
        ui,
        s,
        "msaa",
        "MSAA samples",
        &samples.to_string(),
        &["1", "4"],
    );
    if let Some(f) = c.fxaa {
        choose::<fxaa::Preset>(ui, s, "fxaa-preset", "FXAA preset", f.preset);
        slide(ui, s, "fxaa-subpix", "subpixel", p.fxaa.subpix, (0.0, 1.0));
    }
    if let Some(t) = c.taa {
        slide(
            ui,
            s,
            "taa-blend",
            "history blend",
            p.taa.blend,
            (0.01, 1.0),
        );
        slide(
            ui,
            s,
            "taa-still-samples",
            "still samples",
            p.taa.still_samples,
            (1.0, 256.0),
        );
        choose::<taa::Clip>(ui, s, "taa-clip", "clip", t.clip);
        choose::<taa::History>(ui, s, "taa-history", "history filter", t.history);
    }
}

fn outline_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    let now = match c.outline {
        None => "off",
        Some(o) if o.hull && o.sobel => "both",
        Some(o) if o.hull => "hull",
        Some(_) => "sobel",
    };
    words(
        ui,
        s,
        "outline",
        "mode",
        now,
        &["off", "hull", "sobel", "both"],
    );
    let Some(o) = c.outline else {
        return;
    };
    slide(ui, s, "outline-width", "width", p.outline.width, (0.0, 8.0));
    if !o.hull {
        return;
    }
    let glow = o.glow.unwrap_or(0);
    let mut g = glow;
    if ui
        .add(Slider::new(&mut g, 0..=16).text("glow (px)"))
        .changed()
    {
        match g {
            0 => s.unset("outline-glow"),
            g => {
                let _ = s.set("outline-glow", &[&g.to_string()]);
            }
        }
    }
    choose::<outline::HullNormals>(ui, s, "outline-normals", "hull normals", o.normals);
}

fn motion_blur_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    let on = c.motion_blur.is_some();
    let shutter = format!("{}", p.motion_blur.shutter);
    switch(ui, s, "motion-blur", "on", on, &[&shutter], &[]);
    if let Some(m) = c.motion_blur {
        slide(
            ui,
            s,
            "motion-blur",
            "shutter (frames)",
            p.motion_blur.shutter,
            (0.0, 1.0),
        );
        slide(ui, s, "motion-blur-samples", "samples", m.samples, (3, 31));
    }
}

fn dof_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    let d = p.dof;
    let lens = format!("{},{},{}", d.focal_mm, d.f_number, d.focus_m);
    switch(ui, s, "dof", "on", c.dof.is_some(), &[&lens], &[]);
    let Some(cfg) = c.dof else {
        return;
    };
    let (mut f, mut n, mut z) = (d.focal_mm, d.f_number, d.focus_m);
    let a = ui
        .add(Slider::new(&mut f, 10.0..=300.0).text("focal (mm)"))
        .changed();
    let b = ui
        .add(
            Slider::new(&mut n, 0.7..=22.0)
                .logarithmic(true)
                .text("f-number"),
        )
        .changed();
    let e = ui
        .add(
            Slider::new(&mut z, 0.1..=100.0)
                .logarithmic(true)
                .text("focus (m)"),
        )
        .changed();
    if a || b || e {
        let _ = s.set("dof", &[&format!("{f},{n},{z}")]);
    }
    words(
        ui,
        s,
        "dof-samples",
        "taps",
        &cfg.samples.to_string(),
        &["8", "16", "32", "64"],
    );
    choose::<dof::Resolution>(ui, s, "dof-resolution", "resolution", cfg.resolution);
}

fn god_rays_panel(ui: &mut Ui, s: &mut Settings, c: &Config, p: &FrameParams) {
    switch(ui, s, "god-rays", "on", c.god_rays.is_some(), &[], &[]);
    let Some(g) = c.god_rays else {
        return;
    };
    choose::<god_rays::Method>(ui, s, "god-rays", "method", g.method);
    let r = &p.god_rays;
    match g.method {
        god_rays::Method::March => {
            let steps = ["8", "16", "32", "64"];
            words(
                ui,
                s,
                "god-rays-samples",
                "steps",
                &g.samples.to_string(),
                &steps,
            );
            choose::<god_rays::Resolution>(
                ui,
                s,
                "god-rays-resolution",
                "resolution",
                g.resolution,
            );
            slide(
                ui,
                s,
                "god-rays-scattering",
                "scattering",
                r.scattering,
                (0.0, 0.02),
            );
        }
        god_rays::Method::Radial => {
            let samples = ["16", "32", "64", "128"];
            words(
                ui,
                s,
                "god-rays-samples",
                "samples",
                &g.samples.to_string(),
                &samples,
            );
            slide(ui, s, "god-rays-density", "density", r.density, (0.0, 2.0));
            slide(ui, s, "god-rays-weight", "weight", r.weight, (0.0, 2.0));
            slide(ui, s, "god-rays-decay", "decay", r.decay, (0.8, 1.0));
            slide(
                ui,
                s,
                "god-rays-exposure",
                "exposure",
                r.exposure,
                (0.0, 2.0),
            );
        }
    }
}

fn frame_panel(ui: &mut Ui, st: &Status, actions: &mut Vec<Action>) {
    ui.label(format!(
        "{:.1} fps — {} — {} images",
        st.fps,
        st.present_mode.name(),
        st.images
    ));
    ComboBox::from_label("present mode")
        .selected_text(st.present_mode.name())
        .show_ui(ui, |ui| {
            for m in PresentMode::ALL {
                if ui
                    .selectable_label(m == st.present_mode, m.name())
                    .clicked()
                    && m != st.present_mode
                {
                    actions.push(Action::PresentMode(m));
                }
            }
        });
    let mut asked = st.images_asked;
    if ui
        .add(Slider::new(&mut asked, 1..=16).text("images asked"))
        .changed()
    {
        actions.push(Action::Images(asked));
    }
    gpu_graph(ui, st.history);
    ui.horizontal(|ui| {
        if ui.button("screenshot (S)").clicked() {
            actions.push(Action::Screenshot(std::path::PathBuf::new()));
        }
        if ui.button("hide overlay (F1)").clicked() {
            actions.push(Action::Overlay(false));
        }
    });
}

fn camera_panel(ui: &mut Ui, st: &Status, actions: &mut Vec<Action>) {
    ui.collapsing("Camera", |ui| {
        ui.label(format!("{} ({} in the file)", st.camera, st.cameras));
        ui.label("drag: orbit · right drag / shift: pan · wheel: zoom · arrows, +/−");
        ui.horizontal(|ui| {
            if ui.button("reset (R)").clicked() {
                actions.push(Action::ResetCamera);
            }
            if ui
                .add_enabled(st.cameras > 1, egui::Button::new("next (C)"))
                .clicked()
            {
                actions.push(Action::NextCamera);
            }
        });
    });
}

/// Colours of the graph's lines, the costliest pass first.
const GRAPH_COLOURS: [Color32; 6] = [
    Color32::from_rgb(230, 90, 80),
    Color32::from_rgb(90, 170, 230),
    Color32::from_rgb(120, 200, 100),
    Color32::from_rgb(230, 190, 70),
    Color32::from_rgb(190, 120, 220),
    Color32::from_rgb(200, 200, 200),
];

/// The per-pass GPU ms of the last seconds: one line a pass (the six costliest), scaled to the
/// largest value shown, with the latest value in the legend.
fn gpu_graph(ui: &mut Ui, history: &History) {
    let latest = history.latest();
    let shown: Vec<&str> = latest
        .iter()
        .take(GRAPH_COLOURS.len())
        .map(|p| p.0.as_str())
        .collect();
    let total: f64 = latest.iter().map(|p| p.1).sum();
    ui.label(format!(
        "GPU {total:.2} ms (last {HISTORY_SECONDS:.0} s; lavapipe: CPU time)"
    ));
    let (rect, _) = ui.allocate_exact_size(
        egui::vec2(ui.available_width().min(300.0), 90.0),
        egui::Sense::hover(),
    );
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, Color32::from_black_alpha(120));
    let frames = &history.frames;
    let (Some(first), Some(last)) = (frames.front(), frames.back()) else {
        return;
    };
    let span = last.0.duration_since(first.0).as_secs_f64().max(1e-3);
    let top = graph_top(frames, &shown);
    for (k, name) in shown.iter().enumerate() {
        let points: Vec<egui::Pos2> = frames
            .iter()
            .filter_map(|(t, passes)| {
                let ms = passes.iter().find(|p| p.0 == *name)?.1;
                let x = rect.left()
                    + rect.width() * (t.duration_since(first.0).as_secs_f64() / span) as f32;
                let y = rect.bottom() - rect.height() * (ms / top).min(1.0) as f32;
                Some(egui::pos2(x, y))
            })
            .collect();
        painter.add(egui::Shape::line(
            points,
            egui::Stroke::new(1.5, GRAPH_COLOURS[k]),
        ));
    }
    painter.text(
        rect.left_top() + egui::vec2(4.0, 2.0),
        egui::Align2::LEFT_TOP,
        format!("{top:.2} ms"),
        egui::FontId::monospace(10.0),
        Color32::WHITE,
    );
    for (k, (name, ms)) in latest.iter().take(GRAPH_COLOURS.len()).enumerate() {
        ui.colored_label(GRAPH_COLOURS[k], format!("{name}: {ms:.2} ms"));
    }
}

/// The graph's scale, ms: the 95th percentile of what is shown (plus a tenth), so that one slow
/// frame (a pipeline compiled on first use) does not flatten the rest; a spike is drawn clipped.
fn graph_top(frames: &VecDeque<(Instant, Vec<(String, f64)>)>, shown: &[&str]) -> f64 {
    let mut values: Vec<f64> = frames
        .iter()
        .flat_map(|f| {
            f.1.iter()
                .filter(|p| shown.contains(&p.0.as_str()))
                .map(|p| p.1)
        })
        .collect();
    values.sort_by(f64::total_cmp);
    values
        .get((values.len() * 95 / 100).min(values.len().saturating_sub(1)))
        .copied()
        .unwrap_or(0.0)
        .max(1e-3)
        * 1.1
}
