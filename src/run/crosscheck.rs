//! The cross-check of physics against the kinematic model, from options to a committed run
//! folder (`rows.csv`, `summary.json`, `REPORT.md`).

use super::build::Build;
use super::jobs::{JobResult, Jobs, Shard};
use super::runner::{merge_study, run_study, run_study_shard, RunPlace};
use super::shard::ShardReport;
use super::study::{finished, RunMade, Study};
use crate::error::Result;
use crate::experiment::{summarize_cross_check, BandSummary, CrossCheckRow, CrossCheckTrials};
use crate::report::crosscheck::{crosscheck_report, write_crosscheck_rows, CrossCheckConfig};
use crate::report::RunDir;
use crate::scene::{Mount, SceneSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The bands of φ the cross-check compares, degrees.
pub const BANDS: [[f64; 2]; 2] = [[0.0, 45.0], [45.0, 90.0]];

/// Where and how to run.
#[derive(Debug, Clone)]
pub struct CrossCheckRunOptions {
    /// Random boxes per band of φ.
    pub per_band: usize,
    /// What carries the gripper.
    pub mount: Mount,
    /// Master seed.
    pub seed: u64,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// The run folder to write (replaced if it exists).
    pub out: PathBuf,
    /// Where the scene came from, for the report.
    pub scene_label: String,
    /// Continue a shard from its checkpoint.
    pub resume: bool,
}

/// What a finished cross-check produced.
#[derive(Debug, Clone)]
pub struct CrossCheckRunOutput {
    /// The committed run folder.
    pub path: PathBuf,
    /// Agreement per band.
    pub bands: Vec<BandSummary>,
    /// Trials run.
    pub trials: usize,
    /// Wall time of the trials, s.
    pub wall_s: f64,
    /// Worker threads used.
    pub threads: usize,
}

/// Runs the cross-check in scene `spec` and writes its run folder. `tick` is called after
/// every trial.
pub fn run_crosscheck(spec: &SceneSpec, options: &CrossCheckRunOptions, tick: &(dyn Fn() + Sync)) -> Result<CrossCheckRunOutput> {
    run_study(&CrossCheckStudy::new(spec, options)?, &place(options), tick)
}

/// Runs shard `shard` of the cross-check into a shard folder at `options.out` (resumable
/// with `options.resume`); [`merge_crosscheck`] joins the shards.
pub fn run_crosscheck_shard(
    spec: &SceneSpec,
    options: &CrossCheckRunOptions,
    shard: Shard,
    tick: &(dyn Fn() + Sync),
) -> Result<ShardReport> {
    run_study_shard(&CrossCheckStudy::new(spec, options)?, &place(options), shard, tick)
}

/// Merges the shard folders of one cross-check into the run folder at `out`: the one
/// [`run_crosscheck`] writes (timing aside).
pub fn merge_crosscheck(shards: &[PathBuf], out: &Path) -> Result<CrossCheckRunOutput> {
    merge_study::<CrossCheckStudy>(shards, out)
}

fn place(options: &CrossCheckRunOptions) -> RunPlace {
    RunPlace { out: options.out.clone(), threads: options.threads, resume: options.resume }
}

/// The cross-check as the run layer runs it: its configuration is all it needs.
pub struct CrossCheckStudy {
    config: CrossCheckShardConfig,
}

impl CrossCheckStudy {
    fn new(spec: &SceneSpec, options: &CrossCheckRunOptions) -> Result<Self> {
        Ok(CrossCheckStudy { config: CrossCheckShardConfig::new(spec, options)? })
    }
}

impl Study for CrossCheckStudy {
    type Config = CrossCheckShardConfig;
    type Out = CrossCheckRow;
    type Jobs<'a> = CrossCheckJobs;
    type Output = CrossCheckRunOutput;
    const KIND: &'static str = "crosscheck";
    const SHARD_STUDY: &'static str = "crosscheck-shard";
    const COMMAND: &'static str = "crosscheck";
    const CONFIG_FIELDS: &'static str = "scene, mount, trials per band or seed";

    fn check(&self) -> Result<()> {
        Ok(())
    }

    fn config(&self) -> &CrossCheckShardConfig {
        &self.config
    }

    fn from_config(config: CrossCheckShardConfig) -> Result<Self> {
        Ok(CrossCheckStudy { config })
    }

    fn build(config: &CrossCheckShardConfig) -> Build {
        config.build.clone()
    }

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn jobs(&self, _logs: Option<&Path>) -> Result<CrossCheckJobs> {
        Ok(CrossCheckJobs::new(&self.config))
    }

    fn write(&self, results: Vec<JobResult<CrossCheckRow>>, run: RunDir, made: &RunMade) -> Result<CrossCheckRunOutput> {
        write_crosscheck(&self.config, &finished(results), run, made.wall_s, made.threads)
    }
}

/// A cross-check's configuration, which every shard of it shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossCheckShardConfig {
    scene: SceneSpec,
    /// Where the scene came from, for the report.
    scene_label: String,
    mount: Mount,
    per_band: usize,
    seed: u64,
    build: Build,
}

impl CrossCheckShardConfig {
    fn new(spec: &SceneSpec, options: &CrossCheckRunOptions) -> Result<Self> {
        if options.per_band == 0 {
            return Err(crate::Error::InvalidParam { name: "per_band".into(), value: "0".into(), expected: "at least 1".into() });
        }
        Ok(CrossCheckShardConfig {
            scene: spec.clone(),
            scene_label: options.scene_label.clone(),
            mount: options.mount,
            per_band: options.per_band,
            seed: options.seed,
            build: Build::current(),
        })
    }
}

/// The cross-check's trials as shard jobs (`t<k>`).
pub struct CrossCheckJobs {
    trials: CrossCheckTrials,
    names: Vec<String>,
}

impl CrossCheckJobs {
    fn new(config: &CrossCheckShardConfig) -> Self {
        let trials = CrossCheckTrials::new(&config.scene, config.mount, config.per_band, &BANDS, config.seed);
        let names = (0..trials.len()).map(|k| format!("t{k}")).collect();
        CrossCheckJobs { trials, names }
    }
}

impl Jobs for CrossCheckJobs {
    type Out = CrossCheckRow;

    fn names(&self) -> &[String] {
        &self.names
    }

    fn run(&self, k: usize, progress: &(dyn Fn() + Sync)) -> Result<CrossCheckRow> {
        let row = self.trials.run(k);
        progress();
        Ok(row)
    }

    fn valid(&self, k: usize, row: &CrossCheckRow) -> bool {
        row.index == k
    }

    fn ticks(&self, _: &CrossCheckRow) -> usize {
        1
    }
}

/// Writes `rows.csv`, `summary.json` and `REPORT.md` of the rows (in trial order) into `run`.
fn write_crosscheck(
    config: &CrossCheckShardConfig,
    rows: &[CrossCheckRow],
    run: RunDir,
    wall_s: f64,
    threads: usize,
) -> Result<CrossCheckRunOutput> {
    let bands = summarize_cross_check(rows, &BANDS);
    write_crosscheck_rows(&run.path().join("rows.csv"), rows)?;
    let summary = serde_json::json!({
        "bands": bands, "mount": format!("{:?}", config.mount), "per_band": config.per_band, "seed": config.seed,
        "wall_s": wall_s, "trials_per_s": rows.len() as f64 / wall_s, "threads": threads,
    });
    run.write_json("summary.json", &summary)?;
    let report_config = CrossCheckConfig {
        per_band: config.per_band,
        scene: config.scene_label.clone(),
        mount: config.mount,
        seed: config.seed,
        span_mm: config.scene.gripper.max_opening_mm,
    };
    run.write_text("REPORT.md", &crosscheck_report(&bands, rows, &report_config, wall_s))?;
    let path = run.commit()?;
    Ok(CrossCheckRunOutput { path, bands, trials: rows.len(), wall_s, threads })
}
