//! The paper's simulation-study figures 12–16, described with the plotting model
//! ([`super::plot::model`]) and drawn by [`super::plot::draw`].
//!
//! Data problems never panic: missing learners, empty curves and non-finite values are
//! skipped, and a figure with nothing to show says "no data".

use super::plot::draw::write_both;
use super::plot::model::{
    join_notes, label, moving_average, outcome_legend, Curve, Figure, LegendEntry, LineFigure, ScatterFigure, ScatterPanel, ScatterPoint,
    ACCENTS, IE_ID3, INK, LIGHT_GRAY, LINE_SIZE, MID_GRAY, OPEN_LOOP, RANDOM, SCATTER_SIZE, VERMILLION,
};
use crate::error::{Error, Result};
use crate::experiment::{LearnerSummary, SimSummary};
use plotters::style::{Color as _, RGBColor};
use std::collections::BTreeMap;
use std::path::Path;

/// Width of the centred moving average, interactions.
const MA_WINDOW: usize = 10;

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

/// "mean over N epochs" when the summary knows N.
fn epochs_note(summary: &SimSummary) -> String {
    match summary.epochs {
        0 => String::new(),
        1 => "1 epoch".to_string(),
        n => format!("mean over {n} epochs"),
    }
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

/// The run's learners that are not the paper's three, each with its colour ([`ACCENTS`], reused
/// in turn when a run has more), by key.
fn other_learners(summary: &SimSummary) -> Vec<(&str, RGBColor)> {
    let keys = summary.learners.keys().map(String::as_str).filter(|k| ![IE_ID3, OPEN_LOOP, RANDOM].contains(k));
    keys.zip(ACCENTS.iter().copied().cycle()).collect()
}

fn fig12_hit_rate(summary: &SimSummary) -> Figure {
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    let mut learners = vec![(IE_ID3, INK), (OPEN_LOOP, MID_GRAY)];
    learners.extend(other_learners(summary));
    raw_and_smoothed(summary, &learners, |l| &l.hit_rate, &mut curves, &mut legend);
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
    let paper = [(IE_ID3, INK, false), (OPEN_LOOP, MID_GRAY, false), (RANDOM, VERMILLION, true)];
    let others = other_learners(summary).into_iter().map(|(k, c)| (k, c, false));
    for (key, color, dashed) in paper.into_iter().chain(others) {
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
            merged_shards: 0,
        }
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
        let dir = tempfile::tempdir().unwrap();
        let names = write_sim_figures(dir.path(), &summary(learners), &scatter()).unwrap();
        check_files(dir.path(), &names);
    }

    #[test]
    fn empty_summary_still_writes_figures() {
        let mut s = summary(BTreeMap::new());
        s.classification = None;
        s.epochs = 0;
        s.interactions = 0;
        let dir = tempfile::tempdir().unwrap();
        let names = write_sim_figures(dir.path(), &s, &BTreeMap::new()).unwrap();
        check_files(dir.path(), &names);
        let svg = std::fs::read_to_string(dir.path().join("fig12_hit_rate.svg")).unwrap();
        assert!(svg.contains("no data"));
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
        let dir = tempfile::tempdir().unwrap();
        let names = write_sim_figures(dir.path(), &s, &odd).unwrap();
        check_files(dir.path(), &names);
    }
}
