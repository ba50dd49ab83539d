//! Shards: one run split across machines, and joined again. Every study is a fixed list of
//! independent jobs that depends only on its configuration (epochs; object × condition × run;
//! cross-check trials; learner × epoch). Shard `I/N` runs the jobs at positions `k` with
//! `k mod N = I` ([`Shard::owns`]) and writes a shard folder:
//!
//! - `shard.json`: which study, its whole configuration (with the graspbench version and
//!   commit), which shard, the jobs done and the jobs failed (with why), its wall time;
//! - `jobs/<name>.toml`: each finished job's result (TOML keeps NaN bit for bit);
//! - `rows/<name>.csv`: each finished job's trial rows, for studies that stream them
//!   ([`super::rows`]);
//! - `logs/`: child learners' stderr; `manifest.json`.
//!
//! A shard runs like a resumable run: its jobs are checkpointed as they finish
//! ([`CheckpointDir`]), so a killed shard rerun with `--resume` runs only the rest, and the
//! folder is committed atomically. A [`ShardSet`] reads the folders back, checks that they are
//! one configuration's complete set with every job exactly once, and hands each study the
//! results in job order, from which it writes the run folder its unsharded run writes.

use super::build::Build;
use super::checkpoint::CheckpointDir;
use super::jobs::{JobResult, Jobs, Shard};
use super::rows::{RowSpool, ROWS_DIR};
use crate::error::{Error, Result};
use crate::report::{Manifest, RunDir};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// What a finished shard holds.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardReport {
    /// The committed shard folder.
    pub path: PathBuf,
    /// Which shard.
    pub shard: Shard,
    /// Jobs it completed.
    pub done: usize,
    /// Jobs that failed, with their reasons.
    pub failed: Vec<String>,
}

/// `shard.json`, the index of a shard folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct ShardFile<C> {
    /// Which study ([`super::Study::KIND`]; shards written before the field existed are
    /// benchmarks').
    #[serde(default = "bench_kind")]
    pub study: String,
    /// The run's whole configuration.
    pub config: C,
    /// Which shard.
    pub shard: Shard,
    /// Completed jobs, by name; each is `jobs/<name>.toml`.
    pub done: Vec<String>,
    /// Failed jobs, by name, with their reasons.
    pub failed: BTreeMap<String, String>,
    /// Wall time of this shard's jobs, seconds.
    #[serde(default)]
    pub wall_s: f64,
    /// The kind of machine it ran on ([`machine_type`]; empty in shards of older versions).
    #[serde(default)]
    pub machine: String,
}

/// The kind of a shard that does not say (benchmark shards came first).
fn bench_kind() -> String {
    "bench".into()
}

/// Just the study and machine of a `shard.json`, to tell which merge reads it.
#[derive(Deserialize)]
struct StudyOnly {
    #[serde(default = "bench_kind")]
    study: String,
    #[serde(default)]
    machine: String,
}

/// The kind of machine this process runs on, as far as it can move the numbers: the
/// architecture and, on x86-64, whether the CPU has FMA and AVX2 (glibc picks its `exp`,
/// `pow`, `sin`, … code by them, and the laboratory experiment's fit moves with it).
pub fn machine_type() -> String {
    #[allow(unused_mut)]
    let mut parts = vec![std::env::consts::ARCH.to_string()];
    #[cfg(target_arch = "x86_64")]
    for (name, has) in [("fma", std::arch::is_x86_feature_detected!("fma")), ("avx2", std::arch::is_x86_feature_detected!("avx2"))] {
        parts.push(format!("{}{name}", if has { '+' } else { '-' }));
    }
    parts.join(" ")
}

/// The shard folders `dirs` by the kind of machine they ran on. More than one kind means the
/// merged numbers may not be any one machine's (see the README's "Same numbers on every
/// machine"); `graspbench merge` warns.
pub fn shard_machines(dirs: &[PathBuf]) -> Result<BTreeMap<String, Vec<PathBuf>>> {
    let mut kinds: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for dir in dirs {
        let path = dir.join("shard.json");
        let text = fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let head: StudyOnly = serde_json::from_str(&text)
            .map_err(|e| Error::Results { path: path.clone(), reason: format!("not a shard folder's index: {e}") })?;
        let kind = if head.machine.is_empty() { "unknown".to_string() } else { head.machine };
        kinds.entry(kind).or_default().push(dir.clone());
    }
    Ok(kinds)
}

/// What identifies a shard's run: its study and configuration, and the seed for the manifest.
pub(super) struct ShardHead<'a, C> {
    /// Which study ([`super::Study::KIND`]).
    pub kind: &'static str,
    /// Its shard manifest's `study` ([`super::Study::SHARD_STUDY`]).
    pub manifest_study: &'static str,
    /// The whole configuration (with [`Build`]).
    pub config: &'a C,
    /// Which shard.
    pub shard: Shard,
    /// Master seed, for the manifest.
    pub seed: u64,
    /// Wall time of the shard's jobs, s.
    pub wall_s: f64,
}

/// Writes the shard folder at `run` from its jobs' `results` (in job order, `None` for other
/// shards' jobs), their trial rows in `rows` (studies that stream them) and the child
/// learners' logs in `logs`, and commits it.
pub(super) fn write_shard<C: Serialize, T: Serialize>(
    head: &ShardHead<C>,
    names: &[String],
    results: Vec<Option<JobResult<T>>>,
    logs: &Path,
    rows: Option<&RowSpool>,
    run: RunDir,
    threads: usize,
) -> Result<ShardReport> {
    let store = CheckpointDir::at(run.path().join("jobs"))?;
    let row_store = rows.map(|_| RowSpool::at(run.path().join(ROWS_DIR))).transpose()?;
    let mut file = ShardFile {
        study: head.kind.to_string(),
        config: head.config,
        shard: head.shard,
        done: vec![],
        failed: BTreeMap::new(),
        wall_s: head.wall_s,
        machine: machine_type(),
    };
    for (name, result) in names.iter().zip(results) {
        match result {
            Some(Ok(out)) => {
                store.save(name, &out)?;
                if let (Some(from), Some(to)) = (rows, &row_store) {
                    from.copy_to(name, to)?;
                }
                file.done.push(name.clone());
            }
            Some(Err(why)) => {
                file.failed.insert(name.clone(), why);
            }
            None => {}
        }
    }
    run.write_json("shard.json", &file)?;
    copy_logs(logs, &run.path().join("logs"))?;
    let mut files = ["shard.json", "jobs/", "logs/", "manifest.json"].map(String::from).to_vec();
    if row_store.is_some() {
        files.insert(2, format!("{ROWS_DIR}/"));
    }
    let manifest = Manifest::new(head.manifest_study, head.config, head.seed, threads, head.wall_s, files);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    Ok(ShardReport { path, shard: head.shard, done: file.done.len(), failed: file.failed.into_values().collect() })
}

/// The study the shard folder `dir` holds.
pub fn shard_study(dir: &Path) -> Result<String> {
    let path = dir.join("shard.json");
    let text = fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let head: StudyOnly = serde_json::from_str(&text)
        .map_err(|e| Error::Results { path: path.clone(), reason: format!("not a shard folder's index: {e}") })?;
    Ok(head.study)
}

/// The shard folders of one run, read and checked: one study, one configuration, one shard
/// count, every shard once, ordered by index.
pub(super) struct ShardSet<C> {
    files: Vec<(PathBuf, ShardFile<C>)>,
}

impl<C: DeserializeOwned + PartialEq> ShardSet<C> {
    /// Reads `dirs` as shards of a run of the study of kind `kind` (run by `command`). A
    /// shard of another study or configuration, a shard given twice or a missing shard is an
    /// error naming the folder.
    pub fn read(dirs: &[PathBuf], kind: &str, command: &str) -> Result<ShardSet<C>> {
        let mut files: Vec<(PathBuf, ShardFile<C>)> = Vec::new();
        for dir in dirs {
            let file = read_shard_file::<C>(dir, kind, command)?;
            if let Some((first, f)) = files.first() {
                if f.config != file.config || f.shard.count != file.shard.count {
                    return Err(Error::Results {
                        path: dir.clone(),
                        reason: format!(
                            "shard {} is of another run than {} (configuration, version or shard count differ)",
                            file.shard,
                            first.display()
                        ),
                    });
                }
            }
            if let Some((other, _)) = files.iter().find(|(_, f)| f.shard == file.shard) {
                return Err(Error::Results {
                    path: dir.clone(),
                    reason: format!("shard {} is given twice (also {})", file.shard, other.display()),
                });
            }
            files.push((dir.clone(), file));
        }
        let Some(count) = files.first().map(|(_, f)| f.shard.count) else {
            return Err(Error::InvalidParam { name: "shards".into(), value: "none".into(), expected: "at least one shard folder".into() });
        };
        files.sort_by_key(|(_, f)| f.shard.index);
        if let Some(missing) = (0..count).find(|&i| files.iter().all(|(_, f)| f.shard.index != i)) {
            return Err(Error::Results { path: files[0].0.clone(), reason: format!("shard {missing}/{count} is missing from the merge") });
        }
        Ok(ShardSet { files })
    }

    /// The run's configuration.
    pub fn config(&self) -> &C {
        &self.files[0].1.config
    }

    /// The first shard's folder (errors about the whole set name it).
    pub fn first_dir(&self) -> &Path {
        &self.files[0].0
    }

    /// The shard folders, by index.
    pub fn dirs(&self) -> impl Iterator<Item = &Path> {
        self.files.iter().map(|(d, _)| d.as_path())
    }

    /// How many shards the set holds.
    pub fn len(&self) -> usize {
        self.files.len()
    }

    /// The shards' summed wall time, seconds (one shard's worth of machine at a time).
    pub fn wall_s(&self) -> f64 {
        self.files.iter().map(|(_, f)| f.wall_s).sum()
    }

    /// Refuses shards made by another graspbench than this one (`build` is the shards').
    pub fn check_build(&self, build: &Build) -> Result<()> {
        if *build != Build::current() {
            return Err(Error::Results {
                path: self.first_dir().to_path_buf(),
                reason: format!(
                    "the shards were made by graspbench {} (commit {}), this merge is {} (commit {}): merge with the build that ran them",
                    build.crate_version,
                    build.commit.as_deref().unwrap_or("unknown"),
                    Build::current().crate_version,
                    Build::current().commit.as_deref().unwrap_or("unknown"),
                ),
            });
        }
        Ok(())
    }

    /// Every job's result, in job order, each from the one shard that owns it. A shard that
    /// holds a job it does not own or one the run does not have, or lacks one of its jobs, is
    /// an error naming it; so is a failed job unless `failures` (a benchmark keeps them).
    pub fn collect<J: Jobs>(&self, jobs: &J, failures: bool) -> Result<Vec<JobResult<J::Out>>> {
        let names = jobs.names();
        let count = self.files.len();
        for (dir, file) in &self.files {
            for name in file.done.iter().chain(file.failed.keys()) {
                let owner = names.iter().position(|n| n == name).map(|k| k % count);
                if owner != Some(file.shard.index) {
                    let whose = owner.map_or("no job of this run".to_string(), |o| format!("shard {o}/{count}'s"));
                    return Err(Error::Results {
                        path: dir.clone(),
                        reason: format!("shard {} holds job {name}, which is {whose}", file.shard),
                    });
                }
            }
        }
        names
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let (dir, file) = &self.files[k % count];
                if let Some(why) = file.failed.get(name) {
                    if failures {
                        return Ok(Err(why.clone()));
                    }
                    return Err(Error::Results {
                        path: dir.clone(),
                        reason: format!("shard {} failed job {name} ({why}); rerun it with --resume, then merge", file.shard),
                    });
                }
                let store = CheckpointDir::at(dir.join("jobs"))?;
                let found = file.done.contains(name).then(|| store.load(name, |o| jobs.valid(k, o))).flatten();
                found.map(Ok).ok_or_else(|| Error::Results {
                    path: dir.clone(),
                    reason: format!("shard {} lacks job {name}, or its file is damaged", file.shard),
                })
            })
            .collect()
    }
}

/// Reads `dir/shard.json` as a shard of the study of kind `kind` (run by `command`).
fn read_shard_file<C: DeserializeOwned>(dir: &Path, kind: &str, command: &str) -> Result<ShardFile<C>> {
    let path = dir.join("shard.json");
    let found = shard_study(dir)?;
    if found != kind {
        return Err(Error::Results {
            path: dir.to_path_buf(),
            reason: format!("a shard of study `{found}`, not of `{command}`: merge the shards of one run"),
        });
    }
    let text = fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::Results { path, reason: format!("not a `{command}` shard of this graspbench: {e}") })
}

/// Copies the child learners' stderr logs into a run folder (an empty `logs/` when none ran).
pub(crate) fn copy_logs(from: &Path, to: &Path) -> Result<()> {
    fs::create_dir_all(to).map_err(|e| Error::io(to, e))?;
    let Ok(entries) = fs::read_dir(from) else { return Ok(()) };
    for entry in entries.flatten() {
        let target = to.join(entry.file_name());
        fs::copy(entry.path(), &target).map_err(|e| Error::io(&target, e))?;
    }
    Ok(())
}
