//! One simulation-study run from configuration to a committed run folder.

use super::thread_pool;
use crate::error::{Error, Result};
use crate::experiment::{summarize, SimStudy, SimSummary};
use crate::files::OutputLock;
use crate::objects::ObjectSource;
use crate::oracle::{GraspOracle, KinematicOracle, OracleReading, PhysicsOracle};
use crate::report::markdown::sim_report;
use crate::report::sim_figures::write_sim_figures;
use crate::report::{scatter_from_results, write_trials_csv, InputSources, Manifest, RunDir};
use crate::seed::{Purpose, SeedStream};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Where and how to run.
#[derive(Debug, Clone)]
pub struct SimRunOptions {
    /// The run folder to create (replaced if it exists).
    pub out: PathBuf,
    /// Worker threads; 0 uses rayon's default (one per core).
    pub threads: usize,
    /// Epochs whose learned actions are drawn in figure 15.
    pub scatter_epochs: u32,
    /// Run on the rapier trial instead of the study's kinematic oracle.
    pub physics: Option<PhysicsSim>,
    /// Where the scene and objects came from, for the manifest.
    pub inputs: InputSources,
}

/// The physics version of the simulation study: the oracle and the objects it grasps.
#[derive(Clone)]
pub struct PhysicsSim {
    /// The rapier grasp trial.
    pub oracle: PhysicsOracle,
    /// The objects (random boxes, or meshes from a folder).
    pub objects: Arc<dyn ObjectSource>,
    /// What the objects are, for the manifest and the report (`random boxes`, a folder).
    pub objects_label: String,
}

impl std::fmt::Debug for PhysicsSim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PhysicsSim").field("oracle", &self.oracle).field("objects_label", &self.objects_label).finish()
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
    study.check()?;
    // Locked before the study runs: a second run for this folder stops here, not at the end.
    let lock = OutputLock::acquire(&options.out)?;
    let started = Instant::now();
    let pool = thread_pool(options.threads)?;
    let threads = pool.current_num_threads();
    let (results, sim_s) = pool.install(|| {
        let t = Instant::now();
        let r = match &options.physics {
            None => study.run(progress),
            Some(p) => study.run_on(&p.oracle, p.objects.as_ref(), progress),
        };
        (r, t.elapsed().as_secs_f64())
    });
    let results = results?;
    let mut summary = summarize(study, &results);
    summary.wall_s = sim_s;
    let attempts: usize = results.iter().map(|e| e.records.len()).sum();
    summary.attempts_per_s = attempts as f64 / sim_s.max(1e-9);
    let oracle: &dyn GraspOracle = match &options.physics {
        None => {
            summary.random_action_success_rate = random_rates(study);
            &study.oracle
        }
        Some(p) => {
            summary.oracle_reading =
                format!("physics ({:?} mount, {:?} perception, {})", p.oracle.mount, p.oracle.perception, p.objects_label);
            &p.oracle
        }
    };

    let run = RunDir::with_lock(lock)?;
    write_trials_csv(&run.path().join("trials.csv"), &results, &oracle.percept_names(), &oracle.action_space().names)?;
    run.write_json("summary.json", &summary)?;
    let scatter = scatter_from_results(&results, options.scatter_epochs);
    let mut files = vec!["trials.csv".to_string(), "summary.json".to_string()];
    files.extend(write_sim_figures(run.path(), &summary, &scatter)?);
    run.write_text("REPORT.md", &sim_report(&summary, &files))?;
    files.extend(["REPORT.md".to_string(), "manifest.json".to_string()]);
    // The study's own fields at the top, the physics oracle beside them when it ran.
    let mut config = serde_json::to_value(study).map_err(|e| Error::Results { path: options.out.clone(), reason: e.to_string() })?;
    if let (Some(p), Some(map)) = (&options.physics, config.as_object_mut()) {
        let physics = serde_json::json!({
            "scene": p.oracle.spec, "mount": p.oracle.mount, "perception": p.oracle.perception, "objects": p.objects_label,
        });
        map.insert("physics".into(), physics);
    }
    let manifest =
        Manifest::new("sim", config, study.seed, threads, started.elapsed().as_secs_f64(), files.clone()).with_inputs(&options.inputs);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    Ok(SimRunOutput { path, summary, files })
}

/// The success rate of uniformly random actions under every reading, from a stream of its
/// own so it never shifts the study's draws.
fn random_rates(study: &SimStudy) -> BTreeMap<String, f64> {
    OracleReading::ALL
        .iter()
        .map(|&reading| {
            let oracle = KinematicOracle { reading, ..study.oracle };
            let mut rng = SeedStream::new(study.seed).stream(u64::MAX, Purpose::IndependentTest);
            (reading.key().to_string(), oracle.random_success_rate(&study.objects, RANDOM_RATE_SAMPLES, &mut rng))
        })
        .collect()
}
