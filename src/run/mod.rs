//! The run layer: from a whole configuration to a committed run folder. Each entry point
//! checks the configuration first (every parameter by the `check()` of the type that owns
//! it, so a bad value fails before any work and names the field), builds the one thread pool
//! ([`thread_pool`]), runs the study's jobs on it, checkpoints where a study is long
//! ([`run_lab`]), and hands the results to [`crate::report`] to be written atomically.
//!
//! The command line only parses arguments into these options and prints what comes back;
//! the studies in [`crate::experiment`] only compute.

pub use bench::{merge_bench, run_bench, run_bench_shard, BenchOptions, Shard, ShardReport};
pub use checkpoint::CheckpointDir;
pub use crosscheck::{run_crosscheck, CrossCheckRunOptions, CrossCheckRunOutput, BANDS};
pub use lab::{run_lab, LabRunOptions, LabRunOutput};
pub use perception::{run_perception, PerceptionRunOptions, PerceptionRunOutput};
pub use sim::{run_sim, PhysicsSim, SimRunOptions, SimRunOutput};

mod bench;
mod checkpoint;
mod crosscheck;
mod lab;
mod perception;
mod sim;

use crate::error::{Error, Result};

/// A rayon pool of `threads` workers (0: one per core). Every study runs on one, built here
/// and nowhere else, so results never depend on a global pool's size.
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| Error::InvalidParam {
        name: "threads".into(),
        value: threads.to_string(),
        expected: e.to_string(),
    })
}
