//! The one run, the one shard runner and the one merge, for any [`Study`].
//!
//! - [`run_study`]: check, lock the folder, build the pool, run the jobs (checkpointed when
//!   the study is [`RESUMABLE`](Study::RESUMABLE)), write the run folder;
//! - [`run_study_shard`]: the same for the jobs of one shard, always checkpointed, into a
//!   shard folder ([`super::shard`]);
//! - [`merge_study`]: a complete set of shard folders into the run folder [`run_study`]
//!   writes (timing aside).

use super::checkpoint::CheckpointDir;
use super::jobs::{all_done, execute, Jobs, Shard};
use super::rows::{RowFiles, RowSpool, ROWS_DIR};
use super::shard::{write_shard, ShardHead, ShardReport, ShardSet};
use super::study::{RunMade, Study};
use super::thread_pool;
use crate::error::Result;
use crate::files::OutputLock;
use crate::report::RunDir;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where a study runs: its folder, its threads, and whether it continues a checkpoint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunPlace {
    /// The run (or shard) folder to create (replaced if it exists).
    pub out: PathBuf,
    /// Worker threads; 0 uses one per core. Results do not depend on it.
    pub threads: usize,
    /// Continue from the checkpoint an interrupted run (or shard) of the same configuration
    /// left (a study that is not [`RESUMABLE`](Study::RESUMABLE) checkpoints only shards).
    pub resume: bool,
}

/// Runs every job of `study` at `place` and writes its run folder, atomically. `progress`
/// is called as the jobs go (the study says per what).
pub fn run_study<S: Study>(study: &S, place: &RunPlace, progress: &(dyn Fn() + Sync)) -> Result<S::Output> {
    let started = Instant::now();
    study.check()?;
    // Locked before the study runs: a second run for this folder stops here, not at the end.
    let run = RunDir::with_lock(OutputLock::acquire(&place.out)?)?;
    let pool = thread_pool(place.threads)?;
    let checkpoint =
        if S::RESUMABLE { Some(CheckpointDir::open(&place.out, study.config(), place.resume, S::CONFIG_FIELDS)?) } else { None };
    let logs = checkpoint.as_ref().map(|c| c.dir().join("logs"));
    let jobs = study.jobs(logs.as_deref())?;
    let rows = row_spool(&jobs, &place.out, checkpoint.as_ref())?;
    let ran = Instant::now();
    let (results, resumed_jobs) = pool.install(|| execute(&jobs, checkpoint.as_ref(), rows.as_ref(), None, progress))?;
    let wall_s = ran.elapsed().as_secs_f64();
    let results: Vec<_> = results.into_iter().flatten().collect();
    let results = if S::KEEPS_FAILURES { results } else { all_done(results, jobs.names())?.into_iter().map(Ok).collect() };
    let failed = results.iter().any(|r| r.is_err());
    let made = RunMade {
        wall_s,
        threads: pool.current_num_threads(),
        resumed_jobs,
        merged_shards: 0,
        started,
        logs: logs.into_iter().collect(),
        rows: RowFiles::new(rows.iter().map(|r| r.dir().to_path_buf()).collect()),
    };
    let output = study.write(results, run, &made)?;
    drop(rows);
    if let Some(checkpoint) = checkpoint.filter(|_| !failed) {
        checkpoint.remove()?;
    }
    Ok(output)
}

/// Runs shard `shard` of the run [`run_study`] would make into a shard folder at
/// `place.out`, checkpointing each job (`place.resume` continues a killed shard);
/// [`merge_study`] joins the shards.
pub fn run_study_shard<S: Study>(study: &S, place: &RunPlace, shard: Shard, progress: &(dyn Fn() + Sync)) -> Result<ShardReport> {
    study.check()?;
    let lock = OutputLock::acquire(&place.out)?;
    let pool = thread_pool(place.threads)?;
    let checkpoint = CheckpointDir::open(&place.out, &(study.config().clone(), shard), place.resume, S::CONFIG_FIELDS)?;
    let run = RunDir::with_lock(lock)?;
    let logs = checkpoint.dir().join("logs");
    let jobs = study.jobs(Some(&logs))?;
    let rows = row_spool(&jobs, &place.out, Some(&checkpoint))?;
    let started = Instant::now();
    let (results, _) = pool.install(|| execute(&jobs, Some(&checkpoint), rows.as_ref(), Some(shard), progress))?;
    let head = ShardHead {
        kind: S::KIND,
        manifest_study: S::SHARD_STUDY,
        config: study.config(),
        shard,
        seed: study.seed(),
        wall_s: started.elapsed().as_secs_f64(),
    };
    let report = write_shard(&head, jobs.names(), results, &logs, rows.as_ref(), run, pool.current_num_threads())?;
    if report.failed.is_empty() {
        checkpoint.remove()?;
    }
    Ok(report)
}

/// Merges the shard folders of one run of `S` into the run folder at `out`: the one
/// [`run_study`] writes (timing aside). A shard of another study or configuration, a shard
/// given twice, a missing shard, one made by another graspbench, or one that lacks or failed
/// one of its jobs (unless the study keeps failures) is an error naming the folder.
pub fn merge_study<S: Study>(shards: &[PathBuf], out: &Path) -> Result<S::Output> {
    let started = Instant::now();
    let set: ShardSet<S::Config> = ShardSet::read(shards, S::KIND, S::COMMAND)?;
    let config = set.config().clone();
    set.check_build(&S::build(&config))?;
    let lock = OutputLock::acquire(out)?;
    let study = S::from_config(config)?;
    let jobs = study.jobs(None)?;
    let results = set.collect(&jobs, S::KEEPS_FAILURES)?;
    drop(jobs);
    let logs = set.dirs().map(|d| d.join("logs")).collect();
    let rows = RowFiles::new(set.dirs().map(|d| d.join(ROWS_DIR)).collect());
    let made = RunMade { wall_s: set.wall_s(), threads: 1, resumed_jobs: 0, merged_shards: set.len(), started, logs, rows };
    study.write(results, RunDir::with_lock(lock)?, &made)
}

/// Where a run of `jobs` at `out` writes its trial rows: into its checkpoint, which a resume
/// reads them back from, else into a hidden folder beside `out` that goes with the run; none
/// when the jobs keep their rows in their results.
fn row_spool<J: Jobs>(jobs: &J, out: &Path, checkpoint: Option<&CheckpointDir>) -> Result<Option<RowSpool>> {
    if !jobs.streams_rows() {
        return Ok(None);
    }
    match checkpoint {
        Some(c) => RowSpool::at(c.dir().join(ROWS_DIR)).map(Some),
        None => RowSpool::beside(out).map(Some),
    }
}
