//! A benchmark run: any learners on a versioned [`Task`], from configuration to a committed
//! run folder with one canonical score per learner. Learners in one run meet the same object
//! stream per epoch (common random numbers), so their differences pair.
//!
//! A run is a fixed list of (learner, epoch) jobs that depends only on the configuration.
//! Every job is checkpointed ([`super::CheckpointDir`]) as it finishes. A job that fails (a learner
//! that crashes, hangs or lies) is recorded in the summary, never fatal to the others; the
//! checkpoint is kept while any job failed, so `--resume` reruns exactly the failed and the
//! unfinished jobs and writes what an uninterrupted, successful run writes.
//!
//! Across machines, shard `I/N` ([`run_bench_shard`]) runs the jobs `k` with `k mod N = I`
//! and writes a shard folder; [`merge_bench`] checks that shards of one configuration cover
//! every job exactly once and writes the run folder the unsharded run writes.

use super::build::Build;
use super::jobs::{JobResult, Jobs, Shard};
use super::replays::{needs_physics, run_replayed, ReplayOptions};
use super::runner::{merge_study, run_study, run_study_shard, RunPlace};
use super::shard::{copy_logs, ShardReport};
use super::study::{RunMade, Study};
use crate::error::{Error, Result};
use crate::experiment::{
    bench_summary, run_epoch_with, score_lab, score_sim, suite_scores, BenchSummary, EpochResult, FailedEpoch, LabStudy, LabTrial,
    LearnerScore, Protocol, SimStudy, Task, TaskStudy,
};
use crate::learn::sandbox::{protected_paths, report as isolation_report};
use crate::learn::{learner_build, HostSettings, Isolation, IsolationReport, LearnerSpec};
use crate::objects::{embedded_objects, ObjectSource, RandomBoxes, TableObject};
use crate::oracle::{GraspOracle, PhysicsOracle};
use crate::report::replays::ReplayJob;
use crate::report::{trial_rows, trials_header, write_lab_trials_csv, write_trials_from_rows, Manifest, RunDir};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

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
    /// ([`HostSettings::child_threads`]; `None`: its environment as it is).
    pub learner_threads: Option<u32>,
    /// Continue from the checkpoint of an earlier run of the same task and learners: only the
    /// jobs that failed or never finished run again.
    pub resume: bool,
    /// Replays of some trials (`--replay-dir`; physics tasks only), or none.
    pub replays: Option<ReplayOptions>,
    /// How `exec:` learners are isolated (`--learner-isolation`; sandboxed by default).
    pub learner_isolation: Isolation,
}

/// What a run is made with: a resume or a merge must match it exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchConfig {
    task: Task,
    learners: Vec<String>,
    crate_version: String,
    commit: Option<String>,
    /// Per `exec:` learner, the hash of its command's files ([`learner_build`]): a resume
    /// reruns a failed epoch only with the same learner build.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    learner_builds: Vec<String>,
    /// How its `exec:` learners were isolated (absent: not isolated, as before it existed).
    #[serde(default = "not_isolated", skip_serializing_if = "is_not_isolated")]
    learner_isolation: Isolation,
}

fn is_not_isolated(i: &Isolation) -> bool {
    *i == Isolation::None
}

fn not_isolated() -> Isolation {
    Isolation::None
}

/// What one job produces, by kind of task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobOut {
    /// An epoch of the section 3.4 protocol (boxed: its summaries outweigh a trial list's
    /// handle).
    Sim(Box<EpochResult>),
    /// A laboratory run's trials.
    Lab(Vec<LabTrial>),
}

/// How a task's jobs run and score.
enum Kind {
    Sim {
        study: Box<SimStudy>,
        protocol: Protocol,
        grader: Box<dyn GraspOracle>,
        physics: Option<Box<PhysicsOracle>>,
        /// The epochs' objects (the random boxes, or a suite's objects: loaded only to run jobs).
        objects: Arc<dyn ObjectSource>,
    },
    Lab {
        study: LabStudy,
        oracle: Box<PhysicsOracle>,
        objects: Vec<TableObject>,
    },
}

/// Everything a run of `task` needs before its jobs start.
pub struct Plan {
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

/// Runs `learners` on `task` and writes `summary.json`, `trials.csv` (completed epochs),
/// `task.json`, `manifest.json` and each child learner's stderr under `logs/` into the run
/// folder, atomically. `progress` is called once per interaction (laboratory: per trial). A
/// failed epoch is recorded, never fatal: check [`BenchSummary::failed_epochs`].
pub fn run_bench(task: &Task, learners: &[LearnerSpec], options: &BenchOptions, progress: &(dyn Fn() + Sync)) -> Result<BenchSummary> {
    run_study(&BenchStudy::new(task, learners, options)?, &place(options), progress)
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
    run_study_shard(&BenchStudy::new(task, learners, options)?, &place(options), shard, progress)
}

/// Merges shard folders of one benchmark run into the run folder at `out`: the same
/// `summary.json` (timing aside), `trials.csv`, `task.json` and logs the unsharded run
/// writes. A shard of another configuration, a shard given twice, a missing shard or a shard
/// that lacks one of its jobs is an error naming it.
pub fn merge_bench(shards: &[PathBuf], out: &Path) -> Result<BenchSummary> {
    merge_study::<BenchStudy>(shards, out)
}

fn place(options: &BenchOptions) -> RunPlace {
    RunPlace { out: options.out.clone(), threads: options.threads, resume: options.resume }
}

/// A benchmark as the run layer runs it: the task and learners (its configuration), how
/// child learners are hosted, and which trials are recorded.
pub struct BenchStudy {
    config: BenchConfig,
    task: Task,
    learners: Vec<LearnerSpec>,
    learner_timeout: Duration,
    learner_threads: Option<u32>,
    replays: Option<ReplayOptions>,
    /// What an isolated child must not reach (the run's folder, the binary).
    protected: Vec<PathBuf>,
    /// Whether the jobs load the task's objects (a merge runs none).
    load_objects: bool,
}

impl BenchStudy {
    fn new(task: &Task, learners: &[LearnerSpec], options: &BenchOptions) -> Result<Self> {
        Ok(BenchStudy {
            config: BenchConfig { learner_isolation: options.learner_isolation, ..bench_config(task, learners) },
            task: task.clone(),
            learners: learners.to_vec(),
            learner_timeout: options.learner_timeout,
            learner_threads: options.learner_threads,
            replays: options.replays.clone(),
            protected: protected_paths(Some(&options.out)),
            load_objects: true,
        })
    }
}

impl Study for BenchStudy {
    type Config = BenchConfig;
    type Out = JobOut;
    type Jobs<'a> = Plan;
    type Output = BenchSummary;
    const KIND: &'static str = "bench";
    const SHARD_STUDY: &'static str = "bench-shard";
    const COMMAND: &'static str = "bench";
    const CONFIG_FIELDS: &'static str = "task definition, learners or graspbench version";
    const RESUMABLE: bool = true;
    const KEEPS_FAILURES: bool = true;

    fn check(&self) -> Result<()> {
        check(&self.task, &self.learners)?;
        let Some(replays) = &self.replays else { return Ok(()) };
        if matches!(&self.task.study, TaskStudy::Sim { oracle, .. } if oracle.physics().is_none()) {
            return Err(needs_physics(&format!("task {}", self.task.id)));
        }
        replays.check()
    }

    fn config(&self) -> &BenchConfig {
        &self.config
    }

    fn from_config(config: BenchConfig) -> Result<Self> {
        let learners = config
            .learners
            .iter()
            .map(|key| {
                LearnerSpec::parse(key).map_err(|e| Error::InvalidParam {
                    name: "learner".into(),
                    value: key.clone(),
                    expected: e.to_string(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let task = config.task.clone();
        Ok(BenchStudy {
            config,
            task,
            learners,
            learner_timeout: Duration::ZERO,
            learner_threads: None,
            replays: None,
            protected: Vec::new(),
            load_objects: false,
        })
    }

    fn build(config: &BenchConfig) -> Build {
        Build { crate_version: config.crate_version.clone(), commit: config.commit.clone() }
    }

    fn seed(&self) -> u64 {
        self.task.seed()
    }

    fn jobs(&self, logs: Option<&Path>) -> Result<Plan> {
        let mut plan = plan(&self.task, &self.learners, self.load_objects)?;
        plan.replays = self.replays.clone();
        let settings = HostSettings {
            task: Some(self.task.id.clone()),
            timeout: self.learner_timeout,
            stderr_dir: logs.map(Path::to_path_buf),
            child_threads: self.learner_threads,
            isolation: self.config.learner_isolation,
            protected: self.protected.clone(),
            schedule: self.task.rules.schedule.clone(),
        };
        plan.learners = plan.learners.into_iter().map(|l| l.with_settings(settings.clone())).collect();
        Ok(plan)
    }

    fn write(&self, results: Vec<JobResult<JobOut>>, run: RunDir, made: &RunMade) -> Result<BenchSummary> {
        let plan = plan(&self.task, &self.learners, false)?;
        // A merge's wall time is the shards' summed: attempts per second of one shard's worth of machine.
        let isolation =
            self.learners.iter().any(LearnerSpec::is_exec).then(|| isolation_report(self.config.learner_isolation, &self.protected));
        let summary = write_run(&plan, results, &run, made, isolation)?;
        for dir in &made.logs {
            copy_logs(dir, &run.path().join("logs"))?;
        }
        run.commit()?;
        Ok(summary)
    }
}

/// What a run of `learners` on `task` is made with.
fn bench_config(task: &Task, learners: &[LearnerSpec]) -> BenchConfig {
    let build = Build::current();
    BenchConfig {
        task: task.clone(),
        // The specs as written (a label and the command line), so a merge parses them back.
        learners: learners.iter().map(|l| l.text().to_string()).collect(),
        crate_version: build.crate_version,
        commit: build.commit,
        learner_builds: learners.iter().filter_map(learner_build).collect(),
        learner_isolation: Isolation::None,
    }
}

/// The run's configuration, its job list (learner-major) and how its jobs run.
pub(super) fn plan(task: &Task, learners: &[LearnerSpec], load_objects: bool) -> Result<Plan> {
    check(task, learners)?;
    let config = bench_config(task, learners);
    let jobs: Vec<(usize, u32)> = (0..learners.len()).flat_map(|l| (0..task.epochs() as u32).map(move |e| (l, e))).collect();
    let names = jobs.iter().map(|&(l, e)| format!("l{l}-e{e}")).collect();
    let kind = match (&task.study, task.sim_study()) {
        (TaskStudy::Sim { oracle, .. }, Some(mut study)) => {
            study.learners = learners.to_vec();
            let objects: Arc<dyn ObjectSource> = match task.object_source() {
                _ if !load_objects && task.suite().is_some() => Arc::new(RandomBoxes::default()),
                source => source?.expect("invariant: a simulation task has an object stream"),
            };
            Kind::Sim {
                protocol: Protocol { schedule: task.rules.schedule.clone(), ..study.protocol() },
                study: Box::new(study),
                grader: oracle.build(),
                physics: oracle.physics().map(Box::new),
                objects,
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

    /// Simulation tasks' epochs stream their records (a laboratory run's trials are its
    /// scores' input: they stay).
    fn streams_rows(&self) -> bool {
        matches!(self.kind, Kind::Sim { .. })
    }

    fn take_rows(&self, out: &mut JobOut) -> Result<Option<Vec<u8>>> {
        match out {
            JobOut::Sim(epoch) => trial_rows(&epoch.take_records()).map(Some),
            JobOut::Lab(_) => Ok(None),
        }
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
            Kind::Sim { protocol, objects, .. } => {
                run_epoch_with(protocol, learner, e, oracle, objects.as_ref(), progress).map(|r| JobOut::Sim(Box::new(r)))
            }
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

/// Scores the jobs' results and writes `trials.csv`, `summary.json`, `task.json` and
/// `manifest.json` into `run`.
fn write_run(
    plan: &Plan,
    results: Vec<JobResult<JobOut>>,
    run: &RunDir,
    made: &RunMade,
    isolation: Option<IsolationReport>,
) -> Result<BenchSummary> {
    let RunMade { wall_s, resumed_jobs: resumed, threads, merged_shards, .. } = *made;
    let mut failures: BTreeMap<String, Vec<FailedEpoch>> = BTreeMap::new();
    for (&(l, epoch), r) in plan.jobs.iter().zip(&results) {
        if let Err(error) = r {
            failures.entry(plan.learners[l].key().to_string()).or_default().push(FailedEpoch { epoch, error: error.clone() });
        }
    }
    let csv = run.path().join("trials.csv");
    let (scores, attempts): (BTreeMap<String, LearnerScore>, usize) = match &plan.kind {
        Kind::Sim { study, grader, .. } => {
            let (names, done): (Vec<&str>, Vec<EpochResult>) = plan
                .names
                .iter()
                .zip(results)
                .filter_map(|(name, r)| match r {
                    Ok(JobOut::Sim(e)) => Some((name.as_str(), *e)),
                    _ => None,
                })
                .unzip();
            let header = trials_header(&crate::learn::logged_names(&grader.percept_fields()), &grader.action_space().names)?;
            write_trials_from_rows(&csv, &header, &made.rows.parts(names)?)?;
            let mut scores = score_sim(study, &done, failures, &plan.task.checkpoints);
            if let Some(suite) = plan.task.suite() {
                for (key, score) in scores.iter_mut() {
                    let epochs: Vec<&EpochResult> = done.iter().filter(|e| e.learner.key() == key).collect();
                    score.suite = Some(suite_scores(&epochs, suite));
                }
            }
            (scores, done.iter().map(|e| e.attempts).sum())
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
    let summary = BenchSummary { isolation, ..bench_summary(&plan.task, scores, attempts, wall_s, resumed, merged_shards) };
    run.write_json("summary.json", &summary)?;
    run.write_json("task.json", &plan.task)?;
    let files = ["summary.json", "trials.csv", "task.json", "manifest.json", "logs/"].map(String::from).to_vec();
    let manifest = Manifest::new("bench", &plan.config, plan.task.seed(), threads, wall_s, files);
    run.write_json("manifest.json", &manifest)?;
    Ok(summary)
}
