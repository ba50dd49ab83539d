//! `REPORT.md`: the paper's numbers beside ours, with the figures. A pure function of the
//! summary, so it can be regenerated from a run folder without re-simulating.

use crate::experiment::{ClassificationComparison, LearnerSummary, SimSummary, RANDOM_BOXES_LABEL};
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
    let _ = writeln!(md, "# Section 3.4 simulation study: IE-ID3 vs open loop vs random\n");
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
    if let Some(r) = rnd {
        let _ = writeln!(md, "{}", row("random mean hit rate", "(fig. 13)", format!("{:.3}", r.mean_hit_rate)));
    }
    let _ = writeln!(md, "\nCumulative successes (figure 13), mean over epochs:\n");
    let _ = writeln!(md, "| interaction | IE-ID3 | open loop | random | IE-ID3 > open loop > random |\n|---|---|---|---|---|");
    for i in cumulative_rows(s.interactions) {
        let c = |l: Option<&LearnerSummary>| l.map_or(f64::NAN, |l| at(&l.cumulative_successes, i - 1));
        let (a, b, r) = (c(ie), c(ol), c(rnd));
        let _ = writeln!(md, "| {i} | {a:.1} | {b:.1} | {r:.1} | {} |", if a > b && b > r { "yes" } else { "**no**" });
    }
    md.push('\n');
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
fn test_window(s: &SimSummary) -> usize {
    s.greedy_successes.as_ref().or(s.classification.as_ref()).map_or(PAPER_CLASSIFICATION.window, |c| c.window)
}

fn verdict_cell(c: &ClassificationComparison) -> &'static str {
    if c.ci99[0] > 0.0 {
        "yes"
    } else if c.ci99[1] < 0.0 {
        "no (open loop ahead)"
    } else {
        "not significant"
    }
}

/// One row of the test's table: means, their rates per interaction, the interval.
fn comparison_row(name: &str, c: &ClassificationComparison) -> String {
    let w = c.window.max(1) as f64;
    format!(
        "| {name} | {} | {:.2} ({:.3}) | {:.2} ({:.3}) | [{:.2}, {:.2}] | {} |\n",
        c.window,
        c.mean_ie_id3,
        c.mean_ie_id3 / w,
        c.mean_open_loop,
        c.mean_open_loop / w,
        c.ci99[0],
        c.ci99[1],
        verdict_cell(c)
    )
}

fn write_classification(md: &mut String, s: &SimSummary) {
    let window = test_window(s);
    let p = PAPER_CLASSIFICATION;
    let _ = writeln!(md, "## Classification (figure 16 and the {window}-interaction test)\n");
    let _ = writeln!(
        md,
        "Counts in the first `window` interactions, mean per epoch (in brackets per interaction); 99% Student-t interval of IE-ID3 − open loop. The paper's row is the one it calls \"correct classifications\" over 250 interactions; its counts match our **successful greedy grasps** (IE-ID3's greedy probe, open loop's test action), so it stands beside that row. Our correct classifications (the tree's prediction, success iff x/n > 0.5, matches the outcome) also score correctly predicted failures and are higher; they are shown for figure 16, not as the paper's number.\n"
    );
    let _ = writeln!(md, "| | window | IE-ID3 | open loop | 99% CI of the difference | IE-ID3 ahead |\n|---|---|---|---|---|---|");
    let paper = on_the_papers_objects(s);
    if paper {
        md.push_str(&comparison_row("paper (its \"correct classifications\")", &p));
    }
    if let Some(g) = &s.greedy_successes {
        md.push_str(&comparison_row("ours, successful greedy grasps", g));
    }
    if let Some(c) = &s.classification {
        md.push_str(&comparison_row("ours, correct classifications, performance cases", c));
    }
    if let Some(c) = &s.classification_independent {
        md.push_str(&comparison_row("ours, correct classifications, independent uniform cases", c));
    }
    md.push('\n');
    match &s.greedy_successes {
        Some(g) if paper => md.push_str(&greedy_against_paper(g)),
        _ if !paper => md.push_str(OTHER_OBJECTS),
        _ => {}
    }
}

/// How close our greedy successes come to the paper's counts, in words.
fn greedy_against_paper(g: &ClassificationComparison) -> String {
    let p = PAPER_CLASSIFICATION;
    let off = |ours: f64, paper: f64| format!("{ours:.2} against the paper's {paper:.2} ({:+.1}%)", 100.0 * (ours / paper - 1.0));
    let (ours_gap, paper_gap) = (g.mean_ie_id3 - g.mean_open_loop, p.mean_ie_id3 - p.mean_open_loop);
    let inside = (p.ci99[0]..=p.ci99[1]).contains(&ours_gap);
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
        "Successful greedy grasps: IE-ID3 {}, open loop {}; the difference {ours_gap:.2} against the paper's {paper_gap:.2}, {} the paper's 99% interval, and our own interval {} zero.\n\n",
        off(g.mean_ie_id3, p.mean_ie_id3),
        off(g.mean_open_loop, p.mean_open_loop),
        if inside { "inside" } else { "outside" },
        if g.ci99[0] > 0.0 || g.ci99[1] < 0.0 { "excludes" } else { "includes" }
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
    if is_physics(s) {
        let _ = writeln!(md, "* **Oracle.** Each attempt is a rapier grasp trial, `{}`: the gripper approaches along (θ, φ) in the object's frame, closes, lifts, and the grasp succeeds when the object is still held after the lift and the force check. The kinematic closing-extent rule plays no part here (its agreement with physics is measured by `graspbench crosscheck`).", s.oracle_reading);
        let _ = writeln!(md, "* **Objects.** As named in the oracle above. An object is replaced after 10 interactions or 5 consecutive successes of the counted attempts (open loop: its test actions).");
    } else {
        let _ = writeln!(md, "* **Oracle.** The kinematic model (this run: reading `{}`). The gripper approaches along (θ, φ); the grasp succeeds when the object's extent along the finger-closing axis is below the 70 mm span. Default reading `rz-rx-w`: the fingers start closing along w with the approach straight down, and R = Rz(θ)·Rx(φ), so the closing axis is (cos θ, sin θ, 0) and φ and h are irrelevant attributes. Readings `rz-rx-l` (fingers initially along l) and `rx-rz-w` (extrinsic order) are available with `--reading`.", s.oracle_reading);
        let _ = writeln!(md, "* **Objects.** h uniform in 35–90 mm; exactly one of w, l (each with probability ½) uniform in 35–65 mm, the other in 70–90 mm. An object is replaced after 10 interactions or 5 consecutive successes of the counted attempts (open loop: its test actions).");
    }
    md.push_str(INTERPRETATION);
}

const INTERPRETATION: &str = "* **Open loop.** Each interaction is one cycle: a uniformly random exploration action that is learned from, a rebuild, then a test action drawn in the feasible leaf with the highest raw success rate, not learned from. Its hit rate is the mean of the two; its cumulative successes add that mean, so all three curves count successes per interaction.
* **Trees.** ID3 with real-valued binary splits at midpoints, rebuilt from all exemplars after each trial and pruned with C4.5's pessimistic bound at CF = 0.025; IE-ID3 picks the feasible leaf with the highest Wilson upper bound at α = 0.125 (the paper's equation (2) is a misprinted Wilson interval; we use the true one) and draws the action uniformly inside it.
* **Classification.** At every interaction each tree learner's greedy raw-probability choice on the current object is tried without being learned from (for open loop this is its own test action); a case is correct when the tree's prediction (success iff the leaf's x/n > 0.5) matches the outcome, and a greedy success when the grasp succeeds. The independent stream scores, at every interaction, one uniformly random (object, action) case the same way. IE-ID3 is not expected to lead there, because its data avoid the failure regions.
";

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    fn learner(rate: f64, n: usize) -> LearnerSummary {
        LearnerSummary {
            mean_hit_rate: rate,
            hit_rate: vec![rate; n],
            cumulative_successes: (1..=n).map(|i| rate * i as f64).collect(),
            streams: BTreeMap::new(),
            classification_rate: vec![0.8; n],
            classification_rate_independent: vec![0.7; n],
            classification_correct: vec![200],
            classification_correct_independent: vec![180],
            greedy_successes: vec![170],
        }
    }

    fn comparison(ie: f64, ol: f64, ci99: [f64; 2], window: usize) -> ClassificationComparison {
        ClassificationComparison { mean_ie_id3: ie, mean_open_loop: ol, ci99, window }
    }

    /// A kinematic run of 300 interactions with a 250-interaction test.
    fn summary() -> SimSummary {
        let n = 300;
        let learners = [("ie_id3", 0.7), ("open_loop", 0.4), ("random", 0.18)].map(|(k, r)| (k.to_string(), learner(r, n)));
        SimSummary {
            learners: learners.into_iter().collect(),
            classification: Some(comparison(215.6, 188.7, [23.0, 30.8], 250)),
            classification_independent: Some(comparison(209.9, 220.6, [-13.0, -8.4], 250)),
            greedy_successes: Some(comparison(172.0, 150.0, [18.0, 26.0], 250)),
            oracle_reading: "rz-rx-w".into(),
            random_action_success_rate: BTreeMap::from([("rz-rx-w".to_string(), 0.18)]),
            epochs: 200,
            interactions: n,
            seed: 1,
            wall_s: 1.0,
            attempts_per_s: 1.0,
            merged_shards: 0,
        }
    }

    fn row<'a>(md: &'a str, start: &str) -> &'a str {
        md.lines().find(|l| l.starts_with(start)).unwrap_or_else(|| panic!("no row {start:?} in\n{md}"))
    }

    #[test]
    fn a_short_run_gets_a_cumulative_table_of_its_own_length() {
        let mut s = summary();
        s.interactions = 30;
        s.learners = s.learners.into_iter().map(|(k, l)| (k, learner(l.mean_hit_rate, 30))).collect();
        let md = sim_report(&s, &[]);
        let rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| ") && l.contains(" | yes |") && !l.contains("window")).collect();
        let firsts: Vec<&str> = rows.iter().filter_map(|r| r.split(" | ").next()).filter(|c| c[2..].parse::<usize>().is_ok()).collect();
        assert_eq!(firsts, ["| 5", "| 10", "| 15", "| 20", "| 25", "| 30"], "{md}");
        assert_eq!(cumulative_rows(300), [50, 100, 150, 200, 250, 300]);
        assert_eq!(cumulative_rows(120), [50, 100, 120]);
        assert_eq!(cumulative_rows(3), [1, 2, 3]);
    }

    #[test]
    fn a_run_on_meshes_is_not_set_beside_the_papers_box_numbers() {
        let mut s = summary();
        s.oracle_reading = "physics (Arm mount, Truth perception, 3 meshes of objects/)".into();
        let md = sim_report(&s, &[]);
        assert!(!md.contains("| paper"), "{md}");
        assert!(!md.contains("almost twice") && !md.contains("175.12"), "{md}");
        assert!(md.contains("other objects than the paper's random boxes"), "{md}");
        assert!(row(&md, "| ours, successful greedy grasps").contains("172.00"));
        // Random boxes in physics keep the paper's column.
        s.oracle_reading = format!("physics (Arm mount, Truth perception, {RANDOM_BOXES_LABEL})");
        assert!(sim_report(&s, &[]).contains("| paper"));
    }

    #[test]
    fn the_papers_counts_stand_beside_the_greedy_successes() {
        let md = sim_report(&summary(), &[]);
        assert!(md.contains("## Classification (figure 16 and the 250-interaction test)"));
        assert!(row(&md, "| paper").contains("| 250 | 175.12 (0.700) | 151.12 (0.604) | [18.35, 29.47] | yes |"));
        assert!(row(&md, "| ours, successful greedy grasps").contains("| 250 | 172.00 (0.688) | 150.00 (0.600) | [18.00, 26.00] | yes |"));
        assert!(row(&md, "| ours, correct classifications, performance cases").contains("215.60"));
        // The sentence follows the numbers: 172/175.12 − 1 = −1.8%, 150/151.121 − 1 = −0.7%.
        assert!(
            md.contains("IE-ID3 172.00 against the paper's 175.12 (-1.8%), open loop 150.00 against the paper's 151.12 (-0.7%)"),
            "{md}"
        );
        assert!(
            md.contains(
                "the difference 22.00 against the paper's 24.00, inside the paper's 99% interval, and our own interval excludes zero"
            ),
            "{md}"
        );
        let mut s = summary();
        s.greedy_successes = Some(comparison(200.0, 140.0, [-1.0, 120.0], 250));
        let md = sim_report(&s, &[]);
        assert!(
            md.contains(
                "the difference 60.00 against the paper's 24.00, outside the paper's 99% interval, and our own interval includes zero"
            ),
            "{md}"
        );
        assert!(row(&md, "| ours, successful greedy grasps").ends_with("| not significant |"));
    }

    #[test]
    fn a_merged_run_says_its_wall_time_is_summed_over_its_shards() {
        let one = sim_report(&summary(), &[]);
        assert!(one.contains("Simulated in 1.00 s wall (1 attempts/s,"), "{one}");
        let mut s = summary();
        (s.merged_shards, s.wall_s, s.attempts_per_s) = (4, 2053.0, 263.0);
        let merged = sim_report(&s, &[]);
        assert!(merged.contains("Simulated in 2053.00 s wall summed over 4 shards (263 attempts/s of that sum,"), "{merged}");
    }

    #[test]
    fn the_window_is_the_runs_own() {
        let mut s = summary();
        for c in [&mut s.classification, &mut s.classification_independent, &mut s.greedy_successes].into_iter().flatten() {
            c.window = 150;
        }
        let md = sim_report(&s, &[]);
        assert!(md.contains("## Classification (figure 16 and the 150-interaction test)"), "{md}");
        assert!(!md.contains("250-interaction"));
        assert!(row(&md, "| ours, successful greedy grasps").starts_with("| ours, successful greedy grasps | 150 |"));
        // Different windows are compared per interaction: 172/150 = 1.147 against 0.700.
        assert!(
            md.contains("This run counts 150 interactions, the paper 250: per interaction, IE-ID3 1.15 against the paper's 0.70"),
            "{md}"
        );
    }

    #[test]
    fn the_reading_section_describes_the_runs_oracle() {
        let md = sim_report(&summary(), &[]);
        assert!(md.contains("The kinematic model (this run: reading `rz-rx-w`)"));
        assert!(!md.contains("rapier grasp trial"));
        let mut s = summary();
        s.oracle_reading = "physics (Arm mount, Truth perception, random boxes of section 3.4)".into();
        s.random_action_success_rate.clear();
        let md = sim_report(&s, &[]);
        assert!(
            md.contains("Each attempt is a rapier grasp trial, `physics (Arm mount, Truth perception, random boxes of section 3.4)`"),
            "{md}"
        );
        assert!(!md.contains("kinematic model") && !md.contains("below the 70 mm span"), "{md}");
    }
}
