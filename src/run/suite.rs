//! Building an object suite: procedural objects generated, written, loaded (validated and
//! decomposed), measured (complexity from the decomposition, difficulty from random-action
//! physics trials), binned into a complexity × difficulty grid and split, into a suite folder
//! that is whole or absent.

use super::thread_pool;
use crate::error::{Error, Result};
use crate::experiment::difficulty::{random_success, RandomSuccess};
use crate::objects::procedural::{procedural_object, ProceduralObject};
use crate::objects::suite::{assign_splits, hash_objects, SuiteEntry, SuiteFile, SuiteHeader, SUITE_FORMAT};
use crate::objects::{generate::write_generated, LoadOptions, MeshObject, TableObject};
use crate::oracle::{Perception, PhysicsOracle};
use crate::report::RunDir;
use crate::scene::{Mount, SceneSpec};
use crate::seed::SeedStream;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What `graspbench objects procedural` builds.
#[derive(Debug, Clone)]
pub struct ProceduralSuiteOptions {
    /// Objects to generate.
    pub count: u32,
    /// Seed of the shapes, the difficulty trials and the splits.
    pub seed: u64,
    /// The suite folder to write (replaced whole if it exists).
    pub dir: PathBuf,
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

impl ProceduralSuiteOptions {
    /// Every parameter checked before any work, each error naming its flag.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &str, value: String, expected: &str| Error::InvalidParam { name: name.into(), value, expected: expected.into() };
        if !(1..=100_000).contains(&self.count) {
            return Err(bad("count", self.count.to_string(), "1 to 100000 objects"));
        }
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
    let run = RunDir::create(&options.dir)?;
    let made: Vec<ProceduralObject> = (0..options.count).map(|i| procedural_object(options.seed, i)).collect();
    for p in &made {
        write_generated(run.path(), p.generated.clone())?;
    }
    let oracle = PhysicsOracle { spec: options.scene.clone(), mount: options.mount, perception: Perception::Truth };
    let seeds = SeedStream::new(options.seed);
    let load = LoadOptions::default();
    let dir = run.path().to_path_buf();
    let measured: Vec<std::result::Result<Measured, Rejected>> = thread_pool(options.threads)?.install(|| {
        (0..made.len())
            .into_par_iter()
            .map(|i| {
                let out = measure(&dir, &made[i], &oracle, &load, options.trials, seeds, i as u64);
                progress();
                out
            })
            .collect()
    });
    let (kept, rejected) = partition(measured);
    if kept.is_empty() {
        return Err(Error::Results { path: options.dir.clone(), reason: format!("no object could be used ({} rejected)", rejected.len()) });
    }
    for r in &rejected {
        remove_object(&dir, &r.name);
    }
    let suite = suite_file(options, &dir, &kept)?;
    suite.write(run.path())?;
    let dir = run.commit()?;
    Ok(SuiteBuild { suite, dir, rejected, trials_run: u64::from(options.trials) * kept.len() as u64 })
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
    p: &ProceduralObject,
    oracle: &PhysicsOracle,
    load: &LoadOptions,
    trials: u32,
    seeds: SeedStream,
    job: u64,
) -> std::result::Result<Measured, Rejected> {
    let name = p.generated.sidecar.name.clone();
    let mesh_path = dir.join(&p.generated.sidecar.mesh);
    let object = MeshObject::load(&mesh_path, load).map_err(|e| Rejected { name: name.clone(), reason: e.to_string() })?;
    let report = &object.decomposition.report;
    let complexity = (1.0 - 1.0 / report.convex_hull_ratio).max(0.0);
    let hulls = report.hulls;
    let table = TableObject::shaped(&name, Arc::new(object));
    let difficulty = random_success(oracle, &table, trials, seeds, job);
    Ok(Measured {
        name,
        mesh: p.generated.sidecar.mesh.clone(),
        family: format!("{}/{}", p.family, p.variant),
        complexity,
        hulls,
        difficulty,
    })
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

fn suite_file(options: &ProceduralSuiteOptions, dir: &Path, kept: &[Measured]) -> Result<SuiteFile> {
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
        name: format!("procedural-s{}", options.seed),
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
