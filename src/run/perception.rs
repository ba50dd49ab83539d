//! The perception study from configuration to a committed run folder: every (object, yaw,
//! seed) scan is a job on the one thread pool, collected in job order (so the results do not
//! depend on the thread count), then `scans.csv`, `summary.json`, the figure, `REPORT.md` and
//! `manifest.json`, written atomically. Like every study it shards and merges.

use super::build::Build;
use super::jobs::{JobResult, Jobs, Shard};
use super::runner::{run_study, run_study_shard, RunPlace};
use super::shard::ShardReport;
use super::study::{finished, RunMade, Study};
use crate::error::{Error, Result};
use crate::experiment::{scan_once, summarize_perception, PerceptionScan, PerceptionStudy, PerceptionSummary};
use crate::objects::TableObject;
use crate::report::{perception_report, write_perception_csv, write_perception_figure, InputSources, Manifest, RunDir};
use crate::scene::SceneSpec;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Where and how to run.
#[derive(Debug, Clone)]
pub struct PerceptionRunOptions {
    /// The run folder to create (replaced if it exists).
    pub out: PathBuf,
    /// Worker threads; 0 uses one per core.
    pub threads: usize,
    /// Where the scene and objects came from, for the manifest.
    pub inputs: InputSources,
    /// Continue a shard from its checkpoint (a whole run is not checkpointed: it is minutes).
    pub resume: bool,
}

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct PerceptionRunOutput {
    /// The committed run folder.
    pub path: PathBuf,
    /// Its summary.
    pub summary: PerceptionSummary,
}

/// The configuration a manifest records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PerceptionRecord {
    study: PerceptionStudy,
    scene: SceneSpec,
    objects: Vec<String>,
}

/// A perception run's configuration, which every shard of it shares: the manifest's, where
/// the inputs came from, and the graspbench that ran it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptionConfig {
    run: PerceptionRecord,
    inputs: InputSources,
    build: Build,
}

/// Scans every object of `objects` at every yaw and seed of `study` in scene `spec` and
/// writes the run folder. `tick` is called after every scan.
pub fn run_perception(
    study: &PerceptionStudy,
    spec: &SceneSpec,
    objects: &[TableObject],
    options: &PerceptionRunOptions,
    tick: &(dyn Fn() + Sync),
) -> Result<PerceptionRunOutput> {
    run_study(&PerceptionRunStudy::new(study, spec, objects, options), &place(options), tick)
}

/// Runs shard `shard` of the run [`run_perception`] would make into a shard folder at
/// `options.out` (resumable with `options.resume`); `graspbench merge` joins the shards.
pub fn run_perception_shard(
    study: &PerceptionStudy,
    spec: &SceneSpec,
    objects: &[TableObject],
    options: &PerceptionRunOptions,
    shard: Shard,
    tick: &(dyn Fn() + Sync),
) -> Result<ShardReport> {
    run_study_shard(&PerceptionRunStudy::new(study, spec, objects, options), &place(options), shard, tick)
}

fn place(options: &PerceptionRunOptions) -> RunPlace {
    RunPlace { out: options.out.clone(), threads: options.threads, resume: options.resume }
}

/// The perception study as the run layer runs it: its configuration and the objects it
/// scans (none in a merge).
pub struct PerceptionRunStudy {
    config: PerceptionConfig,
    objects: Vec<TableObject>,
}

impl PerceptionRunStudy {
    fn new(study: &PerceptionStudy, spec: &SceneSpec, objects: &[TableObject], options: &PerceptionRunOptions) -> Self {
        let run =
            PerceptionRecord { study: study.clone(), scene: spec.clone(), objects: objects.iter().map(|o| o.name.to_string()).collect() };
        let config = PerceptionConfig { run, inputs: options.inputs.clone(), build: Build::current() };
        PerceptionRunStudy { config, objects: objects.to_vec() }
    }
}

impl Study for PerceptionRunStudy {
    type Config = PerceptionConfig;
    type Out = PerceptionScan;
    type Jobs<'a> = PerceptionJobs<'a>;
    type Output = PerceptionRunOutput;
    const KIND: &'static str = "perception";
    const SHARD_STUDY: &'static str = "perception-shard";
    const COMMAND: &'static str = "paper perception";
    const CONFIG_FIELDS: &'static str = "study, scene or objects";

    fn check(&self) -> Result<()> {
        self.config.run.study.check()?;
        if self.objects.is_empty() {
            return Err(Error::InvalidParam { name: "objects".into(), value: "none".into(), expected: "at least one object".into() });
        }
        Ok(())
    }

    fn config(&self) -> &PerceptionConfig {
        &self.config
    }

    fn from_config(config: PerceptionConfig) -> Result<Self> {
        Ok(PerceptionRunStudy { config, objects: Vec::new() })
    }

    fn build(config: &PerceptionConfig) -> Build {
        config.build.clone()
    }

    fn seed(&self) -> u64 {
        self.config.run.study.seeds.first().copied().unwrap_or(0)
    }

    fn jobs(&self, _logs: Option<&Path>) -> Result<PerceptionJobs<'_>> {
        let jobs = self.config.run.study.jobs(self.config.run.objects.len());
        let names = jobs.iter().map(|(o, yaw, seed)| format!("o{o}-y{yaw}-s{seed}")).collect();
        Ok(PerceptionJobs { config: &self.config, objects: &self.objects, jobs, names })
    }

    fn write(&self, results: Vec<JobResult<PerceptionScan>>, run: RunDir, made: &RunMade) -> Result<PerceptionRunOutput> {
        write_perception(&self.config, self.seed(), &finished(results), run, made)
    }
}

/// The perception study's scans as jobs (`o<object>-y<yaw>-s<seed>`).
pub struct PerceptionJobs<'a> {
    config: &'a PerceptionConfig,
    /// The objects (empty in a merge, which runs nothing).
    objects: &'a [TableObject],
    jobs: Vec<(usize, f64, u64)>,
    names: Vec<String>,
}

impl Jobs for PerceptionJobs<'_> {
    type Out = PerceptionScan;

    fn names(&self) -> &[String] {
        &self.names
    }

    fn run(&self, k: usize, progress: &(dyn Fn() + Sync)) -> Result<PerceptionScan> {
        let (o, yaw, seed) = self.jobs[k];
        let object = self.objects.get(o).ok_or_else(|| Error::InvalidParam {
            name: "objects".into(),
            value: format!("job {}", self.names[k]),
            expected: "the run's objects loaded".into(),
        })?;
        let scan = scan_once(&self.config.run.scene, object, yaw, seed)?;
        progress();
        Ok(scan)
    }

    fn valid(&self, k: usize, scan: &PerceptionScan) -> bool {
        let (o, yaw, seed) = self.jobs[k];
        scan.object == self.config.run.objects[o] && scan.yaw_deg.to_bits() == yaw.to_bits() && scan.seed == seed
    }

    fn ticks(&self, _: &PerceptionScan) -> usize {
        1
    }
}

/// Summarises the scans (in job order) and writes the run folder.
fn write_perception(
    config: &PerceptionConfig,
    seed: u64,
    scans: &[PerceptionScan],
    run: RunDir,
    made: &RunMade,
) -> Result<PerceptionRunOutput> {
    let summary = summarize_perception(&config.run.study, scans, made.wall_s, made.threads);
    write_perception_csv(&run.path().join("scans.csv"), scans)?;
    run.write_json("summary.json", &summary)?;
    let mut files = vec!["scans.csv".to_string(), "summary.json".to_string()];
    files.extend(write_perception_figure(run.path(), &summary, scans)?);
    files.extend(["REPORT.md".to_string(), "manifest.json".to_string()]);
    run.write_text("REPORT.md", &perception_report(&summary, &files))?;
    let manifest = Manifest::new("perception", &config.run, seed, made.threads, made.wall_s, files).with_inputs(&config.inputs);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    Ok(PerceptionRunOutput { path, summary })
}
