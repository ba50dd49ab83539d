//! The paper's simulation-study figures 12–16, drawn with `plotters`.
//!
//! Every figure is described once as data (a [`Figure`]) and drawn by one function generic
//! over the drawing backend, so the SVG and the PNG of a figure come from the same code.
//! Text uses DejaVu Sans, embedded through the `dejavu` crate and registered with plotters'
//! `ab_glyph` font table on first use.
//!
//! Data problems never panic: missing learners, empty curves and non-finite values are
//! skipped (curves are broken at NaN), and a figure with nothing to show says "no data".

use crate::error::{Error, Result};
use crate::experiment::{LearnerSummary, SimSummary};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle, RGBAColor};
use std::collections::BTreeMap;
use std::fmt::Display;
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

/// One chosen action of a scatter panel: figure 15's (θ, l) or the laboratory figures' (θ, φ).
/// The figure names the axes and their units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScatterPoint {
    /// The horizontal value (figure 15: the approach angle θ, degrees).
    pub x: f64,
    /// The vertical value (figure 15: the object's length l, mm).
    pub y: f64,
    /// Whether the grasp succeeded.
    pub success: bool,
}

/// The font family name the figures register and use.
const FONT: &str = "sans-serif";
/// Width of the centred moving average, interactions.
const MA_WINDOW: usize = 10;
/// At most this many points are drawn per scatter panel (evenly thinned beyond it).
const MAX_SCATTER: usize = 5_000;

pub(super) const IE_ID3: &str = "ie_id3";
const OPEN_LOOP: &str = "open_loop";
pub(super) const RANDOM: &str = "random";

pub(super) const LINE_SIZE: (u32, u32) = (900, 560);
pub(super) const SCATTER_SIZE: (u32, u32) = (1200, 520);
/// Height of the title and one note line at the top of every figure, pixels.
const HEADER_H: u32 = 62;
/// Height of each further note line, pixels.
const NOTE_LINE_H: u32 = 19;
/// Height of one legend row under the header, pixels.
const LEGEND_ROW_H: u32 = 26;

pub(super) const INK: RGBColor = RGBColor(0, 0, 0);
const MID_GRAY: RGBColor = RGBColor(120, 120, 120);
const LIGHT_GRAY: RGBColor = RGBColor(175, 175, 175);
const NOTE_GRAY: RGBColor = RGBColor(90, 90, 90);
const MESH_BOLD: RGBColor = RGBColor(220, 220, 220);
const MESH_LIGHT: RGBColor = RGBColor(242, 242, 242);
pub(super) const VERMILLION: RGBColor = RGBColor(213, 94, 0);
pub(super) const SUCCESS_DOT: RGBColor = RGBColor(30, 30, 30);
pub(super) const FAILURE_CROSS: RGBColor = RGBColor(150, 150, 150);

/// Writes fig12..fig16 as `<dir>/fig12_hit_rate.svg` + `.png`, `fig13_cumulative.svg/.png`,
/// `fig14_open_loop_streams.svg/.png`, `fig15_theta_vs_l.svg/.png`, `fig16_classification.svg/.png`.
/// Returns the file names written (relative to dir), in that order.
///
/// `scatter` is keyed by learner key (`ie_id3`, `open_loop`): the actions each learner learned
/// from. `dir` is created if missing.
pub fn write_sim_figures(dir: &Path, summary: &SimSummary, scatter: &BTreeMap<String, Vec<ScatterPoint>>) -> Result<Vec<String>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let figures = [
        ("fig12_hit_rate", LINE_SIZE, fig12_hit_rate(summary)),
        ("fig13_cumulative", LINE_SIZE, fig13_cumulative(summary)),
        ("fig14_open_loop_streams", LINE_SIZE, fig14_open_loop_streams(summary)),
        ("fig15_theta_vs_l", SCATTER_SIZE, fig15_theta_vs_l(scatter)),
        ("fig16_classification", LINE_SIZE, fig16_classification(summary)),
    ];
    let mut written = Vec::with_capacity(2 * figures.len());
    for (stem, size, figure) in &figures {
        written.extend(write_both(dir, stem, *size, figure)?);
    }
    Ok(written)
}

// ---------------------------------------------------------------------------------------
// Figure descriptions
// ---------------------------------------------------------------------------------------

/// A figure as data, independent of the backend.
#[derive(Debug, Clone)]
pub(super) enum Figure {
    /// Curves over the interaction (or trial) number.
    Lines(LineFigure),
    /// Side-by-side scatter panels.
    Scatter(ScatterFigure),
}

/// What a legend entry shows next to its label.
#[derive(Debug, Clone, Copy)]
pub(super) enum Mark {
    Line {
        color: RGBColor,
        width: u32,
        dashed: bool,
    },
    Dot(RGBColor),
    Cross(RGBColor),
    /// A translucent filled swatch (an interval band).
    Band(RGBColor),
    /// No mark and no label: the next entry starts a new legend row.
    RowBreak,
}

#[derive(Debug, Clone)]
pub(super) struct LegendEntry {
    pub(super) label: String,
    pub(super) mark: Mark,
}

impl LegendEntry {
    pub(super) fn line(label: impl Into<String>, color: RGBColor, width: u32, dashed: bool) -> Self {
        LegendEntry { label: label.into(), mark: Mark::Line { color, width, dashed } }
    }

    fn row_break() -> Self {
        LegendEntry { label: String::new(), mark: Mark::RowBreak }
    }
}

/// One polyline; `points[i]` is drawn at interaction `i + 1`.
#[derive(Debug, Clone)]
pub(super) struct Curve {
    pub(super) points: Vec<f64>,
    pub(super) color: RGBAColor,
    pub(super) width: u32,
    pub(super) dashed: bool,
}

/// A filled area between two curves; `lo[i]`, `hi[i]` are drawn at interaction `i + 1`.
#[derive(Debug, Clone)]
pub(super) struct Band {
    pub(super) lo: Vec<f64>,
    pub(super) hi: Vec<f64>,
    pub(super) color: RGBAColor,
}

#[derive(Debug, Clone)]
pub(super) struct LineFigure {
    pub(super) title: String,
    /// One line of the header per `\n`-separated part.
    pub(super) note: String,
    pub(super) x_label: String,
    pub(super) y_label: String,
    /// `None`: from 0 to a little above the largest finite value.
    pub(super) y_range: Option<Range<f64>>,
    /// Decimals of the y tick labels.
    pub(super) y_decimals: usize,
    /// Drawn under the curves.
    pub(super) bands: Vec<Band>,
    pub(super) curves: Vec<Curve>,
    pub(super) legend: Vec<LegendEntry>,
    /// Interactions on the x axis when no curve says otherwise.
    pub(super) interactions: usize,
}

#[derive(Debug, Clone)]
pub(super) struct ScatterPanel {
    caption: String,
    points: Vec<ScatterPoint>,
    /// Every `stride`-th point is drawn (1: all).
    stride: usize,
}

impl ScatterPanel {
    /// A panel of the finite points of `points`, thinned to at most [`MAX_SCATTER`], its
    /// caption `head` followed by the count and the success rate.
    pub(super) fn new(head: String, points: &[ScatterPoint]) -> Self {
        let points: Vec<ScatterPoint> = points.iter().filter(|p| p.x.is_finite() && p.y.is_finite()).copied().collect();
        let stride = points.len().div_ceil(MAX_SCATTER).max(1);
        let caption = if points.is_empty() {
            head
        } else {
            let ok = points.iter().filter(|p| p.success).count();
            let rate = 100.0 * ok as f64 / points.len() as f64;
            let shown = if stride > 1 { format!(" (1 in {stride} shown)") } else { String::new() };
            format!("{head} — {} actions, {rate:.0}% successful{shown}", points.len())
        };
        ScatterPanel { caption, points, stride }
    }
}

#[derive(Debug, Clone)]
pub(super) struct ScatterFigure {
    pub(super) title: String,
    /// One line of the header per `\n`-separated part.
    pub(super) note: String,
    pub(super) legend: Vec<LegendEntry>,
    pub(super) panels: Vec<ScatterPanel>,
    pub(super) x_label: String,
    pub(super) y_label: String,
    /// The axes' ranges shared by every panel, widened if any point lies outside them.
    pub(super) x_range: Range<f64>,
    pub(super) y_range: Range<f64>,
}

/// The success-dot and failure-cross legend of a scatter figure.
pub(super) fn outcome_legend() -> Vec<LegendEntry> {
    vec![
        LegendEntry { label: "success".into(), mark: Mark::Dot(SUCCESS_DOT) },
        LegendEntry { label: "failure".into(), mark: Mark::Cross(FAILURE_CROSS) },
    ]
}

/// The figure label of a learner key.
pub(super) fn label(key: &str) -> &str {
    match key {
        IE_ID3 => "IE-ID3",
        OPEN_LOOP => "open loop",
        RANDOM => "random",
        other => other,
    }
}

/// "mean over N epochs" when the summary knows N.
fn epochs_note(summary: &SimSummary) -> String {
    match summary.epochs {
        0 => String::new(),
        1 => "1 epoch".to_string(),
        n => format!("mean over {n} epochs"),
    }
}

pub(super) fn join_notes(parts: &[&str]) -> String {
    parts.iter().filter(|p| !p.is_empty()).copied().collect::<Vec<_>>().join("; ")
}

/// Centred moving average over `window` values, ignoring non-finite values; NaN where the
/// window holds none.
fn moving_average(values: &[f64], window: usize) -> Vec<f64> {
    let window = window.max(1);
    let before = window / 2;
    let after = window - 1 - before;
    (0..values.len())
        .map(|i| {
            let lo = i.saturating_sub(before);
            let hi = (i + after).min(values.len() - 1);
            let (sum, n) = values[lo..=hi].iter().filter(|v| v.is_finite()).fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
            if n == 0 {
                f64::NAN
            } else {
                sum / n as f64
            }
        })
        .collect()
}

/// For each learner in `learners` present in the summary: its raw curve thin and light and its
/// moving average bold, with a legend entry for the bold one.
fn raw_and_smoothed(
    summary: &SimSummary,
    learners: &[(&str, RGBColor)],
    curve: impl Fn(&LearnerSummary) -> &[f64],
    curves: &mut Vec<Curve>,
    legend: &mut Vec<LegendEntry>,
) {
    for &(key, color) in learners {
        if let Some(l) = summary.learners.get(key) {
            let raw = curve(l);
            curves.push(Curve { points: raw.to_vec(), color: color.mix(0.3), width: 1, dashed: false });
            curves.push(Curve { points: moving_average(raw, MA_WINDOW), color: color.to_rgba(), width: 3, dashed: false });
            legend.push(LegendEntry::line(label(key), color, 3, false));
        }
    }
}

fn fig12_hit_rate(summary: &SimSummary) -> Figure {
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    raw_and_smoothed(summary, &[(IE_ID3, INK), (OPEN_LOOP, MID_GRAY)], |l| &l.hit_rate, &mut curves, &mut legend);
    Figure::Lines(LineFigure {
        title: "Fig. 12 — hit rate per interaction".into(),
        note: join_notes(&[&epochs_note(summary), &format!("bold: {MA_WINDOW}-interaction centred moving average, light: raw")]),
        x_label: "interaction".into(),
        y_label: "hit rate".into(),
        y_range: Some(0.0..1.0),
        y_decimals: 1,
        bands: Vec::new(),
        curves,
        legend,
        interactions: summary.interactions,
    })
}

fn fig13_cumulative(summary: &SimSummary) -> Figure {
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    for (key, color, dashed) in [(IE_ID3, INK, false), (OPEN_LOOP, MID_GRAY, false), (RANDOM, VERMILLION, true)] {
        if let Some(l) = summary.learners.get(key) {
            curves.push(Curve { points: l.cumulative_successes.clone(), color: color.to_rgba(), width: 3, dashed });
            legend.push(LegendEntry::line(label(key), color, 3, dashed));
        }
    }
    let open_loop_note = if summary.learners.contains_key(OPEN_LOOP) { "open loop counts ½ per successful attempt" } else { "" };
    Figure::Lines(LineFigure {
        title: "Fig. 13 — cumulative successes".into(),
        note: join_notes(&[&epochs_note(summary), open_loop_note]),
        x_label: "interaction".into(),
        y_label: "successes so far".into(),
        y_range: None,
        y_decimals: 0,
        bands: Vec::new(),
        curves,
        legend,
        interactions: summary.interactions,
    })
}

fn fig14_open_loop_streams(summary: &SimSummary) -> Figure {
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    if let Some(ol) = summary.learners.get(OPEN_LOOP) {
        for (stream, color, name) in [("explore", LIGHT_GRAY, "exploration"), ("test", INK, "exploitation (test)")] {
            if let Some(raw) = ol.streams.get(stream) {
                curves.push(Curve { points: raw.clone(), color: color.mix(0.3), width: 1, dashed: false });
                curves.push(Curve { points: moving_average(raw, MA_WINDOW), color: color.to_rgba(), width: 3, dashed: false });
                legend.push(LegendEntry::line(name, color, 3, false));
            }
        }
        if !ol.hit_rate.is_empty() {
            curves.push(Curve { points: moving_average(&ol.hit_rate, MA_WINDOW), color: MID_GRAY.to_rgba(), width: 2, dashed: true });
            legend.push(LegendEntry::line("mean of the two", MID_GRAY, 2, true));
        }
    }
    Figure::Lines(LineFigure {
        title: "Fig. 14 — open loop: exploitation and exploration hit rates".into(),
        note: join_notes(&[&epochs_note(summary), &format!("bold: {MA_WINDOW}-interaction centred moving average, light: raw")]),
        x_label: "interaction".into(),
        y_label: "hit rate".into(),
        y_range: Some(0.0..1.0),
        y_decimals: 1,
        bands: Vec::new(),
        curves,
        legend,
        interactions: summary.interactions,
    })
}

fn fig15_theta_vs_l(scatter: &BTreeMap<String, Vec<ScatterPoint>>) -> Figure {
    let panel =
        |letter: &str, key: &str| ScatterPanel::new(format!("({letter}) {}", label(key)), scatter.get(key).map_or(&[][..], Vec::as_slice));
    Figure::Scatter(ScatterFigure {
        title: "Fig. 15 — approach angle θ against object length l of the actions learned from".into(),
        note: "IE-ID3: its attempts; open loop: its exploration actions".into(),
        legend: outcome_legend(),
        panels: vec![panel("a", OPEN_LOOP), panel("b", IE_ID3)],
        x_label: "θ (deg)".into(),
        y_label: "l (mm)".into(),
        x_range: 0.0..90.0,
        y_range: 30.0..95.0,
    })
}

fn fig16_classification(summary: &SimSummary) -> Figure {
    let learners = [(IE_ID3, INK), (OPEN_LOOP, MID_GRAY)];
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    raw_and_smoothed(summary, &learners, |l| &l.classification_rate, &mut curves, &mut legend);
    legend.push(LegendEntry::row_break());
    for (key, color) in learners {
        if let Some(l) = summary.learners.get(key) {
            if l.classification_rate_independent.iter().any(|v| v.is_finite()) {
                let smooth = moving_average(&l.classification_rate_independent, MA_WINDOW);
                curves.push(Curve { points: smooth, color: color.to_rgba(), width: 2, dashed: true });
                legend.push(LegendEntry::line(format!("{} (independent uniform cases)", label(key)), color, 2, true));
            }
        }
    }
    let ci = summary.classification.as_ref().map(|c| {
        format!(
            "first {}: IE-ID3 {:.1} vs open loop {:.1} correct, 99% CI of difference [{:.1}, {:.1}]",
            c.window, c.mean_ie_id3, c.mean_open_loop, c.ci99[0], c.ci99[1]
        )
    });
    // The paper's 250-interaction counts are successful greedy grasps: set them beside ours.
    let greedy = summary.greedy_successes.as_ref().map(|g| {
        let p = super::markdown::PAPER_CLASSIFICATION;
        format!(
            "\nsuccessful greedy grasps, first {}: IE-ID3 {:.1} vs open loop {:.1}, 99% CI [{:.1}, {:.1}]; paper, first {}: {:.2} vs {:.2}, [{:.2}, {:.2}]",
            g.window, g.mean_ie_id3, g.mean_open_loop, g.ci99[0], g.ci99[1], p.window, p.mean_ie_id3, p.mean_open_loop, p.ci99[0], p.ci99[1]
        )
    });
    Figure::Lines(LineFigure {
        title: "Fig. 16 — classification rate per interaction".into(),
        note: join_notes(&[&epochs_note(summary), &format!("{MA_WINDOW}-interaction moving average"), ci.as_deref().unwrap_or("")])
            + greedy.as_deref().unwrap_or(""),
        x_label: "interaction".into(),
        y_label: "fraction classified correctly".into(),
        y_range: Some(0.0..1.0),
        y_decimals: 1,
        bands: Vec::new(),
        curves,
        legend,
        interactions: summary.interactions,
    })
}

// ---------------------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------------------

/// Registers DejaVu Sans as plotters' `sans-serif` font, once per process.
pub(crate) fn ensure_font() -> std::result::Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let normal = register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok();
        let bold = register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok();
        normal && bold
    });
    if ok {
        Ok(())
    } else {
        Err("could not register the embedded DejaVu Sans font".into())
    }
}

/// Writes `<stem>.svg` and `<stem>.png`, returning their names.
pub(super) fn write_both(dir: &Path, stem: &str, size: (u32, u32), figure: &Figure) -> Result<[String; 2]> {
    let svg_name = format!("{stem}.svg");
    let png_name = format!("{stem}.png");
    let svg_path = dir.join(&svg_name);
    let png_path = dir.join(&png_name);
    ensure_font().map_err(figure_error(&svg_path))?;
    draw(SVGBackend::new(&svg_path, size).into_drawing_area(), figure).map_err(figure_error(&svg_path))?;
    draw(BitMapBackend::new(&png_path, size).into_drawing_area(), figure).map_err(figure_error(&png_path))?;
    Ok([svg_name, png_name])
}

/// Wraps a drawing failure with the figure's path.
fn figure_error(path: &Path) -> impl FnOnce(String) -> Error + '_ {
    move |reason| Error::Figure { path: path.to_path_buf(), reason }
}

/// Turns any plotters error into its message.
trait OrMessage<T> {
    fn msg(self) -> std::result::Result<T, String>;
}

impl<T, E: Display> OrMessage<T> for std::result::Result<T, E> {
    fn msg(self) -> std::result::Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

type Drawn = std::result::Result<(), String>;

/// Draws `figure` on `root` and writes it out: the one drawing function of every backend.
fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &Figure) -> Drawn {
    root.fill(&WHITE).msg()?;
    let (title, note, legend) = match figure {
        Figure::Lines(f) => (&f.title, &f.note, &f.legend),
        Figure::Scatter(f) => (&f.title, &f.note, &f.legend),
    };
    let extra_lines = note.split('\n').count().saturating_sub(1) as u32;
    let (header, rest) = root.split_vertically(HEADER_H + NOTE_LINE_H * extra_lines);
    draw_header(&header, title, note)?;
    let rows = legend_rows(&rest, legend)?;
    let (legend_area, body) = rest.split_vertically(LEGEND_ROW_H * rows.len().max(1) as u32 + 4);
    draw_legend(&legend_area, legend, &rows)?;
    match figure {
        Figure::Lines(f) => draw_lines(&body, f)?,
        Figure::Scatter(f) => draw_scatter(&body, f)?,
    }
    root.present().msg()
}

fn draw_header<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &str, note: &str) -> Drawn {
    let (w, _) = area.dim_in_pixel();
    let centre = (w / 2) as i32;
    let title_style = TextStyle::from(FontDesc::new(FONT.into(), 22.0, FontStyle::Bold)).color(&INK).pos(Pos::new(HPos::Center, VPos::Top));
    area.draw_text(title, &title_style, (centre, 10)).msg()?;
    if !note.is_empty() {
        let note_style = TextStyle::from((FONT, 14).into_font()).color(&NOTE_GRAY).pos(Pos::new(HPos::Center, VPos::Top));
        for (i, line) in note.split('\n').enumerate() {
            area.draw_text(line, &note_style, (centre, 40 + NOTE_LINE_H as i32 * i as i32)).msg()?;
        }
    }
    Ok(())
}

const LEGEND_SAMPLE: i32 = 30;
const LEGEND_GAP: i32 = 8;
const LEGEND_SPACING: i32 = 28;

fn legend_text_style() -> TextStyle<'static> {
    TextStyle::from((FONT, 16).into_font()).color(&INK).pos(Pos::new(HPos::Left, VPos::Center))
}

/// One legend row: its entries' indices and widths, and the row's total width.
type LegendRow = (Vec<(usize, i32)>, i32);

/// Packs the legend entries into centred rows no wider than `area`.
fn legend_rows<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[LegendEntry]) -> std::result::Result<Vec<LegendRow>, String> {
    let style = legend_text_style();
    let max_w = area.dim_in_pixel().0 as i32 - 40;
    let mut rows: Vec<LegendRow> = Vec::new();
    let mut new_row = true;
    for (i, entry) in entries.iter().enumerate() {
        if matches!(entry.mark, Mark::RowBreak) {
            new_row = true;
            continue;
        }
        let w = LEGEND_SAMPLE + LEGEND_GAP + area.estimate_text_size(&entry.label, &style).msg()?.0 as i32;
        match rows.last_mut() {
            Some((row, total)) if !new_row && *total + LEGEND_SPACING + w <= max_w => {
                row.push((i, w));
                *total += LEGEND_SPACING + w;
            }
            _ => rows.push((vec![(i, w)], w)),
        }
        new_row = false;
    }
    Ok(rows)
}

/// The legend as centred rows above the plot, so it never covers data.
fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[LegendEntry], rows: &[LegendRow]) -> Drawn {
    let style = legend_text_style();
    let w = area.dim_in_pixel().0 as i32;
    for (r, (row, total)) in rows.iter().enumerate() {
        let cy = (LEGEND_ROW_H as i32) * r as i32 + LEGEND_ROW_H as i32 / 2 + 2;
        let mut x = ((w - total) / 2).max(4);
        for &(i, width) in row {
            let entry = &entries[i];
            match entry.mark {
                Mark::Line { color, width: stroke, dashed } => {
                    let style = color.stroke_width(stroke);
                    if dashed {
                        for (a, b) in [(0, 8), (11, 19), (22, LEGEND_SAMPLE)] {
                            area.draw(&PathElement::new(vec![(x + a, cy), (x + b, cy)], style)).msg()?;
                        }
                    } else {
                        area.draw(&PathElement::new(vec![(x, cy), (x + LEGEND_SAMPLE, cy)], style)).msg()?;
                    }
                }
                Mark::Dot(color) => area.draw(&Circle::new((x + LEGEND_SAMPLE / 2, cy), 4, color.filled())).msg()?,
                Mark::Cross(color) => area.draw(&Cross::new((x + LEGEND_SAMPLE / 2, cy), 4, color.stroke_width(1))).msg()?,
                Mark::Band(color) => area.draw(&Rectangle::new([(x, cy - 6), (x + LEGEND_SAMPLE, cy + 6)], band_fill(color))).msg()?,
                Mark::RowBreak => continue,
            }
            area.draw_text(&entry.label, &style, (x + LEGEND_SAMPLE + LEGEND_GAP, cy)).msg()?;
            x += width + LEGEND_SPACING;
        }
    }
    Ok(())
}

/// "no data", centred in `area`.
fn draw_no_data<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Drawn {
    let (w, h) = area.dim_in_pixel();
    let style = TextStyle::from((FONT, 20).into_font()).color(&MID_GRAY).pos(Pos::new(HPos::Center, VPos::Center));
    area.draw_text("no data", &style, ((w / 2) as i32, (h / 2) as i32)).msg()
}

/// Splits a curve into runs of finite values, as `(interaction, value)` points.
fn finite_runs(values: &[f64]) -> Vec<Vec<(i32, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (i, &v) in values.iter().enumerate() {
        if v.is_finite() {
            run.push((i32::try_from(i + 1).unwrap_or(i32::MAX), v));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

fn draw_lines<DB: DrawingBackend>(body: &DrawingArea<DB, Shift>, fig: &LineFigure) -> Drawn {
    let has_data = fig.curves.iter().any(|c| c.points.iter().any(|v| v.is_finite()));
    let len = fig.curves.iter().map(|c| c.points.len()).max().unwrap_or(0).max(fig.interactions).max(if has_data { 2 } else { 10 });
    let len = i32::try_from(len).unwrap_or(i32::MAX);
    let y_range = fig.y_range.clone().unwrap_or_else(|| {
        let max = fig.curves.iter().flat_map(|c| c.points.iter().copied()).filter(|v| v.is_finite()).fold(0.0_f64, f64::max);
        0.0..if max > 0.0 { max * 1.05 } else { 1.0 }
    });
    let mut chart = ChartBuilder::on(body)
        .margin_left(12)
        .margin_right(28)
        .margin_top(6)
        .margin_bottom(10)
        .x_label_area_size(52)
        .y_label_area_size(72)
        .build_cartesian_2d(1..len, y_range)
        .msg()?;
    chart
        .configure_mesh()
        .bold_line_style(MESH_BOLD)
        .light_line_style(MESH_LIGHT)
        .max_light_lines(4)
        .axis_style(INK)
        .x_desc(fig.x_label.as_str())
        .y_desc(fig.y_label.as_str())
        .y_label_formatter(&|y| format!("{y:.*}", fig.y_decimals))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()
        .msg()?;
    if !has_data {
        return draw_no_data(&chart.plotting_area().strip_coord_spec());
    }
    for band in &fig.bands {
        for run in finite_band_runs(&band.lo, &band.hi) {
            // The lower edge left to right, then the upper edge back.
            let outline: Vec<(i32, f64)> =
                run.iter().map(|&(x, lo, _)| (x, lo)).chain(run.iter().rev().map(|&(x, _, hi)| (x, hi))).collect();
            chart.draw_series(std::iter::once(Polygon::new(outline, band.color.filled()))).msg()?;
        }
    }
    for curve in &fig.curves {
        let style = ShapeStyle { color: curve.color, filled: false, stroke_width: curve.width };
        for run in finite_runs(&curve.points) {
            if run.len() == 1 {
                chart.draw_series(std::iter::once(Circle::new(run[0], curve.width + 1, style.filled()))).msg()?;
            } else if curve.dashed {
                chart.draw_series(DashedLineSeries::new(run, 9, 6, style)).msg()?;
            } else {
                chart.draw_series(LineSeries::new(run, style)).msg()?;
            }
        }
    }
    Ok(())
}

/// Splits a band into runs of two or more positions where both edges are finite, as
/// `(interaction, lo, hi)`.
fn finite_band_runs(lo: &[f64], hi: &[f64]) -> Vec<Vec<(i32, f64, f64)>> {
    let both: Vec<f64> = lo.iter().zip(hi).map(|(&l, h)| if h.is_finite() { l } else { f64::NAN }).collect();
    finite_runs(&both)
        .into_iter()
        .filter(|run| run.len() > 1)
        .map(|run| run.into_iter().map(|(x, l)| (x, l, hi[(x - 1) as usize])).collect())
        .collect()
}

/// The translucent fill of an interval band of `color`.
pub(super) fn band_fill(color: RGBColor) -> ShapeStyle {
    color.mix(0.18).filled()
}

/// `[lo, hi]` widened to take in every value of `values`.
fn cover(lo: f64, hi: f64, values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((lo, hi), |(lo, hi), v| (lo.min(v), hi.max(v)));
    lo..hi
}

fn draw_scatter<DB: DrawingBackend>(body: &DrawingArea<DB, Shift>, fig: &ScatterFigure) -> Drawn {
    let panels = body.split_evenly((1, fig.panels.len().max(1)));
    let all = || fig.panels.iter().flat_map(|p| p.points.iter());
    // Every panel shares the figure's ranges, widened if any point lies outside them.
    let x_range = cover(fig.x_range.start, fig.x_range.end, all().map(|p| p.x));
    let y_range = cover(fig.y_range.start, fig.y_range.end, all().map(|p| p.y));
    for (area, panel) in panels.iter().zip(&fig.panels) {
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.caption, (FONT, 18))
            .margin_left(12)
            .margin_right(24)
            .margin_bottom(10)
            .x_label_area_size(52)
            .y_label_area_size(66)
            .build_cartesian_2d(x_range.clone(), y_range.clone())
            .msg()?;
        chart
            .configure_mesh()
            .bold_line_style(MESH_BOLD)
            .light_line_style(MESH_LIGHT)
            .max_light_lines(4)
            .axis_style(INK)
            .x_desc(fig.x_label.as_str())
            .y_desc(fig.y_label.as_str())
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()
            .msg()?;
        if panel.points.is_empty() {
            draw_no_data(&chart.plotting_area().strip_coord_spec())?;
            continue;
        }
        let shown = || panel.points.iter().step_by(panel.stride);
        // Failures first, so successes stay visible on top.
        chart.draw_series(shown().filter(|p| !p.success).map(|p| Cross::new((p.x, p.y), 3, FAILURE_CROSS.stroke_width(1)))).msg()?;
        chart.draw_series(shown().filter(|p| p.success).map(|p| Circle::new((p.x, p.y), 3, SUCCESS_DOT.mix(0.85).filled()))).msg()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::ClassificationComparison;

    fn learner(n: usize, level: f64, with_streams: bool) -> LearnerSummary {
        let hit_rate: Vec<f64> = (0..n).map(|i| level * (1.0 - (-(i as f64) / 40.0).exp()) + 0.05 * ((i * 7 % 11) as f64 / 11.0)).collect();
        let cumulative_successes = hit_rate.iter().scan(0.0, |acc, h| {
            *acc += h;
            Some(*acc)
        });
        let mut streams = BTreeMap::new();
        if with_streams {
            streams.insert("explore".to_string(), hit_rate.iter().map(|h| h * 0.6).collect());
            streams.insert("test".to_string(), hit_rate.iter().map(|h| (h * 1.4).min(1.0)).collect());
        } else {
            streams.insert("learn".to_string(), hit_rate.clone());
        }
        let mut classification_rate: Vec<f64> = hit_rate.iter().map(|h| 0.5 + h / 2.0).collect();
        classification_rate[n / 2] = f64::NAN; // a hole: the curve must break, not panic
        LearnerSummary {
            mean_hit_rate: hit_rate.iter().sum::<f64>() / n as f64,
            cumulative_successes: cumulative_successes.collect(),
            streams,
            classification_rate_independent: hit_rate.iter().map(|h| 0.45 + h / 2.0).collect(),
            classification_rate,
            hit_rate,
            classification_correct: vec![200, 210],
            classification_correct_independent: vec![190, 195],
            greedy_successes: vec![170, 180],
        }
    }

    fn summary(learners: BTreeMap<String, LearnerSummary>) -> SimSummary {
        SimSummary {
            learners,
            classification: Some(ClassificationComparison { mean_ie_id3: 205.0, mean_open_loop: 180.0, ci99: [12.0, 38.0], window: 250 }),
            classification_independent: None,
            greedy_successes: Some(ClassificationComparison { mean_ie_id3: 175.0, mean_open_loop: 150.0, ci99: [18.0, 32.0], window: 250 }),
            oracle_reading: "test".into(),
            random_action_success_rate: BTreeMap::new(),
            epochs: 3,
            interactions: 60,
            seed: 1,
            wall_s: 0.0,
            attempts_per_s: 0.0,
        }
    }

    fn temp_dir(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("graspbench-figures-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn scatter() -> BTreeMap<String, Vec<ScatterPoint>> {
        let points = |k: usize| -> Vec<ScatterPoint> {
            (0..200).map(|i| ScatterPoint { x: (i * 37 % 91) as f64, y: 30.0 + (i * k % 66) as f64, success: i % 3 != 0 }).collect()
        };
        BTreeMap::from([(IE_ID3.to_string(), points(13)), (OPEN_LOOP.to_string(), points(7))])
    }

    fn check_files(dir: &Path, names: &[String]) {
        let expected = ["fig12_hit_rate", "fig13_cumulative", "fig14_open_loop_streams", "fig15_theta_vs_l", "fig16_classification"];
        let expected: Vec<String> = expected.iter().flat_map(|s| [format!("{s}.svg"), format!("{s}.png")]).collect();
        assert_eq!(names, expected.as_slice());
        for name in names {
            let bytes = std::fs::read(dir.join(name)).unwrap();
            if name.ends_with(".svg") {
                assert!(!bytes.is_empty());
                assert!(String::from_utf8_lossy(&bytes).contains("<svg"), "{name}");
            } else {
                assert!(bytes.starts_with(&[0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A]), "{name}");
            }
        }
    }

    #[test]
    fn writes_all_ten_files() {
        let n = 60;
        let learners = BTreeMap::from([
            (IE_ID3.to_string(), learner(n, 0.85, false)),
            (OPEN_LOOP.to_string(), learner(n, 0.6, true)),
            (RANDOM.to_string(), learner(n, 0.3, false)),
        ]);
        let dir = temp_dir("full");
        let names = write_sim_figures(&dir, &summary(learners), &scatter()).unwrap();
        check_files(&dir, &names);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn empty_summary_still_writes_figures() {
        let mut s = summary(BTreeMap::new());
        s.classification = None;
        s.epochs = 0;
        s.interactions = 0;
        let dir = temp_dir("empty");
        let names = write_sim_figures(&dir, &s, &BTreeMap::new()).unwrap();
        check_files(&dir, &names);
        let svg = std::fs::read_to_string(dir.join("fig12_hit_rate.svg")).unwrap();
        assert!(svg.contains("no data"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn degenerate_curves_do_not_panic() {
        // One interaction, all-NaN and empty curves, a missing open-loop stream.
        let mut ie = learner(4, 0.8, false);
        ie.hit_rate = vec![0.5];
        ie.cumulative_successes = vec![f64::NAN; 3];
        ie.classification_rate.clear();
        ie.classification_rate_independent = vec![f64::INFINITY];
        let mut ol = learner(4, 0.5, true);
        ol.streams.remove("explore");
        let s = summary(BTreeMap::from([(IE_ID3.to_string(), ie), (OPEN_LOOP.to_string(), ol)]));
        let odd = BTreeMap::from([(IE_ID3.to_string(), vec![ScatterPoint { x: f64::NAN, y: 200.0, success: true }])]);
        let dir = temp_dir("degenerate");
        let names = write_sim_figures(&dir, &s, &odd).unwrap();
        check_files(&dir, &names);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn moving_average_is_centred_and_skips_nan() {
        let v = [0.0, 1.0, f64::NAN, 3.0];
        let m = moving_average(&v, 3);
        assert_eq!(m[0], 0.5);
        assert_eq!(m[1], 0.5);
        assert_eq!(m[2], 2.0);
        assert_eq!(m[3], 3.0);
        assert!(moving_average(&[f64::NAN], 10)[0].is_nan());
        assert!(moving_average(&[], 10).is_empty());
    }
}
