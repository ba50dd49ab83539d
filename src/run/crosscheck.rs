//! The cross-check of physics against the kinematic model, from options to a committed run
//! folder (`rows.csv`, `summary.json`, `REPORT.md`).

use super::shard::{open_shard, run_shard, Build, Jobs, ShardHead, ShardReport, ShardSet, StudyKind};
use super::{thread_pool, Shard};
use crate::error::Result;
use crate::experiment::{cross_check, summarize_cross_check, BandSummary, CrossCheckRow, CrossCheckTrials};
use crate::files::OutputLock;
use crate::report::crosscheck::{crosscheck_report, write_crosscheck_rows, CrossCheckConfig};
use crate::report::RunDir;
use crate::scene::{Mount, SceneSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    let config = CrossCheckShardConfig::new(spec, options)?;
    let pool = thread_pool(options.threads)?;
    let threads = pool.current_num_threads();
    let started = Instant::now();
    let rows = pool.install(|| cross_check(spec, options.mount, options.per_band, &BANDS, options.seed, tick));
    write_crosscheck(&config, &rows, RunDir::create(&options.out)?, started.elapsed().as_secs_f64(), threads)
}

/// Runs shard `shard` of the cross-check into a shard folder at `options.out` (resumable
/// with `options.resume`); [`merge_crosscheck`] joins the shards.
pub fn run_crosscheck_shard(
    spec: &SceneSpec,
    options: &CrossCheckRunOptions,
    shard: Shard,
    tick: &(dyn Fn() + Sync),
) -> Result<ShardReport> {
    let config = CrossCheckShardConfig::new(spec, options)?;
    let fields = "scene, mount, trials per band or seed";
    let (run, pool, checkpoint) = open_shard(&options.out, options.threads, &config, shard, options.resume, fields)?;
    let jobs = CrossCheckJobs::new(&config);
    let head = ShardHead { study: StudyKind::CrossCheck, config: &config, shard, seed: options.seed };
    run_shard(&head, &jobs, checkpoint, run, &pool, tick)
}

/// Merges the shard folders of one cross-check into the run folder at `out`: the one
/// [`run_crosscheck`] writes (timing aside).
pub fn merge_crosscheck(shards: &[PathBuf], out: &Path) -> Result<CrossCheckRunOutput> {
    let set: ShardSet<CrossCheckShardConfig> = ShardSet::read(shards, StudyKind::CrossCheck)?;
    let config = set.config().clone();
    set.check_build(&config.build)?;
    let lock = OutputLock::acquire(out)?;
    let rows = set.collect_done(&CrossCheckJobs::new(&config))?;
    write_crosscheck(&config, &rows, RunDir::with_lock(lock)?, set.wall_s(), 1)
}

/// A cross-check's configuration, which every shard of it shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct CrossCheckShardConfig {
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
struct CrossCheckJobs {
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
