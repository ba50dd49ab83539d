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
use crate::report::figures::ScatterPoint;
use crate::report::markdown::sim_report;
use crate::report::replays::ReplayJob;
use crate::report::sim_figures::write_sim_figures;
use crate::report::{collect_scatter, epoch_scatter, trial_rows, trials_header, write_trials_from_rows, InputSources, Manifest, RunDir};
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

/// What one job of a simulation run keeps: its epoch, whose records go to the run's
/// `trials.csv` as it finishes ([`Jobs::take_rows`]), and its share of figure 15's points
/// (none from epoch `scatter_epochs` on), which the records alone held.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimJob {
    /// The epoch's results.
    pub epoch: EpochResult,
    /// Its learned-from actions as figure 15's points ([`epoch_scatter`]).
    #[serde(default)]
    pub scatter: Vec<ScatterPoint>,
}

impl Study for SimRunStudy {
    type Config = SimShardConfig;
    type Out = SimJob;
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
        SimJobs::new(study, objects, self.replays.as_ref(), self.config.scatter_epochs)
    }

    fn write(&self, results: Vec<JobResult<SimJob>>, run: RunDir, made: &RunMade) -> Result<SimRunOutput> {
        write_sim(&self.config, finished(results), run, made)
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
    /// Epochs whose learned actions figure 15 draws.
    scatter_epochs: u32,
}

impl<'a> SimJobs<'a> {
    /// The study's jobs; `replays` needs the physics oracle (an error otherwise).
    fn new(study: &'a SimStudy, objects: &'a dyn ObjectSource, replays: Option<&'a ReplayOptions>, scatter_epochs: u32) -> Result<Self> {
        let jobs = sim_jobs(study);
        let names = job_names(&jobs);
        let replays = match replays {
            Some(r) => Some((r, study.oracle.physics().ok_or_else(|| needs_physics(study.oracle.label()))?)),
            None => None,
        };
        let (protocol, oracle) = (study.protocol(), study.oracle.build());
        Ok(SimJobs { study, protocol, oracle, objects, jobs, names, replays, scatter_epochs })
    }
}

/// A study's (learner, epoch) jobs, learner-major.
fn sim_jobs(study: &SimStudy) -> Vec<(usize, u32)> {
    (0..study.learners.len()).flat_map(|l| (0..study.epochs as u32).map(move |e| (l, e))).collect()
}

/// The jobs' names (`l<learner>-e<epoch>`), as job and rows files are named.
fn job_names(jobs: &[(usize, u32)]) -> Vec<String> {
    jobs.iter().map(|(l, e)| format!("l{l}-e{e}")).collect()
}

impl Jobs for SimJobs<'_> {
    type Out = SimJob;

    fn names(&self) -> &[String] {
        &self.names
    }

    fn run(&self, k: usize, progress: &(dyn Fn() + Sync)) -> Result<SimJob> {
        let (l, e) = self.jobs[k];
        let learner = &self.study.learners[l];
        let replay_job = ReplayJob { study: "sim", name: &self.names[k], learner: learner.key(), epoch: e };
        let (replays, physics) = self.replays.as_ref().map(|(r, p)| (*r, p)).unzip();
        let epoch = run_replayed(replays, self.oracle.as_ref(), physics, &replay_job, |oracle| {
            run_epoch_with(&self.protocol, learner, e, oracle, self.objects, progress)
        })?;
        Ok(SimJob { scatter: epoch_scatter(&epoch, self.scatter_epochs), epoch })
    }

    fn valid(&self, k: usize, r: &SimJob) -> bool {
        let (l, e) = self.jobs[k];
        let r = &r.epoch;
        r.epoch == e && r.learner.key() == self.study.learners[l].key() && r.hit.len() == self.study.interactions
    }

    fn ticks(&self, _: &SimJob) -> usize {
        self.study.interactions
    }

    fn streams_rows(&self) -> bool {
        true
    }

    fn take_rows(&self, out: &mut SimJob) -> Result<Option<Vec<u8>>> {
        trial_rows(&out.epoch.take_records()).map(Some)
    }
}

/// Summarises the epochs (in job order) and writes the run folder, `trials.csv` joined from
/// the jobs' rows files.
fn write_sim(w: &SimShardConfig, jobs: Vec<SimJob>, run: RunDir, made: &RunMade) -> Result<SimRunOutput> {
    let study = &w.study;
    let names = job_names(&sim_jobs(study));
    let parts = made.rows.parts(names.iter().map(String::as_str))?;
    let scatter = collect_scatter(jobs.iter().map(|j| (j.epoch.learner.key(), j.scatter.as_slice())));
    let results: Vec<EpochResult> = jobs.into_iter().map(|j| j.epoch).collect();
    let mut summary = summarize(study, &results);
    summary.wall_s = made.wall_s;
    let attempts: usize = results.iter().map(|e| e.attempts).sum();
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
    let header = trials_header(&crate::learn::logged_names(&oracle.percept_fields()), &oracle.action_space().names)?;
    write_trials_from_rows(&run.path().join("trials.csv"), &header, &parts)?;
    run.write_json("summary.json", &summary)?;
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

#[cfg(test)]
mod tests {
    use super::super::checkpoint::CheckpointDir;
    use super::super::jobs::execute;
    use super::super::rows::{RowFiles, RowSpool};
    use super::*;
    use crate::experiment::run_epoch;
    use crate::report::{scatter_from_results, write_trials_csv};

    fn small() -> SimStudy {
        SimStudy { epochs: 3, interactions: 20, classification_window: 20, ..SimStudy::default() }
    }

    /// What a run holds once its jobs finished: the jobs' results, in job order.
    fn kept(results: Vec<Option<JobResult<SimJob>>>) -> Vec<SimJob> {
        results.into_iter().flatten().map(|r| r.unwrap()).collect()
    }

    #[test]
    fn finished_jobs_hold_no_records_and_their_rows_make_the_trials_file() {
        let study = small();
        let jobs = SimJobs::new(&study, &study.objects, None, 2).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let spool = RowSpool::at(dir.path().join("rows")).unwrap();
        let kept = kept(execute(&jobs, None, Some(&spool), None, &|| {}).unwrap().0);
        assert_eq!(kept.len(), study.learners.len() * study.epochs);
        // Memory does not grow with the trials: no job keeps a record, only its counts.
        assert!(kept.iter().all(|j| j.epoch.records.is_empty() && j.epoch.attempts >= study.interactions));
        // The same epochs with their records write the same trials.csv, byte for byte.
        let oracle = study.oracle.build();
        let whole: Vec<EpochResult> = sim_jobs(&study)
            .iter()
            .map(|&(l, e)| run_epoch(&study.protocol(), &study.learners[l], e, oracle.as_ref(), &study.objects).unwrap())
            .collect();
        let (percepts, actions) = (crate::learn::logged_names(&oracle.percept_fields()), oracle.action_space().names);
        write_trials_csv(&dir.path().join("records.csv"), &whole, &percepts, &actions).unwrap();
        let parts = RowFiles::new(vec![spool.dir().to_path_buf()]).parts(jobs.names().iter().map(String::as_str)).unwrap();
        write_trials_from_rows(&dir.path().join("rows.csv"), &trials_header(&percepts, &actions).unwrap(), &parts).unwrap();
        assert_eq!(std::fs::read(dir.path().join("rows.csv")).unwrap(), std::fs::read(dir.path().join("records.csv")).unwrap());
        for (job, epoch) in kept.iter().zip(&whole) {
            assert_eq!(job.epoch.attempts, epoch.records.len());
            assert_eq!(job.scatter, epoch_scatter(epoch, 2));
        }
        assert_eq!(collect_scatter(kept.iter().map(|j| (j.epoch.learner.key(), j.scatter.as_slice()))), scatter_from_results(&whole, 2));
    }

    #[test]
    fn a_checkpointed_job_whose_rows_are_missing_runs_again() {
        let study = small();
        let jobs = SimJobs::new(&study, &study.objects, None, 0).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let checkpoint = CheckpointDir::open(&out, &1u32, false, "test").unwrap();
        let spool = RowSpool::at(checkpoint.dir().join("rows")).unwrap();
        let first = kept(execute(&jobs, Some(&checkpoint), Some(&spool), None, &|| {}).unwrap().0);
        std::fs::remove_file(spool.path(&jobs.names()[1])).unwrap();
        let (again, resumed) = execute(&jobs, Some(&checkpoint), Some(&spool), None, &|| {}).unwrap();
        assert_eq!(resumed, jobs.names().len() - 1);
        assert!(spool.has(&jobs.names()[1]));
        assert_eq!(kept(again), first);
    }
}
