//! `--replay-dir DIR` on the studies: which trials are recorded, and their files.
//!
//! A job whose epoch (laboratory: run) is below [`ReplayOptions::runs`] runs on a
//! [`ReplayingOracle`], which keeps the job's first trials whose outcome matches; when the
//! job ends they are written into the folder (`<job>-<index>-<outcome>.json` and `.svg`,
//! and `.rrd` on request: [`crate::report::replays`]). Every other job runs on the bare
//! oracle and records nothing. The selection depends only on each trial's job, index and
//! outcome, so threads and shards never change it, and recording never changes a result.
//! A resumed run writes the replays of the jobs it runs, not of those it loads.

use crate::error::{Error, Result};
use crate::oracle::{GraspOracle, PhysicsOracle, ReplaySelection, ReplayingOracle};
use crate::report::recording::{check_python, python};
use crate::report::replays::{write_job_replays, ReplayFormat, ReplayJob};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The most trials a job keeps: a job holds its kept replays (up to a few MB each) until it
/// ends, one job per thread.
pub const MAX_REPLAYS_PER_JOB: usize = 100;

/// Where a study writes replays and which.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// The folder the files go to (created if missing; shared by the shards of a run).
    pub dir: PathBuf,
    /// Which trials of a recorded job are kept.
    pub selection: ReplaySelection,
    /// Jobs of the first `runs` epochs of each learner (laboratory: the first `runs` runs of
    /// each object and condition) are recorded; the others never are.
    pub runs: u32,
    /// Which files each kept trial becomes.
    pub format: ReplayFormat,
    /// The files written so far.
    written: Arc<Mutex<Vec<PathBuf>>>,
}

impl ReplayOptions {
    /// Replays of the trials `selection` keeps in the first `runs` epochs (or runs), into
    /// `dir` as `format` says.
    pub fn new(dir: PathBuf, selection: ReplaySelection, runs: u32, format: ReplayFormat) -> Self {
        ReplayOptions { dir, selection, runs, format, written: Arc::default() }
    }

    /// Rejects a selection that records nothing, and (for recordings) an interpreter that
    /// cannot write them, before anything runs.
    pub fn check(&self) -> Result<()> {
        let bad =
            |name: &str, value: String, expected: &str| Err(Error::InvalidParam { name: name.into(), value, expected: expected.into() });
        if !(1..=MAX_REPLAYS_PER_JOB).contains(&self.selection.first) {
            return bad("replay_first", self.selection.first.to_string(), &format!("from 1 to {MAX_REPLAYS_PER_JOB} trials per job"));
        }
        if self.runs == 0 {
            return bad("replay_runs", "0".into(), "at least 1 epoch or run");
        }
        if self.format == ReplayFormat::Rrd {
            check_python(&python(), &self.dir)?;
        }
        Ok(())
    }

    /// Every file written so far, sorted.
    pub fn written(&self) -> Vec<PathBuf> {
        let mut files = self.written.lock().unwrap_or_else(|e| e.into_inner()).clone();
        files.sort();
        files
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

/// `replays` is given for a study that is not graded by physics: an error naming the flag.
pub(super) fn needs_physics(study: &str) -> Error {
    Error::InvalidParam {
        name: "replay_dir".into(),
        value: study.into(),
        expected: "a study graded by the physics trial (paper lab, paper sim --oracle physics, a physics task)".into(),
    }
}

/// Runs one job through `run`, handing it `oracle` itself, or (when `replays` asks for this
/// job's epoch `job.epoch`) `physics` wrapped to record; then writes the job's replays.
pub(super) fn run_replayed<T>(
    replays: Option<&ReplayOptions>,
    oracle: &dyn GraspOracle,
    physics: Option<&PhysicsOracle>,
    job: &ReplayJob,
    run: impl FnOnce(&dyn GraspOracle) -> Result<T>,
) -> Result<T> {
    let (Some(replays), Some(physics)) = (replays, physics) else { return run(oracle) };
    if job.epoch >= replays.runs {
        return run(oracle);
    }
    let recording = ReplayingOracle::new(physics, replays.selection);
    let out = run(&recording)?;
    let files = write_job_replays(&replays.dir, &physics.spec, job, &recording.into_recorded(), replays.format)?;
    replays.written.lock().unwrap_or_else(|e| e.into_inner()).extend(files);
    Ok(out)
}
