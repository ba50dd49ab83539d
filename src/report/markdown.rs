//! `REPORT.md`: the paper's numbers beside ours, with the figures. A pure function of the
//! summary, so it can be regenerated from a run folder without re-simulating.

use super::plot::model::{label, IE_ID3, OPEN_LOOP, RANDOM};
use crate::experiment::{mean_ci95, ClassificationComparison, LearnerSummary, SimSummary, RANDOM_BOXES_LABEL};
use std::fmt::Write as _;

/// What the paper reports for its section 3.4 "250 interactions" test: the means it calls
/// correct classifications, and the 99% Student-t interval of their difference. The counts
/// match our successful greedy grasps ([`SimSummary::greedy_successes`]), not our
/// correct classifications, so the report puts them beside the former.
pub const PAPER_CLASSIFICATION: ClassificationComparison =
    ClassificationComparison { mean_ie_id3: 175.12, mean_open_loop: 151.121, ci99: [18.35, 29.4657], window: 250 };

fn at(curve: &[f64], i: usize) -> f64 {
    curve.get(i).copied().unwrap_or(f64::NAN)
}

fn ratio(a: f64, b: f64) -> String {
    if b > 0.0 {
        format!("{:.2}×", a / b)
    } else {
        "n/a".into()
    }
}

/// The report of a simulation run. `figures` are the file names written beside it.
pub fn sim_report(summary: &SimSummary, figures: &[String]) -> String {
    let mut md = String::new();
    let get = |k: &str| summary.learners.get(k);
    let _ = writeln!(
        md,
        "# Section 3.4 simulation study: {}\n",
        learner_order(summary).iter().map(|k| label(k)).collect::<Vec<_>>().join(" vs ")
    );
    let timing = if summary.merged_shards > 0 {
        format!(
            "Simulated in {:.2} s wall summed over {} shards ({:.0} attempts/s of that sum, all roles, probes and independent cases)",
            summary.wall_s, summary.merged_shards, summary.attempts_per_s
        )
    } else {
        format!(
            "Simulated in {:.2} s wall ({:.0} attempts/s, all roles, probes and independent cases)",
            summary.wall_s, summary.attempts_per_s
        )
    };
    let _ = writeln!(
        md,
        "{} epochs × {} interactions per learner, seed {}, oracle reading `{}`. {timing}.\n",
        summary.epochs, summary.interactions, summary.seed, summary.oracle_reading
    );
    write_performance(&mut md, summary, get("ie_id3"), get("open_loop"), get("random"));
    write_classification(&mut md, summary);
    write_per_learner_test(&mut md, summary);
    write_random_rates(&mut md, summary);
    let _ = writeln!(md, "## Figures\n");
    for f in figures.iter().filter(|f| f.ends_with(".svg")) {
        let _ = writeln!(md, "![{f}]({f})\n");
    }
    write_interpretation(&mut md, summary);
    md
}

fn write_performance(
    md: &mut String,
    s: &SimSummary,
    ie: Option<&LearnerSummary>,
    ol: Option<&LearnerSummary>,
    rnd: Option<&LearnerSummary>,
) {
    let _ = writeln!(md, "## Performance (figures 12–14)\n");
    let paper = on_the_papers_objects(s);
    if !paper {
        let _ = writeln!(md, "{OTHER_OBJECTS}");
    }
    // The row's cells: the paper's value only where the run grasped the paper's objects.
    let row = |what: &str, theirs: &str, ours: String| {
        if paper {
            format!("| {what} | {theirs} | {ours} |")
        } else {
            format!("| {what} | {ours} |")
        }
    };
    let _ = writeln!(md, "{}", if paper { "| | paper | ours |\n|---|---|---|" } else { "| | ours |\n|---|---|" });
    if let (Some(ie), Some(ol)) = (ie, ol) {
        let what = format!("IE-ID3 mean hit rate over {} interactions ÷ open loop's (combined)", s.interactions);
        let ours = format!("{:.3} ÷ {:.3} = {}", ie.mean_hit_rate, ol.mean_hit_rate, ratio(ie.mean_hit_rate, ol.mean_hit_rate));
        let _ = writeln!(md, "{}", row(&what, "\"almost twice\" (fig. 12)", ours));
        if let (Some(explore), Some(test)) = (ol.streams.get("explore"), ol.streams.get("test")) {
            let mean = |v: &Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
            let ours = format!("{:.3} / {:.3}", mean(explore), mean(test));
            let _ = writeln!(md, "{}", row("open loop exploration / exploitation mean hit rate", "low / high (fig. 14)", ours));
        }
    }
    for key in learner_order(s) {
        let theirs = match key {
            RANDOM => "(fig. 13)",
            IE_ID3 | OPEN_LOOP => "(figs. 12–13)",
            _ => "not in the paper",
        };
        let _ = writeln!(md, "{}", row(&format!("{} mean hit rate", label(key)), theirs, format!("{:.3}", s.learners[key].mean_hit_rate)));
    }
    write_cumulative(md, s, [ie, ol, rnd]);
}

/// Figure 13's table: every learner's mean cumulative successes, and the paper's ordering
/// (IE-ID3 > open loop > random) tested only when all three of its learners ran.
fn write_cumulative(md: &mut String, s: &SimSummary, paper_learners: [Option<&LearnerSummary>; 3]) {
    let keys = learner_order(s);
    let ordering = match paper_learners {
        [Some(ie), Some(ol), Some(rnd)] => Some((ie, ol, rnd)),
        _ => None,
    };
    let _ = writeln!(md, "\nCumulative successes (figure 13), mean over epochs:\n");
    let mut header = String::from("| interaction |");
    for k in &keys {
        let _ = write!(header, " {} |", label(k));
    }
    let columns = keys.len() + 1 + usize::from(ordering.is_some());
    if ordering.is_some() {
        header.push_str(" IE-ID3 > open loop > random |");
    }
    let _ = writeln!(md, "{header}\n|{}", "---|".repeat(columns));
    for i in cumulative_rows(s.interactions) {
        let mut line = format!("| {i} |");
        for k in &keys {
            let _ = write!(line, " {:.1} |", at(&s.learners[*k].cumulative_successes, i - 1));
        }
        if let Some((ie, ol, rnd)) = ordering {
            let (a, b, r) =
                (at(&ie.cumulative_successes, i - 1), at(&ol.cumulative_successes, i - 1), at(&rnd.cumulative_successes, i - 1));
            let _ = write!(line, " {} |", if a > b && b > r { "yes" } else { "**no**" });
        }
        let _ = writeln!(md, "{line}");
    }
    md.push('\n');
}

/// The learners of a run in the report's order: the paper's three (IE-ID3, open loop,
/// random) first where they ran, then every other learner by key.
pub(crate) fn learner_order(s: &SimSummary) -> Vec<&str> {
    let paper = [IE_ID3, OPEN_LOOP, RANDOM];
    let mut keys: Vec<&str> = paper.into_iter().filter(|k| s.learners.contains_key(*k)).collect();
    keys.extend(s.learners.keys().map(String::as_str).filter(|k| !paper.contains(k)));
    keys
}

/// Every learner's own greedy grasps and classifications over the test window, mean per
/// epoch with a 95% Student-t interval: the paper compares only IE-ID3 and open loop, but
/// every learner makes the greedy probe, so every learner is in this table.
fn write_per_learner_test(md: &mut String, s: &SimSummary) {
    let window = test_window(s);
    let _ = writeln!(md, "Every learner in the first {window} interactions, mean per epoch with its 95% interval:\n");
    let _ = writeln!(md, "| learner | successful greedy grasps | correct classifications, performance cases | correct classifications, independent cases |\n|---|---|---|---|");
    let cell = |counts: &[u32]| count_cell(counts, window);
    for key in learner_order(s) {
        let l = &s.learners[key];
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            label(key),
            cell(&l.greedy_successes),
            cell(&l.classification_correct),
            cell(&l.classification_correct_independent)
        );
    }
    md.push('\n');
}

/// Per-epoch counts out of `window` as a table cell: their mean with its 95% interval, clipped
/// to [0, window] where a count lies; one epoch's count alone; "not measured" without any.
fn count_cell(counts: &[u32], window: usize) -> String {
    let x: Vec<f64> = counts.iter().map(|&c| f64::from(c)).collect();
    match x.len() {
        0 => "not measured".into(),
        1 => format!("{:.2} (1 epoch)", x[0]),
        n => {
            let [lo, hi] = mean_ci95(&x).map(|v| v.clamp(0.0, window as f64));
            format!("{:.2} [{lo:.2}, {hi:.2}]", x.iter().sum::<f64>() / n as f64)
        }
    }
}

/// The interactions the cumulative table shows: every 50th, as figure 13's grid, and the last
/// one; a run shorter than 50 interactions gets at most six rows of a round step instead of
/// an empty table.
fn cumulative_rows(interactions: usize) -> Vec<usize> {
    let step = if interactions >= 50 { 50 } else { [1, 2, 5, 10, 25].into_iter().find(|s| interactions.div_ceil(*s) <= 6).unwrap_or(25) };
    let mut rows: Vec<usize> = (step..=interactions).step_by(step).collect();
    if interactions > 0 && rows.last() != Some(&interactions) {
        rows.push(interactions);
    }
    rows
}

/// Whether the run grasped the paper's objects (the random boxes of section 3.4, on the
/// kinematic model or in physics): only then do the paper's numbers stand beside ours.
pub fn on_the_papers_objects(s: &SimSummary) -> bool {
    !is_physics(s) || s.oracle_reading.contains(RANDOM_BOXES_LABEL)
}

/// Why a run on other objects shows no paper column.
const OTHER_OBJECTS: &str = "This run grasped other objects than the paper's random boxes (see the oracle below), so the paper's section 3.4 numbers, measured on those boxes, are not set beside it.\n";

/// The window of the run's 250-interaction test (the paper's 250 when the summary has none).
/// A run shorter than its window counts every interaction it has.
fn test_window(s: &SimSummary) -> usize {
    let window = s.greedy_successes.as_ref().or(s.classification.as_ref()).map_or(PAPER_CLASSIFICATION.window, |c| c.window);
    if s.interactions > 0 {
        window.min(s.interactions)
    } else {
        window
    }
}

/// Whether IE-ID3 is ahead, by `interval` (the paired one where the run has it).
fn verdict_cell(interval: [f64; 2]) -> &'static str {
    if interval[0] > 0.0 {
        "yes"
    } else if interval[1] < 0.0 {
        "no (open loop ahead)"
    } else {
        "not significant"
    }
}

/// The paired 99% Student-t interval of IE-ID3 − open loop over per-epoch counts: epoch i of
/// both learners draws its objects from the same seeds, so the per-epoch differences are the
/// samples. `None` where the two learners ran different numbers of epochs, or fewer than two.
fn paired_ci99(ie_id3: &[u32], open_loop: &[u32]) -> Option<[f64; 2]> {
    if ie_id3.len() != open_loop.len() {
        return None;
    }
    let diffs: Vec<f64> = ie_id3.iter().zip(open_loop).map(|(&a, &b)| f64::from(a) - f64::from(b)).collect();
    crate::stats::simultaneous_interval(&diffs, 1, 0.01)
}

/// One row of the test's table: means, their rates per interaction, the pooled interval (the
/// paper's method), the paired one (`None` for the paper's row: it gives none), the verdict.
fn comparison_row(name: &str, c: &ClassificationComparison, paired: Option<[f64; 2]>) -> String {
    let w = c.window.max(1) as f64;
    let paired_cell = paired.map_or("—".to_string(), |[lo, hi]| format!("[{lo:.2}, {hi:.2}]"));
    format!(
        "| {name} | {} | {:.2} ({:.3}) | {:.2} ({:.3}) | [{:.2}, {:.2}] | {paired_cell} | {} |\n",
        c.window,
        c.mean_ie_id3,
        c.mean_ie_id3 / w,
        c.mean_open_loop,
        c.mean_open_loop / w,
        c.ci99[0],
        c.ci99[1],
        verdict_cell(paired.unwrap_or(c.ci99))
    )
}

/// The per-epoch counts of IE-ID3 and open loop that `pick` takes from their summaries.
fn per_epoch(s: &SimSummary, pick: fn(&LearnerSummary) -> &Vec<u32>) -> Option<(&[u32], &[u32])> {
    Some((pick(s.learners.get(IE_ID3)?).as_slice(), pick(s.learners.get(OPEN_LOOP)?).as_slice()))
}

fn write_classification(md: &mut String, s: &SimSummary) {
    let window = test_window(s);
    let p = PAPER_CLASSIFICATION;
    let _ = writeln!(md, "## Classification (figure 16 and the {window}-interaction test)\n");
    if s.greedy_successes.is_none() && s.classification.is_none() && s.classification_independent.is_none() {
        let missing: Vec<&str> = [IE_ID3, OPEN_LOOP].into_iter().filter(|k| !s.learners.contains_key(*k)).map(label).collect();
        let _ = writeln!(
            md,
            "The paper's test compares IE-ID3 with open loop; {} did not run here, so there is no such comparison (the paper's counts, in its first {} interactions: IE-ID3 {:.2}, open loop {:.2}).\n",
            missing.join(" and "),
            p.window,
            p.mean_ie_id3,
            p.mean_open_loop
        );
        return;
    }
    let _ = writeln!(
        md,
        "Counts in the first `window` interactions, mean per epoch (in brackets per interaction); 99% Student-t intervals of IE-ID3 − open loop: pooled over the two samples of epochs, as the paper computes it, and paired over epoch i of both learners (which draw their objects from the same seeds), on which the verdict rests. The paper's row is the one it calls \"correct classifications\" over 250 interactions; its counts match our **successful greedy grasps** (IE-ID3's greedy probe, open loop's test action), so it stands beside that row. Our correct classifications (the tree's prediction, success iff x/n > 0.5, matches the outcome) also score correctly predicted failures and are higher; they are shown for figure 16, not as the paper's number.\n"
    );
    let _ = writeln!(
        md,
        "| | window | IE-ID3 | open loop | 99% CI of the difference, pooled | paired | IE-ID3 ahead |\n|---|---|---|---|---|---|---|"
    );
    let paper = on_the_papers_objects(s);
    if paper {
        md.push_str(&comparison_row("paper (its \"correct classifications\")", &p, None));
    }
    let paired = |pick: fn(&LearnerSummary) -> &Vec<u32>| per_epoch(s, pick).and_then(|(a, b)| paired_ci99(a, b));
    if let Some(g) = &s.greedy_successes {
        md.push_str(&comparison_row("ours, successful greedy grasps", g, paired(|l| &l.greedy_successes)));
    }
    if let Some(c) = &s.classification {
        md.push_str(&comparison_row("ours, correct classifications, performance cases", c, paired(|l| &l.classification_correct)));
    }
    if let Some(c) = &s.classification_independent {
        let row = comparison_row(
            "ours, correct classifications, independent uniform cases",
            c,
            paired(|l| &l.classification_correct_independent),
        );
        md.push_str(&row);
    }
    md.push('\n');
    match &s.greedy_successes {
        Some(g) if paper => md.push_str(&greedy_against_paper(g, paired(|l| &l.greedy_successes))),
        _ if !paper => md.push_str(OTHER_OBJECTS),
        _ => {}
    }
}

/// How close our greedy successes come to the paper's counts, in words; our verdict rests
/// on the `paired` interval where the run has one.
fn greedy_against_paper(g: &ClassificationComparison, paired: Option<[f64; 2]>) -> String {
    let p = PAPER_CLASSIFICATION;
    let off = |ours: f64, paper: f64| format!("{ours:.2} against the paper's {paper:.2} ({:+.1}%)", 100.0 * (ours / paper - 1.0));
    let (ours_gap, paper_gap) = (g.mean_ie_id3 - g.mean_open_loop, p.mean_ie_id3 - p.mean_open_loop);
    let inside = (p.ci99[0]..=p.ci99[1]).contains(&ours_gap);
    let ours = paired.unwrap_or(g.ci99);
    if g.window != p.window {
        let (w, pw) = (g.window as f64, p.window as f64);
        return format!(
            "This run counts {} interactions, the paper {}: per interaction, IE-ID3 {} and open loop {}.\n\n",
            g.window,
            p.window,
            off(g.mean_ie_id3 / w, p.mean_ie_id3 / pw),
            off(g.mean_open_loop / w, p.mean_open_loop / pw)
        );
    }
    format!(
        "Successful greedy grasps: IE-ID3 {}, open loop {}; the difference {ours_gap:.2} against the paper's {paper_gap:.2}, {} the paper's 99% interval, and our own ({}) interval {} zero.\n\n",
        off(g.mean_ie_id3, p.mean_ie_id3),
        off(g.mean_open_loop, p.mean_open_loop),
        if inside { "inside" } else { "outside" },
        if paired.is_some() { "paired" } else { "pooled" },
        if ours[0] > 0.0 || ours[1] < 0.0 { "excludes" } else { "includes" }
    ) + GREEDY_DIFFERENCES
}

/// Why our greedy counts need not equal the paper's, whatever the run.
const GREEDY_DIFFERENCES: &str = "Where they differ, the paper leaves open what moves these counts: the reading of its rotations (the task's difficulty, see below), how an object's attempts are retired and replaced, how a greedy action is drawn inside its leaf and how ties between leaves are broken; and its counts, like ours, are the means of one sample of epochs.\n\n";

fn write_random_rates(md: &mut String, s: &SimSummary) {
    if s.random_action_success_rate.is_empty() {
        return;
    }
    let _ = writeln!(md, "## How hard is the task?\n\nSuccess rate of a uniformly random action on a random object, under each reading of the paper's rotations:\n");
    let _ = writeln!(md, "| reading | random-action success rate |\n|---|---|");
    for (k, v) in &s.random_action_success_rate {
        let mark = if *k == s.oracle_reading { " (used here)" } else { "" };
        let _ = writeln!(md, "| `{k}`{mark} | {v:.3} |");
    }
    md.push('\n');
}

/// Whether the run was graded by the rapier trial (its `oracle_reading` names the physics
/// oracle) rather than the kinematic model.
fn is_physics(s: &SimSummary) -> bool {
    s.oracle_reading.starts_with("physics")
}

/// "How the paper was read", describing the oracle and objects this run used.
fn write_interpretation(md: &mut String, s: &SimSummary) {
    let _ = writeln!(md, "## How the paper was read\n");
    let open_loop = s.learners.contains_key(OPEN_LOOP);
    let retirement = format!(
        "An object is replaced after 10 interactions or 5 consecutive successes of the counted attempts{}.",
        if open_loop { " (open loop: its test actions)" } else { "" }
    );
    if is_physics(s) {
        let _ = writeln!(md, "* **Oracle.** Each attempt is a rapier grasp trial, `{}`: the gripper approaches along (θ, φ) in the object's frame, closes, lifts, and the grasp succeeds when the object is still held after the lift and the force check. The kinematic closing-extent rule plays no part here (its agreement with physics is measured by `graspbench crosscheck`).", s.oracle_reading);
        let _ = writeln!(md, "* **Objects.** As named in the oracle above. {retirement}");
    } else {
        let _ = writeln!(md, "* **Oracle.** The kinematic model (this run: reading `{}`). The gripper approaches along (θ, φ); the grasp succeeds when the object's extent along the finger-closing axis is below the 70 mm span. Default reading `rz-rx-w`: the fingers start closing along w with the approach straight down, and R = Rz(θ)·Rx(φ), so the closing axis is (cos θ, sin θ, 0) and φ and h are irrelevant attributes. Readings `rz-rx-l` (fingers initially along l) and `rx-rz-w` (extrinsic order) are available with `--reading`.", s.oracle_reading);
        let _ = writeln!(md, "* **Objects.** h uniform in 35–90 mm; exactly one of w, l (each with probability ½) uniform in 35–65 mm, the other in 70–90 mm. {retirement}");
    }
    if open_loop {
        md.push_str(OPEN_LOOP_READING);
    }
    if s.learners.keys().any(|k| k.starts_with(IE_ID3) || k == OPEN_LOOP) {
        md.push_str(TREES_READING);
    }
    let others: Vec<String> =
        learner_order(s).into_iter().filter(|k| ![IE_ID3, OPEN_LOOP, RANDOM].contains(k)).map(|k| format!("`{k}`")).collect();
    if !others.is_empty() {
        let _ = writeln!(
            md,
            "* **Other learners.** {}: not in the paper; `graspbench bench --list` describes each built-in one.",
            others.join(", ")
        );
    }
    md.push_str(CLASSIFICATION_READING);
    if s.learners.contains_key(IE_ID3) {
        md.push_str(" IE-ID3 is not expected to lead there, because its data avoid the failure regions.");
    }
    md.push('\n');
}

const OPEN_LOOP_READING: &str = "* **Open loop.** Each interaction is one cycle: a uniformly random exploration action that is learned from, a rebuild, then a test action drawn in the feasible leaf with the highest raw success rate, not learned from. Its hit rate is the mean of the two; its cumulative successes add that mean, so every curve counts successes per interaction.\n";

const TREES_READING: &str = "* **Trees.** ID3 with real-valued binary splits at midpoints, rebuilt from all exemplars after each trial and pruned with C4.5's pessimistic bound at CF = 0.025; IE-ID3 picks the feasible leaf with the highest Wilson upper bound at α = 0.125 (the paper's equation (2) is a misprinted Wilson interval; we use the true one) and draws the action uniformly inside it.\n";

const CLASSIFICATION_READING: &str = "* **Classification.** At every interaction each learner's greedy choice on the current object (its exploit action; for open loop its own test action) is tried without being learned from; a case is correct when the learner's prediction (success iff p > 0.5; for a tree the leaf's x/n) matches the outcome, and a greedy success when the grasp succeeds. The independent stream scores, at every interaction, one uniformly random (object, action) case the same way.";

#[cfg(test)]
#[path = "markdown_tests.rs"]
mod tests;
