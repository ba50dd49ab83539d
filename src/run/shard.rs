//! Shards: one run split across machines, and joined again. Every study is a fixed list of
//! independent jobs that depends only on its configuration (epochs; object × condition × run;
//! cross-check trials; learner × epoch). Shard `I/N` runs the jobs at positions `k` with
//! `k mod N = I` ([`Shard::owns`]) and writes a shard folder:
//!
//! - `shard.json`: which study, its whole configuration (with the graspbench version and
//!   commit), which shard, the jobs done and the jobs failed (with why), its wall time;
//! - `jobs/<name>.toml`: each finished job's result (TOML keeps NaN bit for bit);
//! - `logs/`: child learners' stderr; `manifest.json`.
//!
//! A shard runs like a resumable run: its jobs are checkpointed as they finish
//! ([`CheckpointDir`]), so a killed shard rerun with `--resume` runs only the rest, and the
//! folder is committed atomically. A [`ShardSet`] reads the folders back, checks that they are
//! one configuration's complete set with every job exactly once, and hands each study the
//! results in job order, from which it writes the run folder its unsharded run writes.

use super::checkpoint::CheckpointDir;
use super::thread_pool;
use crate::error::{Error, Result};
use crate::files::OutputLock;
use crate::report::{Manifest, RunDir};
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One part of a run split across machines: shard `index` of `count` (0-based) runs the jobs
/// whose position in the run's job list is `index` modulo `count`, so shards are balanced and
/// their jobs depend only on the configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, from 0.
    pub index: usize,
    /// How many shards the run is split into.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` (0 ≤ I < N).
    ///
    /// ```
    /// use graspbench::run::Shard;
    /// assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
    /// assert_eq!(Shard::parse("4/4").unwrap_err(), "shard '4/4': the index must be below the count (0/4 … 3/4)");
    /// ```
    pub fn parse(text: &str) -> std::result::Result<Shard, String> {
        let bad = |why: &str| format!("shard '{text}': {why}");
        let (i, n) = text.split_once('/').ok_or_else(|| bad("expected I/N, e.g. 0/4"))?;
        let index: usize = i.trim().parse().map_err(|_| bad("I is not a whole number"))?;
        let count: usize = n.trim().parse().map_err(|_| bad("N is not a whole number"))?;
        if count == 0 {
            return Err(bad("N must be at least 1"));
        }
        if index >= count {
            return Err(bad(&format!("the index must be below the count (0/{count} … {}/{count})", count - 1)));
        }
        Ok(Shard { index, count })
    }

    /// Whether the job at position `k` of the run's job list is this shard's.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Which study a shard folder holds (`shard.json`'s `study`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StudyKind {
    /// `graspbench bench` (shards written before the field existed are benchmarks).
    #[default]
    Bench,
    /// `graspbench paper sim`, either oracle.
    Sim,
    /// `graspbench paper lab`.
    Lab,
    /// `graspbench crosscheck`.
    #[serde(rename = "crosscheck")]
    CrossCheck,
}

impl StudyKind {
    /// The command that makes such shards, for messages.
    pub fn command(self) -> &'static str {
        match self {
            StudyKind::Bench => "bench",
            StudyKind::Sim => "paper sim",
            StudyKind::Lab => "paper lab",
            StudyKind::CrossCheck => "crosscheck",
        }
    }

    /// The shard manifest's `study`.
    fn manifest_study(self) -> &'static str {
        match self {
            StudyKind::Bench => "bench-shard",
            StudyKind::Sim => "sim-shard",
            StudyKind::Lab => "lab-shard",
            StudyKind::CrossCheck => "crosscheck-shard",
        }
    }
}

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

/// The graspbench that made a run: a resume or a merge must be made by the same.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Build {
    /// The crate version.
    pub crate_version: String,
    /// The git commit it was built from, when known.
    pub commit: Option<String>,
}

impl Build {
    /// This binary's.
    pub fn current() -> Build {
        Build {
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            commit: option_env!("GRASPBENCH_GIT_COMMIT").filter(|c| !c.is_empty()).map(String::from),
        }
    }
}

/// `shard.json`, the index of a shard folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct ShardFile<C> {
    /// Which study.
    #[serde(default)]
    pub study: StudyKind,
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

/// Just the study and machine of a `shard.json`, to tell which merge reads it.
#[derive(Deserialize)]
struct StudyOnly {
    #[serde(default)]
    study: StudyKind,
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

/// One job's result: what it produced, or why it failed.
pub(super) type JobResult<T> = std::result::Result<T, String>;

/// Every job's result in job order (`None` for other shards' jobs), and how many were loaded
/// from the checkpoint.
pub(super) type Executed<T> = (Vec<Option<JobResult<T>>>, usize);

/// A study's fixed list of independent jobs, as shards and checkpoints see it.
pub(super) trait Jobs: Sync {
    /// What one job produces (a job file's content).
    type Out: Serialize + DeserializeOwned + Send;
    /// The jobs' names in job order (job files are `<name>.toml`).
    fn names(&self) -> &[String];
    /// Runs job `k`, calling `progress` as it goes. An error fails this job only.
    fn run(&self, k: usize, progress: &(dyn Fn() + Sync)) -> Result<Self::Out>;
    /// Whether a stored result is the one job `k` of this run produces.
    fn valid(&self, k: usize, out: &Self::Out) -> bool;
    /// Progress ticks one finished job stands for (loaded jobs tick at once).
    fn ticks(&self, out: &Self::Out) -> usize;
}

/// Runs (or loads from `checkpoint`) every job of `shard` (all without one), in job order,
/// saving each into the checkpoint as it finishes; `None` for other shards' jobs. A job that
/// fails is recorded, never fatal to the others; a checkpoint that cannot be written stops
/// the run. Also returns how many jobs were loaded.
pub(super) fn execute<J: Jobs>(
    jobs: &J,
    checkpoint: &CheckpointDir,
    shard: Option<Shard>,
    progress: &(dyn Fn() + Sync),
) -> Result<Executed<J::Out>> {
    let mine = |k: usize| shard.is_none_or(|s| s.owns(k));
    let names = jobs.names();
    let loaded: Vec<Option<J::Out>> =
        (0..names.len()).map(|k| mine(k).then(|| checkpoint.load(&names[k], |o| jobs.valid(k, o))).flatten()).collect();
    let resumed = loaded.iter().flatten().count();
    for _ in 0..loaded.iter().flatten().map(|o| jobs.ticks(o)).sum::<usize>() {
        progress();
    }
    let results = loaded
        .into_par_iter()
        .enumerate()
        .map(|(k, loaded)| match loaded {
            Some(done) => Ok(Some(Ok(done))),
            None if !mine(k) => Ok(None),
            None => match jobs.run(k, progress) {
                Ok(done) => {
                    checkpoint.save(&names[k], &done)?;
                    Ok(Some(Ok(done)))
                }
                Err(e) => Ok(Some(Err(e.to_string()))),
            },
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((results, resumed))
}

/// The results of a whole (unsharded) run, or the first failure as the error.
pub(super) fn all_done<T>(results: Vec<Option<JobResult<T>>>, names: &[String]) -> Result<Vec<T>> {
    results
        .into_iter()
        .zip(names)
        .map(|(r, name)| match r {
            Some(Ok(out)) => Ok(out),
            Some(Err(why)) => Err(Error::JobFailed { job: name.clone(), reason: why }),
            None => Err(Error::JobFailed { job: name.clone(), reason: "it did not run".into() }),
        })
        .collect()
}

/// What identifies a shard's run: its study and configuration, and the seed for the manifest.
pub(super) struct ShardHead<'a, C> {
    /// Which study.
    pub study: StudyKind,
    /// The whole configuration (with [`Build`]).
    pub config: &'a C,
    /// Which shard.
    pub shard: Shard,
    /// Master seed, for the manifest.
    pub seed: u64,
}

/// Starts a shard at `out`: locks the folder, builds the pool of `threads` and opens the
/// checkpoint, which a resume must have made with the same `config` and shard (`fields`
/// names, for the error, what the configuration holds).
pub(super) fn open_shard<C: Serialize + DeserializeOwned + PartialEq + Clone>(
    out: &Path,
    threads: usize,
    config: &C,
    shard: Shard,
    resume: bool,
    fields: &str,
) -> Result<(RunDir, rayon::ThreadPool, CheckpointDir)> {
    let lock = OutputLock::acquire(out)?;
    let pool = thread_pool(threads)?;
    let checkpoint = CheckpointDir::open(out, &(config.clone(), shard), resume, fields)?;
    Ok((RunDir::with_lock(lock)?, pool, checkpoint))
}

/// Runs `head.shard`'s jobs on `pool`, resuming what `checkpoint` holds, and commits the
/// shard folder at `run`; the checkpoint is removed unless a job failed (so `--resume` reruns
/// just those).
pub(super) fn run_shard<C: Serialize + Sync, J: Jobs>(
    head: &ShardHead<C>,
    jobs: &J,
    checkpoint: CheckpointDir,
    run: RunDir,
    pool: &rayon::ThreadPool,
    progress: &(dyn Fn() + Sync),
) -> Result<ShardReport> {
    let started = Instant::now();
    let (results, _) = pool.install(|| execute(jobs, &checkpoint, Some(head.shard), progress))?;
    let wall_s = started.elapsed().as_secs_f64();
    let store = CheckpointDir::at(run.path().join("jobs"))?;
    let mut file = ShardFile {
        study: head.study,
        config: head.config,
        shard: head.shard,
        done: vec![],
        failed: BTreeMap::new(),
        wall_s,
        machine: machine_type(),
    };
    for (name, result) in jobs.names().iter().zip(results) {
        match result {
            Some(Ok(out)) => {
                store.save(name, &out)?;
                file.done.push(name.clone());
            }
            Some(Err(why)) => {
                file.failed.insert(name.clone(), why);
            }
            None => {}
        }
    }
    run.write_json("shard.json", &file)?;
    copy_logs(&checkpoint.dir().join("logs"), &run.path().join("logs"))?;
    let files = ["shard.json", "jobs/", "logs/", "manifest.json"].map(String::from).to_vec();
    let manifest = Manifest::new(head.study.manifest_study(), head.config, head.seed, pool.current_num_threads(), wall_s, files);
    run.write_json("manifest.json", &manifest)?;
    let path = run.commit()?;
    if file.failed.is_empty() {
        checkpoint.remove()?;
    }
    Ok(ShardReport { path, shard: head.shard, done: file.done.len(), failed: file.failed.into_values().collect() })
}

/// The study the shard folder `dir` holds.
pub fn shard_study(dir: &Path) -> Result<StudyKind> {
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
    /// Reads `dirs` as shards of a `study` run. A shard of another study or configuration, a
    /// shard given twice or a missing shard is an error naming the folder.
    pub fn read(dirs: &[PathBuf], study: StudyKind) -> Result<ShardSet<C>> {
        let mut files: Vec<(PathBuf, ShardFile<C>)> = Vec::new();
        for dir in dirs {
            let file = read_shard_file::<C>(dir, study)?;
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

    /// [`collect`](Self::collect) without failures: every job's output.
    pub fn collect_done<J: Jobs>(&self, jobs: &J) -> Result<Vec<J::Out>> {
        Ok(self.collect(jobs, false)?.into_iter().filter_map(|r| r.ok()).collect())
    }
}

/// Reads `dir/shard.json` as a `study` shard.
fn read_shard_file<C: DeserializeOwned>(dir: &Path, study: StudyKind) -> Result<ShardFile<C>> {
    let path = dir.join("shard.json");
    let found = shard_study(dir)?;
    if found != study {
        return Err(Error::Results {
            path: dir.to_path_buf(),
            reason: format!("a shard of `{}`, not of `{}`: merge the shards of one run", found.command(), study.command()),
        });
    }
    let text = fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text)
        .map_err(|e| Error::Results { path, reason: format!("not a `{}` shard of this graspbench: {e}", study.command()) })
}

/// Copies the child learners' stderr logs into a run folder (an empty `logs/` when none ran).
pub(super) fn copy_logs(from: &Path, to: &Path) -> Result<()> {
    fs::create_dir_all(to).map_err(|e| Error::io(to, e))?;
    let Ok(entries) = fs::read_dir(from) else { return Ok(()) };
    for entry in entries.flatten() {
        let target = to.join(entry.file_name());
        fs::copy(entry.path(), &target).map_err(|e| Error::io(&target, e))?;
    }
    Ok(())
}
