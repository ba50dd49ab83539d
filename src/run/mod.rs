//! The run layer: from a whole configuration to a committed run folder. Each entry point
//! checks the configuration first (every parameter by the `check()` of the type that owns
//! it, so a bad value fails before any work and names the field), builds the one thread pool
//! ([`thread_pool`]), runs the study's jobs on it, checkpoints where a study is long
//! ([`run_lab`]), and hands the results to [`crate::report`] to be written atomically.
//!
//! The command line only parses arguments into these options and prints what comes back;
//! the studies in [`crate::experiment`] only compute.

pub use bench::{merge_bench, run_bench, run_bench_shard, BenchOptions};
pub use checkpoint::CheckpointDir;
pub use crosscheck::{merge_crosscheck, run_crosscheck, run_crosscheck_shard, CrossCheckRunOptions, CrossCheckRunOutput, BANDS};
pub use lab::{merge_lab, run_lab, run_lab_shard, LabRunOptions, LabRunOutput};
pub use perception::{run_perception, PerceptionRunOptions, PerceptionRunOutput};
pub use physics_check::{run_physics_check, PhysicsCheckRunOptions, PhysicsCheckRunOutput};
pub use replays::ReplayOptions;
pub use shard::{machine_type, shard_machines, shard_study, Build, Shard, ShardReport, StudyKind};
pub use sim::{merge_sim, run_sim, run_sim_shard, SimObjects, SimRunOptions, SimRunOutput};
pub use suite::{build_procedural_suite, ProceduralSuiteOptions, Rejected, SuiteBuild};

mod bench;
mod checkpoint;
mod crosscheck;
mod lab;
mod perception;
mod physics_check;
mod replays;
mod shard;
mod sim;
mod suite;

use crate::error::{Error, Result};
use crate::experiment::BenchSummary;
use std::path::{Path, PathBuf};

/// What a merge wrote, by study.
#[derive(Debug, Clone)]
pub enum Merged {
    /// A benchmark run's summary.
    Bench(Box<BenchSummary>),
    /// A simulation run.
    Sim(Box<SimRunOutput>),
    /// A laboratory run.
    Lab(Box<LabRunOutput>),
    /// A cross-check.
    CrossCheck(Box<CrossCheckRunOutput>),
}

/// Merges the shard folders of one sharded run, of any study (each `shard.json` says which),
/// into the run folder at `out` that the unsharded run writes.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<Merged> {
    let Some(first) = shards.first() else {
        return Err(Error::InvalidParam { name: "shards".into(), value: "none".into(), expected: "at least one shard folder".into() });
    };
    Ok(match shard_study(first)? {
        StudyKind::Bench => Merged::Bench(Box::new(merge_bench(shards, out)?)),
        StudyKind::Sim => Merged::Sim(Box::new(merge_sim(shards, out)?)),
        StudyKind::Lab => Merged::Lab(Box::new(merge_lab(shards, out)?)),
        StudyKind::CrossCheck => Merged::CrossCheck(Box::new(merge_crosscheck(shards, out)?)),
    })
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
