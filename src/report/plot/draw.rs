//! The drawing: one function generic over the plotters backend turns a [`Figure`] into an
//! image, so the SVG and the PNG of a figure come from the same code. Text uses DejaVu Sans,
//! embedded through the `dejavu` crate and registered with plotters' `ab_glyph` font table on
//! first use ([`ensure_font`]).
//!
//! Data problems never panic: empty curves and non-finite values are skipped (curves are
//! broken at NaN), and a panel with nothing to show says "no data".

use super::model::{
    Figure, IntervalFigure, LegendEntry, LineFigure, Mark, ProfileFigure, ScatterFigure, FAILURE_CROSS, INK, MID_GRAY, SUCCESS_DOT,
};
use crate::error::{Error, Result};
use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};
use std::fmt::Display;
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

/// The font family name the figures register and use.
const FONT: &str = "sans-serif";
/// Height of the title and one note line at the top of every figure, pixels.
const HEADER_H: u32 = 62;
/// Height of each further note line, pixels.
const NOTE_LINE_H: u32 = 19;
/// Height of one legend row under the header, pixels.
const LEGEND_ROW_H: u32 = 26;
/// The header's note text.
const NOTE_GRAY: RGBColor = RGBColor(90, 90, 90);
/// The major grid lines.
const MESH_BOLD: RGBColor = RGBColor(220, 220, 220);
/// The minor grid lines.
const MESH_LIGHT: RGBColor = RGBColor(242, 242, 242);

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
pub(crate) fn write_both(dir: &Path, stem: &str, size: (u32, u32), figure: &Figure) -> Result<[String; 2]> {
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
        Figure::Intervals(f) => (&f.title, &f.note, &f.legend),
        Figure::Profile(f) => (&f.title, &f.note, &f.legend),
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
        Figure::Intervals(f) => draw_intervals(&body, f)?,
        Figure::Profile(f) => draw_profile(&body, f)?,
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
    let mut chart = chart_builder(body, 72).build_cartesian_2d(1..len, y_range).msg()?;
    chart
        .configure_mesh()
        .house_style()
        .x_desc(fig.x_label.as_str())
        .y_desc(fig.y_label.as_str())
        .y_label_formatter(&|y| format!("{y:.*}", fig.y_decimals))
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

/// Curves and bands over real thresholds, y from 0 to 1; non-finite points are skipped.
fn draw_profile<DB: DrawingBackend>(body: &DrawingArea<DB, Shift>, fig: &ProfileFigure) -> Drawn {
    let x_range = fig.taus.first().copied().unwrap_or(0.0)..fig.taus.last().copied().unwrap_or(1.0);
    let mut chart = chart_builder(body, 72).build_cartesian_2d(x_range, 0.0..1.02).msg()?;
    chart.configure_mesh().house_style().x_desc(fig.x_label.as_str()).y_desc(fig.y_label.as_str()).draw().msg()?;
    let at = |values: &[f64]| -> Vec<(f64, f64)> {
        fig.taus.iter().copied().zip(values.iter().copied()).filter(|(_, v)| v.is_finite()).collect()
    };
    for band in &fig.bands {
        let outline: Vec<(f64, f64)> = at(&band.lo).into_iter().chain(at(&band.hi).into_iter().rev()).collect();
        if outline.len() > 2 {
            chart.draw_series(std::iter::once(Polygon::new(outline, band.color.filled()))).msg()?;
        }
    }
    for curve in &fig.curves {
        let style = ShapeStyle { color: curve.color, filled: false, stroke_width: curve.width };
        if curve.dashed {
            chart.draw_series(DashedLineSeries::new(at(&curve.points), 9, 6, style)).msg()?;
        } else {
            chart.draw_series(LineSeries::new(at(&curve.points), style)).msg()?;
        }
    }
    Ok(())
}

/// The rows of an interval figure, the first at the top; rows with a non-finite value are
/// labelled but not drawn.
fn draw_intervals<DB: DrawingBackend>(body: &DrawingArea<DB, Shift>, fig: &IntervalFigure) -> Drawn {
    let n = fig.rows.len().max(1);
    let top = n as f64 - 0.5;
    // Row i sits at y = n − 1 − i, so the first row is drawn at the top.
    let label_of = |y: &f64| {
        let i = (top - 0.5 - y).round();
        if (y - y.round()).abs() < 1e-6 && i >= 0.0 {
            fig.rows.get(i as usize).map_or(String::new(), |r| r.label.clone())
        } else {
            String::new()
        }
    };
    let mut chart = chart_builder(body, 260).build_cartesian_2d(fig.x_range.clone(), -0.5..top).msg()?;
    chart.configure_mesh().house_style().x_desc(fig.x_label.as_str()).y_labels(n * 2 + 1).y_label_formatter(&label_of).draw().msg()?;
    if let Some(x) = fig.reference.filter(|x| x.is_finite()) {
        chart.draw_series(DashedLineSeries::new([(x, -0.5), (x, top)], 7, 5, ShapeStyle::from(MID_GRAY).stroke_width(1))).msg()?;
    }
    for (i, r) in fig.rows.iter().enumerate().filter(|(_, r)| r.value.is_finite()) {
        let y = top - 0.5 - i as f64;
        if r.lo.is_finite() && r.hi.is_finite() {
            chart.draw_series(LineSeries::new([(r.lo, y), (r.hi, y)], ShapeStyle::from(r.color).stroke_width(3))).msg()?;
        }
        chart.draw_series(std::iter::once(Circle::new((r.value, y), 6, ShapeStyle::from(r.color).filled()))).msg()?;
    }
    Ok(())
}

/// A chart builder with the figures' margins and a y label area `y_label_area` wide.
fn chart_builder<'a, 'b, DB: DrawingBackend>(area: &'a DrawingArea<DB, Shift>, y_label_area: u32) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(area);
    builder.margin_left(12).margin_right(28).margin_top(6).margin_bottom(10).x_label_area_size(52).y_label_area_size(y_label_area);
    builder
}

/// The figures' grid, axis and label styles on a chart's mesh.
trait HouseStyle {
    fn house_style(&mut self) -> &mut Self;
}

impl<X: Ranged, Y: Ranged, DB: DrawingBackend> HouseStyle for MeshStyle<'_, '_, X, Y, DB> {
    fn house_style(&mut self) -> &mut Self {
        self.bold_line_style(MESH_BOLD)
            .light_line_style(MESH_LIGHT)
            .max_light_lines(4)
            .axis_style(INK)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
    }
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
pub(crate) fn band_fill(color: RGBColor) -> ShapeStyle {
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
            .house_style()
            .x_desc(fig.x_label.as_str())
            .y_desc(fig.y_label.as_str())
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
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
