//! A learner's page on one task: its scores, cumulative successes at the task's checkpoints,
//! its hit rate epoch by epoch (an SVG drawn here), its failed epochs, and, where the run kept
//! its `trials.csv`, its results per object and its failure modes.

use super::html::{cell, esc, num_cell, page, para, table};
use super::model::TaskRuns;
use super::trials::{read_trials, LearnerTrials};
use super::SiteWriter;
use crate::error::Result;
use crate::report::{hit_rate_cell, LeaderboardRow};
use std::fmt::Write as _;

/// The page's file stem of a row: its learner made a file name, with its run's where the
/// learner has several rows.
pub(crate) fn stem(r: &LeaderboardRow) -> String {
    super::slug(&r.learner)
}

/// Writes `learners/<task stem>/<learner>.html`.
pub(crate) fn write(w: &mut SiteWriter, t: &TaskRuns, r: &LeaderboardRow) -> Result<()> {
    let mut body = format!(
        "<p>On <a href=\"../../tasks/{}.html\">{}</a>: mean hit rate {} over {} epochs ({} failed).</p>\n",
        esc(&t.stem()),
        esc(&t.task.id),
        esc(&hit_rate_cell(r.mean_hit_rate, r.hit_rate_ci95, r.failed_epochs, r.epochs)),
        r.epochs,
        r.failed_epochs
    );
    let score = t.summary_of(&r.run).and_then(|s| s.learners.get(&r.learner));
    if let Some(score) = score {
        let rows: Vec<Vec<String>> = score
            .cumulative_successes
            .iter()
            .map(|c| {
                vec![num_cell(&c.interaction.to_string(), Some(c.interaction as f64)), num_cell(&format!("{:.2}", c.mean), Some(c.mean))]
            })
            .collect();
        body.push_str(&table("Cumulative successes at the task's checkpoints (mean over epochs)", &["interactions", "successes"], &rows));
        body.push_str("<h2>Hit rate per epoch</h2>\n");
        body.push_str(&epoch_svg(&score.per_epoch_hit_rate));
        if !score.failures.is_empty() {
            body.push_str("<h2>Failed epochs</h2>\n");
            let rows: Vec<Vec<String>> =
                score.failures.iter().map(|f| vec![num_cell(&f.epoch.to_string(), Some(f.epoch as f64)), cell(&f.error)]).collect();
            body.push_str(&table("Epochs that failed, with their reasons", &["epoch", "error"], &rows));
        }
    }
    match read_trials(&r.run.join("trials.csv"), &r.learner)? {
        Some(trials) => body.push_str(&trial_tables(&trials)),
        None => body.push_str(&para(&format!(
            "Per-object results and failure modes come from a run's trials.csv; {} does not hold one.",
            r.run.display()
        ))),
    }
    let crumbs = [("tasks", "../../index.html".to_string()), (t.task.id.as_str(), format!("../../tasks/{}.html", t.stem()))];
    let title = format!("{} on {}", r.learner, t.task.id);
    w.page(&format!("learners/{}/{}.html", t.stem(), stem(r)), &page(&title, "../../", &crumbs, &body))
}

fn trial_tables(trials: &LearnerTrials) -> String {
    let mut out = String::from("<h2>Per object</h2>\n");
    let rows: Vec<Vec<String>> = trials
        .per_object
        .iter()
        .map(|(name, &(n, ok))| {
            let rate = ok as f64 / n.max(1) as f64;
            vec![cell(name), num_cell(&n.to_string(), Some(n as f64)), num_cell(&format!("{rate:.3}"), Some(rate))]
        })
        .collect();
    out.push_str(&table("Attempts and success rate per object", &["object", "attempts", "success rate"], &rows));
    out.push_str("<h2>Failure modes</h2>\n");
    let rows: Vec<Vec<String>> =
        trials.failure_modes.iter().map(|(mode, &n)| vec![cell(mode), num_cell(&n.to_string(), Some(n as f64))]).collect();
    out.push_str(&table("Failed attempts by failure mode", &["mode", "attempts"], &rows));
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
