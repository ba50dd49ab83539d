//! A benchmark run: any learners on a versioned [`Task`], from configuration to a committed
//! run folder with one canonical score per learner. Learners in one run meet the same object
//! stream per epoch (common random numbers), so their differences pair.
//!
//! Every (learner, epoch) job is checkpointed ([`CheckpointDir`]) as it finishes. A job that
//! fails (a learner that crashes, hangs or lies) is recorded in the summary, never fatal to
//! the others; the checkpoint is kept while any job failed, so `--resume` reruns exactly the
//! failed and the unfinished jobs and writes what an uninterrupted, successful run writes.

use super::checkpoint::CheckpointDir;
use super::thread_pool;
use crate::error::{Error, Result};
use crate::experiment::{
    bench_summary, run_epoch_with, score_lab, score_sim, BenchSummary, EpochResult, FailedEpoch, LabStudy, LabTrial, LearnerScore,
    SimStudy, Task, TaskStudy,
};
use crate::files::OutputLock;
use crate::learn::{LearnerSpec, RunSettings};
use crate::objects::{LoadOptions, ObjectCatalog, ObjectsDir, RandomBoxes, TableObject};
use crate::oracle::{GraspOracle, OracleSpec};
use crate::report::{write_lab_trials_csv, write_trials_csv, Manifest, RunDir};
use crate::scene::SceneSpec;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How to run a benchmark.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// The run folder to create (replaced if it exists).
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Longest wait for one answer of an `exec:` learner.
    pub learner_timeout: Duration,
    /// Continue from the checkpoint of an earlier run of the same task and learners: only the
    /// jobs that failed or never finished run again.
    pub resume: bool,
}

/// What a checkpoint was made with: a resume must match it exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct BenchConfig {
    task: Task,
    learners: Vec<String>,
    crate_version: String,
    commit: Option<String>,
}

/// One (learner, epoch) job's result: what it produced, or why it failed.
type JobResult<T> = std::result::Result<T, String>;

/// Runs `learners` on `task` and writes `summary.json`, `trials.csv` (completed epochs),
/// `task.json`, `manifest.json` and each child learner's stderr under `logs/` into the run
/// folder, atomically. `progress` is called once per interaction (laboratory: per trial). A
/// failed epoch is recorded, never fatal: check [`BenchSummary::failed_epochs`].
pub fn run_bench(task: &Task, learners: &[LearnerSpec], options: &BenchOptions, progress: &(dyn Fn() + Sync)) -> Result<BenchSummary> {
    check(task, learners)?;
    let lock = OutputLock::acquire(&options.out)?;
    let pool = thread_pool(options.threads)?;
    let keys: Vec<String> = learners.iter().map(|l| l.key().to_string()).collect();
    let config = BenchConfig {
        task: task.clone(),
        learners: keys.clone(),
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        commit: option_env!("GRASPBENCH_GIT_COMMIT").filter(|c| !c.is_empty()).map(String::from),
    };
    let checkpoint = CheckpointDir::open(&options.out, &config, options.resume, "task definition, learners or graspbench version")?;
    let logs = checkpoint.dir().join("logs");
    let settings = RunSettings { task: Some(task.id.clone()), timeout: options.learner_timeout, stderr_dir: Some(logs.clone()) };
    let learners: Vec<LearnerSpec> = learners.iter().map(|l| l.clone().with_settings(settings.clone())).collect();
    let jobs: Vec<(usize, u32)> = (0..learners.len()).flat_map(|l| (0..task.epochs() as u32).map(move |e| (l, e))).collect();
    let run = RunDir::with_lock(lock)?;
    let started = Instant::now();
    let ctx = Jobs { learners: &learners, jobs: &jobs, checkpoint: &checkpoint, run: &run, progress };
    let ran = pool.install(|| match (&task.study, task.sim_study()) {
        (TaskStudy::Sim { oracle, objects, .. }, Some(study)) => run_sim_jobs(task, study, oracle, objects, &ctx),
        (TaskStudy::Lab { scene, objects, study }, _) => run_lab_jobs(task, scene, objects, study, &ctx),
        (TaskStudy::Sim { .. }, None) => {
            Err(Error::InvalidParam { name: "task".into(), value: task.id.clone(), expected: "a runnable study".into() })
        }
    })?;
    let wall_s = started.elapsed().as_secs_f64();
    let summary = bench_summary(task, ran.scores, ran.attempts, wall_s, ran.resumed);
    run.write_json("summary.json", &summary)?;
    run.write_json("task.json", task)?;
    copy_logs(&logs, &run.path().join("logs"))?;
    let files = ["summary.json", "trials.csv", "task.json", "manifest.json", "logs/"].map(String::from).to_vec();
    let manifest = Manifest::new("bench", &config, task.seed(), pool.current_num_threads(), wall_s, files);
    run.write_json("manifest.json", &manifest)?;
    run.commit()?;
    if summary.failed_epochs() == 0 {
        checkpoint.remove()?;
    }
    Ok(summary)
}

/// Rejects a run that cannot start: no learner, a learner twice, no epoch.
fn check(task: &Task, learners: &[LearnerSpec]) -> Result<()> {
    let bad = |name: &str, value: String, expected: &str| Err(Error::InvalidParam { name: name.into(), value, expected: expected.into() });
    if learners.is_empty() {
        return bad("learner", "none".into(), "at least one learner");
    }
    for (i, l) in learners.iter().enumerate() {
        if learners[..i].iter().any(|o| o.key() == l.key()) {
            return bad("learner", l.key().to_string(), "each learner once");
        }
    }
    if task.epochs() == 0 || task.interactions() == 0 {
        return bad("epochs", format!("{} × {}", task.epochs(), task.interactions()), "at least one epoch of one interaction");
    }
    if let TaskStudy::Lab { study, .. } = &task.study {
        study.check_protocol()?;
    }
    Ok(())
}

/// The jobs of a run and where they go.
struct Jobs<'a> {
    learners: &'a [LearnerSpec],
    jobs: &'a [(usize, u32)],
    checkpoint: &'a CheckpointDir,
    run: &'a RunDir,
    progress: &'a (dyn Fn() + Sync),
}

/// What the jobs of a run produced.
struct Ran {
    scores: BTreeMap<String, LearnerScore>,
    attempts: usize,
    resumed: usize,
}

/// Runs (or loads from the checkpoint) every job, in job order, recording failures by
/// learner key.
fn run_jobs<T: Serialize + serde::de::DeserializeOwned + Send>(
    ctx: &Jobs,
    ticks_per_job: usize,
    valid: impl Fn(&T, usize, u32) -> bool + Sync,
    job: impl Fn(usize, u32) -> Result<T> + Sync,
) -> Result<(Vec<JobResult<T>>, usize)> {
    let name = |l: usize, e: u32| format!("l{l}-e{e}");
    let loaded: Vec<Option<T>> = ctx.jobs.iter().map(|&(l, e)| ctx.checkpoint.load(&name(l, e), |t| valid(t, l, e))).collect();
    let resumed = loaded.iter().flatten().count();
    for _ in 0..resumed * ticks_per_job {
        (ctx.progress)();
    }
    let results = ctx
        .jobs
        .par_iter()
        .zip(loaded)
        .map(|(&(l, e), loaded)| match loaded {
            Some(done) => Ok(Ok(done)),
            None => match job(l, e) {
                Ok(done) => {
                    ctx.checkpoint.save(&name(l, e), &done)?;
                    Ok(Ok(done))
                }
                // The job fails, not the run (a failure to save it, a full disk, stops the run).
                Err(e) => Ok(Err(e.to_string())),
            },
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((results, resumed))
}

/// Failures by learner key, with each failed epoch's index.
fn failures_of<T>(learners: &[LearnerSpec], jobs: &[(usize, u32)], results: &[JobResult<T>]) -> BTreeMap<String, Vec<FailedEpoch>> {
    let mut failures: BTreeMap<String, Vec<FailedEpoch>> = BTreeMap::new();
    for (&(l, epoch), r) in jobs.iter().zip(results) {
        if let Err(error) = r {
            failures.entry(learners[l].key().to_string()).or_default().push(FailedEpoch { epoch, error: error.clone() });
        }
    }
    failures
}

/// The jobs of a simulation task: epochs of the section 3.4 protocol.
fn run_sim_jobs(task: &Task, mut study: SimStudy, oracle: &OracleSpec, objects: &RandomBoxes, ctx: &Jobs) -> Result<Ran> {
    let learners = ctx.learners;
    study.learners = learners.to_vec();
    let protocol = study.protocol();
    let grader: Box<dyn GraspOracle> = oracle.build();
    let valid =
        |r: &EpochResult, l: usize, e: u32| r.epoch == e && r.learner.key() == learners[l].key() && r.hit.len() == study.interactions;
    let (results, resumed) = run_jobs(ctx, study.interactions, valid, |l, e| {
        run_epoch_with(&protocol, &learners[l], e, grader.as_ref(), objects, ctx.progress)
    })?;
    let failures = failures_of(learners, ctx.jobs, &results);
    let done: Vec<EpochResult> = results.into_iter().flatten().collect();
    write_trials_csv(&ctx.run.path().join("trials.csv"), &done, &grader.percept_names(), &grader.action_space().names)?;
    let attempts = done.iter().map(|e| e.records.len()).sum();
    Ok(Ran { scores: score_sim(&study, &done, failures, &task.checkpoints), attempts, resumed })
}

/// The jobs of a laboratory task: epoch `e` is run `e % runs` on object `e / runs`.
fn run_lab_jobs(task: &Task, scene: &SceneSpec, names: &[String], study: &LabStudy, ctx: &Jobs) -> Result<Ran> {
    let learners = ctx.learners;
    let objects = embedded_objects(names)?;
    let oracle = study.oracle(scene);
    let runs = study.runs as u32;
    let valid = |t: &Vec<LabTrial>, _: usize, e: u32| t.len() == study.trials && t.iter().all(|t| t.run == e % runs);
    let (results, resumed) = run_jobs(ctx, study.trials, valid, |l, e| {
        study.run_learner(&oracle, &objects[(e / runs) as usize], &learners[l], e % runs, ctx.progress)
    })?;
    let failures = failures_of(learners, ctx.jobs, &results);
    let mut per_learner: Vec<Vec<Option<Vec<LabTrial>>>> = vec![Vec::new(); learners.len()];
    for (&(l, _), r) in ctx.jobs.iter().zip(results) {
        per_learner[l].push(r.ok());
    }
    let trials: Vec<LabTrial> = per_learner.iter().flatten().flatten().flatten().cloned().collect();
    write_lab_trials_csv(&ctx.run.path().join("trials.csv"), &trials)?;
    Ok(Ran { scores: score_lab(learners, &per_learner, failures, &task.checkpoints), attempts: trials.len(), resumed })
}

/// The objects called `names` among the ones built into graspbench (a task's objects never
/// depend on the working directory).
fn embedded_objects(names: &[String]) -> Result<Vec<TableObject>> {
    let dir = ObjectsDir::embedded()?;
    let catalog = ObjectCatalog::from_dir(dir.path(), &LoadOptions::default())?;
    names
        .iter()
        .map(|name| {
            let object = catalog.get(name).ok_or_else(|| Error::InvalidParam {
                name: "objects".into(),
                value: name.clone(),
                expected: "an object built into graspbench".into(),
            })?;
            Ok(TableObject::shaped(name, object.clone()))
        })
        .collect()
}

/// Copies the child learners' stderr logs into the run folder (an empty `logs/` when none ran).
fn copy_logs(from: &Path, to: &Path) -> Result<()> {
    fs::create_dir_all(to).map_err(|e| Error::io(to, e))?;
    let Ok(entries) = fs::read_dir(from) else { return Ok(()) };
    for entry in entries.flatten() {
        let target = to.join(entry.file_name());
        fs::copy(entry.path(), &target).map_err(|e| Error::io(&target, e))?;
    }
    Ok(())
}
