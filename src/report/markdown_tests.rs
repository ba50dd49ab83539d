//! Tests of the simulation report ([`super::sim_report`]).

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
    assert!(row(&md, "| paper").contains("| 250 | 175.12 (0.700) | 151.12 (0.604) | [18.35, 29.47] | — | yes |"));
    assert!(row(&md, "| ours, successful greedy grasps").contains("| 250 | 172.00 (0.688) | 150.00 (0.600) | [18.00, 26.00] | — | yes |"));
    assert!(row(&md, "| ours, correct classifications, performance cases").contains("215.60"));
    // The sentence follows the numbers: 172/175.12 − 1 = −1.8%, 150/151.121 − 1 = −0.7%.
    assert!(md.contains("IE-ID3 172.00 against the paper's 175.12 (-1.8%), open loop 150.00 against the paper's 151.12 (-0.7%)"), "{md}");
    assert!(
        md.contains(
            "the difference 22.00 against the paper's 24.00, inside the paper's 99% interval, and our own (pooled) interval excludes zero"
        ),
        "{md}"
    );
    let mut s = summary();
    s.greedy_successes = Some(comparison(200.0, 140.0, [-1.0, 120.0], 250));
    let md = sim_report(&s, &[]);
    assert!(
        md.contains(
            "the difference 60.00 against the paper's 24.00, outside the paper's 99% interval, and our own (pooled) interval includes zero"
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
    assert!(md.contains("This run counts 150 interactions, the paper 250: per interaction, IE-ID3 1.15 against the paper's 0.70"), "{md}");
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

/// A run of IE-ID3, `kernel_beta` and random, as `paper sim --learners ie_id3,kernel_beta,random`
/// makes it: no IE-ID3 − open loop comparisons, since open loop never ran.
fn without_open_loop() -> SimSummary {
    let mut s = summary();
    s.learners.remove("open_loop");
    s.learners.insert("kernel_beta".into(), learner(0.8, 300));
    (s.classification, s.classification_independent, s.greedy_successes) = (None, None, None);
    s
}

#[test]
fn every_learner_that_ran_is_in_every_table_and_no_other() {
    let md = sim_report(&without_open_loop(), &[]);
    assert!(md.starts_with("# Section 3.4 simulation study: IE-ID3 vs random vs kernel_beta\n"), "{md}");
    assert!(!md.contains("NaN") && !md.contains("open loop |") && !md.contains("IE-ID3 > open loop > random"), "{md}");
    assert!(row(&md, "| kernel_beta mean hit rate").contains("| not in the paper | 0.800 |"), "{md}");
    assert!(row(&md, "| IE-ID3 mean hit rate").contains("0.700"), "{md}");
    assert!(row(&md, "| interaction |").contains("| IE-ID3 | random | kernel_beta |"), "{md}");
    // 0.8 × 300 successes by the last interaction; the row has no ordering verdict.
    assert_eq!(row(&md, "| 300 |"), "| 300 | 210.0 | 54.0 | 240.0 |");
    // Every learner's own test counts: 170 greedy grasps in each epoch, an empty interval.
    assert!(row(&md, "| kernel_beta | 170.00").contains("| 200.00 (1 epoch) |") || row(&md, "| kernel_beta |").contains("170.00"), "{md}");
    assert!(md.contains("open loop did not run here, so there is no such comparison"), "{md}");
    assert!(md.contains("* **Other learners.** `kernel_beta`: not in the paper"), "{md}");
    assert!(!md.contains("* **Open loop.**") && !md.contains("(open loop: its test actions)"), "{md}");
}

#[test]
fn the_papers_three_keep_the_ordering_verdict_and_every_learner_has_its_test_row() {
    let md = sim_report(&summary(), &[]);
    assert!(md.starts_with("# Section 3.4 simulation study: IE-ID3 vs open loop vs random\n"));
    assert_eq!(row(&md, "| 300 |"), "| 300 | 210.0 | 120.0 | 54.0 | yes |");
    for name in ["IE-ID3", "open loop", "random"] {
        // One epoch each in the fixture: a count, no interval.
        assert_eq!(row(&md, &format!("| {name} | 170")), format!("| {name} | 170.00 (1 epoch) | 200.00 (1 epoch) | 180.00 (1 epoch) |"));
    }
    assert!(md.contains("* **Open loop.**") && !md.contains("Other learners"));
}

#[test]
fn the_paired_interval_is_the_t_interval_of_per_epoch_differences() {
    // Differences 2, 3, 1: mean 2, sd 1, se 1/√3; t(0.995, 2) = 9.9248: 2 ± 5.7301.
    let [lo, hi] = paired_ci99(&[3, 5, 4], &[1, 2, 3]).unwrap();
    assert!((lo - (2.0 - 5.730_1)).abs() < 1e-3 && (hi - (2.0 + 5.730_1)).abs() < 1e-3, "{lo} {hi}");
    // Epochs that do not pair, or too few of them, give no interval (and no paired verdict).
    assert_eq!(paired_ci99(&[3, 5, 4], &[1, 2]), None);
    assert_eq!(paired_ci99(&[3], &[1]), None);
}

#[test]
fn the_verdict_rests_on_the_paired_interval_where_there_is_one() {
    let c = comparison(200.0, 190.0, [-1.0, 21.0], 250);
    let row = comparison_row("ours", &c, Some([2.0, 18.0]));
    assert!(row.contains("[-1.00, 21.00] | [2.00, 18.00] | yes"), "{row}");
    let row = comparison_row("paper", &c, None);
    assert!(row.contains("[-1.00, 21.00] | — | not significant"), "{row}");
}
