//! One laboratory-experiment run from configuration to a committed run folder, resumable.
//!
//! Finished jobs (one condition's run on one object) are checkpointed ([`CheckpointDir`]); a
//! killed run leaves only the hidden checkpoint, and `--resume` finishes it with the results
//! an uninterrupted run writes, because every job is deterministic from (seed, object, run).

use super::build::Build;
use super::jobs::{JobResult, Jobs, Shard};
use super::replays::{run_replayed, ReplayOptions};
use super::runner::{merge_study, run_study, run_study_shard, RunPlace};
use super::shard::ShardReport;
use super::study::{finished, RunMade, Study};
use crate::error::{Error, Result};
use crate::experiment::{summarize_lab, LabJob, LabStudy, LabSummary, LabTrial};
use crate::objects::TableObject;
use crate::oracle::PhysicsOracle;
use crate::report::replays::ReplayJob;
use crate::report::{lab_report, write_lab_figures, write_lab_trials_csv, InputSources, Manifest, RunDir};
use crate::scene::SceneSpec;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
pub struct CheckpointConfig {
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
pub struct LabJobs<'a> {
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
pub struct LabShardConfig {
    run: CheckpointConfig,
    inputs: InputSources,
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
    run_study(&LabRunStudy::new(study, spec, objects, options), &place(options), tick)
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
    run_study_shard(&LabRunStudy::new(study, spec, objects, options), &place(options), shard, tick)
}

/// Merges the shard folders of one laboratory run into the run folder at `out`: the one
/// [`run_lab`] writes (timing aside).
pub fn merge_lab(shards: &[PathBuf], out: &Path) -> Result<LabRunOutput> {
    merge_study::<LabRunStudy>(shards, out)
}

fn place(options: &LabRunOptions) -> RunPlace {
    RunPlace { out: options.out.clone(), threads: options.threads, resume: options.resume }
}

/// The laboratory experiment as the run layer runs it: its configuration, the objects it
/// grasps (none in a merge) and the trials it records.
pub struct LabRunStudy {
    config: LabShardConfig,
    objects: Vec<TableObject>,
    replays: Option<ReplayOptions>,
}

impl LabRunStudy {
    fn new(study: &LabStudy, spec: &SceneSpec, objects: &[TableObject], options: &LabRunOptions) -> Self {
        let config = LabShardConfig { run: checkpoint_config(study, spec, objects), inputs: options.inputs.clone() };
        LabRunStudy { config, objects: objects.to_vec(), replays: options.replays.clone() }
    }
}

impl Study for LabRunStudy {
    type Config = LabShardConfig;
    type Out = Vec<LabTrial>;
    type Jobs<'a> = LabJobs<'a>;
    type Output = LabRunOutput;
    const KIND: &'static str = "lab";
    const SHARD_STUDY: &'static str = "lab-shard";
    const COMMAND: &'static str = "paper lab";
    const CONFIG_FIELDS: &'static str = "seed, runs, trials, scene or objects";
    const RESUMABLE: bool = true;

    fn check(&self) -> Result<()> {
        let run = &self.config.run;
        validate(&run.study, &run.scene, &self.objects, self.replays.as_ref())
    }

    fn config(&self) -> &LabShardConfig {
        &self.config
    }

    fn from_config(config: LabShardConfig) -> Result<Self> {
        Ok(LabRunStudy { config, objects: Vec::new(), replays: None })
    }

    fn build(config: &LabShardConfig) -> Build {
        Build { crate_version: config.run.crate_version.clone(), commit: config.run.commit.clone() }
    }

    fn seed(&self) -> u64 {
        self.config.run.study.seed
    }

    fn jobs(&self, _logs: Option<&Path>) -> Result<LabJobs<'_>> {
        let run = &self.config.run;
        Ok(LabJobs::new(&run.study, &run.scene, &self.objects, run.objects.len(), self.replays.as_ref()))
    }

    fn write(&self, results: Vec<JobResult<Vec<LabTrial>>>, run: RunDir, made: &RunMade) -> Result<LabRunOutput> {
        write_lab(&self.config, finished(results), run, made)
    }
}

/// Summarises the jobs' trials (in job order) and writes the run folder.
fn write_lab(config: &LabShardConfig, per_job: Vec<Vec<LabTrial>>, run: RunDir, made: &RunMade) -> Result<LabRunOutput> {
    let study = &config.run.study;
    // Throughput of this session only: resumed jobs took no time here.
    let ran_trials = (per_job.len() - made.resumed_jobs) * study.trials;
    let trials: Vec<LabTrial> = per_job.into_iter().flatten().collect();
    let mut summary = summarize_lab(study, &config.run.objects, &trials, made.wall_s, made.threads);
    summary.trials_per_s = ran_trials as f64 / made.wall_s.max(1e-9);
    summary.resumed_jobs = made.resumed_jobs;
    summary.merged_shards = made.merged_shards;
    write_lab_trials_csv(&run.path().join("trials.csv"), &trials)?;
    run.write_json("summary.json", &summary)?;
    let mut files = vec!["trials.csv".to_string(), "summary.json".to_string()];
    files.extend(write_lab_figures(run.path(), &summary, &trials)?);
    run.write_text("REPORT.md", &lab_report(&summary, &trials, &files))?;
    files.extend(["REPORT.md".to_string(), "manifest.json".to_string()]);
    let elapsed = made.started.elapsed().as_secs_f64();
    let manifest = Manifest::new("lab", &config.run, study.seed, made.threads, elapsed, files.clone()).with_inputs(&config.inputs);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    Ok(LabRunOutput { path, summary, files, resumed_jobs: made.resumed_jobs })
}

/// Rejects configurations that cannot run: the study's own parameters and scene, the
/// replays asked for, then the objects (at least one, each once, with random streams of
/// their own).
fn validate(study: &LabStudy, spec: &SceneSpec, objects: &[TableObject], replays: Option<&ReplayOptions>) -> Result<()> {
    study.check()?;
    study.check_scene(spec)?;
    if let Some(replays) = replays {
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
