//! Object suites: a folder of objects (mesh + sidecar, as everywhere) and a `suite.toml` that
//! names every object's split and its measured attributes, with a hash over the meshes' and
//! sidecars' bytes so that a task built on the suite knows exactly which objects it grasps.
//!
//! The splits follow the generalisation claims grasp papers make (GraspNet-1Billion's seen /
//! similar / novel): `train` objects are learned on; `test_similar` objects come from the same
//! cells of the complexity × difficulty grid as training objects; `test_novel` objects come
//! from whole cells that no training object occupies ([`assign_splits`]).

use crate::error::{Error, Result};
use crate::seed::{ExpRng, Purpose, SeedStream};
use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The suite file's name inside a suite folder.
pub const SUITE_FILE: &str = "suite.toml";

/// The suite file's format version (bumped when its fields change meaning).
pub const SUITE_FORMAT: u32 = 1;

/// Share of every training cell held out as `test_similar`.
pub const SIMILAR_SHARE: f64 = 0.2;

/// Which part of a suite an object belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Split {
    /// Learned on.
    Train,
    /// Unseen, from grid cells that training objects share.
    TestSimilar,
    /// Unseen, from grid cells held out whole.
    TestNovel,
}

impl Split {
    /// Every split, in order.
    pub const ALL: [Split; 3] = [Split::Train, Split::TestSimilar, Split::TestNovel];

    /// The split's name as written in files (`test_novel`).
    pub fn as_str(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::TestSimilar => "test_similar",
            Split::TestNovel => "test_novel",
        }
    }

    /// Parses a split name.
    pub fn parse(text: &str) -> std::result::Result<Split, String> {
        Split::ALL
            .into_iter()
            .find(|s| s.as_str() == text)
            .ok_or_else(|| format!("unknown split '{text}' (train, test_similar, test_novel)"))
    }
}

/// The suite file: its header and one entry per object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    /// What the suite is and how it was made.
    pub suite: SuiteHeader,
    /// The objects, in name order.
    #[serde(rename = "object", default)]
    pub objects: Vec<SuiteEntry>,
}

/// A suite's header.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteHeader {
    /// The suite's name (`procedural-s1`).
    pub name: String,
    /// [`SUITE_FORMAT`] when written.
    pub format: u32,
    /// How it was made (the command line, or the import's source).
    pub source: String,
    /// blake3 over every object's name, mesh bytes and sidecar bytes, in name order
    /// ([`hash_objects`]).
    pub hash: String,
    /// The seed of the generator and of the split assignment.
    pub seed: u64,
    /// Grid cells along complexity and along difficulty.
    pub grid: [usize; 2],
    /// Random-action trials each object's difficulty was measured with.
    pub difficulty_trials: u32,
    /// Inner edges of the complexity bins (quantiles of the suite's complexities).
    pub complexity_edges: Vec<f64>,
    /// Inner edges of the difficulty bins (quantiles of the suite's difficulties).
    pub difficulty_edges: Vec<f64>,
    /// The cells held out whole as `test_novel`, `[complexity bin, difficulty bin]`.
    pub novel_cells: Vec<[usize; 2]>,
}

/// One object of a suite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteEntry {
    /// The object's name (its sidecar's).
    pub name: String,
    /// The mesh file, in the suite folder.
    pub mesh: String,
    /// Its split.
    pub split: Split,
    /// What made it (`superquadric/bent`, `urdf`...).
    pub family: String,
    /// Shape complexity: 1 − volume / convex-hull volume (0 for a convex object).
    pub complexity: f64,
    /// Convex parts of its decomposition.
    pub hulls: usize,
    /// Success rate of uniformly random actions in the physics trial.
    pub random_success: f64,
    /// Grasp difficulty: 1 − `random_success`.
    pub difficulty: f64,
    /// Its grid cell, `[complexity bin, difficulty bin]`.
    pub cell: [usize; 2],
}

impl SuiteFile {
    /// The suite file of the folder `dir`.
    pub fn path_in(dir: &Path) -> PathBuf {
        dir.join(SUITE_FILE)
    }

    /// Reads and checks the suite file of `dir` (its fields; not yet the objects' bytes).
    pub fn load(dir: &Path) -> Result<SuiteFile> {
        let path = SuiteFile::path_in(dir);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let suite: SuiteFile = toml::from_str(&text).map_err(|e| Error::Config {
            path: path.clone(),
            line: e.span().map(|s| text[..s.start].lines().count().max(1)),
            field: None,
            reason: e.message().to_string(),
        })?;
        suite.check().map_err(|reason| Error::Config { path, line: None, field: Some("object".into()), reason })?;
        Ok(suite)
    }

    /// Writes the suite file into `dir`, atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = SuiteFile::path_in(dir);
        let text =
            toml::to_string(self).map_err(|e| Error::Config { path: path.clone(), line: None, field: None, reason: e.to_string() })?;
        crate::files::write_atomic(&path, text.as_bytes())
    }

    /// The entries' consistency: unique names, cells inside the grid, novel cells held out.
    pub fn check(&self) -> std::result::Result<(), String> {
        if self.suite.format != SUITE_FORMAT {
            return Err(format!("suite format {} (this graspbench reads {SUITE_FORMAT})", self.suite.format));
        }
        let mut names: Vec<&str> = self.objects.iter().map(|o| o.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("object '{}' is listed twice", w[0]));
        }
        let [nc, nd] = self.suite.grid;
        for o in &self.objects {
            if o.cell[0] >= nc || o.cell[1] >= nd {
                return Err(format!("object '{}': cell {:?} outside the {nc} x {nd} grid", o.name, o.cell));
            }
            let novel_cell = self.suite.novel_cells.contains(&o.cell);
            if novel_cell != (o.split == Split::TestNovel) {
                return Err(format!(
                    "object '{}': split {} in cell {:?} (novel cells: {:?})",
                    o.name,
                    o.split.as_str(),
                    o.cell,
                    self.suite.novel_cells
                ));
            }
        }
        Ok(())
    }

    /// The objects of one split.
    pub fn split(&self, split: Split) -> impl Iterator<Item = &SuiteEntry> {
        self.objects.iter().filter(move |o| o.split == split)
    }

    /// Recomputes the hash of `dir`'s objects and compares it with the header's.
    pub fn verify_hash(&self, dir: &Path) -> Result<()> {
        let actual = hash_objects(dir, &self.objects)?;
        if actual != self.suite.hash {
            return Err(Error::Config {
                path: SuiteFile::path_in(dir),
                line: None,
                field: Some("suite.hash".into()),
                reason: format!("the objects' bytes hash to {actual}, the suite says {}: a mesh or sidecar changed", self.suite.hash),
            });
        }
        Ok(())
    }
}

/// blake3 over every entry's name, mesh bytes and sidecar bytes, in name order, each length-
/// prefixed: `blake3:<hex>`. Fails naming the file that cannot be read.
pub fn hash_objects(dir: &Path, entries: &[SuiteEntry]) -> Result<String> {
    hash_named_meshes(dir, entries.iter().map(|e| (e.name.as_str(), e.mesh.as_str())), MissingSidecar::Error)
}

/// What [`hash_named_meshes`] does with a mesh that has no sidecar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum MissingSidecar {
    /// An error naming it (a suite's objects all have sidecars).
    Error,
    /// Hashed as empty (a task may be made of bare meshes).
    Empty,
}

/// blake3 over every (name, mesh file in `dir`) pair's name, mesh bytes and sidecar bytes, in
/// name order, each length-prefixed: `blake3:<hex>`. The one object hash of suites
/// ([`hash_objects`]) and of tasks made from a folder (`task_suite::hash_task_objects`).
pub(crate) fn hash_named_meshes<'a>(
    dir: &Path,
    objects: impl Iterator<Item = (&'a str, &'a str)>,
    missing: MissingSidecar,
) -> Result<String> {
    let mut sorted: Vec<(&str, &str)> = objects.collect();
    sorted.sort_by(|a, b| a.0.cmp(b.0));
    let mut hasher = blake3::Hasher::new();
    for (name, mesh) in sorted {
        let mesh = dir.join(mesh);
        let sidecar = super::Sidecar::path_for(&mesh);
        hasher.update(&(name.len() as u64).to_le_bytes());
        hasher.update(name.as_bytes());
        let read = |path: &Path| std::fs::read(path).map_err(|err| Error::io(path, err));
        let mesh_bytes = read(&mesh)?;
        let sidecar_bytes = if missing == MissingSidecar::Empty && !sidecar.is_file() { Vec::new() } else { read(&sidecar)? };
        for bytes in [mesh_bytes, sidecar_bytes] {
            hasher.update(&(bytes.len() as u64).to_le_bytes());
            hasher.update(&bytes);
        }
    }
    Ok(format!("blake3:{}", hasher.finalize().to_hex()))
}

/// The inner edges of `bins` equal-count bins of `values` (the empirical quantiles at
/// k / bins, by the nearest-rank rule).
pub fn quantile_edges(values: &[f64], bins: usize) -> Vec<f64> {
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return Vec::new();
    }
    (1..bins).map(|k| v[(k * v.len() / bins).min(v.len() - 1)]).collect()
}

/// The bin of `value` among inner `edges` (a value on an edge goes to the upper bin).
pub fn bin_of(value: f64, edges: &[f64]) -> usize {
    edges.iter().take_while(|&&e| value >= e).count()
}

/// What the split assignment decided.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitPlan {
    /// Each object's cell, in input order.
    pub cells: Vec<[usize; 2]>,
    /// Each object's split, in input order.
    pub splits: Vec<Split>,
    /// Inner edges of the complexity bins.
    pub complexity_edges: Vec<f64>,
    /// Inner edges of the difficulty bins.
    pub difficulty_edges: Vec<f64>,
    /// The cells held out whole.
    pub novel_cells: Vec<[usize; 2]>,
}

/// Bins objects by quantiles of complexity and of difficulty into a `grid` and assigns splits:
/// `held_out` occupied cells, no two sharing a complexity or a difficulty bin (so training
/// still covers every bin of both), become `test_novel` whole; of every other cell a seeded
/// [`SIMILAR_SHARE`] (at least one object where the cell has three or more) becomes
/// `test_similar`; the rest `train`. Deterministic in `seed`.
pub fn assign_splits(complexity: &[f64], difficulty: &[f64], grid: [usize; 2], held_out: usize, seed: u64) -> SplitPlan {
    let complexity_edges = quantile_edges(complexity, grid[0]);
    let difficulty_edges = quantile_edges(difficulty, grid[1]);
    let cells: Vec<[usize; 2]> =
        complexity.iter().zip(difficulty).map(|(&c, &d)| [bin_of(c, &complexity_edges), bin_of(d, &difficulty_edges)]).collect();
    let mut rng = SeedStream::new(seed).stream(0, Purpose::Splits);
    let novel_cells = choose_novel_cells(&cells, grid, held_out, &mut rng);
    let mut splits: Vec<Split> = cells.iter().map(|c| if novel_cells.contains(c) { Split::TestNovel } else { Split::Train }).collect();
    for ci in 0..grid[0] {
        for di in 0..grid[1] {
            let cell = [ci, di];
            if novel_cells.contains(&cell) {
                continue;
            }
            let mut members: Vec<usize> = (0..cells.len()).filter(|&i| cells[i] == cell).collect();
            members.shuffle(&mut rng);
            let take = if members.len() >= 3 { ((members.len() as f64 * SIMILAR_SHARE).round() as usize).max(1) } else { 0 };
            for &i in &members[..take] {
                splits[i] = Split::TestSimilar;
            }
        }
    }
    SplitPlan { cells, splits, complexity_edges, difficulty_edges, novel_cells }
}

/// Up to `count` occupied cells in distinct complexity and difficulty bins, drawn from `rng`.
fn choose_novel_cells(cells: &[[usize; 2]], grid: [usize; 2], count: usize, rng: &mut ExpRng) -> Vec<[usize; 2]> {
    let mut candidates: Vec<[usize; 2]> =
        (0..grid[0]).flat_map(|c| (0..grid[1]).map(move |d| [c, d])).filter(|cell| cells.contains(cell)).collect();
    candidates.shuffle(rng);
    let mut chosen: Vec<[usize; 2]> = Vec::new();
    for cell in candidates {
        if chosen.len() == count {
            break;
        }
        if chosen.iter().all(|c| c[0] != cell[0] && c[1] != cell[1]) {
            chosen.push(cell);
        }
    }
    chosen.sort_unstable();
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_bins_are_equal_count() {
        let v: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let edges = quantile_edges(&v, 4);
        assert_eq!(edges, vec![25.0, 50.0, 75.0]);
        let mut counts = [0; 4];
        v.iter().for_each(|&x| counts[bin_of(x, &edges)] += 1);
        assert_eq!(counts, [25; 4]);
    }

    #[test]
    fn novel_cells_are_held_out_whole_and_training_covers_every_bin() {
        // 400 objects spread over a 4 x 4 grid by construction.
        let c: Vec<f64> = (0..400).map(|i| (i % 4) as f64 + 0.5).collect();
        let d: Vec<f64> = (0..400).map(|i| ((i / 4) % 4) as f64 + 0.5).collect();
        let plan = assign_splits(&c, &d, [4, 4], 3, 9);
        assert_eq!(plan.novel_cells.len(), 3);
        for (i, cell) in plan.cells.iter().enumerate() {
            assert_eq!(plan.splits[i] == Split::TestNovel, plan.novel_cells.contains(cell));
        }
        for bin in 0..4 {
            assert!(plan.cells.iter().zip(&plan.splits).any(|(c, s)| *s == Split::Train && c[0] == bin));
            assert!(plan.cells.iter().zip(&plan.splits).any(|(c, s)| *s == Split::Train && c[1] == bin));
        }
        let similar = plan.splits.iter().filter(|s| **s == Split::TestSimilar).count();
        assert_eq!(similar, 13 * 5, "a fifth of each of the 13 training cells of 25");
        assert_eq!(plan, assign_splits(&c, &d, [4, 4], 3, 9), "deterministic");
        assert_ne!(plan.splits, assign_splits(&c, &d, [4, 4], 3, 10).splits);
    }

    #[test]
    fn split_names_round_trip() {
        for s in Split::ALL {
            assert_eq!(Split::parse(s.as_str()), Ok(s));
        }
        assert!(Split::parse("test").unwrap_err().contains("test_novel"));
    }
}
