//! The plotting model: a figure described as data (curves, bands, scatter panels, legend
//! entries), independent of the drawing backend, and the palette and sizes the figures share.
//!
//! The paper's figures ([`super::super::figures`], [`super::super::lab_figures`]) build these
//! values; [`super::draw`] turns them into SVG and PNG.

use plotters::style::{RGBAColor, RGBColor};
use std::ops::Range;

/// One chosen action of a scatter panel: figure 15's (θ, l) or the laboratory figures' (θ, φ).
/// The figure names the axes and their units.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScatterPoint {
    /// The horizontal value (figure 15: the approach angle θ, degrees).
    pub x: f64,
    /// The vertical value (figure 15: the object's length l, mm).
    pub y: f64,
    /// Whether the grasp succeeded.
    pub success: bool,
}

/// At most this many points are drawn per scatter panel (evenly thinned beyond it).
const MAX_SCATTER: usize = 5_000;

/// The learner key of IE-ID3.
pub(crate) const IE_ID3: &str = "ie_id3";
/// The learner key of the open-loop baseline.
pub(crate) const OPEN_LOOP: &str = "open_loop";
/// The learner key of the random baseline.
pub(crate) const RANDOM: &str = "random";

/// Size of a line figure, pixels.
pub(crate) const LINE_SIZE: (u32, u32) = (900, 560);
/// Size of a two-panel scatter figure, pixels.
pub(crate) const SCATTER_SIZE: (u32, u32) = (1200, 520);

/// Axes, text and the first learner's curves.
pub(crate) const INK: RGBColor = RGBColor(0, 0, 0);
/// The second learner's curves and "no data".
pub(crate) const MID_GRAY: RGBColor = RGBColor(120, 120, 120);
/// Light curves (open loop's exploration stream).
pub(crate) const LIGHT_GRAY: RGBColor = RGBColor(175, 175, 175);
/// The random baseline's curves.
pub(crate) const VERMILLION: RGBColor = RGBColor(213, 94, 0);
/// Learners beyond the first three in a figure (Okabe–Ito's blue, bluish green, reddish
/// purple, orange and sky blue, after the paper's black, grey and vermillion), taken in turn.
pub(crate) const ACCENTS: [RGBColor; 5] =
    [RGBColor(0, 114, 178), RGBColor(0, 158, 115), RGBColor(204, 121, 167), RGBColor(230, 159, 0), RGBColor(86, 180, 233)];
/// A successful action's dot.
pub(crate) const SUCCESS_DOT: RGBColor = RGBColor(30, 30, 30);
/// A failed action's cross.
pub(crate) const FAILURE_CROSS: RGBColor = RGBColor(150, 150, 150);

/// A figure as data, independent of the backend.
#[derive(Debug, Clone)]
pub(crate) enum Figure {
    /// Curves over the interaction (or trial) number.
    Lines(LineFigure),
    /// Side-by-side scatter panels.
    Scatter(ScatterFigure),
    /// One labelled row per entry, a value with its interval (a leaderboard).
    Intervals(IntervalFigure),
    /// Curves over a real-valued threshold (performance profiles).
    Profile(ProfileFigure),
}

/// What a legend entry shows next to its label.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Mark {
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
pub(crate) struct LegendEntry {
    pub(crate) label: String,
    pub(crate) mark: Mark,
}

impl LegendEntry {
    pub(crate) fn line(label: impl Into<String>, color: RGBColor, width: u32, dashed: bool) -> Self {
        LegendEntry { label: label.into(), mark: Mark::Line { color, width, dashed } }
    }

    pub(crate) fn row_break() -> Self {
        LegendEntry { label: String::new(), mark: Mark::RowBreak }
    }
}

/// One polyline; `points[i]` is drawn at interaction `i + 1`.
#[derive(Debug, Clone)]
pub(crate) struct Curve {
    pub(crate) points: Vec<f64>,
    pub(crate) color: RGBAColor,
    pub(crate) width: u32,
    pub(crate) dashed: bool,
}

/// A filled area between two curves; `lo[i]`, `hi[i]` are drawn at interaction `i + 1`.
#[derive(Debug, Clone)]
pub(crate) struct Band {
    pub(crate) lo: Vec<f64>,
    pub(crate) hi: Vec<f64>,
    pub(crate) color: RGBAColor,
}

#[derive(Debug, Clone)]
pub(crate) struct LineFigure {
    pub(crate) title: String,
    /// One line of the header per `\n`-separated part.
    pub(crate) note: String,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    /// `None`: from 0 to a little above the largest finite value.
    pub(crate) y_range: Option<Range<f64>>,
    /// Decimals of the y tick labels.
    pub(crate) y_decimals: usize,
    /// Drawn under the curves.
    pub(crate) bands: Vec<Band>,
    pub(crate) curves: Vec<Curve>,
    pub(crate) legend: Vec<LegendEntry>,
    /// Interactions on the x axis when no curve says otherwise.
    pub(crate) interactions: usize,
}

/// Curves and bands over the thresholds `taus` (`points[i]` is drawn at `taus[i]`): the
/// fraction of epochs scoring above each threshold, per learner.
#[derive(Debug, Clone)]
pub(crate) struct ProfileFigure {
    pub(crate) title: String,
    /// One line of the header per `\n`-separated part.
    pub(crate) note: String,
    pub(crate) legend: Vec<LegendEntry>,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    pub(crate) taus: Vec<f64>,
    /// Drawn under the curves.
    pub(crate) bands: Vec<Band>,
    pub(crate) curves: Vec<Curve>,
}

#[derive(Debug, Clone)]
pub(crate) struct ScatterPanel {
    pub(crate) caption: String,
    pub(crate) points: Vec<ScatterPoint>,
    /// Every `stride`-th point is drawn (1: all).
    pub(crate) stride: usize,
}

impl ScatterPanel {
    /// A panel of the finite points of `points`, thinned to at most [`MAX_SCATTER`], its
    /// caption `head` followed by the count and the success rate.
    pub(crate) fn new(head: String, points: &[ScatterPoint]) -> Self {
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
pub(crate) struct ScatterFigure {
    pub(crate) title: String,
    /// One line of the header per `\n`-separated part.
    pub(crate) note: String,
    pub(crate) legend: Vec<LegendEntry>,
    pub(crate) panels: Vec<ScatterPanel>,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    /// The axes' ranges shared by every panel, widened if any point lies outside them.
    pub(crate) x_range: Range<f64>,
    pub(crate) y_range: Range<f64>,
}

/// One row of an interval figure: a value and its interval.
#[derive(Debug, Clone)]
pub(crate) struct IntervalRow {
    pub(crate) label: String,
    pub(crate) value: f64,
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) color: RGBColor,
}

/// Labelled rows top to bottom, each a dot at its value and a bar over its interval, with an
/// optional vertical reference line.
#[derive(Debug, Clone)]
pub(crate) struct IntervalFigure {
    pub(crate) title: String,
    /// One line of the header per `\n`-separated part.
    pub(crate) note: String,
    pub(crate) legend: Vec<LegendEntry>,
    pub(crate) x_label: String,
    pub(crate) x_range: Range<f64>,
    pub(crate) rows: Vec<IntervalRow>,
    /// A dashed vertical line at this value.
    pub(crate) reference: Option<f64>,
}

/// The success-dot and failure-cross legend of a scatter figure.
pub(crate) fn outcome_legend() -> Vec<LegendEntry> {
    vec![
        LegendEntry { label: "success".into(), mark: Mark::Dot(SUCCESS_DOT) },
        LegendEntry { label: "failure".into(), mark: Mark::Cross(FAILURE_CROSS) },
    ]
}

/// The figure label of a learner key.
pub(crate) fn label(key: &str) -> &str {
    match key {
        IE_ID3 => "IE-ID3",
        OPEN_LOOP => "open loop",
        RANDOM => "random",
        "ie_id3_shape" => "IE-ID3 + shape",
        other => other,
    }
}

pub(crate) fn join_notes(parts: &[&str]) -> String {
    parts.iter().filter(|p| !p.is_empty()).copied().collect::<Vec<_>>().join("; ")
}

/// Centred moving average over `window` values, ignoring non-finite values; NaN where the
/// window holds none.
pub(crate) fn moving_average(values: &[f64], window: usize) -> Vec<f64> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
