//! The run layer: from a whole configuration to a committed run folder, for every study in
//! one shape. A study implements [`Study`] (its configuration and `check()`, its [`Jobs`],
//! how their results are summarised and written, its kind); [`run_study`] checks it, locks
//! the folder, builds the one thread pool ([`thread_pool`]), runs the jobs on it (checkpointed
//! when the study is resumable) and hands the results to the study's writer, which writes
//! through [`crate::report`] atomically. [`run_study_shard`] runs one shard of the jobs into a
//! shard folder and [`merge_study`] joins a complete set; `graspbench merge` finds the study
//! by the kind its shards name, in one [`Registry`].
//!
//! Each study's file holds its `Study` and the entry points that build it (`run_sim`,
//! `run_sim_shard`, `merge_sim`, …). The command line only parses arguments into these
//! options and prints what comes back; the studies in [`crate::experiment`] only compute.

pub use bench::{merge_bench, run_bench, run_bench_shard, BenchOptions, BenchStudy};
pub use build::Build;
pub use bundle::{pack, write_bundle, BinaryId, Bundle, LearnerIdentity, BUNDLE_FILES, BUNDLE_FORMAT};
pub use checkpoint::CheckpointDir;
pub use crosscheck::{
    merge_crosscheck, run_crosscheck, run_crosscheck_shard, CrossCheckRunOptions, CrossCheckRunOutput, CrossCheckStudy, BANDS,
};
pub use import::{find_urdfs, import_urdfs, Imported, NotImported, UrdfImport, UrdfImportOptions, IMPORT_RECORD};
pub use jobs::{JobResult, Jobs, Shard};
pub use lab::{merge_lab, run_lab, run_lab_shard, LabRunOptions, LabRunOutput, LabRunStudy};
pub use perception::{run_perception, run_perception_shard, PerceptionRunOptions, PerceptionRunOutput, PerceptionRunStudy};
pub use physics_check::{run_physics_check, PhysicsCheckRunOptions, PhysicsCheckRunOutput};
pub use registry::{Merged, Registry};
pub use replays::ReplayOptions;
pub use rows::RowFiles;
pub use runner::{merge_study, run_study, run_study_shard, RunPlace};
pub use shard::{machine_type, shard_machines, shard_study, ShardReport};
pub use sim::{merge_sim, run_sim, run_sim_shard, SimJob, SimObjects, SimRunOptions, SimRunOutput, SimRunStudy};
pub use study::{finished, RunMade, Study};
pub use suite::{build_folder_suite, build_procedural_suite, ProceduralSuiteOptions, Rejected, SuiteBuild, SuiteMeasurement};
pub use verify::{unpack, verify, Refusal, Verdict, Verification, VerifyOptions};

mod bench;
mod build;
mod bundle;
mod checkpoint;
mod crosscheck;
mod import;
mod jobs;
mod lab;
mod perception;
mod physics_check;
mod registry;
mod replays;
mod rows;
mod runner;
mod shard;
mod sim;
mod study;
mod suite;
mod verify;

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Merges the shard folders of one sharded run, of any of graspbench's studies (each
/// `shard.json` says which), into the run folder at `out` that the unsharded run writes.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<Merged> {
    Registry::builtin().merge(shards, out)
}

/// A rayon pool of `threads` workers (0: one per core). Every study runs on one, built here
/// and nowhere else, so results never depend on a global pool's size.
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| Error::InvalidParam {
        name: "threads".into(),
        value: threads.to_string(),
        expected: e.to_string(),
    })
}
