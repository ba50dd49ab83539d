//! The benchmark: any learner on a versioned [`Task`], a run folder with one canonical score
//! per learner, and a leaderboard of paired intervals against IE-ID3. Learners in one run
//! meet the same object stream per epoch (common random numbers), so differences pair.

pub use leaderboard::{leaderboard, Leaderboard};
pub use task::{Task, TaskOracle, TaskProtocol};

mod leaderboard;
mod task;

use crate::error::{Error, Result};
use crate::experiment::{mean_ci95, summarize, EpochResult};
use crate::learn::{LearnerSpec, RunSettings};
use crate::oracle::GraspOracle;
use crate::report::{write_trials_csv, Manifest, RunDir};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How to run a benchmark.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// The run folder to create (replaced if it exists).
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Longest wait for one answer of an `exec:` learner.
    pub learner_timeout: Duration,
}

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
    /// Per epoch, its mean hit rate (`null` where it failed): what paired intervals use.
    pub per_epoch_hit_rate: Vec<Option<f64>>,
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
    /// Epochs run per learner.
    pub epochs: usize,
    /// Master seed.
    pub seed: u64,
    /// Per learner key.
    pub learners: BTreeMap<String, LearnerScore>,
    /// Wall time of the learners' epochs, seconds.
    pub wall_s: f64,
    /// Attempts per second of wall time.
    pub attempts_per_s: f64,
}

impl BenchSummary {
    /// The number of failed epochs over all learners.
    pub fn failed_epochs(&self) -> usize {
        self.learners.values().map(|l| l.failed_epochs).sum()
    }
}

/// Runs `learners` on `task` and writes `summary.json`, `trials.csv` (completed epochs),
/// `task.json`, `manifest.json` and each child learner's stderr under `logs/` into the run
/// folder, atomically. A failed epoch is recorded, never fatal: check
/// [`BenchSummary::failed_epochs`].
pub fn run_bench(task: &Task, learners: &[LearnerSpec], options: &BenchOptions, progress: &(dyn Fn() + Sync)) -> Result<BenchSummary> {
    if learners.is_empty() {
        return Err(Error::InvalidParam { name: "learner".into(), value: "none".into(), expected: "at least one learner".into() });
    }
    if task.epochs == 0 {
        return Err(Error::InvalidParam { name: "epochs".into(), value: "0".into(), expected: "at least 1".into() });
    }
    let run = RunDir::create(&options.out)?;
    let settings = RunSettings { task: Some(task.id.clone()), timeout: options.learner_timeout, stderr_dir: Some(run.path().join("logs")) };
    let mut study = task.study();
    study.learners = learners.iter().map(|l| l.clone().with_settings(settings.clone())).collect();
    let grader = task.grader()?;
    let oracle: &dyn GraspOracle = grader.as_ref();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(options.threads).build().map_err(|e| Error::InvalidParam {
        name: "threads".into(),
        value: options.threads.to_string(),
        expected: e.to_string(),
    })?;
    let started = Instant::now();
    let each = pool.install(|| study.run_each(oracle, &study.objects, progress));
    let wall_s = started.elapsed().as_secs_f64();

    let mut failures: BTreeMap<String, Vec<FailedEpoch>> = BTreeMap::new();
    let mut done: Vec<EpochResult> = Vec::new();
    for (i, result) in each.into_iter().enumerate() {
        match result {
            Ok(r) => done.push(r),
            Err(e) => {
                let key = study.learners[i / study.epochs].key().to_string();
                failures.entry(key).or_default().push(FailedEpoch { epoch: (i % study.epochs) as u32, error: e.to_string() });
            }
        }
    }
    let summary = score(task, &study, &done, failures, wall_s);
    write_trials_csv(&run.path().join("trials.csv"), &done, &oracle.percept_names(), &oracle.action_space().names)?;
    run.write_json("summary.json", &summary)?;
    run.write_json("task.json", task)?;
    let files = ["summary.json", "trials.csv", "task.json", "manifest.json", "logs/"].map(String::from).to_vec();
    let manifest = Manifest::new("bench", &study, study.seed, pool.current_num_threads(), wall_s, files);
    run.write_json("manifest.json", &manifest)?;
    run.commit()?;
    Ok(summary)
}

/// The canonical scores of the completed epochs.
fn score(
    task: &Task,
    study: &crate::experiment::SimStudy,
    done: &[EpochResult],
    mut failures: BTreeMap<String, Vec<FailedEpoch>>,
    wall_s: f64,
) -> BenchSummary {
    let sim = summarize(study, done);
    let mut learners = BTreeMap::new();
    for spec in &study.learners {
        let key = spec.key();
        let failed = failures.remove(key).unwrap_or_default();
        let mut per_epoch = vec![None; study.epochs];
        for e in done.iter().filter(|e| e.learner == *spec) {
            per_epoch[e.epoch as usize] = Some(e.hit.iter().sum::<f64>() / e.hit.len().max(1) as f64);
        }
        let completed: Vec<f64> = per_epoch.iter().flatten().copied().collect();
        let curve = sim.learners.get(key).map(|l| l.cumulative_successes.clone()).unwrap_or_default();
        let score = LearnerScore {
            mean_hit_rate: sim.learners.get(key).map_or(f64::NAN, |l| l.mean_hit_rate),
            hit_rate_ci95: mean_ci95(&completed),
            cumulative_successes: task
                .checkpoints
                .iter()
                .filter(|&&c| c >= 1 && c <= curve.len())
                .map(|&c| Checkpoint { interaction: c, mean: curve[c - 1] })
                .collect(),
            normalized_score: None,
            failed_epochs: failed.len(),
            failures: failed,
            per_epoch_hit_rate: per_epoch,
        };
        learners.insert(key.to_string(), score);
    }
    let reference = |k: &str| learners.get(k).filter(|l: &&LearnerScore| l.failed_epochs == 0).map(|l| l.mean_hit_rate);
    if let (Some(random), Some(ceiling)) = (reference(LearnerSpec::RANDOM), reference("clairvoyant")) {
        for l in learners.values_mut() {
            l.normalized_score = (ceiling > random).then(|| (l.mean_hit_rate - random) / (ceiling - random));
        }
    }
    let attempts: usize = done.iter().map(|e| e.records.len()).sum();
    BenchSummary {
        task: task.id.clone(),
        task_hash: task.hash(),
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        commit: option_env!("GRASPBENCH_GIT_COMMIT").filter(|c| !c.is_empty()).map(String::from),
        epochs: study.epochs,
        seed: study.seed,
        learners,
        wall_s,
        attempts_per_s: attempts as f64 / wall_s.max(1e-9),
    }
}
