//! One laboratory-experiment run from configuration to a committed run folder, resumable.
//!
//! Finished jobs (one condition's run on one object) are checkpointed ([`CheckpointDir`]); a
//! killed run leaves only the hidden checkpoint, and `--resume` finishes it with the results
//! an uninterrupted run writes, because every job is deterministic from (seed, object, run).

use super::checkpoint::CheckpointDir;
use super::thread_pool;
use crate::error::{Error, Result};
use crate::experiment::{summarize_lab, LabJob, LabStudy, LabSummary, LabTrial};
use crate::files::OutputLock;
use crate::objects::TableObject;
use crate::report::{lab_report, write_lab_figures, write_lab_trials_csv, InputSources, Manifest, RunDir};
use crate::scene::SceneSpec;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;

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
struct CheckpointConfig {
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
    validate(study, objects)?;
    // Locked before the checkpoint is touched: a second run for this folder stops here.
    let lock = OutputLock::acquire(&options.out)?;
    let started = Instant::now();
    let pool = thread_pool(options.threads)?;
    let threads = pool.current_num_threads();
    let names: Vec<String> = objects.iter().map(|o| o.name.to_string()).collect();
    let jobs = study.jobs(objects.len());
    let config = CheckpointConfig {
        study: study.clone(),
        scene: spec.clone(),
        objects: names.clone(),
        object_fingerprints: objects.iter().map(fingerprint).collect(),
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        commit: option_env!("GRASPBENCH_GIT_COMMIT").filter(|c| !c.is_empty()).map(String::from),
    };
    let checkpoint = CheckpointDir::open(&options.out, &config, options.resume, "seed, runs, trials, scene or objects")?;
    let done: Vec<(LabJob, Vec<LabTrial>)> = jobs
        .iter()
        .filter_map(|job| {
            let valid = |t: &Vec<LabTrial>| t.len() == study.trials && t.iter().all(|t| t.run == job.run);
            checkpoint.load(&job_name(job), valid).map(|t| (*job, t))
        })
        .collect();
    let resumed_jobs = done.len();
    for _ in 0..done.iter().map(|(_, t)| t.len()).sum::<usize>() {
        tick();
    }
    let todo: Vec<LabJob> = jobs.iter().filter(|j| !done.iter().any(|(d, _)| d == *j)).copied().collect();
    let oracle = study.oracle(spec);
    let ran_started = Instant::now();
    let ran: Vec<(LabJob, Vec<LabTrial>)> = pool.install(|| {
        todo.par_iter()
            .map(|&job| {
                let trials = study.run_job(&oracle, &objects[job.object], job, tick)?;
                checkpoint.save(&job_name(&job), &trials)?;
                Ok((job, trials))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    let wall_s = ran_started.elapsed().as_secs_f64();
    let ran_trials: usize = ran.iter().map(|(_, t)| t.len()).sum();

    let mut all: Vec<(LabJob, Vec<LabTrial>)> = done.into_iter().chain(ran).collect();
    all.sort_by_key(|(job, _)| *job);
    let trials: Vec<LabTrial> = all.into_iter().flat_map(|(_, t)| t).collect();
    let mut summary = summarize_lab(study, &names, &trials, wall_s, threads);
    // Throughput of this session only: resumed jobs took no time here.
    summary.trials_per_s = ran_trials as f64 / wall_s.max(1e-9);
    summary.resumed_jobs = resumed_jobs;

    let run = RunDir::with_lock(lock)?;
    write_lab_trials_csv(&run.path().join("trials.csv"), &trials)?;
    run.write_json("summary.json", &summary)?;
    let mut files = vec!["trials.csv".to_string(), "summary.json".to_string()];
    files.extend(write_lab_figures(run.path(), &summary, &trials)?);
    run.write_text("REPORT.md", &lab_report(&summary, &trials, &files))?;
    files.extend(["REPORT.md".to_string(), "manifest.json".to_string()]);
    let manifest =
        Manifest::new("lab", &config, study.seed, threads, started.elapsed().as_secs_f64(), files.clone()).with_inputs(&options.inputs);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    checkpoint.remove()?;
    Ok(LabRunOutput { path, summary, files, resumed_jobs })
}

/// Rejects configurations that cannot run: the study's own parameters, then the objects
/// (at least one, each once, with random streams of their own).
fn validate(study: &LabStudy, objects: &[TableObject]) -> Result<()> {
    study.check()?;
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
