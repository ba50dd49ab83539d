//! The simulation study's summary: epochs turned into the numbers the paper reports
//! (hit-rate curves, cumulative successes, classification counts and the Student-t interval
//! of their difference).

use super::metrics::{mean_var, student_t_interval};
use super::{EpochResult, SimStudy};
use crate::learn::{LearnerSpec, Role};
use crate::oracle::OracleSpec;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One learner's curves and totals, averaged over epochs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerSummary {
    /// Mean of `hit_rate` over all interactions.
    pub mean_hit_rate: f64,
    /// Per interaction, the fraction of epochs whose attempt succeeded (open loop: the mean
    /// of its exploration and test attempts).
    pub hit_rate: Vec<f64>,
    /// Per interaction, the mean over epochs of the successes so far (open loop counts
    /// half a success per successful attempt, matching its averaged hit rate).
    pub cumulative_successes: Vec<f64>,
    /// Per role in the learner's schedule (`learn`, `explore`, `test`), its own hit rate.
    pub streams: BTreeMap<String, Vec<f64>>,
    /// Per interaction, the fraction of epochs whose classification case was right.
    pub classification_rate: Vec<f64>,
    /// Per interaction, the same for the independent uniform cases.
    pub classification_rate_independent: Vec<f64>,
    /// Per epoch, correct classification cases among the first `classification_window`.
    pub classification_correct: Vec<u32>,
    /// Per epoch, correct independent cases among the first `classification_window`.
    pub classification_correct_independent: Vec<u32>,
    /// Per epoch, successful greedy grasps (the test action, else the classification probe)
    /// among the first `classification_window` interactions.
    #[serde(default)]
    pub greedy_successes: Vec<u32>,
}

/// IE-ID3 against open loop on per-epoch counts over the first `window` interactions
/// (correct classifications, or successful greedy grasps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassificationComparison {
    /// Mean count per epoch for IE-ID3.
    pub mean_ie_id3: f64,
    /// Mean count per epoch for open loop.
    pub mean_open_loop: f64,
    /// 99% Student-t interval of `mean_ie_id3 − mean_open_loop` (pooled variance).
    pub ci99: [f64; 2],
    /// Interactions counted per epoch.
    pub window: usize,
}

/// `summary.json` of a simulation run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimSummary {
    /// Per learner key (`ie_id3`, `open_loop`, `random`).
    #[serde(flatten)]
    pub learners: BTreeMap<String, LearnerSummary>,
    /// Classification on the performance cases (absent unless both IE-ID3 and open loop ran).
    pub classification: Option<ClassificationComparison>,
    /// Classification on the independent uniform cases.
    pub classification_independent: Option<ClassificationComparison>,
    /// Successful greedy grasps in the first `window` interactions (IE-ID3's greedy probe,
    /// open loop's test action): the quantity whose means the paper reports as 175.12 and
    /// 151.121 (absent unless both IE-ID3 and open loop ran).
    #[serde(default)]
    pub greedy_successes: Option<ClassificationComparison>,
    /// The oracle reading used.
    pub oracle_reading: String,
    /// Success rate of uniformly random (object, action) pairs under each reading.
    pub random_action_success_rate: BTreeMap<String, f64>,
    /// Epochs per learner.
    pub epochs: usize,
    /// Interactions per epoch.
    pub interactions: usize,
    /// Master seed.
    pub seed: u64,
    /// Wall time of the simulation itself, seconds.
    pub wall_s: f64,
    /// Attempts simulated per second of wall time (all roles, probes and independent cases).
    pub attempts_per_s: f64,
    /// The shard folders a `graspbench merge` joined into this run (0, and then not written:
    /// run in one process). For a merge `wall_s` is the shards' wall times summed and
    /// `attempts_per_s` is per second of that sum, whatever ran side by side.
    #[serde(default, skip_serializing_if = "super::run_in_one_process")]
    pub merged_shards: usize,
}

/// Mean over epochs of a per-interaction quantity.
fn mean_curve<'a>(curves: impl Iterator<Item = &'a [f64]> + Clone, len: usize) -> Vec<f64> {
    let n = curves.clone().count().max(1) as f64;
    let mut sum = vec![0.0; len];
    for c in curves {
        for (s, v) in sum.iter_mut().zip(c) {
            *s += v;
        }
    }
    sum.iter().map(|s| s / n).collect()
}

fn as_f64(b: &[bool]) -> Vec<f64> {
    b.iter().map(|&x| f64::from(u8::from(x))).collect()
}

fn count_true(b: &[bool], window: usize) -> u32 {
    b.iter().take(window).filter(|&&x| x).count() as u32
}

/// Averages one learner's epochs.
fn summarize_learner(epochs: &[&EpochResult], study: &SimStudy) -> LearnerSummary {
    let len = study.interactions;
    let hit_rate = mean_curve(epochs.iter().map(|e| e.hit.as_slice()), len);
    let cumulative: Vec<Vec<f64>> = epochs
        .iter()
        .map(|e| {
            e.hit
                .iter()
                .scan(0.0, |acc, h| {
                    *acc += h;
                    Some(*acc)
                })
                .collect()
        })
        .collect();
    let cumulative_successes = mean_curve(cumulative.iter().map(Vec::as_slice), len);
    let mut streams = BTreeMap::new();
    if let Some(first) = epochs.first() {
        for (slot, (role, _)) in first.role_hits.iter().enumerate() {
            let per_epoch: Vec<Vec<f64>> = epochs.iter().map(|e| as_f64(&e.role_hits[slot].1)).collect();
            streams.insert(role_key(*role).to_string(), mean_curve(per_epoch.iter().map(Vec::as_slice), len));
        }
    }
    let class: Vec<Vec<f64>> = epochs.iter().map(|e| as_f64(&e.classified)).collect();
    let indep: Vec<Vec<f64>> = epochs.iter().map(|e| as_f64(&e.classified_independent)).collect();
    LearnerSummary {
        mean_hit_rate: hit_rate.iter().sum::<f64>() / len.max(1) as f64,
        hit_rate,
        cumulative_successes,
        streams,
        classification_rate: mean_curve(class.iter().map(Vec::as_slice), len),
        classification_rate_independent: mean_curve(indep.iter().map(Vec::as_slice), len),
        classification_correct: epochs.iter().map(|e| count_true(&e.classified, study.classification_window)).collect(),
        classification_correct_independent: epochs
            .iter()
            .map(|e| count_true(&e.classified_independent, study.classification_window))
            .collect(),
        greedy_successes: epochs.iter().map(|e| count_true(&e.greedy, study.classification_window)).collect(),
    }
}

fn role_key(role: Role) -> &'static str {
    match role {
        Role::Learn => "learn",
        Role::Explore => "explore",
        Role::Test => "test",
    }
}

fn compare(ie: &[u32], ol: &[u32], window: usize) -> ClassificationComparison {
    let a: Vec<f64> = ie.iter().map(|&v| f64::from(v)).collect();
    let b: Vec<f64> = ol.iter().map(|&v| f64::from(v)).collect();
    let (lo, hi) = student_t_interval(&a, &b, 0.01);
    ClassificationComparison { mean_ie_id3: mean_var(&a).0, mean_open_loop: mean_var(&b).0, ci99: [lo, hi], window }
}

/// The run's summary. `wall_s` and `attempts_per_s` are filled in by the caller, which timed
/// the run; `random_action_success_rate` likewise.
pub fn summarize(study: &SimStudy, results: &[EpochResult]) -> SimSummary {
    let mut learners = BTreeMap::new();
    for kind in &study.learners {
        let mine: Vec<&EpochResult> = results.iter().filter(|r| r.learner == *kind).collect();
        learners.insert(kind.key().to_string(), summarize_learner(&mine, study));
    }
    let ie = learners.get(LearnerSpec::IE_ID3);
    let ol = learners.get(LearnerSpec::OPEN_LOOP);
    let both = |count: fn(&LearnerSummary) -> &[u32]| match (ie, ol) {
        (Some(ie), Some(ol)) => Some(compare(count(ie), count(ol), study.classification_window)),
        _ => None,
    };
    let classification = both(|l| &l.classification_correct);
    let classification_independent = both(|l| &l.classification_correct_independent);
    let greedy_successes = both(|l| &l.greedy_successes);
    SimSummary {
        learners,
        classification,
        classification_independent,
        greedy_successes,
        oracle_reading: match &study.oracle {
            OracleSpec::Kinematic(k) => k.reading.key().to_string(),
            OracleSpec::Physics { .. } => "physics".to_string(),
        },
        random_action_success_rate: BTreeMap::new(),
        epochs: study.epochs,
        interactions: study.interactions,
        seed: study.seed,
        wall_s: 0.0,
        attempts_per_s: 0.0,
        merged_shards: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An epoch whose only content is its classification and greedy vectors.
    fn epoch(learner: LearnerSpec, index: u32, classified: &[bool], greedy: &[bool]) -> EpochResult {
        EpochResult {
            learner,
            epoch: index,
            hit: vec![0.0; classified.len()],
            role_hits: Vec::new(),
            classified: classified.to_vec(),
            classified_independent: Vec::new(),
            greedy: greedy.to_vec(),
            objects: Vec::new(),
            attempts: 0,
            records: Vec::new(),
        }
    }

    #[test]
    fn counts_cover_the_first_window_only_and_compare_ie_with_open_loop() {
        let (t, f) = (true, false);
        let study = SimStudy {
            epochs: 2,
            interactions: 5,
            classification_window: 3,
            learners: vec![LearnerSpec::parse("ie_id3").unwrap(), LearnerSpec::parse("open_loop").unwrap()],
            ..SimStudy::default()
        };
        // The last two interactions lie outside the window and must not count.
        let results = [
            epoch(LearnerSpec::parse("ie_id3").unwrap(), 0, &[t, t, f, t, t], &[t, f, t, t, t]),
            epoch(LearnerSpec::parse("ie_id3").unwrap(), 1, &[t, t, t, f, f], &[t, t, t, f, f]),
            epoch(LearnerSpec::parse("open_loop").unwrap(), 0, &[f, t, f, t, t], &[f, f, t, t, t]),
            epoch(LearnerSpec::parse("open_loop").unwrap(), 1, &[f, f, f, t, t], &[t, f, f, t, t]),
        ];
        let s = summarize(&study, &results);
        assert_eq!(s.learners["ie_id3"].classification_correct, [2, 3]);
        assert_eq!(s.learners["open_loop"].classification_correct, [1, 0]);
        assert_eq!(s.learners["ie_id3"].greedy_successes, [2, 3]);
        assert_eq!(s.learners["open_loop"].greedy_successes, [1, 1]);
        let c = s.classification.unwrap();
        assert_eq!((c.mean_ie_id3, c.mean_open_loop, c.window), (2.5, 0.5, 3));
        let g = s.greedy_successes.unwrap();
        assert_eq!((g.mean_ie_id3, g.mean_open_loop, g.window), (2.5, 1.0, 3));
        // Differences 2.5 − 1 = 1.5, pooled s² = (0.5 + 0) / 2 = 0.25, se = 0.5,
        // t(0.995, 2) = 9.9248: 1.5 ± 4.9624.
        assert!((g.ci99[0] - (1.5 - 4.962_4)).abs() < 1e-3 && (g.ci99[1] - (1.5 + 4.962_4)).abs() < 1e-3, "{:?}", g.ci99);
    }

    #[test]
    fn without_open_loop_there_is_no_comparison() {
        let study = SimStudy {
            epochs: 1,
            interactions: 2,
            classification_window: 2,
            learners: vec![LearnerSpec::parse("ie_id3").unwrap()],
            ..SimStudy::default()
        };
        let s = summarize(&study, &[epoch(LearnerSpec::parse("ie_id3").unwrap(), 0, &[true, false], &[true, true])]);
        assert!(s.classification.is_none() && s.greedy_successes.is_none());
        assert_eq!(s.learners["ie_id3"].greedy_successes, [2]);
    }
}
