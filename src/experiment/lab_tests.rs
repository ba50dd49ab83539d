//! Unit tests of the laboratory experiment: its jobs, trials, summaries and intervals.

use super::lab::*;
use super::lab_summary::*;
use super::lab_trial::*;
use super::metrics::*;
use crate::oracle::Perception;
use crate::scene::{PerceptAttributes, SceneSpec};

fn trial(run: u32, trial: u32, success: bool, condition: &str) -> LabTrial {
    LabTrial {
        object: "o".into(),
        condition: condition.into(),
        run,
        trial,
        true_h_mm: 40.0,
        true_w_mm: 60.0,
        true_l_mm: 100.0,
        seen_h_mm: 40.0,
        seen_w_mm: 60.0,
        seen_l_mm: 100.0,
        centroid_error_mm: Some(1.0),
        yaw_error_deg: Some(2.0),
        fitted: Some(true),
        theta_deg: 0.0,
        phi_deg: 0.0,
        predicted: 0.5,
        success,
        outcome: if success { "Success".into() } else { "EmptyClose".into() },
        eps1: None,
        eps2: None,
        concavity: None,
    }
}

#[test]
fn windowed_hit_rate_and_cumulative_probability() {
    // Two runs of 4 trials, window 2: run 0 = 1100, run 1 = 0110.
    let study = LabStudy { runs: 2, trials: 4, window: 2, ..LabStudy::default() };
    let mut trials = Vec::new();
    for (run, pattern) in [(0, [true, true, false, false]), (1, [false, true, true, false])] {
        for (k, &s) in pattern.iter().enumerate() {
            trials.push(trial(run, k as u32, s, "ie_id3"));
            trials.push(trial(run, k as u32, k == 0, "random"));
        }
    }
    let s = summarize_lab(&study, &["o".into()], &trials, 1.0, 1);
    let o = &s.objects["o"];
    // Windows: run 0 → 1, .5, 0; run 1 → .5, 1, .5; mean → .75, .75, .25.
    assert_eq!(o.learning.hit_rate, vec![0.75, 0.75, 0.25]);
    assert_eq!(o.learning.cumulative, 0.5);
    assert_eq!(o.random.cumulative, 0.25);
    assert!((o.difference - 0.25).abs() < 1e-12);
    assert_eq!(o.learning.outcomes["Success"], 4);
    assert_eq!(s.trials_per_s, 16.0);
    // Both runs of the learner have 0.5: a zero-width interval.
    assert_eq!(o.learning.ci95, [0.5, 0.5]);
    // Paired differences 0.25 and 0.25: a zero-width interval at +0.25.
    assert_eq!(o.difference_ci95, [0.25, 0.25]);
}

#[test]
fn the_shape_condition_is_a_third_job_per_object_and_run() {
    let study = LabStudy { runs: 2, ..LabStudy::default() };
    assert_eq!(study.condition_count(), 3);
    assert_eq!((0..3).map(|c| study.condition_key(c)).collect::<Vec<_>>(), ["ie_id3", "random", "ie_id3_shape"]);
    let jobs = study.jobs(2);
    assert_eq!(jobs.len(), 2 * 3 * 2);
    assert_eq!(jobs[4], LabJob { object: 0, condition: 2, run: 0 });
    assert!(study.is_shape_condition(2) && !study.is_shape_condition(0));
    let off = LabStudy { shape_comparison: false, ..study.clone() };
    assert_eq!((off.condition_count(), off.jobs(2).len()), (2, 8));
    // True perception has no shape attributes; a scene that already adds them leaves nothing to compare.
    let truth = LabStudy { perception: Perception::Truth, ..study.clone() };
    assert!(truth.check().unwrap_err().to_string().contains("shape_comparison"));
    assert!(LabStudy { shape_comparison: false, ..truth }.check().is_ok());
    let mut scene = SceneSpec::embedded();
    assert!(study.check_scene(&scene).is_ok());
    scene.scanner.attributes = PerceptAttributes::ExtentsAndShape;
    assert!(study.check_scene(&scene).unwrap_err().to_string().contains("scanner.attributes"));
    assert!(off.check_scene(&scene).is_ok());
}

#[test]
fn a_study_written_without_the_shape_field_reads_back_without_it() {
    let off = LabStudy { shape_comparison: false, ..LabStudy::default() };
    let json = serde_json::to_string(&off).unwrap();
    assert!(!json.contains("shape_comparison"), "{json}");
    let back: LabStudy = serde_json::from_str(&json).unwrap();
    assert!(!back.shape_comparison);
    let on = serde_json::to_string(&LabStudy::default()).unwrap();
    assert!(on.contains("\"shape_comparison\":true"), "{on}");
}

#[test]
fn prediction_interval_is_wider_by_the_square_root_of_one_plus_one_over_n() {
    // mean 2, s = 1, n = 3: 4.3027 · sqrt(4/3) = 4.9683.
    let [lo, hi] = prediction_interval95(&[1.0, 2.0, 3.0]);
    assert!((lo - (2.0 - 4.968_3)).abs() < 1e-3 && (hi - (2.0 + 4.968_3)).abs() < 1e-3);
}

#[test]
fn epochs_depend_on_the_name_and_run_only() {
    // The run fills the low 16 bits; the name alone the high ones.
    assert_eq!(LabStudy::epoch_of("spool", 3) & 0xFFFF, 3);
    assert_eq!(LabStudy::epoch_of("spool", 3) >> 16, LabStudy::epoch_of("spool", 0) >> 16);
    assert_ne!(LabStudy::epoch_of("spool", 3), LabStudy::epoch_of("spool", 4));
    let names = crate::objects::PAPER_OBJECTS;
    let high: std::collections::BTreeSet<u32> = names.iter().map(|n| LabStudy::epoch_of(n, 0) >> 16).collect();
    assert_eq!(high.len(), names.len(), "the six objects' streams are distinct");
}

#[test]
fn mean_interval_matches_the_t_table() {
    // mean 2, s = 1, n = 3: t(0.975, 2) = 4.3027, half-width 4.3027/sqrt(3) = 2.4841.
    let [lo, hi] = mean_ci95(&[1.0, 2.0, 3.0]);
    assert!((lo - (2.0 - 2.484_1)).abs() < 1e-3 && (hi - (2.0 + 2.484_1)).abs() < 1e-3);
}

#[test]
fn a_missing_run_is_left_out_of_the_pairs_not_shifted_into_them() {
    // Learning runs 0, 1, 2 succeed in 4, 2, 0 of 4 trials; random holds runs 0 and 2
    // only, with 2 and 0 successes. Matched on the index the pairs are (4 − 2, 0 − 0)/4:
    // differences 0.5 and 0. By position run 1 would have been set against random's run 2
    // (2 − 0)/4 and run 2 left out, differences 0.5 and 0.5 (a zero-width interval).
    let study = LabStudy { runs: 3, trials: 4, window: 2, ..LabStudy::default() };
    let mut trials = Vec::new();
    for (run, wins) in [(0u32, 4u32), (1, 2), (2, 0)] {
        for k in 0..4 {
            trials.push(trial(run, k, k < wins, "ie_id3"));
        }
    }
    for (run, wins) in [(0u32, 2u32), (2, 0)] {
        for k in 0..4 {
            trials.push(trial(run, k, k < wins, "random"));
        }
    }
    let s = summarize_lab(&study, &["o".into()], &trials, 1.0, 1);
    let o = &s.objects["o"];
    assert_eq!(o.unpaired_runs, vec![1]);
    assert!((o.difference - 0.25).abs() < 1e-12, "{}", o.difference);
    // mean 0.25, sd 0.3536, n 2, t(0.975, 1) = 12.706: 0.25 ± 3.177.
    assert!(
        (o.difference_ci95[0] - (0.25 - 3.1766)).abs() < 1e-3 && (o.difference_ci95[1] - (0.25 + 3.1766)).abs() < 1e-3,
        "{:?}",
        o.difference_ci95
    );
}

#[test]
fn matched_runs_pair_on_the_index() {
    let a = [trial(0, 0, true, "a"), trial(3, 0, false, "a")];
    let b = [trial(3, 0, true, "b"), trial(5, 0, true, "b")];
    let (ra, rb) = ([vec![&a[0]], vec![&a[1]]], [vec![&b[0]], vec![&b[1]]]);
    let (pa, pb, unpaired) = matched_runs(&ra, &rb);
    assert_eq!((pa.len(), pb.len()), (1, 1));
    assert_eq!((pa[0][0].run, pb[0][0].run), (3, 3));
    assert_eq!(unpaired, vec![0, 5]);
}
