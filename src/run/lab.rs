//! One laboratory-experiment run from configuration to a committed run folder, resumable.
//!
//! Finished jobs (one condition's run on one object) are checkpointed ([`CheckpointDir`]); a
//! killed run leaves only the hidden checkpoint, and `--resume` finishes it with the results
//! an uninterrupted run writes, because every job is deterministic from (seed, object, run).

use super::checkpoint::CheckpointDir;
use super::replays::{run_replayed, ReplayOptions};
use super::shard::{all_done, execute, open_shard, run_shard, Build, Jobs, ShardHead, ShardReport, ShardSet, StudyKind};
use super::{thread_pool, Shard};
use crate::error::{Error, Result};
use crate::experiment::{summarize_lab, LabJob, LabStudy, LabSummary, LabTrial};
use crate::files::OutputLock;
use crate::objects::TableObject;
use crate::oracle::PhysicsOracle;
use crate::report::replays::ReplayJob;
use crate::report::{lab_report, write_lab_figures, write_lab_trials_csv, InputSources, Manifest, RunDir};
use crate::scene::SceneSpec;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where and how to run.
#[derive(Debug, Clone)]
pub struct LabRunOptions {
    /// The run folder to create (replaced if it exists).
    pub out: PathBuf,
    /// Worker threads; 0 uses one per core.
    pub threads: usize,
    /// Continue from the checkpoint of an interrupted run with the same configuration.
    pub resume: bool,
    /// Where the scene and objects came from, for the manifest.
    pub inputs: InputSources,
    /// Replays of some trials (`--replay-dir`), or none.
    pub replays: Option<ReplayOptions>,
}

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct LabRunOutput {
    /// The committed run folder.
    pub path: PathBuf,
    /// Its summary.
    pub summary: LabSummary,
    /// Files in the folder.
    pub files: Vec<String>,
    /// Jobs loaded from the checkpoint rather than run.
    pub resumed_jobs: usize,
}

/// What a checkpoint was made with: a resume must match it exactly, down to the program that
/// wrote it and the objects' shapes and materials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct CheckpointConfig {
    study: LabStudy,
    scene: SceneSpec,
    objects: Vec<String>,
    /// Per object: its extents, mass and friction, as exact floats.
    object_fingerprints: Vec<String>,
    crate_version: String,
    commit: Option<String>,
}

/// An object's identity for the checkpoint: name, extents (mm), mass and friction.
fn fingerprint(o: &TableObject) -> String {
    let d = o.dims;
    let material = o.geometry.as_ref().map(|g| (g.mass_kg(), g.friction()));
    format!("{} {:?} {:?} {:?} {:?}", o.name, d.h_mm, d.w_mm, d.l_mm, material)
}

fn job_name(job: &LabJob) -> String {
    format!("o{}-c{}-r{}", job.object, job.condition, job.run)
}

/// A laboratory study's jobs: one condition's run on one object each, object-major.
struct LabJobs<'a> {
    study: &'a LabStudy,
    oracle: PhysicsOracle,
    /// The objects (empty in a merge, which runs nothing).
    objects: &'a [TableObject],
    jobs: Vec<LabJob>,
    names: Vec<String>,
    /// Which trials to record, if any.
    replays: Option<&'a ReplayOptions>,
}

impl<'a> LabJobs<'a> {
    fn new(
        study: &'a LabStudy,
        spec: &SceneSpec,
        objects: &'a [TableObject],
        n_objects: usize,
        replays: Option<&'a ReplayOptions>,
    ) -> Self {
        let jobs = study.jobs(n_objects);
        let names = jobs.iter().map(job_name).collect();
        LabJobs { study, oracle: study.oracle(spec), objects, jobs, names, replays }
    }
}

impl Jobs for LabJobs<'_> {
    type Out = Vec<LabTrial>;

    fn names(&self) -> &[String] {
        &self.names
    }

    fn run(&self, k: usize, progress: &(dyn Fn() + Sync)) -> Result<Vec<LabTrial>> {
        let job = self.jobs[k];
        let object = self.objects.get(job.object).ok_or_else(|| Error::InvalidParam {
            name: "objects".into(),
            value: format!("job {}", self.names[k]),
            expected: "the run's objects loaded".into(),
        })?;
        let key = self.study.condition_key(job.condition);
        let replay_job = ReplayJob { study: "lab", name: &self.names[k], learner: &key, epoch: job.run };
        let physics = self.study.oracle_for(&self.oracle, job.condition);
        run_replayed(self.replays, physics.as_ref(), Some(physics.as_ref()), &replay_job, |oracle| {
            self.study.run_job(oracle, object, job, progress)
        })
    }

    fn valid(&self, k: usize, trials: &Vec<LabTrial>) -> bool {
        trials.len() == self.study.trials && trials.iter().all(|t| t.run == self.jobs[k].run)
    }

    fn ticks(&self, trials: &Vec<LabTrial>) -> usize {
        trials.len()
    }
}

/// A laboratory shard's configuration: the run's, and where its inputs came from (the
/// merged manifest names them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct LabShardConfig {
    run: CheckpointConfig,
    inputs: InputSources,
}

/// What a run writes besides its trials: the configuration and timing.
struct LabWrite<'a> {
    config: &'a CheckpointConfig,
    inputs: &'a InputSources,
    wall_s: f64,
    threads: usize,
    ran_trials: usize,
    resumed_jobs: usize,
    /// The shards a merge joined (0: one process).
    merged_shards: usize,
    started: Instant,
}

fn checkpoint_config(study: &LabStudy, spec: &SceneSpec, objects: &[TableObject]) -> CheckpointConfig {
    let build = Build::current();
    CheckpointConfig {
        study: study.clone(),
        scene: spec.clone(),
        objects: objects.iter().map(|o| o.name.to_string()).collect(),
        object_fingerprints: objects.iter().map(fingerprint).collect(),
        crate_version: build.crate_version,
        commit: build.commit,
    }
}

const CONFIG_FIELDS: &str = "seed, runs, trials, scene or objects";

/// Runs the study on `objects` in scene `spec`, checkpointing each job, then writes
/// `trials.csv`, `summary.json`, the figures, `REPORT.md` and `manifest.json` into
/// `options.out` atomically. `tick` is called after every trial.
pub fn run_lab(
    study: &LabStudy,
    spec: &SceneSpec,
    objects: &[TableObject],
    options: &LabRunOptions,
    tick: &(dyn Fn() + Sync),
) -> Result<LabRunOutput> {
    validate(study, spec, objects, options)?;
    // Locked before the checkpoint is touched: a second run for this folder stops here.
    let lock = OutputLock::acquire(&options.out)?;
    let started = Instant::now();
    let pool = thread_pool(options.threads)?;
    let config = checkpoint_config(study, spec, objects);
    let checkpoint = CheckpointDir::open(&options.out, &config, options.resume, CONFIG_FIELDS)?;
    let jobs = LabJobs::new(study, spec, objects, objects.len(), options.replays.as_ref());
    let ran_started = Instant::now();
    let (results, resumed_jobs) = pool.install(|| execute(&jobs, &checkpoint, None, tick))?;
    let wall_s = ran_started.elapsed().as_secs_f64();
    let per_job = all_done(results, &jobs.names)?;
    let ran_trials = (per_job.len() - resumed_jobs) * study.trials;
    let write = LabWrite {
        config: &config,
        inputs: &options.inputs,
        wall_s,
        threads: pool.current_num_threads(),
        ran_trials,
        resumed_jobs,
        merged_shards: 0,
        started,
    };
    let output = write_lab(study, per_job, RunDir::with_lock(lock)?, &write)?;
    checkpoint.remove()?;
    Ok(output)
}

/// Runs shard `shard` of the run [`run_lab`] would make into a shard folder at
/// `options.out` (resumable with `options.resume`); [`merge_lab`] joins the shards.
pub fn run_lab_shard(
    study: &LabStudy,
    spec: &SceneSpec,
    objects: &[TableObject],
    options: &LabRunOptions,
    shard: Shard,
    tick: &(dyn Fn() + Sync),
) -> Result<ShardReport> {
    validate(study, spec, objects, options)?;
    let config = LabShardConfig { run: checkpoint_config(study, spec, objects), inputs: options.inputs.clone() };
    let (run, pool, checkpoint) = open_shard(&options.out, options.threads, &config, shard, options.resume, CONFIG_FIELDS)?;
    let jobs = LabJobs::new(study, spec, objects, objects.len(), options.replays.as_ref());
    let head = ShardHead { study: StudyKind::Lab, config: &config, shard, seed: study.seed };
    run_shard(&head, &jobs, checkpoint, run, &pool, tick)
}

/// Merges the shard folders of one laboratory run into the run folder at `out`: the one
/// [`run_lab`] writes (timing aside).
pub fn merge_lab(shards: &[PathBuf], out: &Path) -> Result<LabRunOutput> {
    let started = Instant::now();
    let set: ShardSet<LabShardConfig> = ShardSet::read(shards, StudyKind::Lab)?;
    let config = set.config().clone();
    set.check_build(&Build { crate_version: config.run.crate_version.clone(), commit: config.run.commit.clone() })?;
    let lock = OutputLock::acquire(out)?;
    let study = &config.run.study;
    let jobs = LabJobs::new(study, &config.run.scene, &[], config.run.objects.len(), None);
    let per_job = set.collect_done(&jobs)?;
    let ran_trials = per_job.iter().map(Vec::len).sum();
    let write = LabWrite {
        config: &config.run,
        inputs: &config.inputs,
        wall_s: set.wall_s(),
        threads: 1,
        ran_trials,
        resumed_jobs: 0,
        merged_shards: set.len(),
        started,
    };
    write_lab(study, per_job, RunDir::with_lock(lock)?, &write)
}

/// Summarises the jobs' trials (in job order) and writes the run folder.
fn write_lab(study: &LabStudy, per_job: Vec<Vec<LabTrial>>, run: RunDir, w: &LabWrite) -> Result<LabRunOutput> {
    let trials: Vec<LabTrial> = per_job.into_iter().flatten().collect();
    let mut summary = summarize_lab(study, &w.config.objects, &trials, w.wall_s, w.threads);
    // Throughput of this session only: resumed jobs took no time here.
    summary.trials_per_s = w.ran_trials as f64 / w.wall_s.max(1e-9);
    summary.resumed_jobs = w.resumed_jobs;
    summary.merged_shards = w.merged_shards;
    write_lab_trials_csv(&run.path().join("trials.csv"), &trials)?;
    run.write_json("summary.json", &summary)?;
    let mut files = vec!["trials.csv".to_string(), "summary.json".to_string()];
    files.extend(write_lab_figures(run.path(), &summary, &trials)?);
    run.write_text("REPORT.md", &lab_report(&summary, &trials, &files))?;
    files.extend(["REPORT.md".to_string(), "manifest.json".to_string()]);
    let manifest =
        Manifest::new("lab", w.config, study.seed, w.threads, w.started.elapsed().as_secs_f64(), files.clone()).with_inputs(w.inputs);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    Ok(LabRunOutput { path, summary, files, resumed_jobs: w.resumed_jobs })
}

/// Rejects configurations that cannot run: the study's own parameters and scene, the
/// replays asked for, then the objects (at least one, each once, with random streams of
/// their own).
fn validate(study: &LabStudy, spec: &SceneSpec, objects: &[TableObject], options: &LabRunOptions) -> Result<()> {
    study.check()?;
    study.check_scene(spec)?;
    if let Some(replays) = &options.replays {
        replays.check()?;
    }
    let bad = |value: String, expected: &str| Err(Error::InvalidParam { name: "objects".into(), value, expected: expected.into() });
    if objects.is_empty() {
        return bad("none".into(), "at least one object");
    }
    for (i, a) in objects.iter().enumerate() {
        for b in &objects[..i] {
            if a.name == b.name {
                return bad(a.name.to_string(), "each object once");
            }
            if LabStudy::epoch_of(&a.name, 0) == LabStudy::epoch_of(&b.name, 0) {
                return bad(format!("{} and {}", a.name, b.name), "names whose random streams differ (rename one)");
            }
        }
    }
    Ok(())
}
