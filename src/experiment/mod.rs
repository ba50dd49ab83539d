//! Experiment protocols: what each study computes, as data with its `check()`. The section
//! 3.4 simulation study is [`SimStudy`] (sim.rs: independent epochs, each a fresh learner
//! facing a stream of random objects, collected in index order so results never depend on
//! the thread count; sim_summary.rs: its numbers); the laboratory experiment is [`LabStudy`]
//! (lab.rs; lab_trial.rs: its trial record; lab_summary.rs: its numbers; lab_shape.rs: the
//! with/without-shape comparison); general statistics are in metrics.rs.

pub use crosscheck::{cross_check, summarize_cross_check, Agreement, BandSummary, CrossCheckRow, CrossCheckTrials};
pub use epoch::{run_epoch, run_epoch_with, EpochResult, Protocol, RecordKind, TrialRecord};
pub use lab::{LabJob, LabStudy};
pub use lab_shape::{compare_shape, LowPhiComparison, PairedDifference, PhiRegion, ShapeComparison};
pub use lab_summary::{matched_runs, summarize_lab, LabConditionSummary, LabObjectSummary, LabSummary, PAPER_CUMULATIVE};
pub use lab_trial::{LabTrial, LOW_PHI_LIMIT_DEG};
pub use metrics::{mean_ci95, percentile_rank, prediction_interval95, run_range95, student_t_interval};
pub use perception::{
    scan_once, summarize_object, summarize_perception, PerceptionObjectSummary, PerceptionScan, PerceptionStudy, PerceptionSummary,
};
pub use physics_check::{Criterion, PhysicsCheck, PhysicsCheckConfig};
pub use score::{bench_summary, counted, score_lab, score_sim, BenchSummary, Checkpoint, FailedEpoch, LearnerScore};
pub use session::{Episode, GraspSession};
pub use sim::{SimStudy, RANDOM_BOXES_LABEL};
pub use sim_summary::{summarize, ClassificationComparison, LearnerSummary, SimSummary};
pub use splits::{suite_scores, GeneralisationGap, ObjectScore, SplitScore, SuiteScores};
pub use stream::{ObjectStream, Retirement};
pub use task::{Task, TaskObjects, TaskProtocol, TaskStudy};
pub use task_file::FolderTask;
pub use task_rules::TaskRules;

mod crosscheck;
pub mod difficulty;
mod epoch;
#[cfg(test)]
mod epoch_tests;
mod lab;
mod lab_shape;
mod lab_summary;
#[cfg(test)]
mod lab_tests;
mod lab_trial;
mod metrics;
mod perception;
pub mod physics_check;
mod score;
mod session;
mod sim;
mod sim_summary;
mod splits;
mod stream;
mod task;
mod task_file;
mod task_levels;
mod task_objects;
mod task_physics_levels;
mod task_rules;
mod task_scenes;

/// Whether a summary's `merged_shards` says the run was not a merge (0: run in one process),
/// so that the field is written only for merged runs (sim, lab and bench summaries).
fn run_in_one_process(merged_shards: &usize) -> bool {
    *merged_shards == 0
}
