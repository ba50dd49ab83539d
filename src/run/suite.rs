//! Building an object suite: procedural objects generated and written (or a folder's objects
//! as they are), loaded (validated and decomposed), measured (complexity from the decomposition, difficulty from random-action
//! physics trials), binned into a complexity × difficulty grid and split, into a suite folder
//! that is whole or absent.

use super::thread_pool;
use crate::error::{Error, Result};
use crate::experiment::difficulty::{random_success, RandomSuccess};
use crate::objects::procedural::{procedural_object, ProceduralObject};
use crate::objects::suite::{assign_splits, hash_objects, SuiteEntry, SuiteFile, SuiteHeader, SUITE_FORMAT};
use crate::objects::{generate::write_generated, mesh_files, LoadOptions, MeshObject, Sidecar, TableObject};
use crate::oracle::{Perception, PhysicsOracle};
use crate::report::RunDir;
use crate::scene::{Mount, SceneSpec};
use crate::seed::SeedStream;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How a suite's objects are measured (complexity from the decomposition, difficulty from
/// random-action physics trials) and split, whichever way they were made.
#[derive(Debug, Clone)]
pub struct SuiteMeasurement {
    /// Seed of the difficulty trials and the splits (and of the shapes, when generated).
    pub seed: u64,
    /// Random-action trials per object for its difficulty.
    pub trials: u32,
    /// Cells along complexity and along difficulty.
    pub grid: [usize; 2],
    /// Occupied cells held out whole as `test_novel`.
    pub novel_cells: usize,
    /// The scene the difficulty trials run in.
    pub scene: SceneSpec,
    /// What carries the gripper in those trials.
    pub mount: Mount,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// The command line, recorded as the suite's `source`.
    pub command: String,
}

impl SuiteMeasurement {
    /// Every parameter checked before any work, each error naming its flag.
    pub fn check(&self) -> Result<()> {
        if !(1..=10_000).contains(&self.trials) {
            return Err(bad("trials", self.trials.to_string(), "1 to 10000 trials per object"));
        }
        if self.grid.iter().any(|&g| !(1..=16).contains(&g)) {
            return Err(bad("grid", format!("{}x{}", self.grid[0], self.grid[1]), "1 to 16 cells along each axis"));
        }
        if self.novel_cells > self.grid[0].min(self.grid[1]) {
            return Err(bad(
                "novel-cells",
                self.novel_cells.to_string(),
                "at most the smaller grid dimension (held-out cells share no bin)",
            ));
        }
        Ok(())
    }
}

fn bad(name: &str, value: String, expected: &str) -> Error {
    Error::InvalidParam { name: name.into(), value, expected: expected.into() }
}

/// What `graspbench objects procedural` builds.
#[derive(Debug, Clone)]
pub struct ProceduralSuiteOptions {
    /// Objects to generate.
    pub count: u32,
    /// The suite folder to write (replaced whole if it exists).
    pub dir: PathBuf,
    /// How they are measured and split.
    pub measurement: SuiteMeasurement,
}

impl ProceduralSuiteOptions {
    /// Every parameter checked before any work, each error naming its flag.
    pub fn check(&self) -> Result<()> {
        if !(1..=100_000).contains(&self.count) {
            return Err(bad("count", self.count.to_string(), "1 to 100000 objects"));
        }
        self.measurement.check()
    }
}

/// An object that could not go into the suite, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejected {
    /// The object's name.
    pub name: String,
    /// Why it was left out.
    pub reason: String,
}

/// What a suite build made.
#[derive(Debug, Clone)]
pub struct SuiteBuild {
    /// The suite file as written.
    pub suite: SuiteFile,
    /// Where it was written.
    pub dir: PathBuf,
    /// Objects generated but left out, with their reasons (never silently dropped).
    pub rejected: Vec<Rejected>,
    /// Trials run for the difficulties.
    pub trials_run: u64,
}

/// Generates, measures, bins and splits `options.count` procedural objects into a suite
/// folder. `progress` is called once per object measured (from worker threads).
pub fn build_procedural_suite(options: &ProceduralSuiteOptions, progress: &(dyn Fn() + Sync)) -> Result<SuiteBuild> {
    options.check()?;
    let m = &options.measurement;
    let run = RunDir::create(&options.dir)?;
    let made: Vec<ProceduralObject> = (0..options.count).map(|i| procedural_object(m.seed, i)).collect();
    for p in &made {
        write_generated(run.path(), p.generated.clone())?;
    }
    let candidates: Vec<Candidate> = made
        .iter()
        .map(|p| Candidate {
            name: p.generated.sidecar.name.clone(),
            mesh: p.generated.sidecar.mesh.clone(),
            family: format!("{}/{}", p.family, p.variant),
        })
        .collect();
    let (kept, rejected) = measure_all(run.path(), &candidates, m, progress)?;
    for r in &rejected {
        remove_object(run.path(), &r.name);
    }
    let suite = suite_file(m, &format!("procedural-s{}", m.seed), run.path(), &kept)?;
    suite.write(run.path())?;
    let dir = run.commit()?;
    Ok(SuiteBuild { suite, dir, rejected, trials_run: u64::from(m.trials) * kept.len() as u64 })
}

/// Measures, bins and splits the objects already in the folder `dir` (every mesh with a
/// sidecar: `objects add`, `objects import-urdf` or a user's own) and writes its
/// `suite.toml`, named `name`. Objects that do not load are left out of the suite with their
/// reasons, and left in the folder.
pub fn build_folder_suite(dir: &Path, name: &str, m: &SuiteMeasurement, progress: &(dyn Fn() + Sync)) -> Result<SuiteBuild> {
    m.check()?;
    let mut candidates = Vec::new();
    let mut rejected = Vec::new();
    for mesh in mesh_files(dir)? {
        let file = mesh.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        match Sidecar::load(&Sidecar::path_for(&mesh)) {
            Ok(sidecar) => candidates.push(Candidate { name: sidecar.name, mesh: file, family: "folder".into() }),
            Err(e) => rejected.push(Rejected { name: file, reason: format!("no usable sidecar: {e}") }),
        }
    }
    let (kept, measured_out) = measure_all(dir, &candidates, m, progress)?;
    rejected.extend(measured_out);
    let suite = suite_file(m, name, dir, &kept)?;
    suite.write(dir)?;
    Ok(SuiteBuild { suite, dir: dir.to_path_buf(), rejected, trials_run: u64::from(m.trials) * kept.len() as u64 })
}

/// An object to measure: its name, its mesh file in the suite folder, its family.
struct Candidate {
    name: String,
    mesh: String,
    family: String,
}

/// Every candidate measured in parallel (difficulty trials on streams of the measurement's
/// seed, job = the candidate's index): the kept and the rejected, in candidate order.
fn measure_all(
    dir: &Path,
    candidates: &[Candidate],
    m: &SuiteMeasurement,
    progress: &(dyn Fn() + Sync),
) -> Result<(Vec<Measured>, Vec<Rejected>)> {
    let oracle = PhysicsOracle::new(m.scene.clone(), m.mount, Perception::Truth);
    let seeds = SeedStream::new(m.seed);
    let load = LoadOptions::default();
    let measured: Vec<std::result::Result<Measured, Rejected>> = thread_pool(m.threads)?.install(|| {
        (0..candidates.len())
            .into_par_iter()
            .map(|i| {
                let out = measure(dir, &candidates[i], &oracle, &load, m.trials, seeds, i as u64);
                progress();
                out
            })
            .collect()
    });
    let (kept, rejected) = partition(measured);
    if kept.is_empty() {
        return Err(Error::Results { path: dir.to_path_buf(), reason: format!("no object could be used ({} rejected)", rejected.len()) });
    }
    Ok((kept, rejected))
}

/// One object with its measurements.
struct Measured {
    name: String,
    mesh: String,
    family: String,
    complexity: f64,
    hulls: usize,
    difficulty: RandomSuccess,
}

fn measure(
    dir: &Path,
    c: &Candidate,
    oracle: &PhysicsOracle,
    load: &LoadOptions,
    trials: u32,
    seeds: SeedStream,
    job: u64,
) -> std::result::Result<Measured, Rejected> {
    let object = MeshObject::load(&dir.join(&c.mesh), load).map_err(|e| Rejected { name: c.name.clone(), reason: e.to_string() })?;
    let report = &object.decomposition.report;
    let complexity = (1.0 - 1.0 / report.convex_hull_ratio).max(0.0);
    let hulls = report.hulls;
    let table = TableObject::shaped(&c.name, Arc::new(object));
    let difficulty = random_success(oracle, &table, trials, seeds, job);
    Ok(Measured { name: c.name.clone(), mesh: c.mesh.clone(), family: c.family.clone(), complexity, hulls, difficulty })
}

fn partition(measured: Vec<std::result::Result<Measured, Rejected>>) -> (Vec<Measured>, Vec<Rejected>) {
    let (mut kept, mut rejected) = (Vec::new(), Vec::new());
    for m in measured {
        match m {
            Ok(m) => kept.push(m),
            Err(r) => rejected.push(r),
        }
    }
    (kept, rejected)
}

fn remove_object(dir: &Path, name: &str) {
    for ext in ["obj", "toml"] {
        let _ = std::fs::remove_file(dir.join(format!("{name}.{ext}")));
    }
}

fn suite_file(options: &SuiteMeasurement, name: &str, dir: &Path, kept: &[Measured]) -> Result<SuiteFile> {
    let complexity: Vec<f64> = kept.iter().map(|m| m.complexity).collect();
    let difficulty: Vec<f64> = kept.iter().map(|m| 1.0 - m.difficulty.rate()).collect();
    let plan = assign_splits(&complexity, &difficulty, options.grid, options.novel_cells, options.seed);
    let objects: Vec<SuiteEntry> = kept
        .iter()
        .enumerate()
        .map(|(i, m)| SuiteEntry {
            name: m.name.clone(),
            mesh: m.mesh.clone(),
            split: plan.splits[i],
            family: m.family.clone(),
            complexity: round6(m.complexity),
            hulls: m.hulls,
            random_success: round6(m.difficulty.rate()),
            difficulty: round6(difficulty[i]),
            cell: plan.cells[i],
        })
        .collect();
    let hash = hash_objects(dir, &objects)?;
    let suite = SuiteHeader {
        name: name.to_string(),
        format: SUITE_FORMAT,
        source: options.command.clone(),
        hash,
        seed: options.seed,
        grid: options.grid,
        difficulty_trials: options.trials,
        complexity_edges: plan.complexity_edges.iter().map(|&e| round6(e)).collect(),
        difficulty_edges: plan.difficulty_edges.iter().map(|&e| round6(e)).collect(),
        novel_cells: plan.novel_cells,
    };
    Ok(SuiteFile { suite, objects })
}

fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}
