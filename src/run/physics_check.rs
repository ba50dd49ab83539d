//! The physics check from options to a committed run folder (`summary.json`, `REPORT.md`,
//! the figures and `manifest.json`).

use super::thread_pool;
use crate::error::Result;
use crate::experiment::physics_check::{EngineResults, PhysicsCheck, PhysicsCheckConfig};
use crate::report::physics_check::{physics_check_report, write_physics_check_figures};
use crate::report::{InputSources, Manifest, RunDir};
use crate::scene::SceneSpec;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Where and how to run.
#[derive(Debug, Clone)]
pub struct PhysicsCheckRunOptions {
    /// The study's size.
    pub config: PhysicsCheckConfig,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// The run folder to write (replaced if it exists).
    pub out: PathBuf,
    /// Another engine's results on the same tests, to put beside rapier's.
    pub other: Option<PathBuf>,
    /// Where the inputs came from (`scene`), for the manifest.
    pub inputs: InputSources,
}

/// What a finished physics check produced.
#[derive(Debug, Clone)]
pub struct PhysicsCheckRunOutput {
    /// The committed run folder.
    pub path: PathBuf,
    /// The results.
    pub check: PhysicsCheck,
    /// Wall time of the tests, s.
    pub wall_s: f64,
}

#[derive(Serialize)]
struct Config<'a> {
    study: &'a PhysicsCheckConfig,
    scene: &'a SceneSpec,
    other_engine: Option<&'a str>,
}

/// Runs the physics check in scene `spec` and writes its run folder.
pub fn run_physics_check(spec: &SceneSpec, options: &PhysicsCheckRunOptions) -> Result<PhysicsCheckRunOutput> {
    if spec.trial.lift_accel_m_s2.is_none() {
        return Err(crate::Error::InvalidParam {
            name: "scene trial.lift_accel_m_s2".into(),
            value: "absent".into(),
            expected: "a lift acceleration: without one the lift's velocity is a step, with no bounded acceleration for Coulomb's limit"
                .into(),
        });
    }
    let other = options.other.as_deref().map(EngineResults::read).transpose()?;
    let pool = thread_pool(options.threads)?;
    let threads = pool.current_num_threads();
    let started = Instant::now();
    let check = pool.install(|| PhysicsCheck::run(spec, &options.config));
    let wall_s = started.elapsed().as_secs_f64();
    let run = RunDir::create(&options.out)?;
    let criteria = check.check();
    let summary = serde_json::json!({
        "results": &check, "criteria": criteria, "all_pass": criteria.iter().all(|c| c.pass),
        "other_engine": other, "wall_s": wall_s, "threads": threads,
    });
    run.write_json("summary.json", &summary)?;
    let mut files = vec!["summary.json".to_string()];
    files.extend(write_physics_check_figures(run.path(), &check, other.as_ref())?);
    files.extend(["REPORT.md".to_string(), "manifest.json".to_string()]);
    let scene = options.inputs.get("scene").map_or("embedded", String::as_str);
    run.write_text("REPORT.md", &physics_check_report(&check, other.as_ref(), scene, wall_s))?;
    let config = Config { study: &options.config, scene: spec, other_engine: other.as_ref().map(|o| o.engine.as_str()) };
    let manifest = Manifest::new("physics-check", &config, 0, threads, wall_s, files).with_inputs(&options.inputs);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    Ok(PhysicsCheckRunOutput { path, check, wall_s })
}
