//! A task's leaderboard page: its definition, the ranked learners with intervals, normalised
//! scores and paired comparisons with IE-ID3, the aggregates (IQM, probabilities of
//! improvement), and the leaderboard's figures and JSON beside it.

use super::html::{cell, esc, link_cell, num_cell, page, para, table};
use super::model::{objects_phrase, TaskRuns};
use super::SiteWriter;
use crate::error::Result;
use crate::report::{hit_rate_cell, write_leaderboard, LeaderboardRow};
use std::fmt::Write as _;

/// Writes `tasks/<stem>.html` and the leaderboard's files under `tasks/<stem>/`.
pub(crate) fn write(w: &mut SiteWriter, t: &TaskRuns) -> Result<()> {
    let stem = t.stem();
    let dir = w.out.join("tasks").join(&stem);
    for written in write_leaderboard(&t.board, &dir.join("leaderboard.md"))? {
        w.bytes += std::fs::metadata(&written).map_or(0, |m| m.len());
    }
    let mut body = definition(t);
    body.push_str("<h2>Ranking</h2>\n");
    body.push_str(&ranking(t));
    body.push_str(&verdicts(t));
    let _ = write!(
        body,
        "<figure><img src=\"{s}/leaderboard.svg\" alt=\"Mean hit rate of each learner with its 95% interval, best first\">\
         <figcaption>Mean hit rate over epochs with its 95% interval; dashed: IE-ID3.</figcaption></figure>\n\
         <figure><img src=\"{s}/leaderboard-profile.svg\" alt=\"Performance profiles: the fraction of epochs above each hit rate, per learner\">\
         <figcaption>Performance profiles with their bootstrap bands.</figcaption></figure>\n\
         <p>The same table as <a href=\"{s}/leaderboard.json\">JSON</a> and <a href=\"{s}/leaderboard.md\">Markdown</a>.</p>\n",
        s = esc(&stem)
    );
    body.push_str("<h2>Probability of improvement</h2>\n");
    body.push_str(&improvement(t));
    let title = format!("Leaderboard: {}", t.task.id);
    w.page(&format!("tasks/{stem}.html"), &page(&title, "../", &[("tasks", "../index.html".into())], &body))
}

fn definition(t: &TaskRuns) -> String {
    let mut out = para(&t.task.description);
    let runs: Vec<String> = t.runs.iter().map(|r| format!("<code>{}</code>", esc(&r.display().to_string()))).collect();
    let _ = writeln!(
        out,
        "<dl><dt>definition hash</dt><dd><code>{}</code></dd><dt>size</dt><dd>{}</dd><dt>seed</dt><dd>{}</dd>\
         <dt>objects</dt><dd>{}</dd><dt>runs</dt><dd>{}</dd></dl>",
        esc(&t.board.task_hash),
        esc(&t.task.size_phrase()),
        t.task.seed(),
        esc(&objects_phrase(&t.task)),
        runs.join(", ")
    );
    out
}

fn interval(v: Option<(f64, [f64; 2])>, note: &Option<String>) -> (String, Option<f64>) {
    match v {
        Some((d, [lo, hi])) => (format!("{d:+.3} [{lo:+.3}, {hi:+.3}]"), Some(d)),
        None => (format!("— ({})", note.as_deref().unwrap_or("not computed")), None),
    }
}

fn ranking(t: &TaskRuns) -> String {
    let rows: Vec<Vec<String>> = t.board.rows.iter().enumerate().map(|(i, r)| ranking_row(t, i, r)).collect();
    table(
        "Learners ranked by mean hit rate (sort by any column)",
        &[
            "rank",
            "learner",
            "mean hit rate (95% CI)",
            "normalised",
            "− IE-ID3 (paired 95% CI)",
            "IQM (95% CI)",
            "failed epochs",
            "verified",
        ],
        &rows,
    )
}

fn ranking_row(t: &TaskRuns, i: usize, r: &LeaderboardRow) -> Vec<String> {
    let normalized =
        r.normalized_score.map_or_else(|| format!("— ({})", r.normalized_note.as_deref().unwrap_or("not computed")), |v| format!("{v:.3}"));
    let (versus, d) = interval(r.versus_ie_id3, &r.versus_note);
    let a = &r.aggregates;
    let iqm = if r.failed() { "—".to_string() } else { format!("{:.3} [{:.3}, {:.3}]", a.iqm, a.iqm_ci95[0], a.iqm_ci95[1]) };
    vec![
        num_cell(&(i + 1).to_string(), Some((i + 1) as f64)),
        link_cell(&r.learner, &format!("../{}", t.learner_page(r))),
        num_cell(&hit_rate_cell(r.mean_hit_rate, r.hit_rate_ci95, r.failed_epochs, r.epochs), (!r.failed()).then_some(r.mean_hit_rate)),
        num_cell(&normalized, r.normalized_score),
        num_cell(&versus, d),
        num_cell(&iqm, (!r.failed()).then_some(a.iqm)),
        num_cell(&format!("{} of {}", r.failed_epochs, r.epochs), Some(r.failed_epochs as f64)),
        cell(if r.verified { "yes: re-run by graspbench verify" } else { "no" }),
    ]
}

/// The verdicts against IE-ID3, as the leaderboard's: on the simultaneous intervals over the
/// board's comparisons, the unadjusted one beside, after the pairing sentence.
fn verdicts(t: &TaskRuns) -> String {
    let mut out = String::new();
    if t.board.rows.iter().any(|r| r.versus_ie_id3.is_some()) {
        let _ = writeln!(out, "<p>{}</p>", esc(crate::report::wording::BENCH_PAIRING));
    }
    out.push_str("<ul>\n");
    for r in &t.board.rows {
        let (Some((_, [lo, hi])), Some([slo, shi])) = (r.versus_ie_id3, r.versus_ie_id3_simultaneous) else { continue };
        let _ = writeln!(
            out,
            "<li><code>{}</code> {} (simultaneous 95% interval [{slo:+.3}, {shi:+.3}]; unadjusted paired [{lo:+.3}, {hi:+.3}]).</li>",
            esc(&r.learner),
            site_verdict([slo, shi])
        );
    }
    out.push_str("</ul>\n");
    out
}

/// The words of a verdict on a simultaneous interval of (learner − IE-ID3).
fn site_verdict([lo, hi]: [f64; 2]) -> &'static str {
    if lo > 0.0 {
        "beats IE-ID3"
    } else if hi < 0.0 {
        "is behind IE-ID3"
    } else {
        "is not distinguishable from IE-ID3"
    }
}

fn improvement(t: &TaskRuns) -> String {
    let names: Vec<&str> = t.board.rows.iter().map(|r| r.learner.as_str()).collect();
    let mut header = vec!["P(row beats column)"];
    header.extend(&names);
    let rows: Vec<Vec<String>> = t
        .board
        .rows
        .iter()
        .map(|r| {
            let mut cells = vec![cell(&r.learner)];
            for other in &names {
                cells.push(match r.aggregates.probability_of_improvement.get(*other) {
                    Some(e) => num_cell(&format!("{:.2} [{:.2}, {:.2}]", e.value, e.ci95[0], e.ci95[1]), Some(e.value)),
                    None => num_cell("—", None),
                });
            }
            cells
        })
        .collect();
    table("Probability that the row's learner scores higher on a random epoch (ties half), 95% bootstrap interval", &header, &rows)
}

#[cfg(test)]
mod tests {
    use super::site_verdict;

    #[test]
    fn a_site_verdict_follows_the_simultaneous_interval() {
        assert_eq!(site_verdict([0.003, 0.049]), "beats IE-ID3");
        assert_eq!(site_verdict([-0.014, 0.031]), "is not distinguishable from IE-ID3");
        assert_eq!(site_verdict([0.0, 0.031]), "is not distinguishable from IE-ID3");
        assert_eq!(site_verdict([-0.3, -0.2]), "is behind IE-ID3");
    }
}
