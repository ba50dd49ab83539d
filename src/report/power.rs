//! `graspbench power`: from a benchmark run's per-epoch hit rates, how many paired epochs
//! detect a difference `delta` between each learner and a reference learner at a given level
//! and power, and what difference the run's own epochs detect ([`crate::stats::power`]).

use super::leaderboard::read_summary;
use crate::error::{Error, Result};
use crate::stats::{epochs_needed, minimum_detectable_difference, sample_sd};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One learner against the reference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PowerRow {
    /// The learner's key.
    pub learner: String,
    /// Epochs where both completed.
    pub paired_epochs: usize,
    /// Mean per-epoch difference (learner − reference).
    pub observed_difference: f64,
    /// Standard deviation of the per-epoch differences: the variance the answer rests on.
    pub sd_difference: f64,
    /// The difference the run's paired epochs detect at the level and power asked.
    pub minimum_detectable_difference: f64,
    /// Paired epochs that detect `delta` (`null` where the differences do not vary).
    pub epochs_needed: Option<usize>,
}

/// The answer for one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PowerReport {
    /// The run folder whose variance was used.
    pub run: PathBuf,
    /// The task's id.
    pub task: String,
    /// The reference learner.
    pub versus: String,
    /// The difference of hit rates to detect.
    pub delta: f64,
    /// Two-sided significance level.
    pub level: f64,
    /// Power.
    pub power: f64,
    /// One row per other learner of the run, by key.
    pub rows: Vec<PowerRow>,
}

/// Reads `run`'s `summary.json` (a benchmark run of task `task`) and answers for every
/// learner against `versus`. Errors name the run, the task, the learner or the flag.
pub fn power_analysis(run: &Path, task: &str, versus: &str, delta: f64, level: f64, power: f64) -> Result<PowerReport> {
    // The flags are checked once, on a unit variance.
    epochs_needed(1.0, delta, level, power)?;
    let summary = read_summary(run)?;
    if summary.task != task {
        return Err(Error::Results {
            path: run.join("summary.json"),
            reason: format!("a run of task {}, not of {task}: its variance says nothing about {task}", summary.task),
        });
    }
    let reference = summary.learners.get(versus).ok_or_else(|| Error::InvalidParam {
        name: "versus".into(),
        value: versus.into(),
        expected: format!("a learner of {}: {}", run.display(), summary.learners.keys().cloned().collect::<Vec<_>>().join(", ")),
    })?;
    let rows = summary
        .learners
        .iter()
        .filter(|(key, _)| key.as_str() != versus)
        .map(|(key, score)| {
            let diffs: Vec<f64> =
                score.per_epoch_hit_rate.iter().zip(&reference.per_epoch_hit_rate).filter_map(|(a, b)| Some((*a)? - (*b)?)).collect();
            let sd = sample_sd(&diffs);
            PowerRow {
                learner: key.clone(),
                paired_epochs: diffs.len(),
                observed_difference: diffs.iter().sum::<f64>() / diffs.len() as f64,
                sd_difference: sd,
                minimum_detectable_difference: minimum_detectable_difference(sd, diffs.len(), level, power),
                epochs_needed: epochs_needed(sd, delta, level, power).ok(),
            }
        })
        .collect();
    Ok(PowerReport { run: run.to_path_buf(), task: task.into(), versus: versus.into(), delta, level, power, rows })
}
