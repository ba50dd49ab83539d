//! A study's jobs and the one executor every run uses: a fixed list of independent jobs,
//! run in parallel on the current pool, each saved into a checkpoint as it finishes (when
//! the run keeps one), collected in job order so results never depend on the thread count;
//! and which of them one shard of a run owns ([`Shard`]).

use super::checkpoint::CheckpointDir;
use super::rows::RowSpool;
use crate::error::{Error, Result};
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// One part of a run split across machines: shard `index` of `count` (0-based) runs the jobs
/// whose position in the run's job list is `index` modulo `count`, so shards are balanced and
/// their jobs depend only on the configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, from 0.
    pub index: usize,
    /// How many shards the run is split into.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` (0 ≤ I < N).
    ///
    /// ```
    /// use graspbench::run::Shard;
    /// assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
    /// assert_eq!(Shard::parse("4/4").unwrap_err(), "shard '4/4': the index must be below the count (0/4 … 3/4)");
    /// ```
    pub fn parse(text: &str) -> std::result::Result<Shard, String> {
        let bad = |why: &str| format!("shard '{text}': {why}");
        let (i, n) = text.split_once('/').ok_or_else(|| bad("expected I/N, e.g. 0/4"))?;
        let index: usize = i.trim().parse().map_err(|_| bad("I is not a whole number"))?;
        let count: usize = n.trim().parse().map_err(|_| bad("N is not a whole number"))?;
        if count == 0 {
            return Err(bad("N must be at least 1"));
        }
        if index >= count {
            return Err(bad(&format!("the index must be below the count (0/{count} … {}/{count})", count - 1)));
        }
        Ok(Shard { index, count })
    }

    /// Whether the job at position `k` of the run's job list is this shard's.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// One job's result: what it produced, or why it failed.
pub type JobResult<T> = std::result::Result<T, String>;

/// Every job's result in job order (`None` for other shards' jobs), and how many were loaded
/// from the checkpoint.
pub(super) type Executed<T> = (Vec<Option<JobResult<T>>>, usize);

/// A study's fixed list of independent jobs, as runs, shards and checkpoints see it.
pub trait Jobs: Sync {
    /// What one job produces (a job file's content).
    type Out: Serialize + DeserializeOwned + Send;
    /// The jobs' names in job order (job files are `<name>.toml`).
    fn names(&self) -> &[String];
    /// Runs job `k`, calling `progress` as it goes. An error fails this job only.
    fn run(&self, k: usize, progress: &(dyn Fn() + Sync)) -> Result<Self::Out>;
    /// Whether a stored result is the one job `k` of this run produces.
    fn valid(&self, k: usize, out: &Self::Out) -> bool;
    /// Progress ticks one finished job stands for (loaded jobs tick at once).
    fn ticks(&self, out: &Self::Out) -> usize;

    /// Whether the jobs' trial rows stream to disk ([`super::rows`]): each finished job's
    /// [`take_rows`](Jobs::take_rows) goes to a file of its own, and the run keeps only what
    /// is left of the result. Studies whose summaries need every row keep them (the default).
    fn streams_rows(&self) -> bool {
        false
    }

    /// Takes the trial rows out of a finished job's result, as the lines they add to the
    /// run's `trials.csv`, leaving the summaries the run needs (asked only of jobs that
    /// [stream them](Jobs::streams_rows)); `None`: the result keeps its rows (the default).
    fn take_rows(&self, _out: &mut Self::Out) -> Result<Option<Vec<u8>>> {
        Ok(None)
    }
}

/// Runs (or loads from `checkpoint`, when the run keeps one) every job of `shard` (all
/// without one), in job order, saving each into the checkpoint as it finishes; `None` for
/// other shards' jobs. With a `rows` spool (jobs that [stream rows](Jobs::streams_rows)) each
/// finished job's trial rows are written there first ([`Jobs::take_rows`]), and a
/// checkpointed job loads only if its rows are there too.
/// A job that fails is recorded, never fatal to the others; a checkpoint or rows file that
/// cannot be written stops the run. Also returns how many jobs were loaded.
pub(super) fn execute<J: Jobs>(
    jobs: &J,
    checkpoint: Option<&CheckpointDir>,
    rows: Option<&RowSpool>,
    shard: Option<Shard>,
    progress: &(dyn Fn() + Sync),
) -> Result<Executed<J::Out>> {
    let mine = |k: usize| shard.is_none_or(|s| s.owns(k));
    let names = jobs.names();
    let has_rows = |k: usize| rows.is_none_or(|r| r.has(&names[k]));
    let load = |k: usize| checkpoint.filter(|_| has_rows(k)).and_then(|c| c.load(&names[k], |o| jobs.valid(k, o)));
    let loaded: Vec<Option<J::Out>> = (0..names.len()).map(|k| mine(k).then(|| load(k)).flatten()).collect();
    let resumed = loaded.iter().flatten().count();
    for _ in 0..loaded.iter().flatten().map(|o| jobs.ticks(o)).sum::<usize>() {
        progress();
    }
    let results = loaded
        .into_par_iter()
        .enumerate()
        .map(|(k, loaded)| match loaded {
            Some(done) => Ok(Some(Ok(done))),
            None if !mine(k) => Ok(None),
            None => match jobs.run(k, progress) {
                Ok(done) => keep(jobs, &names[k], done, checkpoint, rows).map(|done| Some(Ok(done))),
                Err(e) => Ok(Some(Err(e.to_string()))),
            },
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((results, resumed))
}

/// Keeps a finished job: its trial rows into the `rows` spool (jobs that stream them), then
/// what is left of its result into the checkpoint (a job loads only if both are there).
fn keep<J: Jobs>(jobs: &J, name: &str, mut done: J::Out, checkpoint: Option<&CheckpointDir>, rows: Option<&RowSpool>) -> Result<J::Out> {
    if let Some(rows) = rows {
        if let Some(lines) = jobs.take_rows(&mut done)? {
            rows.save(name, &lines)?;
        }
    }
    if let Some(checkpoint) = checkpoint {
        checkpoint.save(name, &done)?;
    }
    Ok(done)
}

/// The results of a whole (unsharded) run, or the first failure in job order as the error.
pub(super) fn all_done<T>(results: Vec<JobResult<T>>, names: &[String]) -> Result<Vec<T>> {
    results.into_iter().zip(names).map(|(r, name)| r.map_err(|why| Error::JobFailed { job: name.clone(), reason: why })).collect()
}
