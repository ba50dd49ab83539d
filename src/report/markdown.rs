//! `REPORT.md`: the paper's numbers beside ours, with the figures. A pure function of the
//! summary, so it can be regenerated from a run folder without re-simulating.

use crate::experiment::{ClassificationComparison, LearnerSummary, SimSummary};
use std::fmt::Write as _;

/// What the paper reports for the section 3.4 classification test (250 interactions).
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
    let _ = writeln!(
        md,
        "{} epochs × {} interactions per learner, seed {}, oracle reading `{}`. Simulated in {:.2} s wall ({:.0} attempts/s, all roles, probes and independent cases).\n",
        summary.epochs, summary.interactions, summary.seed, summary.oracle_reading, summary.wall_s, summary.attempts_per_s
    );
    write_performance(&mut md, summary, get("ie_id3"), get("open_loop"), get("random"));
    write_classification(&mut md, summary);
    write_random_rates(&mut md, summary);
    let _ = writeln!(md, "## Figures\n");
    for f in figures.iter().filter(|f| f.ends_with(".svg")) {
        let _ = writeln!(md, "![{f}]({f})\n");
    }
    md.push_str(INTERPRETATION);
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
    let _ = writeln!(md, "| | paper | ours |\n|---|---|---|");
    if let (Some(ie), Some(ol)) = (ie, ol) {
        let _ = writeln!(
            md,
            "| IE-ID3 mean hit rate over {n} interactions ÷ open loop's (combined) | \"almost twice\" (fig. 12) | {:.3} ÷ {:.3} = {} |",
            ie.mean_hit_rate,
            ol.mean_hit_rate,
            ratio(ie.mean_hit_rate, ol.mean_hit_rate),
            n = s.interactions
        );
        if let (Some(explore), Some(test)) = (ol.streams.get("explore"), ol.streams.get("test")) {
            let mean = |v: &Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
            let _ = writeln!(
                md,
                "| open loop exploration / exploitation mean hit rate | low / high (fig. 14) | {:.3} / {:.3} |",
                mean(explore),
                mean(test)
            );
        }
    }
    if let Some(r) = rnd {
        let _ = writeln!(md, "| random mean hit rate | (fig. 13) | {:.3} |", r.mean_hit_rate);
    }
    let _ = writeln!(md, "\nCumulative successes (figure 13), mean over epochs:\n");
    let _ = writeln!(md, "| interaction | IE-ID3 | open loop | random | IE-ID3 > open loop > random |\n|---|---|---|---|---|");
    for i in (50..=s.interactions).step_by(50) {
        let c = |l: Option<&LearnerSummary>| l.map_or(f64::NAN, |l| at(&l.cumulative_successes, i - 1));
        let (a, b, r) = (c(ie), c(ol), c(rnd));
        let _ = writeln!(md, "| {i} | {a:.1} | {b:.1} | {r:.1} | {} |", if a > b && b > r { "yes" } else { "**no**" });
    }
    md.push('\n');
}

fn write_classification(md: &mut String, s: &SimSummary) {
    let _ = writeln!(md, "## Classification (figure 16 and the 250-interaction test)\n");
    let p = PAPER_CLASSIFICATION;
    let _ = writeln!(
        md,
        "Correct classifications in the first {} interactions, mean per epoch; 99% Student-t interval of IE-ID3 − open loop.\n",
        p.window
    );
    let _ = writeln!(md, "| | IE-ID3 | open loop | 99% CI of the difference | IE-ID3 ahead |\n|---|---|---|---|---|");
    let row = |name: &str, c: &ClassificationComparison| {
        format!(
            "| {name} | {:.2} | {:.2} | [{:.2}, {:.2}] | {} |\n",
            c.mean_ie_id3,
            c.mean_open_loop,
            c.ci99[0],
            c.ci99[1],
            if c.ci99[0] > 0.0 {
                "yes"
            } else if c.ci99[1] < 0.0 {
                "no (open loop ahead)"
            } else {
                "not significant"
            }
        )
    };
    md.push_str(&row("paper", &p));
    if let Some(c) = &s.classification {
        md.push_str(&row("ours, performance cases", c));
    }
    if let Some(c) = &s.classification_independent {
        md.push_str(&row("ours, independent uniform cases", c));
    }
    md.push('\n');
}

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

const INTERPRETATION: &str = "## How the paper was read

* **Oracle.** The gripper approaches along (θ, φ); the grasp succeeds when the object's extent along the finger-closing axis is below the 70 mm span. Default reading `rz-rx-w`: the fingers start closing along w with the approach straight down, and R = Rz(θ)·Rx(φ), so the closing axis is (cos θ, sin θ, 0) and φ and h are irrelevant attributes. Readings `rz-rx-l` (fingers initially along l) and `rx-rz-w` (extrinsic order) are available with `--reading`.
* **Objects.** h uniform in 35–90 mm; exactly one of w, l (each with probability ½) uniform in 35–65 mm, the other in 70–90 mm. An object is replaced after 10 interactions or 5 consecutive successes of the counted attempts (open loop: its test actions).
* **Open loop.** Each interaction is one cycle: a uniformly random exploration action that is learned from, a rebuild, then a test action drawn in the feasible leaf with the highest raw success rate, not learned from. Its hit rate is the mean of the two; its cumulative successes add that mean, so all three curves count successes per interaction.
* **Trees.** ID3 with real-valued binary splits at midpoints, rebuilt from all exemplars after each trial and pruned with C4.5's pessimistic bound at CF = 0.025; IE-ID3 picks the feasible leaf with the highest Wilson upper bound at α = 0.125 (the paper's equation (2) is a misprinted Wilson interval; we use the true one) and draws the action uniformly inside it.
* **Classification.** At every interaction each tree learner's greedy raw-probability choice on the current object is tried without being learned from (for open loop this is its own test action); a case is correct when the tree's prediction (success iff the leaf's x/n > 0.5) matches the outcome. The independent stream scores, at every interaction, one uniformly random (object, action) case the same way. IE-ID3 is not expected to lead there, because its data avoid the failure regions.
";
