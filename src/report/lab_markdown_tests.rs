//! Unit tests of the laboratory report.

use super::*;
use crate::report::lab_figures::tests::{synthetic_summary, synthetic_trials, SIX};

fn report_of(edge: f64) -> (LabSummary, String) {
    let trials = synthetic_trials(&SIX, 6, 30, edge);
    let summary = synthetic_summary(&SIX, &trials, 6, 30, 10);
    let files: Vec<String> = SIX.iter().flat_map(|o| ["hit_rate", "actions"].map(|k| format!("{}_{k}.svg", lab_figure_stem(o)))).collect();
    let md = lab_report(&summary, &trials, &files);
    (summary, md)
}

#[test]
fn every_object_has_its_row_and_figures() {
    let (summary, md) = report_of(1.0);
    for name in &summary.object_order {
        let o = &summary.objects[name];
        let row = format!("| {} | ", display_name(name));
        assert!(md.contains(&row), "no row for {name}");
        assert!(md.contains(&format!("{:.2} {}", o.learning.cumulative, interval(o.learning.ci95))), "{name}");
        assert!(md.contains(&format!("![{0}_hit_rate.svg]({0}_hit_rate.svg)", lab_figure_stem(name))), "{name}");
    }
    assert!(md.contains("0.83 / 0.43"));
    assert!(md.contains("\"similar to the stapler\""));
    assert!(md.contains("seed 7"));
    assert!(md.contains("## The spool"));
    assert!(md.contains("φ < 30°"));
}

fn verdict_line(md: &str, name: &str) -> String {
    md.lines().find(|l| l.starts_with(&format!("- {name}: "))).unwrap_or_else(|| panic!("no verdict for {name}")).to_string()
}

#[test]
fn a_merged_run_says_its_wall_time_is_summed_over_its_shards() {
    let (mut summary, md) = report_of(1.0);
    assert!(md.contains("those run in this session took") && !md.contains("summed over"), "{md}");
    let trials = synthetic_trials(&SIX, 6, 30, 1.0);
    (summary.merged_shards, summary.wall_s, summary.trials_per_s) = (3, 300.0, 21.6);
    let md = lab_report(&summary, &trials, &[]);
    assert!(md.contains("; they took 300.0 s wall summed over 3 shards, 21.60 trials/s of that sum."), "{md}");
}

#[test]
fn verdicts_follow_the_interval() {
    let (mut summary, _) = report_of(1.0);
    let trials = synthetic_trials(&SIX, 6, 30, 1.0);
    // Constructed: the balsa block's interval excludes zero, the stapler's includes it,
    // the spool's lies below zero.
    let set = |s: &mut LabSummary, name: &str, ci: [f64; 2]| {
        let o = s.objects.get_mut(name).unwrap();
        o.difference = (ci[0] + ci[1]) / 2.0;
        o.difference_ci95 = ci;
    };
    set(&mut summary, "balsa_block", [0.12, 0.48]);
    set(&mut summary, "stapler", [-0.05, 0.30]);
    set(&mut summary, "spool", [-0.30, -0.02]);
    set(&mut summary, "eraser", [f64::NAN, f64::NAN]);
    let md = lab_report(&summary, &trials, &[]);
    assert!(verdict_line(&md, "balsa block").contains("**yes**"));
    assert!(verdict_line(&md, "stapler").contains("**not shown**"));
    assert!(verdict_line(&md, "spool").contains("**no, random is better**"));
    assert!(verdict_line(&md, "eraser").contains("**cannot tell**"));
    assert!(md.contains("on the eraser, spool and stapler this run does not confirm the paper"), "{md}");
}

#[test]
fn synthetic_edge_decides_the_verdict() {
    // With a strong learning edge the synthetic data give an interval above zero; with
    // none, learning and random draw from the same success rule.
    let (summary, md) = report_of(1.0);
    assert!(summary.objects["balsa_block"].difference_ci95[0] > 0.0);
    assert!(verdict_line(&md, "balsa block").contains("**yes**"));
    let (summary, md) = report_of(0.0);
    let o = &summary.objects["balsa_block"];
    let line = verdict_line(&md, "balsa block");
    assert_eq!(line.contains("**yes**"), o.difference_ci95[0] > 0.0);
}

#[test]
fn spool_split_is_computed_from_the_trials() {
    let (_, md) = report_of(1.0);
    // Synthetic failures at φ ≥ 30° are all approach collisions.
    assert!(md.contains("failures at φ ≥ 30° are `ApproachCollision`"));
    assert!(md.contains("Under random approach, success at φ < 30° minus success at φ ≥ 30° is +"), "{md}");
    assert!(md.contains("as in the paper, the low approaches are the better ones (95% interval [+"), "{md}");
    let trials = synthetic_trials(&SIX, 6, 30, 1.0);
    let summary = synthetic_summary(&SIX, &trials, 6, 30, 10);
    let md = lab_report(&summary, &[], &[]);
    assert!(md.contains("the split by φ is not computed"));
}

fn agreement_line(md: &str, name: &str) -> String {
    md.lines().find(|l| l.starts_with(&format!("- **{name}**: "))).unwrap_or_else(|| panic!("no agreement line for {name}")).to_string()
}

#[test]
fn the_papers_single_run_is_placed_among_our_runs() {
    let (mut summary, _) = report_of(1.0);
    let set = |s: &mut LabSummary, runs: &[f64]| s.objects.get_mut("balsa_block").unwrap().learning.per_run = runs.to_vec();
    set(&mut summary, &[0.5, 0.6, 0.7, 0.7, 0.8, 0.9]);
    let line = agreement_line(&lab_report(&summary, &[], &[]), "balsa block");
    assert!(
        line.contains("against the paper's 0.83 (within the middle 95% of our runs, [0.50, 0.90]; 83% of our runs lie below it)"),
        "{line}"
    );
    set(&mut summary, &[0.3, 0.4, 0.4, 0.5, 0.5, 0.6]);
    let line = agreement_line(&lab_report(&summary, &[], &[]), "balsa block");
    assert!(
        line.contains("against the paper's 0.83 (above the middle 95% of our runs, [0.30, 0.60]; 100% of our runs lie below it)"),
        "{line}"
    );
    // Never a range past [0, 1], whatever the spread (a t interval of these runs is).
    set(&mut summary, &[0.0, 0.0, 1.0, 1.0, 0.0, 1.0]);
    let line = agreement_line(&lab_report(&summary, &[], &[]), "balsa block");
    assert!(line.contains("(within the middle 95% of our runs, [0.00, 1.00]; 50% of our runs lie below it)"), "{line}");
}

#[test]
fn the_difference_interval_is_called_paired() {
    let (summary, md) = report_of(1.0);
    assert!(md.contains(&format!("the Student-t interval of the {} per-run differences", summary.runs)), "{md}");
    assert!(!md.contains("independent samples"));
}

#[test]
fn the_spool_split_claims_only_what_its_interval_shows() {
    // The reference run's random trials on the spool: 84 of 309 below 30°, 71 of 291 above.
    let even = low_against_high(Tally { ok: 84, n: 309 }, Tally { ok: 71, n: 291 });
    assert_eq!(
        even,
        "Under random approach, success at φ < 30° minus success at φ ≥ 30° is +0.03 (Newcombe's interval of two proportions): these trials neither confirm nor contradict the paper's finding that the low approaches are the better ones (95% interval [-0.04, +0.10] includes zero)."
    );
    let better = low_against_high(Tally { ok: 200, n: 300 }, Tally { ok: 80, n: 300 });
    assert!(
        better.contains("+0.40") && better.contains("as in the paper, the low approaches are the better ones (95% interval [+0."),
        "{better}"
    );
    let worse = low_against_high(Tally { ok: 80, n: 300 }, Tally { ok: 200, n: 300 });
    assert!(worse.contains("unlike the paper, the low approaches are the worse ones here (95% interval [-0."), "{worse}");
    assert!(low_against_high(Tally { ok: 0, n: 0 }, Tally { ok: 3, n: 9 }).starts_with("One side of the split has no random trials"));
}

#[test]
fn likeness_to_the_stapler_rests_on_the_interval_of_the_difference() {
    let (summary, _) = report_of(1.0);
    let (mut eraser, mut stapler) = (summary.objects["eraser"].clone(), summary.objects["stapler"].clone());
    // Intervals of their own that do not overlap ([0.79, 0.81] and [0.69, 0.71] or so), and
    // a difference whose two-sample interval excludes zero: "not similar".
    let set = |o: &mut LabObjectSummary, runs: &[f64]| {
        o.learning.per_run = runs.to_vec();
        o.learning.cumulative = runs.iter().sum::<f64>() / runs.len() as f64;
    };
    set(&mut eraser, &[0.80, 0.81, 0.79, 0.80]);
    set(&mut stapler, &[0.70, 0.71, 0.69, 0.70]);
    let s = like_the_stapler(&eraser, &stapler);
    assert!(s.starts_with("the difference +0.10 (two-sample Student-t over runs"), "{s}");
    assert!(
        s.contains("learning succeeds more often than on the stapler, so not similar (95% interval [+0.09, +0.11], above zero)"),
        "{s}"
    );
    // Spread runs: the difference's interval includes zero, so no claim either way.
    set(&mut eraser, &[0.5, 0.9, 0.6, 1.0]);
    set(&mut stapler, &[0.4, 0.8, 0.9, 0.5]);
    let s = like_the_stapler(&eraser, &stapler);
    assert!(s.contains("no difference from the stapler is shown (95% interval [") && s.ends_with("includes zero)"), "{s}");
    assert!(!s.contains("similar"), "{s}");
}

#[test]
fn a_run_missing_from_one_condition_is_named_and_the_pairs_counted() {
    let (mut summary, _) = report_of(1.0);
    let o = summary.objects.get_mut("spool").unwrap();
    o.random.per_run.pop();
    o.unpaired_runs = vec![5];
    let md = lab_report(&summary, &[], &[]);
    assert!(md.contains("the Student-t interval of the 5 per-run differences (learning − random)"), "{md}");
    assert!(md.contains("Runs held by one condition only, left out of the difference: spool: run 5."), "{md}");
}
