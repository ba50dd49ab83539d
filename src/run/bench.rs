//! A benchmark run: any learners on a versioned [`Task`], from configuration to a committed
//! run folder with one canonical score per learner. Learners in one run meet the same object
//! stream per epoch (common random numbers), so their differences pair.
//!
//! A run is a fixed list of (learner, epoch) jobs that depends only on the configuration.
//! Every job is checkpointed ([`CheckpointDir`]) as it finishes. A job that fails (a learner
//! that crashes, hangs or lies) is recorded in the summary, never fatal to the others; the
//! checkpoint is kept while any job failed, so `--resume` reruns exactly the failed and the
//! unfinished jobs and writes what an uninterrupted, successful run writes.
//!
//! Across machines, shard `I/N` ([`run_bench_shard`]) runs the jobs `k` with `k mod N = I`
//! and writes a shard folder; [`merge_bench`] checks that shards of one configuration cover
//! every job exactly once and writes the run folder the unsharded run writes.

use super::checkpoint::CheckpointDir;
use super::replays::{needs_physics, run_replayed, ReplayOptions};
use super::shard::{copy_logs, execute, run_shard, Build, JobResult, Jobs, ShardHead, ShardReport, ShardSet, StudyKind};
use super::{thread_pool, Shard};
use crate::error::{Error, Result};
use crate::experiment::{
    bench_summary, run_epoch_with, score_lab, score_sim, BenchSummary, EpochResult, FailedEpoch, LabStudy, LabTrial, LearnerScore,
    Protocol, SimStudy, Task, TaskStudy,
};
use crate::files::OutputLock;
use crate::learn::{LearnerSpec, RunSettings};
use crate::objects::{LoadOptions, ObjectCatalog, ObjectsDir, RandomBoxes, TableObject};
use crate::oracle::{GraspOracle, PhysicsOracle};
use crate::report::replays::ReplayJob;
use crate::report::{write_lab_trials_csv, write_trials_csv, Manifest, RunDir};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How to run a benchmark.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// The run folder to create (replaced if it exists); a shard's folder for a shard.
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Longest wait for one answer of an `exec:` learner.
    pub learner_timeout: Duration,
    /// The maths libraries' thread count in an `exec:` learner's environment
    /// ([`RunSettings::child_threads`]; `None`: its environment as it is).
    pub learner_threads: Option<u32>,
    /// Continue from the checkpoint of an earlier run of the same task and learners: only the
    /// jobs that failed or never finished run again.
    pub resume: bool,
    /// Replays of some trials (`--replay-dir`; physics tasks only), or none.
    pub replays: Option<ReplayOptions>,
}

/// What a run is made with: a resume or a merge must match it exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct BenchConfig {
    task: Task,
    learners: Vec<String>,
    crate_version: String,
    commit: Option<String>,
}

/// What one job produces, by kind of task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum JobOut {
    /// An epoch of the section 3.4 protocol.
    Sim(EpochResult),
    /// A laboratory run's trials.
    Lab(Vec<LabTrial>),
}

/// How a task's jobs run and score.
enum Kind {
    Sim { study: SimStudy, protocol: Protocol, grader: Box<dyn GraspOracle>, physics: Option<Box<PhysicsOracle>>, objects: RandomBoxes },
    Lab { study: LabStudy, oracle: Box<PhysicsOracle>, objects: Vec<TableObject> },
}

/// Everything a run of `task` needs before its jobs start.
struct Plan {
    task: Task,
    config: BenchConfig,
    learners: Vec<LearnerSpec>,
    jobs: Vec<(usize, u32)>,
    /// The jobs' names (`l<learner>-e<epoch>`), in job order.
    names: Vec<String>,
    kind: Kind,
    /// Which trials to record, if any.
    replays: Option<ReplayOptions>,
}

const CONFIG_FIELDS: &str = "task definition, learners or graspbench version";

/// Runs `learners` on `task` and writes `summary.json`, `trials.csv` (completed epochs),
/// `task.json`, `manifest.json` and each child learner's stderr under `logs/` into the run
/// folder, atomically. `progress` is called once per interaction (laboratory: per trial). A
/// failed epoch is recorded, never fatal: check [`BenchSummary::failed_epochs`].
pub fn run_bench(task: &Task, learners: &[LearnerSpec], options: &BenchOptions, progress: &(dyn Fn() + Sync)) -> Result<BenchSummary> {
    let lock = OutputLock::acquire(&options.out)?;
    let pool = thread_pool(options.threads)?;
    let (plan, checkpoint) = prepare(task, learners, options, true)?;
    let run = RunDir::with_lock(lock)?;
    let started = Instant::now();
    let (results, resumed) = pool.install(|| execute(&plan, &checkpoint, None, progress))?;
    let results: Vec<JobResult<JobOut>> = results.into_iter().flatten().collect();
    let wall_s = started.elapsed().as_secs_f64();
    let timing = Timing { wall_s, resumed, threads: pool.current_num_threads(), merged_shards: 0 };
    let summary = write_run(&plan, results, &run, timing)?;
    copy_logs(&checkpoint.dir().join("logs"), &run.path().join("logs"))?;
    run.commit()?;
    if summary.failed_epochs() == 0 {
        checkpoint.remove()?;
    }
    Ok(summary)
}

/// Runs shard `shard` of the run [`run_bench`] would make and writes its shard folder
/// (`shard.json`, `jobs/`, `logs/`, `manifest.json`) at `options.out`, atomically. Resumable
/// like a whole run. [`merge_bench`] turns a complete set of shards into the run folder.
pub fn run_bench_shard(
    task: &Task,
    learners: &[LearnerSpec],
    options: &BenchOptions,
    shard: Shard,
    progress: &(dyn Fn() + Sync),
) -> Result<ShardReport> {
    let lock = OutputLock::acquire(&options.out)?;
    let pool = thread_pool(options.threads)?;
    let (plan, checkpoint) = prepare(task, learners, options, true)?;
    let run = RunDir::with_lock(lock)?;
    let head = ShardHead { study: StudyKind::Bench, config: &plan.config, shard, seed: task.seed() };
    run_shard(&head, &plan, checkpoint, run, &pool, progress)
}

/// Merges shard folders of one benchmark run into the run folder at `out`: the same
/// `summary.json` (timing aside), `trials.csv`, `task.json` and logs the unsharded run
/// writes. A shard of another configuration, a shard given twice, a missing shard or a shard
/// that lacks one of its jobs is an error naming it.
pub fn merge_bench(shards: &[PathBuf], out: &Path) -> Result<BenchSummary> {
    let set: ShardSet<BenchConfig> = ShardSet::read(shards, StudyKind::Bench)?;
    let config = set.config().clone();
    let learners = config
        .learners
        .iter()
        .map(|key| LearnerSpec::parse(key).map_err(|e| Error::Results { path: set.first_dir().to_path_buf(), reason: e.to_string() }))
        .collect::<Result<Vec<_>>>()?;
    let lock = OutputLock::acquire(out)?;
    let plan = plan(&config.task, &learners, false)?;
    set.check_build(&Build { crate_version: config.crate_version.clone(), commit: config.commit.clone() })?;
    let results = set.collect(&plan, true)?;
    let run = RunDir::with_lock(lock)?;
    // The shards' summed wall time: attempts per second of one shard's worth of machine.
    let summary = write_run(&plan, results, &run, Timing { wall_s: set.wall_s(), resumed: 0, threads: 1, merged_shards: set.len() })?;
    for dir in set.dirs() {
        copy_logs(&dir.join("logs"), &run.path().join("logs"))?;
    }
    run.commit()?;
    Ok(summary)
}

/// Checks the configuration, opens the checkpoint and plans the jobs.
fn prepare(task: &Task, learners: &[LearnerSpec], options: &BenchOptions, load_objects: bool) -> Result<(Plan, CheckpointDir)> {
    let mut plan = plan(task, learners, load_objects)?;
    if let Some(replays) = &options.replays {
        if matches!(plan.kind, Kind::Sim { physics: None, .. }) {
            return Err(needs_physics(&format!("task {}", task.id)));
        }
        replays.check()?;
        plan.replays = Some(replays.clone());
    }
    let checkpoint = CheckpointDir::open(&options.out, &plan.config, options.resume, CONFIG_FIELDS)?;
    let settings = RunSettings {
        task: Some(task.id.clone()),
        timeout: options.learner_timeout,
        stderr_dir: Some(checkpoint.dir().join("logs")),
        child_threads: options.learner_threads,
    };
    plan.learners = plan.learners.into_iter().map(|l| l.with_settings(settings.clone())).collect();
    Ok((plan, checkpoint))
}

/// The run's configuration, its job list (learner-major) and how its jobs run.
fn plan(task: &Task, learners: &[LearnerSpec], load_objects: bool) -> Result<Plan> {
    check(task, learners)?;
    let build = Build::current();
    let config = BenchConfig {
        task: task.clone(),
        // The specs as written (a label and the command line), so a merge parses them back.
        learners: learners.iter().map(|l| l.text().to_string()).collect(),
        crate_version: build.crate_version,
        commit: build.commit,
    };
    let jobs: Vec<(usize, u32)> = (0..learners.len()).flat_map(|l| (0..task.epochs() as u32).map(move |e| (l, e))).collect();
    let names = jobs.iter().map(|&(l, e)| format!("l{l}-e{e}")).collect();
    let kind = match (&task.study, task.sim_study()) {
        (TaskStudy::Sim { oracle, objects, .. }, Some(mut study)) => {
            study.learners = learners.to_vec();
            Kind::Sim {
                protocol: study.protocol(),
                study,
                grader: oracle.build(),
                physics: oracle.physics().map(Box::new),
                objects: *objects,
            }
        }
        (TaskStudy::Lab { scene, objects, study }, _) => Kind::Lab {
            study: study.clone(),
            oracle: Box::new(study.oracle(scene)),
            objects: if load_objects { embedded_objects(objects)? } else { Vec::new() },
        },
        (TaskStudy::Sim { .. }, None) => {
            return Err(Error::InvalidParam { name: "task".into(), value: task.id.clone(), expected: "a runnable study".into() })
        }
    };
    Ok(Plan { task: task.clone(), config, learners: learners.to_vec(), jobs, names, kind, replays: None })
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

/// A benchmark's jobs: (learner, epoch), learner-major.
impl Jobs for Plan {
    type Out = JobOut;

    fn names(&self) -> &[String] {
        &self.names
    }

    fn run(&self, k: usize, progress: &(dyn Fn() + Sync)) -> Result<JobOut> {
        let (l, e) = self.jobs[k];
        let learner = &self.learners[l];
        let replay_job = ReplayJob { study: "bench", name: &self.names[k], learner: learner.key(), epoch: self.kind.run_of(e) };
        let (oracle, physics): (&dyn GraspOracle, _) = match &self.kind {
            Kind::Sim { grader, physics, .. } => (grader.as_ref(), physics.as_deref()),
            Kind::Lab { oracle, .. } => (oracle.as_ref(), Some(oracle.as_ref())),
        };
        run_replayed(self.replays.as_ref(), oracle, physics, &replay_job, |oracle| self.kind.run(oracle, learner, e, progress))
    }

    fn valid(&self, k: usize, out: &JobOut) -> bool {
        let (l, e) = self.jobs[k];
        self.kind.valid(out, &self.learners, l, e)
    }

    fn ticks(&self, _: &JobOut) -> usize {
        self.kind.ticks()
    }
}

impl Kind {
    /// Progress ticks per job.
    fn ticks(&self) -> usize {
        match self {
            Kind::Sim { study, .. } => study.interactions,
            Kind::Lab { study, .. } => study.trials,
        }
    }

    /// The epoch of job epoch `e` for the replays' selection (laboratory: its run, `e % runs`).
    fn run_of(&self, e: u32) -> u32 {
        match self {
            Kind::Sim { .. } => e,
            Kind::Lab { study, .. } => e % study.runs as u32,
        }
    }

    /// Runs `learner`'s epoch `e` (laboratory: run `e % runs` on object `e / runs`) on
    /// `oracle` (the task's, or it wrapped to record replays).
    fn run(&self, oracle: &dyn GraspOracle, learner: &LearnerSpec, e: u32, progress: &(dyn Fn() + Sync)) -> Result<JobOut> {
        match self {
            Kind::Sim { protocol, objects, .. } => run_epoch_with(protocol, learner, e, oracle, objects, progress).map(JobOut::Sim),
            Kind::Lab { study, objects, .. } => {
                let runs = study.runs as u32;
                let object = objects.get((e / runs) as usize).ok_or_else(|| Error::InvalidParam {
                    name: "objects".into(),
                    value: format!("epoch {e}"),
                    expected: "an object for every epoch (objects were not loaded)".into(),
                })?;
                study.run_learner(oracle, object, learner, e % runs, progress).map(JobOut::Lab)
            }
        }
    }

    /// Whether a stored job result is the one job (`l`, `e`) of this run would produce.
    fn valid(&self, out: &JobOut, learners: &[LearnerSpec], l: usize, e: u32) -> bool {
        match (self, out) {
            (Kind::Sim { study, .. }, JobOut::Sim(r)) => {
                r.epoch == e && r.learner.key() == learners[l].key() && r.hit.len() == study.interactions
            }
            (Kind::Lab { study, .. }, JobOut::Lab(t)) => {
                t.len() == study.trials && t.iter().all(|t| t.run == e % study.runs as u32 && t.condition == learners[l].key())
            }
            _ => false,
        }
    }
}

/// How a run's results were timed: its wall time, epochs resumed from a checkpoint, threads,
/// and the shards a merge joined (0: one process).
struct Timing {
    wall_s: f64,
    resumed: usize,
    threads: usize,
    merged_shards: usize,
}

/// Scores the jobs' results and writes `trials.csv`, `summary.json`, `task.json` and
/// `manifest.json` into `run`.
fn write_run(plan: &Plan, results: Vec<JobResult<JobOut>>, run: &RunDir, timing: Timing) -> Result<BenchSummary> {
    let Timing { wall_s, resumed, threads, merged_shards } = timing;
    let mut failures: BTreeMap<String, Vec<FailedEpoch>> = BTreeMap::new();
    for (&(l, epoch), r) in plan.jobs.iter().zip(&results) {
        if let Err(error) = r {
            failures.entry(plan.learners[l].key().to_string()).or_default().push(FailedEpoch { epoch, error: error.clone() });
        }
    }
    let csv = run.path().join("trials.csv");
    let (scores, attempts): (BTreeMap<String, LearnerScore>, usize) = match &plan.kind {
        Kind::Sim { study, grader, .. } => {
            let done: Vec<EpochResult> = results
                .into_iter()
                .filter_map(|r| match r {
                    Ok(JobOut::Sim(e)) => Some(e),
                    _ => None,
                })
                .collect();
            write_trials_csv(&csv, &done, &grader.percept_names(), &grader.action_space().names)?;
            (score_sim(study, &done, failures, &plan.task.checkpoints), done.iter().map(|e| e.records.len()).sum())
        }
        Kind::Lab { .. } => {
            let mut per_learner: Vec<Vec<Option<Vec<LabTrial>>>> = vec![Vec::new(); plan.learners.len()];
            for (&(l, _), r) in plan.jobs.iter().zip(results) {
                per_learner[l].push(match r {
                    Ok(JobOut::Lab(t)) => Some(t),
                    _ => None,
                });
            }
            let trials: Vec<LabTrial> = per_learner.iter().flatten().flatten().flatten().cloned().collect();
            write_lab_trials_csv(&csv, &trials)?;
            (score_lab(&plan.learners, &per_learner, failures, &plan.task.checkpoints), trials.len())
        }
    };
    let summary = bench_summary(&plan.task, scores, attempts, wall_s, resumed, merged_shards);
    run.write_json("summary.json", &summary)?;
    run.write_json("task.json", &plan.task)?;
    let files = ["summary.json", "trials.csv", "task.json", "manifest.json", "logs/"].map(String::from).to_vec();
    let manifest = Manifest::new("bench", &plan.config, plan.task.seed(), threads, wall_s, files);
    run.write_json("manifest.json", &manifest)?;
    Ok(summary)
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
