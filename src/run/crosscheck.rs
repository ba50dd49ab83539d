//! The cross-check of physics against the kinematic model, from options to a committed run
//! folder (`rows.csv`, `summary.json`, `REPORT.md`).

use super::thread_pool;
use crate::error::Result;
use crate::experiment::{cross_check, summarize_cross_check, BandSummary};
use crate::report::crosscheck::{crosscheck_report, write_crosscheck_rows, CrossCheckConfig};
use crate::report::RunDir;
use crate::scene::{Mount, SceneSpec};
use std::path::PathBuf;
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
    if options.per_band == 0 {
        return Err(crate::Error::InvalidParam { name: "per_band".into(), value: "0".into(), expected: "at least 1".into() });
    }
    let pool = thread_pool(options.threads)?;
    let threads = pool.current_num_threads();
    let started = Instant::now();
    let rows = pool.install(|| cross_check(spec, options.mount, options.per_band, &BANDS, options.seed, tick));
    let wall_s = started.elapsed().as_secs_f64();
    let bands = summarize_cross_check(&rows, &BANDS);

    let run = RunDir::create(&options.out)?;
    write_crosscheck_rows(&run.path().join("rows.csv"), &rows)?;
    let summary = serde_json::json!({
        "bands": bands, "mount": format!("{:?}", options.mount), "per_band": options.per_band, "seed": options.seed,
        "wall_s": wall_s, "trials_per_s": rows.len() as f64 / wall_s, "threads": threads,
    });
    run.write_json("summary.json", &summary)?;
    let config = CrossCheckConfig {
        per_band: options.per_band,
        scene: options.scene_label.clone(),
        mount: options.mount,
        seed: options.seed,
        span_mm: spec.gripper.max_opening_mm,
    };
    run.write_text("REPORT.md", &crosscheck_report(&bands, &rows, &config, wall_s))?;
    let path = run.commit()?;
    Ok(CrossCheckRunOutput { path, bands, trials: rows.len(), wall_s, threads })
}
