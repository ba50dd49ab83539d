//! The laboratory experiment's figures (the paper's figures 8–11): per object, the windowed
//! hit rate of the learning and the random condition with their 95% bands, and the (θ, φ)
//! scatter of the chosen actions; with the shape comparison, the learning condition's hit
//! rate with and without section 4.1's shape attributes. Drawn with the machinery of [`super::plot`], so they look
//! like the simulation figures and come out as SVG and PNG from the same code.

use super::plot::draw::{band_fill, write_both};
use super::plot::model::{
    join_notes, label, outcome_legend, Band, Curve, Figure, LegendEntry, LineFigure, Mark, ScatterFigure, ScatterPanel, ScatterPoint, INK,
    LINE_SIZE, VERMILLION,
};
use crate::error::{Error, Result};
use crate::experiment::{LabConditionSummary, LabObjectSummary, LabSummary, LabTrial};
use plotters::style::Color as _;
use std::path::Path;

/// The paper's figure number of each object it shows (section 3.3).
const PAPER_FIGURES: [(&str, u32); 4] = [("balsa_block", 8), ("flashlight", 9), ("stapler", 10), ("spool", 11)];

/// Size of the two-panel action scatter: a little taller than the simulation's, since θ and
/// φ share the same 0–90° range.
const ACTIONS_SIZE: (u32, u32) = (1200, 600);

/// How far the scatter's axes reach beyond 0° and 90°, degrees.
const ANGLE_MARGIN_DEG: f64 = 2.0;

/// The paper's figure number for `object`, if the paper shows one (figures 8–11).
pub fn paper_figure(object: &str) -> Option<u32> {
    PAPER_FIGURES.iter().find(|(name, _)| *name == object).map(|&(_, n)| n)
}

/// The file stem of `object`'s figures: `fig08_balsa_block`, `fig09_flashlight`,
/// `fig10_stapler`, `fig11_spool` for the objects the paper shows, `lab_<object>` otherwise.
/// The files are `<stem>_hit_rate.{svg,png}` and `<stem>_actions.{svg,png}`.
pub fn lab_figure_stem(object: &str) -> String {
    match paper_figure(object) {
        Some(n) => format!("fig{n:02}_{object}"),
        None => format!("lab_{object}"),
    }
}

/// An object's name for people: `balsa_block` → `balsa block`.
pub(super) fn display_name(object: &str) -> String {
    object.replace('_', " ")
}

/// Writes, for every object of `summary.object_order`, its hit-rate figure
/// (`<stem>_hit_rate.svg/.png`) and its action scatter (`<stem>_actions.svg/.png`), the stem
/// from [`lab_figure_stem`]. The scatter pools every run of `trials` on the object, one panel
/// for the learning condition and one for random. Where the summary has the learning
/// condition with the shape attributes, also `<stem>_shape_hit_rate.svg/.png`, the hit rate
/// without and with them. `dir` is created if missing. Returns the file names written
/// (relative to `dir`), object by object in that order.
pub fn write_lab_figures(dir: &Path, summary: &LabSummary, trials: &[LabTrial]) -> Result<Vec<String>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut written = Vec::new();
    for name in &summary.object_order {
        let Some(object) = summary.objects.get(name) else { continue };
        let stem = lab_figure_stem(name);
        let paper = object.paper.map(|[l, r]| format!("paper {l:.2} / {r:.2}")).unwrap_or_default();
        let pair = HitRatePair {
            name,
            title: "hit rate over a sliding",
            first: &object.learning,
            second: &object.random,
            paper: &paper,
            paper_figure: true,
        };
        written.extend(write_both(dir, &format!("{stem}_hit_rate"), LINE_SIZE, &hit_rate_figure(&pair, summary))?);
        written.extend(write_both(dir, &format!("{stem}_actions"), ACTIONS_SIZE, &actions_figure(name, object, summary, trials))?);
        if let Some(shape) = &object.learning_shape {
            let title = "IE-ID3 with and without the shape attributes, hit rate over a sliding";
            let pair = HitRatePair { name, title, first: &object.learning, second: shape, paper: "", paper_figure: false };
            written.extend(write_both(dir, &format!("{stem}_shape_hit_rate"), LINE_SIZE, &hit_rate_figure(&pair, summary))?);
        }
    }
    Ok(written)
}

/// "Fig. 8 (a) — balsa block" or "Eraser": the start of a figure's title.
fn title_head(object: &str, part: &str) -> String {
    match paper_figure(object) {
        Some(n) => format!("Fig. {n}{part} — {}", display_name(object)),
        None => capitalised(&display_name(object)),
    }
}

/// What the note says of an object the paper shows no figure of.
fn not_in_paper(object: &str) -> &'static str {
    if paper_figure(object).is_some() {
        ""
    } else {
        "no figure in the paper"
    }
}

fn capitalised(s: &str) -> String {
    let mut chars = s.chars();
    chars.next().map_or_else(String::new, |c| c.to_uppercase().chain(chars).collect())
}

/// `0.83 [0.75, 0.91]`.
fn with_interval(value: f64, ci: [f64; 2]) -> String {
    format!("{value:.2} [{:.2}, {:.2}]", ci[0], ci[1])
}

fn runs_note(summary: &LabSummary) -> String {
    match summary.runs {
        1 => format!("1 run of {} trials", summary.trials),
        n => format!("mean over {n} runs of {} trials", summary.trials),
    }
}

/// Two conditions' hit rates on one object, and what the figure says of them.
struct HitRatePair<'a> {
    /// The object.
    name: &'a str,
    /// The title after the object, before "{window}-trial window".
    title: &'a str,
    /// The solid curve.
    first: &'a LabConditionSummary,
    /// The dashed curve.
    second: &'a LabConditionSummary,
    /// The paper's values, if the figure shows them.
    paper: &'a str,
    /// Whether this is the paper's figure of the object (the learning and the random
    /// condition), titled with its number.
    paper_figure: bool,
}

fn hit_rate_figure(pair: &HitRatePair, summary: &LabSummary) -> Figure {
    let (name, learning, random) = (pair.name, pair.first, pair.second);
    let mut bands = Vec::new();
    let mut curves = Vec::new();
    let mut legend = Vec::new();
    for (condition, color, dashed) in [(learning, INK, false), (random, VERMILLION, true)] {
        let name = label(&condition.learner);
        bands.push(Band {
            // A rate lies in [0, 1]; the Student-t interval can reach past either end.
            lo: condition.hit_rate_ci95.iter().map(|c| c[0].max(0.0)).collect(),
            hi: condition.hit_rate_ci95.iter().map(|c| c[1].min(1.0)).collect(),
            color: band_fill(color).color,
        });
        curves.push(Curve { points: condition.hit_rate.clone(), color: color.to_rgba(), width: 3, dashed });
        legend.push(LegendEntry::line(name, color, 3, dashed));
        legend.push(LegendEntry { label: format!("{name} 95% interval"), mark: Mark::Band(color) });
    }
    let cumulative = format!(
        "cumulative P(success): {} {}, {} {}",
        label(&learning.learner),
        with_interval(learning.cumulative, learning.ci95),
        label(&random.learner),
        with_interval(random.cumulative, random.ci95)
    );
    let window = summary.window;
    let protocol = format!("{}; trial k: share of successes in trials k … k+{}", runs_note(summary), window.saturating_sub(1));
    // The paper's figure for the paper's two conditions; the shape comparison is ours alone.
    let (head, not_shown) = if pair.paper_figure {
        (title_head(name, " (a)"), not_in_paper(name))
    } else {
        (capitalised(&display_name(name)), "not in the paper")
    };
    Figure::Lines(LineFigure {
        title: format!("{head}: {} {window}-trial window", pair.title),
        note: format!("{}\n{}", join_notes(&[&cumulative, pair.paper]), join_notes(&[not_shown, &protocol])),
        x_label: "trial (first of the window)".into(),
        y_label: "hit rate".into(),
        y_range: Some(0.0..1.0),
        y_decimals: 1,
        bands,
        curves,
        legend,
        interactions: (summary.trials + 1).saturating_sub(window),
    })
}

/// The (θ, φ) points of `condition` on `object`, every run pooled.
fn actions_of(trials: &[LabTrial], object: &str, condition: &LabConditionSummary) -> Vec<ScatterPoint> {
    trials
        .iter()
        .filter(|t| t.object == object && t.condition == condition.learner)
        .map(|t| ScatterPoint { x: t.theta_deg, y: t.phi_deg, success: t.success })
        .collect()
}

fn actions_figure(name: &str, object: &LabObjectSummary, summary: &LabSummary, trials: &[LabTrial]) -> Figure {
    let panel = |letter: &str, condition: &LabConditionSummary| {
        ScatterPanel::new(format!("({letter}) {}", label(&condition.learner)), &actions_of(trials, name, condition))
    };
    let pooled = match summary.runs {
        1 => format!("1 run of {} trials", summary.trials),
        n => format!("all {n} runs of {} trials pooled", summary.trials),
    };
    // φ to 60° as in the paper's figure 8 when every action lies there, else to 90°.
    let phi_max = if trials.iter().filter(|t| t.object == name).all(|t| t.phi_deg <= 60.0) { 60.0 } else { 90.0 };
    Figure::Scatter(ScatterFigure {
        title: format!("{}: chosen approach directions", title_head(name, " (b)")),
        note: join_notes(&[not_in_paper(name), "θ measured from the object's w axis, φ from the vertical", &pooled]),
        legend: outcome_legend(),
        panels: vec![panel("a", &object.learning), panel("b", &object.random)],
        x_label: "θ (deg)".into(),
        y_label: "φ (deg)".into(),
        // The action ranges with a margin, so that actions on the edges show whole.
        x_range: -ANGLE_MARGIN_DEG..90.0 + ANGLE_MARGIN_DEG,
        y_range: -ANGLE_MARGIN_DEG..phi_max + ANGLE_MARGIN_DEG,
    })
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::experiment::{summarize_lab, LabStudy};

    /// A synthetic trial: success decided by `success`, outcome named after it.
    pub(crate) fn trial(object: &str, condition: &str, run: u32, k: u32, theta: f64, phi: f64, success: bool) -> LabTrial {
        LabTrial {
            object: object.into(),
            condition: condition.into(),
            run,
            trial: k,
            true_h_mm: 40.0,
            true_w_mm: 60.0,
            true_l_mm: 100.0,
            seen_h_mm: 41.0 + f64::from(k % 3),
            seen_w_mm: 59.0,
            seen_l_mm: 102.0,
            centroid_error_mm: Some(1.5),
            yaw_error_deg: Some(2.0),
            fitted: Some(true),
            theta_deg: theta,
            phi_deg: phi,
            predicted: 0.5,
            success,
            outcome: if success {
                "Success".into()
            } else if phi >= 30.0 {
                "ApproachCollision".into()
            } else {
                "EmptyClose".into()
            },
            eps1: None,
            eps2: None,
            concavity: None,
        }
    }

    /// Deterministic pseudo-random numbers in [0, 1) for the synthetic data.
    fn unit(seed: u64) -> f64 {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
        x ^= x >> 29;
        x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x ^= x >> 32;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Synthetic trials of `objects`: the learner moves towards small θ and φ and succeeds
    /// more often there; random spreads over the square. `learning_edge` scales how much
    /// better learning does (0: the two conditions succeed equally often). The learner with
    /// the shape attributes (`ie_id3_shape`) follows the learner's rule on draws of its own.
    pub(crate) fn synthetic_trials(objects: &[&str], runs: u32, trials: u32, learning_edge: f64) -> Vec<LabTrial> {
        let mut out = Vec::new();
        for (o, object) in objects.iter().enumerate() {
            for run in 0..runs {
                for k in 0..trials {
                    let seed = ((o as u64) << 40) | (u64::from(run) << 20) | u64::from(k);
                    let progress = f64::from(k) / f64::from(trials.max(1));
                    let spread = 90.0 * (1.0 - 0.7 * progress * learning_edge);
                    let (theta, phi) = (spread * unit(seed), spread * unit(seed + 7));
                    let good = |t: f64, p: f64| t < 40.0 && p < 30.0;
                    let learn_ok = unit(seed + 11) < if good(theta, phi) { 0.9 } else { 0.2 + 0.2 * (1.0 - learning_edge) };
                    out.push(trial(object, "ie_id3", run, k, theta, phi, learn_ok));
                    let (rt, rp) = (90.0 * unit(seed + 13), 90.0 * unit(seed + 17));
                    let random_ok = unit(seed + 19) < if good(rt, rp) { 0.9 } else { 0.2 + 0.2 * (1.0 - learning_edge) };
                    out.push(trial(object, "random", run, k, rt, rp, random_ok));
                    let (st, sp) = (spread * unit(seed + 23), spread * unit(seed + 29));
                    let shape_ok = unit(seed + 31) < if good(st, sp) { 0.9 } else { 0.2 + 0.2 * (1.0 - learning_edge) };
                    let concavity = Some(0.1 + 0.01 * unit(seed + 37));
                    out.push(LabTrial {
                        eps1: Some(0.5),
                        eps2: Some(1.0),
                        concavity,
                        ..trial(object, "ie_id3_shape", run, k, st, sp, shape_ok)
                    });
                }
            }
        }
        out
    }

    /// The study's summary of synthetic `trials` (seed 7, 12.5 s on 2 threads).
    pub(crate) fn synthetic_summary(objects: &[&str], trials: &[LabTrial], runs: u32, n_trials: usize, window: usize) -> LabSummary {
        let study = LabStudy { seed: 7, runs: runs as usize, trials: n_trials, window, ..LabStudy::default() };
        let names: Vec<String> = objects.iter().map(|s| s.to_string()).collect();
        summarize_lab(&study, &names, trials, 12.5, 2)
    }

    pub(crate) const SIX: [&str; 6] = ["balsa_block", "eraser", "flashlight", "spool", "screwdriver", "stapler"];

    #[test]
    fn stems_follow_the_paper_figures() {
        let expected = [
            ("balsa_block", "fig08_balsa_block"),
            ("flashlight", "fig09_flashlight"),
            ("stapler", "fig10_stapler"),
            ("spool", "fig11_spool"),
            ("eraser", "lab_eraser"),
            ("mug", "lab_mug"),
        ];
        for (object, stem) in expected {
            assert_eq!(lab_figure_stem(object), stem);
        }
    }

    #[test]
    fn writes_every_object_s_figures() {
        let trials = synthetic_trials(&SIX, 5, 30, 1.0);
        let summary = synthetic_summary(&SIX, &trials, 5, 30, 10);
        let dir = tempfile::Builder::new().prefix("graspbench-lab-figures-").tempdir().unwrap();
        let names = write_lab_figures(dir.path(), &summary, &trials).unwrap();
        let expected: Vec<String> = SIX
            .iter()
            .flat_map(|o| {
                let stem = lab_figure_stem(o);
                ["hit_rate", "actions", "shape_hit_rate"]
                    .into_iter()
                    .flat_map(move |kind| ["svg", "png"].map(|ext| format!("{stem}_{kind}.{ext}")))
            })
            .collect();
        assert_eq!(names, expected);
        assert!(names.contains(&"fig08_balsa_block_hit_rate.svg".to_string()));
        assert!(names.contains(&"lab_screwdriver_actions.png".to_string()));
        for name in &names {
            let bytes = std::fs::read(dir.path().join(name)).unwrap();
            assert!(!bytes.is_empty(), "{name}");
            if name.ends_with(".png") {
                assert!(bytes.starts_with(&[0x89, b'P', b'N', b'G']), "{name}");
            }
        }
        let svg = std::fs::read_to_string(dir.path().join("fig08_balsa_block_hit_rate.svg")).unwrap();
        assert!(svg.contains("Fig. 8 (a) — balsa block: hit rate over a sliding 10-trial window"), "title missing");
        assert!(svg.contains("paper 0.83 / 0.43"));
        // The shape comparison is ours, not the paper's figure: no figure number.
        let svg = std::fs::read_to_string(dir.path().join("fig11_spool_shape_hit_rate.svg")).unwrap();
        assert!(
            svg.contains("Spool: IE-ID3 with and without the shape attributes, hit rate over a sliding 10-trial window"),
            "shape title"
        );
        assert!(svg.contains("not in the paper") && svg.contains("IE-ID3 + shape"));
        let svg = std::fs::read_to_string(dir.path().join("lab_eraser_actions.svg")).unwrap();
        assert!(svg.contains("Eraser: chosen approach directions"));
        assert!(svg.contains("no figure in the paper"));
        assert!(svg.contains("φ (deg)"));
        if std::env::var_os("GRASPBENCH_KEEP_FIGURES").is_some() {
            eprintln!("figures kept in {}", dir.keep().display());
        }
    }

    #[test]
    fn degenerate_data_does_not_panic() {
        // One run (zero-width intervals), fewer trials than the window (no hit-rate points),
        // no trials at all for the scatter, and an object missing from `objects`.
        let trials = synthetic_trials(&["spool"], 1, 6, 1.0);
        let mut summary = synthetic_summary(&["spool"], &trials, 1, 6, 10);
        summary.object_order.push("ghost".into());
        let dir = tempfile::tempdir().unwrap();
        let names = write_lab_figures(dir.path(), &summary, &[]).unwrap();
        assert_eq!(names.len(), 6, "hit rate, actions and the shape comparison, SVG and PNG");
        let svg = std::fs::read_to_string(dir.path().join("fig11_spool_actions.svg")).unwrap();
        assert!(svg.contains("no data"));
    }
}
