//! A task's objects: a folder of meshes (sidecars where present) with every object's split,
//! hashed over the objects' bytes so that a task knows exactly what it grasps, and the epoch's
//! object stream it makes ([`SuiteSource`]): the first `train_objects` objects of an epoch come
//! from the `train` split; after them the unseen test splits take turns.

use super::suite::{hash_named_meshes, MissingSidecar, Split, SuiteFile};
use super::{LoadOptions, MeshObject, ObjectCatalog, ObjectSource, TableObject};
use crate::error::{Error, Result};
use crate::seed::{ExpRng, Purpose, SeedStream};
use rand::seq::SliceRandom;
use rand::Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Component, Path, PathBuf};

/// One object of a task's suite.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskObject {
    /// The object's name (its sidecar's, or the mesh file's stem).
    pub name: String,
    /// The mesh file, in the suite's folder.
    pub mesh: String,
    /// Its split.
    pub split: Split,
}

/// The objects of a task, as its definition holds them.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSuite {
    /// The folder holding the objects, relative to the task file (or absolute).
    pub folder: String,
    /// blake3 over every object's name, mesh bytes and sidecar bytes ([`hash_task_objects`]).
    pub hash: String,
    /// Objects of an epoch drawn from `train` before the test splits take turns.
    pub train_objects: u32,
    /// The objects, in name order.
    pub objects: Vec<TaskObject>,
    /// The command that builds the folder where it is missing (a shipped task's suite, whose
    /// meshes are not committed: `scripts/procedural-suite`), named by the error a missing or
    /// changed folder gives. Left out of the JSON (and so of the hash) when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub build: Option<String>,
    /// Where `folder` is on this machine (set when the task is read from its file).
    #[serde(skip)]
    root: Option<PathBuf>,
}

impl PartialEq for TaskSuite {
    fn eq(&self, other: &Self) -> bool {
        (&self.folder, &self.hash, self.train_objects, &self.objects, &self.build)
            == (&other.folder, &other.hash, other.train_objects, &other.objects, &other.build)
    }
}

/// How `task new` splits a folder's objects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SplitRule {
    /// The splits of the folder's `suite.toml`.
    Suite,
    /// Seeded shares of `test_similar` and `test_novel` (the rest `train`).
    Shares {
        /// Share of the objects held out as `test_similar`.
        similar: f64,
        /// Share held out as `test_novel`.
        novel: f64,
    },
}

impl SplitRule {
    /// Parses `suite` or `train=0.6,test_similar=0.2,test_novel=0.2` (shares summing to 1).
    pub fn parse(text: &str) -> std::result::Result<SplitRule, String> {
        if text == "suite" {
            return Ok(SplitRule::Suite);
        }
        let mut shares = [None; 3];
        for part in text.split(',') {
            let (key, value) = part.split_once('=').ok_or_else(|| format!("'{part}': expected split=share or 'suite'"))?;
            let split = Split::parse(key.trim())?;
            let share: f64 = value.trim().parse().map_err(|_| format!("'{value}': not a number"))?;
            if !(0.0..=1.0).contains(&share) {
                return Err(format!("{key}={value}: a share is between 0 and 1"));
            }
            shares[split as usize] = Some(share);
        }
        let [train, similar, novel] = shares.map(|s| s.unwrap_or(0.0));
        if (train + similar + novel - 1.0).abs() > 1e-9 || train == 0.0 {
            return Err(format!("shares {train} + {similar} + {novel}: they sum to 1 and train's is above 0"));
        }
        Ok(SplitRule::Shares { similar, novel })
    }
}

impl TaskSuite {
    /// The suite of every mesh in `dir`, split by `rule` (seeded by `seed`), its folder written
    /// relative to `task_dir` (where the task file goes). Any mesh that does not load is an
    /// error naming it: a task never drops an object silently.
    pub fn from_folder(dir: &Path, task_dir: &Path, rule: SplitRule, seed: u64, train_objects: u32) -> Result<TaskSuite> {
        let catalog = ObjectCatalog::from_dir(dir, &LoadOptions::default())?;
        if let Some((path, reason)) = catalog.skipped().first() {
            return Err(Error::Mesh { path: path.clone(), reason: format!("{reason} (a task's folder holds only usable objects)") });
        }
        let mut objects: Vec<TaskObject> = catalog
            .objects()
            .iter()
            .map(|o| TaskObject {
                name: o.sidecar.name.clone(),
                mesh: o.path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
                split: Split::Train,
            })
            .collect();
        objects.sort_by(|a, b| a.name.cmp(&b.name));
        if let Some(w) = objects.windows(2).find(|w| w[0].name == w[1].name) {
            return Err(Error::Mesh { path: dir.join(&w[1].mesh), reason: format!("a second object named '{}'", w[0].name) });
        }
        assign(&mut objects, dir, rule, seed)?;
        let hash = hash_task_objects(dir, &objects)?;
        let folder = relative_to(&absolute(task_dir)?, &absolute(dir)?).to_string_lossy().into_owned();
        Ok(TaskSuite { folder, hash, train_objects, objects, build: None, root: Some(dir.to_path_buf()) })
    }

    /// The suite of a suite file's objects with their splits and its hash, the folder at
    /// `folder` (relative to where the task is located) and built by `build` where it is
    /// missing: a shipped task whose manifest is committed and whose meshes are not.
    pub fn from_suite_file(suite: &SuiteFile, folder: &str, train_objects: u32, build: &str) -> TaskSuite {
        let mut objects: Vec<TaskObject> =
            suite.objects.iter().map(|e| TaskObject { name: e.name.clone(), mesh: e.mesh.clone(), split: e.split }).collect();
        objects.sort_by(|a, b| a.name.cmp(&b.name));
        TaskSuite {
            folder: folder.into(),
            hash: suite.suite.hash.clone(),
            train_objects,
            objects,
            build: Some(build.into()),
            root: Some(PathBuf::from(folder)),
        }
    }

    /// Places the suite's folder relative to `task_dir` (the task file's folder).
    pub fn locate(&mut self, task_dir: &Path) {
        self.root = Some(task_dir.join(&self.folder));
    }

    /// The objects of one split.
    pub fn split(&self, split: Split) -> impl Iterator<Item = &TaskObject> {
        self.objects.iter().filter(move |o| o.split == split)
    }

    /// The split of the object called `name`.
    pub fn split_of(&self, name: &str) -> Option<Split> {
        self.objects.iter().find(|o| o.name == name).map(|o| o.split)
    }

    /// Checks the folder's bytes against the hash and loads every object: the epoch's stream.
    pub fn load(&self, options: &LoadOptions) -> Result<SuiteSource> {
        let root = self.root.as_deref().ok_or_else(|| Error::InvalidParam {
            name: "objects.folder".into(),
            value: self.folder.clone(),
            expected: "a task read from its file (the folder is relative to it)".into(),
        })?;
        self.check_present(root)?;
        let actual = hash_task_objects(root, &self.objects)?;
        if actual != self.hash {
            return Err(Error::Config {
                path: root.to_path_buf(),
                line: None,
                field: Some("objects.hash".into()),
                reason: format!(
                    "the objects' bytes hash to {actual}, the task says {}: a mesh or sidecar changed{}",
                    self.hash,
                    self.build_hint("rebuild")
                ),
            });
        }
        let loaded: Vec<(Split, TableObject)> = self
            .objects
            .par_iter()
            .map(|o| {
                let object = MeshObject::load(&root.join(&o.mesh), options)?;
                Ok((o.split, TableObject::shaped(&o.name, std::sync::Arc::new(object))))
            })
            .collect::<Result<_>>()?;
        let pick = |s: Split| loaded.iter().filter(|(split, _)| *split == s).map(|(_, o)| o.clone()).collect::<Vec<_>>();
        let tests: Vec<Vec<TableObject>> = [Split::TestSimilar, Split::TestNovel].map(pick).into_iter().filter(|v| !v.is_empty()).collect();
        Ok(SuiteSource { train: pick(Split::Train), tests, train_objects: self.train_objects })
    }
}

impl TaskSuite {
    /// Fails naming the folder (and the command that builds it) where the folder or one of
    /// its objects' meshes is missing, before any object is read.
    fn check_present(&self, root: &Path) -> Result<()> {
        let missing = if !root.is_dir() {
            "the folder does not exist".to_string()
        } else if let Some(o) = self.objects.iter().find(|o| !root.join(&o.mesh).is_file()) {
            format!("its object '{}' ({}) is missing", o.name, o.mesh)
        } else {
            return Ok(());
        };
        Err(Error::Config {
            path: root.to_path_buf(),
            line: None,
            field: Some("objects.folder".into()),
            reason: format!("the task's object suite is not here: {missing}{}", self.build_hint("build")),
        })
    }

    /// `; build it with `CMD` from the repository root` where the suite names its command.
    fn build_hint(&self, verb: &str) -> String {
        self.build.as_deref().map(|cmd| format!("; {verb} it with `{cmd}` (from the repository root)")).unwrap_or_default()
    }
}

/// Assigns the splits by `rule`: the folder's suite file, or seeded shares.
fn assign(objects: &mut [TaskObject], dir: &Path, rule: SplitRule, seed: u64) -> Result<()> {
    match rule {
        SplitRule::Suite => {
            let suite = SuiteFile::load(dir)?;
            for o in objects.iter_mut() {
                let entry = suite.objects.iter().find(|e| e.name == o.name).ok_or_else(|| Error::Config {
                    path: SuiteFile::path_in(dir),
                    line: None,
                    field: Some("object".into()),
                    reason: format!("no entry for the folder's object '{}'", o.name),
                })?;
                o.split = entry.split;
            }
        }
        SplitRule::Shares { similar, novel } => {
            let n = objects.len();
            let (n_similar, n_novel) = ((n as f64 * similar).round() as usize, (n as f64 * novel).round() as usize);
            if n_similar + n_novel >= n {
                return Err(Error::InvalidParam {
                    name: "split".into(),
                    value: format!("{n_similar} test_similar + {n_novel} test_novel of {n} objects"),
                    expected: "at least one train object".into(),
                });
            }
            let mut order: Vec<usize> = (0..n).collect();
            order.shuffle(&mut SeedStream::new(seed).stream(0, Purpose::Splits));
            for (k, &i) in order.iter().enumerate() {
                objects[i].split = if k < n_similar {
                    Split::TestSimilar
                } else if k < n_similar + n_novel {
                    Split::TestNovel
                } else {
                    Split::Train
                };
            }
        }
    }
    Ok(())
}

/// blake3 over every object's name, mesh bytes and sidecar bytes (a mesh without a sidecar:
/// an empty one), in name order, each length-prefixed: `blake3:<hex>`.
pub fn hash_task_objects(dir: &Path, objects: &[TaskObject]) -> Result<String> {
    hash_named_meshes(dir, objects.iter().map(|o| (o.name.as_str(), o.mesh.as_str())), MissingSidecar::Empty)
}

/// `path` made absolute and free of `.` and `..` (it must exist).
fn absolute(path: &Path) -> Result<PathBuf> {
    std::fs::canonicalize(path).map_err(|e| Error::io(path, e))
}

/// The path of `target` seen from `base` (both absolute): `../objects`.
fn relative_to(base: &Path, target: &Path) -> PathBuf {
    let (b, t): (Vec<Component>, Vec<Component>) = (base.components().collect(), target.components().collect());
    let common = b.iter().zip(&t).take_while(|(x, y)| x == y).count();
    let mut out: PathBuf = b[common..].iter().map(|_| "..").collect();
    out.extend(&t[common..]);
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}

/// The object stream of a suite task's epoch: objects `0..train_objects` are drawn uniformly
/// from `train`; after them, the test splits (`test_similar`, `test_novel`, those that have
/// objects) take turns, each object drawn uniformly from its split. The independent test cases
/// ([`ObjectSource::next_object`]) are training objects.
#[derive(Debug, Clone)]
pub struct SuiteSource {
    train: Vec<TableObject>,
    tests: Vec<Vec<TableObject>>,
    train_objects: u32,
}

impl SuiteSource {
    fn draw(objects: &[TableObject], rng: &mut ExpRng) -> TableObject {
        objects[rng.random_range(0..objects.len())].clone()
    }
}

impl ObjectSource for SuiteSource {
    fn next_object(&self, rng: &mut ExpRng) -> TableObject {
        SuiteSource::draw(&self.train, rng)
    }

    fn object_at(&self, index: u32, rng: &mut ExpRng) -> TableObject {
        if index < self.train_objects || self.tests.is_empty() {
            return self.next_object(rng);
        }
        let turn = (index - self.train_objects) as usize % self.tests.len();
        SuiteSource::draw(&self.tests[turn], rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_rules_parse_and_explain_their_errors() {
        assert_eq!(SplitRule::parse("suite"), Ok(SplitRule::Suite));
        assert_eq!(SplitRule::parse("train=0.6,test_similar=0.2,test_novel=0.2"), Ok(SplitRule::Shares { similar: 0.2, novel: 0.2 }));
        assert!(SplitRule::parse("train=0.5").unwrap_err().contains("sum to 1"));
        assert!(SplitRule::parse("test=1").unwrap_err().contains("test_novel"));
        assert!(SplitRule::parse("train=x").unwrap_err().contains("not a number"));
    }

    fn named(name: &str) -> TableObject {
        let dims = crate::objects::ObjectDims { h_mm: 50.0, w_mm: 40.0, l_mm: 80.0 };
        TableObject { name: std::sync::Arc::from(name), ..TableObject::boxed(dims) }
    }

    #[test]
    fn an_epoch_trains_first_then_the_unseen_splits_take_turns() {
        let source = SuiteSource {
            train: vec![named("t1"), named("t2")],
            tests: vec![vec![named("s1")], vec![named("n1"), named("n2")]],
            train_objects: 3,
        };
        let mut rng = SeedStream::new(1).stream(0, Purpose::Objects);
        let names: Vec<String> = (0..9).map(|i| source.object_at(i, &mut rng).name.to_string()).collect();
        assert!(names[..3].iter().all(|n| n.starts_with('t')), "{names:?}");
        for (k, n) in names[3..].iter().enumerate() {
            assert!(n.starts_with(if k % 2 == 0 { 's' } else { 'n' }), "{names:?}");
        }
        assert!(names[3..].iter().any(|n| n == "n1") && names[3..].iter().any(|n| n == "n2"), "{names:?}");
        assert!(source.next_object(&mut rng).name.starts_with('t'), "independent cases are training objects");
    }

    #[test]
    fn relative_paths_climb_to_the_common_folder() {
        assert_eq!(relative_to(Path::new("/a/b"), Path::new("/a/c/d")), PathBuf::from("../c/d"));
        assert_eq!(relative_to(Path::new("/a"), Path::new("/a/objs")), PathBuf::from("objs"));
        assert_eq!(relative_to(Path::new("/a"), Path::new("/a")), PathBuf::from("."));
    }
}
