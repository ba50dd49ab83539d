//! One simulation-study run from configuration to a committed run folder.

use super::build::Build;
use super::jobs::{JobResult, Jobs, Shard};
use super::replays::{needs_physics, run_replayed, ReplayOptions};
use super::runner::{merge_study, run_study, run_study_shard, RunPlace};
use super::shard::ShardReport;
use super::study::{finished, RunMade, Study};
use crate::error::{Error, Result};
use crate::experiment::{run_epoch_with, summarize, EpochResult, Protocol, SimStudy, SimSummary, RANDOM_BOXES_LABEL};
use crate::objects::ObjectSource;
use crate::oracle::{GraspOracle, KinematicOracle, OracleReading, OracleSpec, PhysicsOracle};
use crate::report::markdown::sim_report;
use crate::report::replays::ReplayJob;
use crate::report::sim_figures::write_sim_figures;
use crate::report::{scatter_from_results, write_trials_csv, InputSources, Manifest, RunDir};
use crate::seed::{Purpose, SeedStream};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where and how to run.
#[derive(Debug, Clone)]
pub struct SimRunOptions {
    /// The run folder to create (replaced if it exists).
    pub out: PathBuf,
    /// Worker threads; 0 uses rayon's default (one per core).
    pub threads: usize,
    /// Epochs whose learned actions are drawn in figure 15.
    pub scatter_epochs: u32,
    /// What the oracle grasps instead of the study's random boxes (meshes from a folder);
    /// `None` for the study's own.
    pub objects: Option<SimObjects>,
    /// Where the scene and objects came from, for the manifest.
    pub inputs: InputSources,
    /// Continue a shard from its checkpoint (a whole run is not checkpointed: it is minutes).
    pub resume: bool,
    /// Replays of some trials (`--replay-dir`; physics oracle only), or none.
    pub replays: Option<ReplayOptions>,
}

/// Objects that replace a study's random boxes, with what they are for the manifest.
#[derive(Clone)]
pub struct SimObjects {
    /// The objects (meshes from a folder).
    pub source: Arc<dyn ObjectSource>,
    /// What they are, for the manifest and the report (`12 meshes from objects`).
    pub label: String,
}

impl std::fmt::Debug for SimObjects {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimObjects").field("label", &self.label).finish()
    }
}

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct SimRunOutput {
    /// The committed run folder.
    pub path: PathBuf,
    /// Its summary.
    pub summary: SimSummary,
    /// Files in the folder.
    pub files: Vec<String>,
}

/// Samples per reading when measuring the random-action success rate.
const RANDOM_RATE_SAMPLES: usize = 200_000;

/// Runs `study` and writes `trials.csv`, `summary.json`, `manifest.json`, the figures and
/// `REPORT.md` into `options.out`, atomically.
pub fn run_sim(study: &SimStudy, options: &SimRunOptions, progress: &(dyn Fn() + Sync)) -> Result<SimRunOutput> {
    run_study(&SimRunStudy::new(study, options), &place(options), progress)
}

/// Runs shard `shard` of the run [`run_sim`] would make into a shard folder at
/// `options.out`, checkpointing each epoch (`options.resume` continues a killed shard);
/// [`merge_sim`] joins the shards.
pub fn run_sim_shard(study: &SimStudy, options: &SimRunOptions, shard: Shard, progress: &(dyn Fn() + Sync)) -> Result<ShardReport> {
    run_study_shard(&SimRunStudy::new(study, options), &place(options), shard, progress)
}

/// Merges the shard folders of one simulation run into the run folder at `out`: the one
/// [`run_sim`] writes (timing aside).
pub fn merge_sim(shards: &[PathBuf], out: &Path) -> Result<SimRunOutput> {
    merge_study::<SimRunStudy>(shards, out)
}

fn place(options: &SimRunOptions) -> RunPlace {
    RunPlace { out: options.out.clone(), threads: options.threads, resume: options.resume }
}

/// The simulation study as the run layer runs it: its configuration, and what grasps and
/// records (neither is part of the configuration a merge reads back).
pub struct SimRunStudy {
    config: SimShardConfig,
    /// What the physics oracle grasps instead of the study's random boxes.
    objects: Option<SimObjects>,
    /// Which trials to record.
    replays: Option<ReplayOptions>,
}

impl SimRunStudy {
    fn new(study: &SimStudy, options: &SimRunOptions) -> Self {
        SimRunStudy { config: SimShardConfig::new(study, options), objects: options.objects.clone(), replays: options.replays.clone() }
    }
}

impl Study for SimRunStudy {
    type Config = SimShardConfig;
    type Out = EpochResult;
    type Jobs<'a> = SimJobs<'a>;
    type Output = SimRunOutput;
    const KIND: &'static str = "sim";
    const SHARD_STUDY: &'static str = "sim-shard";
    const COMMAND: &'static str = "paper sim";
    const CONFIG_FIELDS: &'static str = "study, oracle, objects or graspbench version";

    fn check(&self) -> Result<()> {
        check(&self.config.study, self.replays.as_ref())
    }

    fn config(&self) -> &SimShardConfig {
        &self.config
    }

    fn from_config(config: SimShardConfig) -> Result<Self> {
        Ok(SimRunStudy { config, objects: None, replays: None })
    }

    fn build(config: &SimShardConfig) -> Build {
        config.build.clone()
    }

    fn seed(&self) -> u64 {
        self.config.study.seed
    }

    fn jobs(&self, _logs: Option<&Path>) -> Result<SimJobs<'_>> {
        let study = &self.config.study;
        let objects: &dyn ObjectSource = self.objects.as_ref().map_or(&study.objects, |o| o.source.as_ref());
        SimJobs::new(study, objects, self.replays.as_ref())
    }

    fn write(&self, results: Vec<JobResult<EpochResult>>, run: RunDir, made: &RunMade) -> Result<SimRunOutput> {
        write_sim(&self.config, &finished(results), run, made)
    }
}

/// The study's own check, then the replays': they need the physics oracle.
fn check(study: &SimStudy, replays: Option<&ReplayOptions>) -> Result<()> {
    study.check()?;
    let Some(replays) = replays else { return Ok(()) };
    if study.oracle.physics().is_none() {
        return Err(needs_physics(&format!("paper sim on the {} oracle", study.oracle.label())));
    }
    replays.check()
}

/// Everything a simulation run's folder records about how it was made: a shard's
/// configuration, which every shard of a run shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimShardConfig {
    study: SimStudy,
    scatter_epochs: u32,
    /// What the physics oracle grasped.
    objects: String,
    inputs: InputSources,
    build: Build,
}

impl SimShardConfig {
    fn new(study: &SimStudy, options: &SimRunOptions) -> Self {
        SimShardConfig {
            study: study.clone(),
            scatter_epochs: options.scatter_epochs,
            objects: options.objects.as_ref().map_or(RANDOM_BOXES_LABEL, |o| o.label.as_str()).to_string(),
            inputs: options.inputs.clone(),
            build: Build::current(),
        }
    }
}

/// A simulation study's jobs: (learner, epoch), learner-major, as [`SimStudy::run_on`] orders
/// its results.
pub struct SimJobs<'a> {
    study: &'a SimStudy,
    protocol: Protocol,
    oracle: Box<dyn GraspOracle>,
    objects: &'a dyn ObjectSource,
    jobs: Vec<(usize, u32)>,
    names: Vec<String>,
    /// Which trials to record, with the physics oracle that records them.
    replays: Option<(&'a ReplayOptions, PhysicsOracle)>,
}

impl<'a> SimJobs<'a> {
    /// The study's jobs; `replays` needs the physics oracle (an error otherwise).
    fn new(study: &'a SimStudy, objects: &'a dyn ObjectSource, replays: Option<&'a ReplayOptions>) -> Result<Self> {
        let jobs: Vec<(usize, u32)> = (0..study.learners.len()).flat_map(|l| (0..study.epochs as u32).map(move |e| (l, e))).collect();
        let names = jobs.iter().map(|(l, e)| format!("l{l}-e{e}")).collect();
        let replays = match replays {
            Some(r) => Some((r, study.oracle.physics().ok_or_else(|| needs_physics(study.oracle.label()))?)),
            None => None,
        };
        Ok(SimJobs { study, protocol: study.protocol(), oracle: study.oracle.build(), objects, jobs, names, replays })
    }
}

impl Jobs for SimJobs<'_> {
    type Out = EpochResult;

    fn names(&self) -> &[String] {
        &self.names
    }

    fn run(&self, k: usize, progress: &(dyn Fn() + Sync)) -> Result<EpochResult> {
        let (l, e) = self.jobs[k];
        let learner = &self.study.learners[l];
        let replay_job = ReplayJob { study: "sim", name: &self.names[k], learner: learner.key(), epoch: e };
        let (replays, physics) = self.replays.as_ref().map(|(r, p)| (*r, p)).unzip();
        run_replayed(replays, self.oracle.as_ref(), physics, &replay_job, |oracle| {
            run_epoch_with(&self.protocol, learner, e, oracle, self.objects, progress)
        })
    }

    fn valid(&self, k: usize, r: &EpochResult) -> bool {
        let (l, e) = self.jobs[k];
        r.epoch == e && r.learner.key() == self.study.learners[l].key() && r.hit.len() == self.study.interactions
    }

    fn ticks(&self, _: &EpochResult) -> usize {
        self.study.interactions
    }
}

/// Summarises the epochs (in job order) and writes the run folder.
fn write_sim(w: &SimShardConfig, results: &[EpochResult], run: RunDir, made: &RunMade) -> Result<SimRunOutput> {
    let study = &w.study;
    let mut summary = summarize(study, results);
    summary.wall_s = made.wall_s;
    let attempts: usize = results.iter().map(|e| e.records.len()).sum();
    summary.attempts_per_s = attempts as f64 / made.wall_s.max(1e-9);
    summary.merged_shards = made.merged_shards;
    let objects_label = &w.objects;
    match &study.oracle {
        OracleSpec::Kinematic(k) => summary.random_action_success_rate = random_rates(k, study),
        OracleSpec::Physics { mount, perception, .. } => {
            summary.oracle_reading = format!("physics ({mount:?} mount, {perception:?} perception, {objects_label})");
        }
    }
    let oracle = study.oracle.build();
    write_trials_csv(
        &run.path().join("trials.csv"),
        results,
        &crate::learn::logged_names(&oracle.percept_fields()),
        &oracle.action_space().names,
    )?;
    run.write_json("summary.json", &summary)?;
    let scatter = scatter_from_results(results, w.scatter_epochs);
    let mut files = vec!["trials.csv".to_string(), "summary.json".to_string()];
    files.extend(write_sim_figures(run.path(), &summary, &scatter)?);
    run.write_text("REPORT.md", &sim_report(&summary, &files))?;
    files.extend(["REPORT.md".to_string(), "manifest.json".to_string()]);
    // The study's record, with what the physics oracle grasped when it was not the study's own.
    let mut config = serde_json::to_value(study).map_err(|e| Error::Results { path: run.target().to_path_buf(), reason: e.to_string() })?;
    if let Some(physics) = config.get_mut("physics").and_then(|p| p.as_object_mut()) {
        physics.insert("objects".into(), objects_label.as_str().into());
    }
    let elapsed = made.started.elapsed().as_secs_f64();
    let manifest = Manifest::new("sim", config, study.seed, made.threads, elapsed, files.clone()).with_inputs(&w.inputs);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    Ok(SimRunOutput { path, summary, files })
}

/// The success rate of uniformly random actions under every reading, from a stream of its
/// own so it never shifts the study's draws.
fn random_rates(model: &KinematicOracle, study: &SimStudy) -> BTreeMap<String, f64> {
    OracleReading::ALL
        .iter()
        .map(|&reading| {
            let oracle = KinematicOracle { reading, ..*model };
            let mut rng = SeedStream::new(study.seed).stream(u64::MAX, Purpose::IndependentTest);
            (reading.key().to_string(), oracle.random_success_rate(&study.objects, RANDOM_RATE_SAMPLES, &mut rng))
        })
        .collect()
}
