//! The benchmark's canonical scores: per learner, the mean hit rate with a 95% interval over
//! epochs, cumulative successes at the task's checkpoints, the normalised score and the
//! epochs that failed. Computed from results only; the run layer writes them.
//!
//! **A failed epoch counts.** Every interaction of an epoch that failed (the learner
//! crashed, hung, lied or exited) scores as a failure: the epoch's hit rate is 0 in the mean,
//! its interval, the cumulative successes, the paired differences and the aggregates. A
//! failed job keeps no results, so the interactions it completed before failing are not
//! credited either: failing never raises a score (at best it leaves it where finishing the
//! epoch with nothing but failures would have).

use super::{mean_ci95, summarize, EpochResult, LabTrial, SimStudy, Task};
use crate::learn::LearnerSpec;
use crate::stats::{learner_aggregates, Estimate};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Cumulative successes at one checkpoint, mean over epochs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Interactions so far.
    pub interaction: usize,
    /// Mean successes so far.
    pub mean: f64,
}

/// One epoch that failed, with its one-line reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedEpoch {
    /// The epoch.
    pub epoch: u32,
    /// What went wrong.
    pub error: String,
}

/// One learner's canonical score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerScore {
    /// Mean hit rate over interactions and the completed epochs.
    pub mean_hit_rate: f64,
    /// 95% Student-t interval of the mean over epochs.
    pub hit_rate_ci95: [f64; 2],
    /// Cumulative successes at the task's checkpoints.
    pub cumulative_successes: Vec<Checkpoint>,
    /// `(learner − random) / (clairvoyant − random)` when both references ran; else `null`.
    pub normalized_score: Option<f64>,
    /// Epochs that failed (their results are left out).
    pub failed_epochs: usize,
    /// Why they failed.
    pub failures: Vec<FailedEpoch>,
    /// Per epoch, its mean hit rate (`null` where it failed; a failed epoch scores 0, see
    /// [`LearnerScore::counted_hit_rates`]): what paired intervals use.
    pub per_epoch_hit_rate: Vec<Option<f64>>,
    /// The interquartile mean of the completed epochs' hit rates (rliable's IQM; absent in
    /// summaries written before it was computed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iqm: Option<f64>,
    /// Its 95% bootstrap interval over epochs ([`crate::stats::BOOTSTRAP_REPS`] resamples).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iqm_ci95: Option<[f64; 2]>,
    /// Per other learner of the run, the probability that this one's hit rate is higher on a
    /// random epoch (ties half), with its 95% bootstrap interval.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub probability_of_improvement: BTreeMap<String, Estimate>,
    /// On a suite task: `splits`, `objects` and `generalisation_gap` (absent otherwise).
    #[serde(flatten)]
    pub suite: Option<super::SuiteScores>,
}

/// `summary.json` of a benchmark run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchSummary {
    /// The task's id.
    pub task: String,
    /// The hash of its definition.
    pub task_hash: String,
    /// The graspbench version.
    pub crate_version: String,
    /// The commit graspbench was built from, when known.
    pub commit: Option<String>,
    /// Epochs run per learner (laboratory tasks: objects × runs).
    pub epochs: usize,
    /// Master seed.
    pub seed: u64,
    /// Per learner key.
    pub learners: BTreeMap<String, LearnerScore>,
    /// Wall time of the learners' epochs run in this session, seconds.
    pub wall_s: f64,
    /// Attempts per second of that wall time.
    pub attempts_per_s: f64,
    /// Epochs loaded from a checkpoint (`--resume`) rather than run.
    #[serde(default)]
    pub resumed_epochs: usize,
    /// The shard folders a `graspbench merge` joined into this run (0, and then not written:
    /// run in one process). For a merge `wall_s` is the shards' wall times summed and
    /// `attempts_per_s` is per second of that sum, whatever ran side by side.
    #[serde(default, skip_serializing_if = "super::run_in_one_process")]
    pub merged_shards: usize,
    /// Which isolation held for the run's `exec:` learners (absent without one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub isolation: Option<crate::learn::IsolationReport>,
}

impl LearnerScore {
    /// Per epoch, the hit rate that counts: a failed epoch's is 0 (every interaction a failure).
    pub fn counted_hit_rates(&self) -> Vec<f64> {
        counted(&self.per_epoch_hit_rate)
    }
}

/// `per_epoch` with every failed epoch (`None`) scored 0.
pub fn counted(per_epoch: &[Option<f64>]) -> Vec<f64> {
    per_epoch.iter().map(|h| h.unwrap_or(0.0)).collect()
}

impl BenchSummary {
    /// The number of failed epochs over all learners.
    pub fn failed_epochs(&self) -> usize {
        self.learners.values().map(|l| l.failed_epochs).sum()
    }

    /// Whether every learner's mean, interval and failures follow from its per-epoch hit
    /// rates over the summary's epochs (a failed epoch scored 0): what a leaderboard and `verify` check before they
    /// rank or accept it (a hand-edited mean or interval is refused, with the learner named).
    pub fn check_scores(&self) -> std::result::Result<(), String> {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 || (a.is_nan() && b.is_nan());
        for (key, s) in &self.learners {
            let done: Vec<f64> = s.per_epoch_hit_rate.iter().flatten().copied().collect();
            let failed = s.per_epoch_hit_rate.len() - done.len();
            if s.per_epoch_hit_rate.len() != self.epochs || failed != s.failed_epochs || failed != s.failures.len() {
                return Err(format!("learner `{key}`: its epochs and failures do not add up to the run's {} epochs", self.epochs));
            }
            // Every number is over all epochs, a failed one scored 0 (as `learner_score` makes them).
            let all = s.counted_hit_rates();
            let mean = all.iter().sum::<f64>() / all.len().max(1) as f64;
            if !all.is_empty() && !close(mean, s.mean_hit_rate) {
                return Err(format!(
                    "learner `{key}`: mean hit rate {} is not the mean of its per-epoch hit rates, {mean}",
                    s.mean_hit_rate
                ));
            }
            let ci = mean_ci95(&all);
            if all.len() > 1 && !(close(ci[0], s.hit_rate_ci95[0]) && close(ci[1], s.hit_rate_ci95[1])) {
                return Err(format!("learner `{key}`: interval {:?} is not that of its per-epoch hit rates, {ci:?}", s.hit_rate_ci95));
            }
        }
        Ok(())
    }
}

/// Scores of a simulation task's completed epochs (`study` carries the learners); the hit
/// rates and curves are the simulation study's own ([`summarize`]), so a benchmark of the
/// paper's learners reproduces `paper sim` to the last digit.
pub fn score_sim(
    study: &SimStudy,
    done: &[EpochResult],
    mut failures: BTreeMap<String, Vec<FailedEpoch>>,
    checkpoints: &[usize],
) -> BTreeMap<String, LearnerScore> {
    let sim = summarize(study, done);
    let mut learners = BTreeMap::new();
    for spec in &study.learners {
        let key = spec.key();
        let mut per_epoch = vec![None; study.epochs];
        for e in done.iter().filter(|e| e.learner == *spec) {
            per_epoch[e.epoch as usize] = Some(e.hit.iter().sum::<f64>() / e.hit.len().max(1) as f64);
        }
        let curve = sim.learners.get(key).map(|l| l.cumulative_successes.clone()).unwrap_or_default();
        let mean = sim.learners.get(key).map_or(f64::NAN, |l| l.mean_hit_rate);
        learners.insert(key.to_string(), learner_score(mean, &curve, checkpoints, per_epoch, failures.remove(key).unwrap_or_default()));
    }
    normalize(&mut learners);
    learners
}

/// Scores of a laboratory task: `jobs[l][e]` is learner `l`'s epoch `e` (object-major:
/// object × runs + run), its trials where it completed.
pub fn score_lab(
    learners: &[LearnerSpec],
    jobs: &[Vec<Option<Vec<LabTrial>>>],
    mut failures: BTreeMap<String, Vec<FailedEpoch>>,
    checkpoints: &[usize],
) -> BTreeMap<String, LearnerScore> {
    let mut scores = BTreeMap::new();
    for (spec, epochs) in learners.iter().zip(jobs) {
        let hits: Vec<Vec<f64>> = epochs.iter().flatten().map(|t| t.iter().map(|t| f64::from(u8::from(t.success))).collect()).collect();
        let per_epoch =
            epochs.iter().map(|e| e.as_ref().map(|t| t.iter().filter(|t| t.success).count() as f64 / t.len().max(1) as f64)).collect();
        let n_trials = hits.iter().map(Vec::len).max().unwrap_or(0);
        let curve: Vec<f64> =
            (1..=n_trials).map(|c| hits.iter().map(|h| h.iter().take(c).sum::<f64>()).sum::<f64>() / hits.len().max(1) as f64).collect();
        let all: f64 = hits.iter().flatten().sum();
        let count = hits.iter().map(Vec::len).sum::<usize>();
        let mean = if count == 0 { f64::NAN } else { all / count as f64 };
        let key = spec.key();
        scores.insert(key.to_string(), learner_score(mean, &curve, checkpoints, per_epoch, failures.remove(key).unwrap_or_default()));
    }
    normalize(&mut scores);
    scores
}

/// One learner's score from the mean and curve of its completed epochs; where an epoch
/// failed, every number is over all epochs with the failed ones scored 0 (the module's rule).
fn learner_score(mean: f64, curve: &[f64], checkpoints: &[usize], per_epoch: Vec<Option<f64>>, failed: Vec<FailedEpoch>) -> LearnerScore {
    let completed = per_epoch.iter().flatten().count();
    let (mean, scores, scale) = if completed == per_epoch.len() {
        (mean, per_epoch.iter().flatten().copied().collect(), 1.0)
    } else {
        let all = counted(&per_epoch);
        (all.iter().sum::<f64>() / all.len().max(1) as f64, all, completed as f64 / per_epoch.len() as f64)
    };
    LearnerScore {
        mean_hit_rate: mean,
        hit_rate_ci95: mean_ci95(&scores),
        cumulative_successes: checkpoints
            .iter()
            .filter(|&&c| c >= 1 && c <= curve.len())
            .map(|&c| Checkpoint { interaction: c, mean: curve[c - 1] * scale })
            .collect(),
        normalized_score: None,
        failed_epochs: failed.len(),
        failures: failed,
        per_epoch_hit_rate: per_epoch,
        iqm: None,
        iqm_ci95: None,
        probability_of_improvement: BTreeMap::new(),
        suite: None,
    }
}

/// Fills in every learner's IQM and probabilities of improvement over the others, seeded by
/// the task's `seed` (the leaderboard computes the same numbers from the same scores).
fn attach_aggregates(learners: &mut BTreeMap<String, LearnerScore>, seed: u64) {
    let scores = learners.iter().map(|(k, l)| (k.clone(), vec![l.counted_hit_rates()])).collect();
    for (key, a) in learner_aggregates(&scores, seed) {
        if let Some(l) = learners.get_mut(&key) {
            (l.iqm, l.iqm_ci95, l.probability_of_improvement) = (Some(a.iqm), Some(a.iqm_ci95), a.probability_of_improvement);
        }
    }
}

/// `(learner − random) / (clairvoyant − random)` for every learner, when both references ran
/// without a failure and the ceiling lies above random.
fn normalize(learners: &mut BTreeMap<String, LearnerScore>) {
    let reference = |k: &str| learners.get(k).filter(|l: &&LearnerScore| l.failed_epochs == 0).map(|l| l.mean_hit_rate);
    if let (Some(random), Some(ceiling)) = (reference(LearnerSpec::RANDOM), reference("clairvoyant")) {
        for l in learners.values_mut() {
            l.normalized_score = (ceiling > random).then(|| (l.mean_hit_rate - random) / (ceiling - random));
        }
    }
}

/// The summary of a benchmark run of `task` from its learners' scores; `merged_shards` is
/// the number of shards a merge joined (0: run in one process, `wall_s` its own).
pub fn bench_summary(
    task: &Task,
    learners: BTreeMap<String, LearnerScore>,
    attempts: usize,
    wall_s: f64,
    resumed_epochs: usize,
    merged_shards: usize,
) -> BenchSummary {
    let mut learners = learners;
    attach_aggregates(&mut learners, task.seed());
    BenchSummary {
        task: task.id.clone(),
        task_hash: task.hash(),
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        commit: option_env!("GRASPBENCH_GIT_COMMIT").filter(|c| !c.is_empty()).map(String::from),
        epochs: task.epochs(),
        seed: task.seed(),
        learners,
        wall_s,
        attempts_per_s: attempts as f64 / wall_s.max(1e-9),
        resumed_epochs,
        merged_shards,
        isolation: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(success: bool) -> LabTrial {
        LabTrial {
            object: "spool".into(),
            condition: "random".into(),
            run: 0,
            trial: 0,
            true_h_mm: 1.0,
            true_w_mm: 1.0,
            true_l_mm: 1.0,
            seen_h_mm: 1.0,
            seen_w_mm: 1.0,
            seen_l_mm: 1.0,
            centroid_error_mm: None,
            yaw_error_deg: None,
            fitted: None,
            theta_deg: 0.0,
            phi_deg: 0.0,
            predicted: 0.5,
            success,
            outcome: "Success".into(),
            eps1: None,
            eps2: None,
            concavity: None,
        }
    }

    #[test]
    fn laboratory_scores_count_completed_runs_and_their_cumulative_successes() {
        let learners = [LearnerSpec::parse("random").unwrap(), LearnerSpec::parse("clairvoyant").unwrap()];
        let (t, f) = (trial(true), trial(false));
        let jobs = vec![
            vec![Some(vec![t.clone(), f.clone()]), Some(vec![f.clone(), f.clone()]), None],
            vec![Some(vec![t.clone(), t.clone()]), Some(vec![t.clone(), f.clone()]), Some(vec![t.clone(), t.clone()])],
        ];
        let failures = BTreeMap::from([("random".to_string(), vec![FailedEpoch { epoch: 2, error: "boom".into() }])]);
        let s = score_lab(&learners, &jobs, failures, &[1, 2, 3]);
        let random = &s["random"];
        // The failed run counts: both its trials score as failures.
        assert_eq!(random.mean_hit_rate, 0.5 / 3.0);
        assert_eq!(random.per_epoch_hit_rate, vec![Some(0.5), Some(0.0), None]);
        assert_eq!(random.counted_hit_rates(), vec![0.5, 0.0, 0.0]);
        assert_eq!(random.hit_rate_ci95, mean_ci95(&[0.5, 0.0, 0.0]));
        let third = 0.5 * (2.0 / 3.0);
        assert_eq!(
            random.cumulative_successes,
            vec![Checkpoint { interaction: 1, mean: third }, Checkpoint { interaction: 2, mean: third }]
        );
        assert_eq!((random.failed_epochs, random.failures[0].error.as_str()), (1, "boom"));
        // A failed reference leaves every normalised score undefined.
        assert!(s.values().all(|l| l.normalized_score.is_none()));
        let s = score_lab(&learners, &jobs, BTreeMap::new(), &[2]);
        assert_eq!(s["clairvoyant"].normalized_score, Some(1.0));
        assert_eq!(s["random"].normalized_score, Some(0.0));
    }

    /// The crash-to-win learner of issue 32: it exits whenever its running hit rate falls
    /// below 0.45, so only its good epochs complete. Scored with the failed epochs as
    /// failures, its score is below what finishing every epoch would have given.
    #[test]
    fn crashing_out_of_bad_epochs_never_raises_a_score() {
        let learners = [LearnerSpec::parse("random").unwrap()];
        let honest: Vec<f64> = vec![0.60, 0.40, 0.55, 0.30, 0.50, 0.42];
        type LabJobs = (Vec<Vec<Option<Vec<LabTrial>>>>, BTreeMap<String, Vec<FailedEpoch>>);
        let lab = |rates: &[f64], crash_below: f64| -> LabJobs {
            let mut failures = Vec::new();
            let jobs = rates
                .iter()
                .enumerate()
                .map(|(e, &r)| {
                    if r < crash_below {
                        failures.push(FailedEpoch { epoch: e as u32, error: "exited".into() });
                        return None;
                    }
                    Some((0..100).map(|i| trial(f64::from(i) < (r * 100.0).round())).collect())
                })
                .collect();
            (vec![jobs], BTreeMap::from([("random".to_string(), failures)]))
        };
        let (jobs, failures) = lab(&honest, 0.0);
        let finished = score_lab(&learners, &jobs, failures, &[]);
        let (jobs, failures) = lab(&honest, 0.45);
        let crashed = score_lab(&learners, &jobs, failures, &[]);
        let (f, c) = (&finished["random"], &crashed["random"]);
        assert_eq!(c.failed_epochs, 3);
        assert!((f.mean_hit_rate - 2.77 / 6.0).abs() < 1e-12, "{}", f.mean_hit_rate);
        assert!(c.mean_hit_rate < f.mean_hit_rate, "crashing gained: {} ≥ {}", c.mean_hit_rate, f.mean_hit_rate);
        assert!((c.mean_hit_rate - 1.65 / 6.0).abs() < 1e-12, "{}", c.mean_hit_rate);
    }
}
