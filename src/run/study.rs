//! The shape every study has, as the run layer sees it: a configuration that a shard records
//! and a merge reads back, a check, a fixed list of jobs, and how the jobs' results become a
//! run folder. One generic run, shard runner and merge ([`super::runner`]) serve every
//! study; `graspbench merge` finds a study by its [`Study::KIND`] in one registration
//! ([`super::registry`]).

use super::build::Build;
use super::jobs::{JobResult, Jobs};
use super::rows::RowFiles;
use crate::error::Result;
use crate::report::RunDir;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A study: its configuration and [`check`](Study::check), its jobs, how their results are
/// summarised and written into a run folder, and its kind.
pub trait Study: Sized + Sync {
    /// Everything a run folder records about how it was made; every shard of a run holds it
    /// in `shard.json` (with the [`Build`]), and a merge rebuilds the study from it.
    type Config: Serialize + DeserializeOwned + PartialEq + Clone + Send + Sync;
    /// What one job produces (a job file's content).
    type Out: Serialize + DeserializeOwned + Send;
    /// The study's jobs, ready to run (they may borrow the study).
    type Jobs<'a>: Jobs<Out = Self::Out>
    where
        Self: 'a;
    /// What a finished run (or merge) hands back.
    type Output;
    /// `shard.json`'s `study`: the key a merge finds the study by.
    const KIND: &'static str;
    /// A shard folder's `manifest.json` `study`: the kind with `-shard` (`sim-shard`).
    const SHARD_STUDY: &'static str;
    /// The command that runs the study, for messages (`paper sim`).
    const COMMAND: &'static str;
    /// What the configuration holds, for the error when a resume does not match it.
    const CONFIG_FIELDS: &'static str;
    /// Whether a whole (unsharded) run checkpoints its jobs, so `--resume` finishes it (a
    /// shard always does).
    const RESUMABLE: bool = false;
    /// Whether a failed job is part of the results (a benchmark scores it) rather than the
    /// run's error.
    const KEEPS_FAILURES: bool = false;

    /// Rejects a configuration that cannot run, naming the field, before any work.
    fn check(&self) -> Result<()>;
    /// The run's configuration.
    fn config(&self) -> &Self::Config;
    /// The study a merge writes from the shards' configuration (it runs no job).
    fn from_config(config: Self::Config) -> Result<Self>;
    /// The graspbench that made `config` (a resume or a merge must be made by the same).
    fn build(config: &Self::Config) -> Build;
    /// The master seed, for the manifest.
    fn seed(&self) -> u64;
    /// The jobs; child learners write their stderr under `logs` (when the run keeps them).
    fn jobs(&self, logs: Option<&Path>) -> Result<Self::Jobs<'_>>;
    /// Summarises the jobs' results (in job order; failures only if
    /// [`KEEPS_FAILURES`](Study::KEEPS_FAILURES)) and writes and commits the run folder.
    fn write(&self, results: Vec<JobResult<Self::Out>>, run: RunDir, made: &RunMade) -> Result<Self::Output>;
}

/// How a run folder's results were made: timing and provenance, which the run folder
/// records beside the results.
#[derive(Debug, Clone)]
pub struct RunMade {
    /// Wall time of the jobs, s (a merge: the shards' summed wall time).
    pub wall_s: f64,
    /// Worker threads (a merge: 1).
    pub threads: usize,
    /// Jobs loaded from a checkpoint rather than run.
    pub resumed_jobs: usize,
    /// The shards a merge joined (0: one process).
    pub merged_shards: usize,
    /// When the run (or merge) started.
    pub started: Instant,
    /// Folders of child learners' stderr logs to copy into the run folder's `logs/`.
    pub logs: Vec<PathBuf>,
    /// Where the finished jobs' trial rows are, for studies whose jobs
    /// [stream them](super::Jobs::STREAMS_ROWS) (empty for the others).
    pub rows: RowFiles,
}

/// The results of the jobs that finished, in job order.
pub fn finished<T>(results: Vec<JobResult<T>>) -> Vec<T> {
    results.into_iter().filter_map(|r| r.ok()).collect()
}
