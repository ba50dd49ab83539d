//! A learner's page on one task: its scores, cumulative successes at the task's checkpoints,
//! its hit rate epoch by epoch (an SVG drawn here), its failed epochs, and, where the run kept
//! its `trials.csv`, its failure modes; on a suite task its results per split and per object
//! (linking to the objects' pages).

use super::html::{cell, esc, link_cell, num_cell, page, para, table};
use super::model::TaskRuns;
use super::objects::ObjectSet;
use super::trials::LearnerTrials;
use super::SiteWriter;
use crate::error::Result;
use crate::experiment::{LearnerScore, SuiteScores};
use crate::objects::suite::Split;
use crate::report::{hit_rate_cell, LeaderboardRow};
use std::fmt::Write as _;

/// Writes `learners/<task stem>/<learner>.html`; `objects`: the task's, where it is a suite
/// task (the per-object table links to their pages).
pub(crate) fn write(w: &mut SiteWriter, t: &TaskRuns, objects: Option<&ObjectSet>, r: &LeaderboardRow) -> Result<()> {
    let mut body = format!(
        "<p>On <a href=\"../../tasks/{}.html\">{}</a>: mean hit rate {} over {} epochs ({} failed).</p>\n",
        esc(&t.stem()),
        esc(&t.task.id),
        esc(&hit_rate_cell(r.mean_hit_rate, r.hit_rate_ci95, r.failed_epochs, r.epochs)),
        r.epochs,
        r.failed_epochs
    );
    if let Some(score) = t.summary_of(&r.run).and_then(|s| s.learners.get(&r.learner)) {
        body.push_str(&score_sections(score));
    }
    if let Some(suite) = &r.suite {
        body.push_str(&split_table(suite));
    }
    let trials = t.trials_of(r);
    match (objects, &r.suite) {
        (Some(_), Some(suite)) => body.push_str(&suite_objects_table(t, suite, trials)),
        _ => {
            if let Some(trials) = trials {
                body.push_str(&trial_objects_table(trials));
            }
        }
    }
    match trials {
        Some(trials) => body.push_str(&failure_modes_table(trials)),
        None => body.push_str(&para(&format!(
            "Failure modes (and attempts per object) come from a run's trials.csv; {} does not hold one.",
            r.run.display()
        ))),
    }
    let crumbs = [("tasks", "../../index.html".to_string()), (t.task.id.as_str(), format!("../../tasks/{}.html", t.stem()))];
    let title = format!("{} on {}", r.learner, t.task.id);
    w.page(&t.learner_page(r), &page(&title, "../../", &crumbs, &body))
}

/// Cumulative successes, the per-epoch curve and the failed epochs.
fn score_sections(score: &LearnerScore) -> String {
    let rows: Vec<Vec<String>> = score
        .cumulative_successes
        .iter()
        .map(|c| vec![num_cell(&c.interaction.to_string(), Some(c.interaction as f64)), num_cell(&format!("{:.2}", c.mean), Some(c.mean))])
        .collect();
    let mut out = table("Cumulative successes at the task's checkpoints (mean over epochs)", &["interactions", "successes"], &rows);
    out.push_str("<h2>Hit rate per epoch</h2>\n");
    out.push_str(&epoch_svg(&score.per_epoch_hit_rate));
    if !score.failures.is_empty() {
        out.push_str("<h2>Failed epochs</h2>\n");
        let rows: Vec<Vec<String>> =
            score.failures.iter().map(|f| vec![num_cell(&f.epoch.to_string(), Some(f.epoch as f64)), cell(&f.error)]).collect();
        out.push_str(&table("Epochs that failed, with their reasons", &["epoch", "error"], &rows));
    }
    out
}

/// Per split: mean hit rate with its interval, the greedy (zero-shot) hit rate, epochs and
/// interactions; and the generalisation gap.
fn split_table(suite: &SuiteScores) -> String {
    let mut out = String::from("<h2>Per split</h2>\n");
    let rows: Vec<Vec<String>> = Split::ALL
        .iter()
        .filter_map(|s| suite.splits.get(s.as_str()).map(|v| (s, v)))
        .map(|(s, v)| {
            vec![
                cell(s.as_str()),
                num_cell(&format!("{:.3} [{:.3}, {:.3}]", v.mean_hit_rate, v.hit_rate_ci95[0], v.hit_rate_ci95[1]), Some(v.mean_hit_rate)),
                num_cell(&format!("{:.3}", v.greedy_hit_rate), Some(v.greedy_hit_rate)),
                num_cell(&v.epochs.to_string(), Some(v.epochs as f64)),
                num_cell(&v.interactions.to_string(), Some(v.interactions as f64)),
            ]
        })
        .collect();
    out.push_str(&table(
        "Hit rate per split (while learning, 95% interval over epochs) and greedy hit rate (exploit only)",
        &["split", "hit rate (95% CI)", "greedy hit rate", "epochs", "interactions"],
        &rows,
    ));
    out.push_str(&para(&match &suite.generalisation_gap {
        Some(g) => format!(
            "Generalisation gap (train − test_novel, paired over {} epochs): {:+.3} [{:+.3}, {:+.3}].",
            g.epochs, g.mean, g.ci95[0], g.ci95[1]
        ),
        None => "Generalisation gap: no epoch met both train and test_novel objects.".into(),
    }));
    out
}

/// Per object of a suite task (from the summary), linking to the objects' pages, with the
/// attempts and main failure modes where the run kept its trials.
fn suite_objects_table(t: &TaskRuns, suite: &SuiteScores, trials: Option<&LearnerTrials>) -> String {
    let rows: Vec<Vec<String>> = suite
        .objects
        .iter()
        .map(|(name, o)| {
            let tally = trials.and_then(|l| l.per_object.get(name));
            vec![
                link_cell(name, &format!("../../{}", ObjectSet::page_of(t, name))),
                cell(o.split.as_str()),
                num_cell(&format!("{:.3}", o.hit_rate), Some(o.hit_rate)),
                num_cell(&format!("{:.3}", o.greedy_hit_rate), Some(o.greedy_hit_rate)),
                num_cell(&o.interactions.to_string(), Some(o.interactions as f64)),
                tally.map_or_else(|| num_cell("—", None), |m| num_cell(&m.attempts.to_string(), Some(m.attempts as f64))),
                cell(&tally.map_or_else(|| "—".to_string(), |m| m.main_modes(2))),
            ]
        })
        .collect();
    let mut out = String::from("<h2>Per object</h2>\n");
    out.push_str(&table(
        "Hit rate per object (pooled over epochs), greedy hit rate, interactions; attempts and main failure modes from trials.csv",
        &["object", "split", "hit rate", "greedy hit rate", "interactions", "attempts", "main failure modes"],
        &rows,
    ));
    out
}

/// Per object from the trials alone (a task without a suite).
fn trial_objects_table(trials: &LearnerTrials) -> String {
    let rows: Vec<Vec<String>> = trials
        .per_object
        .iter()
        .map(|(name, m)| {
            let rate = m.rate();
            vec![cell(name), num_cell(&m.attempts.to_string(), Some(m.attempts as f64)), num_cell(&format!("{rate:.3}"), Some(rate))]
        })
        .collect();
    let mut out = String::from("<h2>Per object</h2>\n");
    out.push_str(&table("Scheduled attempts and success rate per object", &["object", "attempts", "success rate"], &rows));
    out
}

fn failure_modes_table(trials: &LearnerTrials) -> String {
    let mut out = String::from("<h2>Failure modes</h2>\n");
    let rows: Vec<Vec<String>> =
        trials.failure_modes.iter().map(|(mode, &n)| vec![cell(mode), num_cell(&n.to_string(), Some(n as f64))]).collect();
    out.push_str(&table("Failed scheduled attempts by failure mode", &["mode", "attempts"], &rows));
    out
}

/// The per-epoch hit rates as an SVG line (a failed epoch is a gap), 0 to 1 upwards.
fn epoch_svg(per_epoch: &[Option<f64>]) -> String {
    let (w, h, pad) = (600.0, 160.0, 24.0);
    let n = per_epoch.len().max(2) as f64 - 1.0;
    let x = |i: usize| pad + (w - 2.0 * pad) * i as f64 / n;
    let y = |v: f64| h - pad - (h - 2.0 * pad) * v.clamp(0.0, 1.0);
    let mut path = String::new();
    let mut pen_up = true;
    for (i, v) in per_epoch.iter().enumerate() {
        match v {
            Some(v) => {
                let _ = write!(path, "{}{:.1},{:.1} ", if pen_up { "M" } else { "L" }, x(i), y(*v));
                pen_up = false;
            }
            None => pen_up = true,
        }
    }
    format!(
        "<figure><svg viewBox=\"0 0 {w} {h}\" width=\"{w}\" height=\"{h}\" role=\"img\" aria-label=\"Hit rate of each epoch, from 0 to 1\">\
         <line x1=\"{pad}\" y1=\"{b}\" x2=\"{r}\" y2=\"{b}\" stroke=\"#999\"/><line x1=\"{pad}\" y1=\"{pad}\" x2=\"{pad}\" y2=\"{b}\" stroke=\"#999\"/>\
         <text x=\"2\" y=\"{t}\" font-size=\"11\">1</text><text x=\"2\" y=\"{b}\" font-size=\"11\">0</text>\
         <path d=\"{path}\" fill=\"none\" stroke=\"#1a1a1a\" stroke-width=\"1\"/></svg>\
         <figcaption>Hit rate of epochs 0 to {last}, left to right (gaps: failed epochs).</figcaption></figure>\n",
        b = h - pad,
        r = w - pad,
        t = pad + 4.0,
        last = per_epoch.len().saturating_sub(1),
    )
}
