//! Experiment protocols. The section 3.4 simulation study is [`SimStudy`]: independent
//! epochs, each a fresh learner facing a stream of random objects, run in parallel with
//! rayon and collected in index order so results never depend on the thread count.

pub use crosscheck::{cross_check, summarize_cross_check, Agreement, BandSummary, CrossCheckRow};
pub use epoch::{run_epoch, run_epoch_with, EpochResult, Protocol, RecordKind, TrialRecord};
pub use lab::{
    mean_ci95, percentile_rank, prediction_interval95, run_range95, summarize_lab, LabConditionSummary, LabJob, LabObjectSummary, LabStudy,
    LabSummary, LabTrial, PAPER_CUMULATIVE,
};
pub use metrics::{student_t_interval, summarize, ClassificationComparison, LearnerSummary, SimSummary};
pub use perception::{
    scan_once, summarize_object, summarize_perception, PerceptionObjectSummary, PerceptionScan, PerceptionStudy, PerceptionSummary,
};
pub use score::{bench_summary, score_lab, score_sim, BenchSummary, Checkpoint, FailedEpoch, LearnerScore};
pub use session::{Episode, GraspSession};
pub use stream::{ObjectStream, Retirement};
pub use task::{Task, TaskProtocol, TaskStudy};

mod crosscheck;
mod epoch;
#[cfg(test)]
mod epoch_tests;
mod lab;
mod metrics;
mod perception;
mod score;
mod session;
mod stream;
mod task;

use crate::error::Result;
use crate::learn::{LearnerParams, LearnerSpec};
use crate::objects::{ObjectSource, RandomBoxes};
use crate::oracle::{GraspOracle, KinematicOracle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The section 3.4 simulation study as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimStudy {
    /// Master seed of every random stream.
    pub seed: u64,
    /// Independent epochs per learner (200 in the paper).
    pub epochs: usize,
    /// Interactions per epoch (300 in the paper). For open loop one interaction is one
    /// cycle of an exploration and a test action.
    pub interactions: usize,
    /// An object is replaced after this many interactions (10 in the paper)...
    pub max_attempts_per_object: usize,
    /// ...or after this many consecutive successes of the counted attempts (5).
    pub successes_to_retire: usize,
    /// Interactions counted in the classification test (250 in the paper).
    pub classification_window: usize,
    /// Learners compared.
    pub learners: Vec<LearnerSpec>,
    /// Their shared settings.
    pub learner_params: LearnerParams,
    /// The gripper model.
    pub oracle: KinematicOracle,
    /// The object distribution.
    pub objects: RandomBoxes,
}

impl Default for SimStudy {
    fn default() -> Self {
        SimStudy {
            seed: 1,
            epochs: 200,
            interactions: 300,
            max_attempts_per_object: 10,
            successes_to_retire: 5,
            classification_window: 250,
            learners: LearnerSpec::paper(),
            learner_params: LearnerParams::default(),
            oracle: KinematicOracle::default(),
            objects: RandomBoxes::default(),
        }
    }
}

impl SimStudy {
    /// Rejects configurations that cannot run, naming the field.
    pub fn check(&self) -> crate::Result<()> {
        let bad = |name: &str, value: String, expected: &str| {
            Err(crate::Error::InvalidParam { name: name.into(), value, expected: expected.into() })
        };
        if self.epochs == 0 {
            return bad("epochs", "0".into(), "at least 1");
        }
        if self.interactions == 0 {
            return bad("interactions", "0".into(), "at least 1");
        }
        if self.learners.is_empty() {
            return bad("learners", "none".into(), "at least one learner");
        }
        self.learner_params.check()?;
        if self.classification_window > self.interactions {
            return bad("classification_window", self.classification_window.to_string(), "at most the number of interactions");
        }
        Ok(())
    }

    /// The rules each epoch follows.
    pub fn protocol(&self) -> Protocol {
        Protocol {
            seed: self.seed,
            interactions: self.interactions,
            max_attempts_per_object: self.max_attempts_per_object,
            successes_to_retire: self.successes_to_retire,
            classification_probe: true,
            independent_test: true,
            learner_params: self.learner_params,
        }
    }

    /// Runs every (learner, epoch) pair in parallel on the current rayon pool, calling
    /// `progress` once per finished interaction. Results are ordered by learner, then epoch;
    /// the first failed epoch is the error.
    pub fn run(&self, progress: &(dyn Fn() + Sync)) -> Result<Vec<EpochResult>> {
        self.run_on(&self.oracle, &self.objects, progress)
    }

    /// [`run`](Self::run) with another oracle and object source than the study's own
    /// kinematic model and random boxes (the physics version of the study).
    pub fn run_on(&self, oracle: &dyn GraspOracle, objects: &dyn ObjectSource, progress: &(dyn Fn() + Sync)) -> Result<Vec<EpochResult>> {
        self.run_each(oracle, objects, progress).into_iter().collect()
    }

    /// Every (learner, epoch) pair's own result, failed epochs included: a learner that fails
    /// loses its epoch and nothing else. Ordered by learner, then epoch.
    pub fn run_each(&self, oracle: &dyn GraspOracle, objects: &dyn ObjectSource, progress: &(dyn Fn() + Sync)) -> Vec<Result<EpochResult>> {
        let jobs: Vec<(&LearnerSpec, u32)> = self.learners.iter().flat_map(|k| (0..self.epochs as u32).map(move |e| (k, e))).collect();
        let protocol = self.protocol();
        jobs.par_iter().map(|&(kind, epoch)| run_epoch_with(&protocol, kind, epoch, oracle, objects, progress)).collect()
    }

    /// Total number of interactions over all learners and epochs (the progress bar's length).
    pub fn total_interactions(&self) -> u64 {
        (self.learners.len() * self.epochs * self.interactions) as u64
    }
}
