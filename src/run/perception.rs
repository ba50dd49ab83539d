//! The perception study from configuration to a committed run folder: every (object, yaw,
//! seed) scan on the one thread pool, collected in job order (so the results do not depend on
//! the thread count), then `scans.csv`, `summary.json`, the figure, `REPORT.md` and
//! `manifest.json`, written atomically.

use super::thread_pool;
use crate::error::{Error, Result};
use crate::experiment::{scan_once, summarize_perception, PerceptionStudy, PerceptionSummary};
use crate::objects::TableObject;
use crate::report::{perception_report, write_perception_csv, write_perception_figure, InputSources, Manifest, RunDir};
use crate::scene::SceneSpec;
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Where and how to run.
#[derive(Debug, Clone)]
pub struct PerceptionRunOptions {
    /// The run folder to create (replaced if it exists).
    pub out: PathBuf,
    /// Worker threads; 0 uses one per core.
    pub threads: usize,
    /// Where the scene and objects came from, for the manifest.
    pub inputs: InputSources,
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
#[derive(Serialize)]
struct Config<'a> {
    study: &'a PerceptionStudy,
    scene: &'a SceneSpec,
    objects: Vec<&'a str>,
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
    study.check()?;
    if objects.is_empty() {
        return Err(Error::InvalidParam { name: "objects".into(), value: "none".into(), expected: "at least one object".into() });
    }
    let started = Instant::now();
    let pool = thread_pool(options.threads)?;
    let threads = pool.current_num_threads();
    let jobs = study.jobs(objects.len());
    let scans = pool.install(|| {
        jobs.par_iter()
            .map(|&(o, yaw, seed)| {
                let scan = scan_once(spec, &objects[o], yaw, seed);
                tick();
                scan
            })
            .collect::<Result<Vec<_>>>()
    })?;
    let wall_s = started.elapsed().as_secs_f64();
    let summary = summarize_perception(study, &scans, wall_s, threads);

    let run = RunDir::create(&options.out)?;
    write_perception_csv(&run.path().join("scans.csv"), &scans)?;
    run.write_json("summary.json", &summary)?;
    let mut files = vec!["scans.csv".to_string(), "summary.json".to_string()];
    files.extend(write_perception_figure(run.path(), &summary, &scans)?);
    files.extend(["REPORT.md".to_string(), "manifest.json".to_string()]);
    run.write_text("REPORT.md", &perception_report(&summary, &files))?;
    let config = Config { study, scene: spec, objects: objects.iter().map(|o| &*o.name).collect() };
    let seed = study.seeds.first().copied().unwrap_or(0);
    let manifest = Manifest::new("perception", &config, seed, threads, wall_s, files).with_inputs(&options.inputs);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    Ok(PerceptionRunOutput { path, summary })
}
