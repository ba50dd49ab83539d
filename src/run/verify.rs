//! `graspbench verify`: a submission bundle ([`Bundle`]) is accepted only if it was made by
//! this very build (clean, same commit), of the task definition this build ships, its scores
//! follow from its trials, and a sample of its epochs, chosen by the bundle's own hash,
//! re-run here to the same trials byte for byte and the same hit rates bit for bit.
//! Anything else is a [`Refusal`] naming the part that failed.

use super::bundle::{manifest_learners, BinaryId, Bundle, LearnerIdentity};
use super::jobs::Jobs;
use crate::error::{Error, Result};
use crate::experiment::{BenchSummary, Task, TaskStudy};
use std::collections::BTreeMap;

/// How to verify.
#[derive(Debug, Clone)]
pub struct VerifyOptions {
    /// Epochs re-run per learner (fewer where a learner completed fewer).
    pub epochs_per_learner: usize,
    /// The verifying graspbench: the bundle must be of this build ([`BinaryId::current`]).
    pub verifier: BinaryId,
}

/// Why a bundle is refused: the part that failed (`manifest.json`, `task.json`,
/// `summary.json`, `trials.csv` or `learner KEY`) and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal {
    /// The part that failed.
    pub part: String,
    /// What is wrong.
    pub reason: String,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.part, self.reason)
    }
}

/// An accepted bundle.
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// blake3 of the bundle.
    pub bundle_hash: String,
    /// The run's summary.
    pub summary: BenchSummary,
    /// The (learner, epoch) jobs re-run, in order.
    pub rerun: Vec<(String, u32)>,
}

/// The verdict: accepted, or refused with the reason.
pub type Verdict = std::result::Result<Verification, Refusal>;

fn refuse<T>(part: &str, reason: impl Into<String>) -> std::result::Result<T, Refusal> {
    Err(Refusal { part: part.to_string(), reason: reason.into() })
}

/// Verifies `bundle`. `Err` only when it cannot be read at all (a field missing); every
/// failed check is an `Ok(Err(Refusal))`.
pub fn verify(bundle: &Bundle, options: &VerifyOptions) -> Result<Verdict> {
    let manifest: serde_json::Value = parse(bundle, "manifest.json")?;
    let task: Task = parse(bundle, "task.json")?;
    let summary: BenchSummary = parse(bundle, "summary.json")?;
    let checks = || -> Verdict {
        check_build(&manifest, &summary, &options.verifier)?;
        check_task(&task, &summary)?;
        check_learners(&manifest, &bundle.learners, &summary)?;
        if summary.epochs != task.epochs() {
            return refuse("summary.json", format!("it scores {} epochs, the task's are {}", summary.epochs, task.epochs()));
        }
        summary.check_scores().or_else(|reason| refuse("summary.json", reason))?;
        let rows = trial_rows(bundle.file("trials.csv").unwrap_or_default(), &JobKey::of(&task))?;
        check_rows_cover(&rows, &summary)?;
        let picks = sample(&bundle.hash(), &bundle.learners, &summary, options.epochs_per_learner);
        rerun(&task, &bundle.learners, &picks, &rows, &summary)?;
        Ok(Verification {
            bundle_hash: bundle.hash(),
            summary: summary.clone(),
            rerun: picks.iter().map(|(_, k, e)| (k.clone(), *e)).collect(),
        })
    };
    Ok(checks())
}

fn parse<T: serde::de::DeserializeOwned>(bundle: &Bundle, name: &str) -> Result<T> {
    serde_json::from_str(bundle.file(name)?).map_err(|e| Error::InvalidParam {
        name: format!("bundle's {name}"),
        value: e.to_string(),
        expected: format!("the {name} of a benchmark run"),
    })
}

/// The run was made by this build: the same version and commit, both clean.
fn check_build(manifest: &serde_json::Value, summary: &BenchSummary, verifier: &BinaryId) -> std::result::Result<(), Refusal> {
    let part = "manifest.json";
    let made = BinaryId {
        crate_version: manifest.get("crate_version").and_then(|v| v.as_str()).unwrap_or("?").to_string(),
        commit: manifest.get("commit").and_then(|v| v.as_str()).map(String::from),
        dirty: manifest.get("dirty").and_then(serde_json::Value::as_bool),
    };
    match made.dirty {
        Some(false) => {}
        Some(true) => {
            return refuse(part, "the run was made by a dirty build (uncommitted source changes): its commit does not say what ran")
        }
        None => return refuse(part, "the run was made by a build outside git: nothing says what ran"),
    }
    if verifier.dirty != Some(false) {
        return refuse(
            part,
            "this graspbench is not a clean build of a commit, so it cannot vouch for a re-run; build it from a clean checkout",
        );
    }
    if (&made.crate_version, &made.commit) != (&verifier.crate_version, &verifier.commit) {
        return refuse(
            part,
            format!(
                "the run was made by graspbench {} at commit {}, this is {} at commit {}: a different build; verify with a build of the run's commit",
                made.crate_version,
                made.commit.as_deref().unwrap_or("unknown"),
                verifier.crate_version,
                verifier.commit.as_deref().unwrap_or("unknown")
            ),
        );
    }
    if summary.commit != made.commit || summary.crate_version != made.crate_version {
        return refuse("summary.json", "its crate_version or commit is not the manifest's");
    }
    Ok(())
}

/// The task is the definition this build ships under its id (with the run's epochs, seed and
/// interactions), and the summary's hash is its hash.
fn check_task(task: &Task, summary: &BenchSummary) -> std::result::Result<(), Refusal> {
    if summary.task != task.id || summary.task_hash != task.hash() {
        return refuse(
            "summary.json",
            format!("task {} hash {} is not the bundle's task.json ({} hash {})", summary.task, summary.task_hash, task.id, task.hash()),
        );
    }
    // `--epochs` counts a laboratory task's runs per object, a simulation task's epochs.
    let epochs = match &task.study {
        TaskStudy::Lab { study, .. } => study.runs,
        TaskStudy::Sim { .. } => task.epochs(),
    };
    let shipped = match Task::find(&task.id) {
        Ok(t) => t.with_epochs(epochs).with_seed(task.seed()).with_interactions(task.interactions()),
        Err(why) => return refuse("task.json", why),
    };
    if shipped.hash() != task.hash() {
        return refuse(
            "task.json",
            format!(
                "another version of task {}: its definition hashes to {}, this graspbench's (same epochs, seed and interactions) to {}",
                task.id,
                task.hash(),
                shipped.hash()
            ),
        );
    }
    Ok(())
}

/// The learners are the manifest's, each with a result; an `exec:` learner's files are the ones
/// here now.
fn check_learners(manifest: &serde_json::Value, ids: &[LearnerIdentity], summary: &BenchSummary) -> std::result::Result<(), Refusal> {
    let specs = manifest_learners(manifest).unwrap_or_default();
    let named: Vec<&str> = ids.iter().map(|l| l.spec.as_str()).collect();
    if specs.iter().map(String::as_str).ne(named.iter().copied()) {
        return refuse("manifest.json", format!("its learners {specs:?} are not the bundle's {named:?}"));
    }
    for id in ids {
        if !summary.learners.contains_key(&id.key) {
            return refuse("summary.json", format!("no scores of learner `{}`", id.key));
        }
        let here = LearnerIdentity::of(&id.key, &id.spec);
        if let Some((file, _)) = id.files.iter().find(|(f, h)| here.files.get(*f) != Some(*h)) {
            return refuse(
                &format!("learner {}", id.key),
                format!("its file {file} is not the one submitted (its hash differs or it is missing)"),
            );
        }
    }
    if summary.learners.len() != ids.len() {
        return refuse("summary.json", "it scores learners the manifest does not list");
    }
    Ok(())
}

/// A trials log: its header and its rows per (learner, epoch), as CSV fields.
struct Rows {
    header: csv::StringRecord,
    by_job: BTreeMap<(String, u32), Vec<csv::StringRecord>>,
}

/// How a row of a task's `trials.csv` names its job (learner, epoch).
enum JobKey {
    /// A simulation task's log: the learner and the epoch are its first two fields.
    Sim,
    /// A laboratory task's log: the learner is the `condition`, the epoch is
    /// `object index × runs + run` (object-major, as the benchmark's jobs).
    Lab {
        /// The task's objects, in order.
        objects: Vec<String>,
        /// Runs per object.
        runs: u32,
    },
}

impl JobKey {
    /// The key of `task`'s logs.
    fn of(task: &Task) -> JobKey {
        match &task.study {
            TaskStudy::Sim { .. } => JobKey::Sim,
            TaskStudy::Lab { objects, study, .. } => JobKey::Lab { objects: objects.clone(), runs: study.runs as u32 },
        }
    }

    /// The (learner, epoch) of `record` under `header`, or why it has none.
    fn job(&self, header: &csv::StringRecord, record: &csv::StringRecord) -> std::result::Result<(String, u32), String> {
        let column = |name: &str| header.iter().position(|h| h == name).and_then(|c| record.get(c));
        match self {
            JobKey::Sim => match (record.get(0), record.get(1).map(str::parse::<u32>)) {
                (Some(learner), Some(Ok(epoch))) => Ok((learner.to_string(), epoch)),
                _ => Err("no learner and epoch in its first two fields".into()),
            },
            JobKey::Lab { objects, runs } => {
                let (Some(learner), Some(object), Some(Ok(run))) =
                    (column("condition"), column("object"), column("run").map(str::parse::<u32>))
                else {
                    return Err("no condition, object and run fields".into());
                };
                let index = objects.iter().position(|o| o == object).ok_or_else(|| format!("object `{object}` is not the task's"))?;
                Ok((learner.to_string(), index as u32 * runs + run))
            }
        }
    }
}

fn trial_rows(text: &str, key: &JobKey) -> std::result::Result<Rows, Refusal> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = match reader.headers() {
        Ok(h) => h.clone(),
        Err(e) => return refuse("trials.csv", format!("no header: {e}")),
    };
    let mut by_job: BTreeMap<(String, u32), Vec<csv::StringRecord>> = BTreeMap::new();
    for (i, record) in reader.records().enumerate() {
        let bad = |why: String| refuse("trials.csv", format!("line {}: {why}", i + 2));
        let record = match record {
            Ok(r) => r,
            Err(e) => return bad(e.to_string()),
        };
        match key.job(&header, &record) {
            Ok(job) => by_job.entry(job).or_default().push(record),
            Err(why) => return bad(why),
        }
    }
    Ok(Rows { header, by_job })
}

/// Trials are logged for exactly the completed epochs.
fn check_rows_cover(rows: &Rows, summary: &BenchSummary) -> std::result::Result<(), Refusal> {
    for (key, s) in &summary.learners {
        for (e, hit) in s.per_epoch_hit_rate.iter().enumerate() {
            if hit.is_some() != rows.by_job.contains_key(&(key.clone(), e as u32)) {
                let what = if hit.is_some() { "no trials for its completed epoch" } else { "trials for its failed epoch" };
                return refuse("trials.csv", format!("learner `{key}`: {what} {e}"));
            }
        }
    }
    if let Some((k, e)) =
        rows.by_job.keys().find(|(k, e)| summary.learners.get(k).is_none_or(|s| *e as usize >= s.per_epoch_hit_rate.len()))
    {
        return refuse("trials.csv", format!("trials of learner `{k}` epoch {e}, which the summary does not have"));
    }
    Ok(())
}

/// Per learner (its index, key), the `n` completed epochs whose blake3 of (bundle hash,
/// learner, epoch) is lowest: a sample no submitter can aim at without changing the bundle.
fn sample(hash: &str, ids: &[LearnerIdentity], summary: &BenchSummary, n: usize) -> Vec<(usize, String, u32)> {
    let mut picks = Vec::new();
    for (l, id) in ids.iter().enumerate() {
        let per_epoch = summary.learners.get(&id.key).map_or(&[][..], |s| &s.per_epoch_hit_rate[..]);
        let mut done: Vec<(String, u32)> = (0..per_epoch.len() as u32)
            .filter(|&e| per_epoch[e as usize].is_some())
            .map(|e| (blake3::hash(format!("{hash}\n{}\n{e}", id.key).as_bytes()).to_hex().to_string(), e))
            .collect();
        done.sort();
        let mut chosen: Vec<u32> = done.into_iter().take(n).map(|(_, e)| e).collect();
        chosen.sort_unstable();
        picks.extend(chosen.into_iter().map(|e| (l, id.key.clone(), e)));
    }
    picks
}

/// Re-runs the picked jobs and compares their trials and hit rates with the bundle's.
fn rerun(
    task: &Task,
    ids: &[LearnerIdentity],
    picks: &[(usize, String, u32)],
    rows: &Rows,
    summary: &BenchSummary,
) -> std::result::Result<(), Refusal> {
    let specs: Vec<crate::learn::LearnerSpec> = ids.iter().filter_map(|l| crate::learn::LearnerSpec::parse(&l.spec).ok()).collect();
    let plan = match super::bench::plan(task, &specs, true) {
        Ok(p) => p,
        Err(e) => return refuse("task.json", format!("cannot be run here: {e}")),
    };
    let dir = tempfile::tempdir().map_err(|e| Refusal { part: "verifier".into(), reason: e.to_string() })?;
    let key = JobKey::of(task);
    for (l, learner, e) in picks {
        let job = l * task.epochs() + *e as usize;
        let fresh = match plan.run(job, &|| {}) {
            Ok(out) => out,
            Err(err) => return refuse(&format!("learner {learner}"), format!("epoch {e} did not re-run: {err}")),
        };
        let path = dir.path().join("trials.csv");
        let hit = write_rerun(task, &fresh, &path).map_err(|err| Refusal { part: "verifier".into(), reason: err.to_string() })?;
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        let again = trial_rows(&text, &key)?;
        compare_rows(rows, &again, learner, *e)?;
        let claimed = summary.learners.get(learner).and_then(|s| s.per_epoch_hit_rate.get(*e as usize).copied().flatten());
        if claimed.map(f64::to_bits) != Some(hit.to_bits()) {
            return refuse("summary.json", format!("learner `{learner}` epoch {e}: hit rate {claimed:?} in the summary, {hit} re-run"));
        }
    }
    Ok(())
}

/// Writes a re-run job's trials at `path` as the benchmark writes them and returns its hit
/// rate as the summary scores it (a simulation epoch's mean hit; a laboratory run's share of
/// successful trials).
fn write_rerun(task: &Task, out: &super::bench::JobOut, path: &std::path::Path) -> Result<f64> {
    match out {
        super::bench::JobOut::Sim(fresh) => {
            let oracle = task.grader();
            let names = crate::learn::logged_names(&oracle.percept_fields());
            crate::report::write_trials_csv(path, std::slice::from_ref(&**fresh), &names, &oracle.action_space().names)?;
            Ok(fresh.hit.iter().sum::<f64>() / fresh.hit.len().max(1) as f64)
        }
        super::bench::JobOut::Lab(trials) => {
            crate::report::write_lab_trials_csv(path, trials)?;
            Ok(trials.iter().filter(|t| t.success).count() as f64 / trials.len().max(1) as f64)
        }
    }
}

fn compare_rows(bundle: &Rows, fresh: &Rows, key: &str, e: u32) -> std::result::Result<(), Refusal> {
    if bundle.header != fresh.header {
        return refuse("trials.csv", "its header is not the one this graspbench writes");
    }
    let job = (key.to_string(), e);
    let (ours, theirs) = (bundle.by_job.get(&job).map_or(&[][..], Vec::as_slice), fresh.by_job.get(&job).map_or(&[][..], Vec::as_slice));
    if let Some(i) = (0..ours.len().max(theirs.len())).find(|&i| ours.get(i) != theirs.get(i)) {
        let show = |r: Option<&csv::StringRecord>| r.map_or_else(|| "nothing".to_string(), |r| r.iter().collect::<Vec<_>>().join(","));
        return refuse(
            "trials.csv",
            format!(
                "learner `{key}` epoch {e}, attempt {i}: the bundle has `{}`, the re-run gives `{}`",
                show(ours.get(i)),
                show(theirs.get(i))
            ),
        );
    }
    Ok(())
}

/// Writes an accepted bundle's run files into the run folder `dir` (created), with the
/// `verified.json` mark the leaderboard reads ([`crate::report::verified`]).
pub fn unpack(bundle: &Bundle, verification: &Verification, dir: &std::path::Path, verifier: &BinaryId) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    for (name, text) in &bundle.files {
        crate::files::write_atomic(&dir.join(name), text.as_bytes())?;
    }
    let mark = crate::report::verified::VerifiedMark {
        bundle_hash: verification.bundle_hash.clone(),
        summary_blake3: blake3::hash(bundle.file("summary.json")?.as_bytes()).to_hex().to_string(),
        rerun: verification.rerun.clone(),
        verifier: format!("graspbench {} at {}", verifier.crate_version, verifier.commit.as_deref().unwrap_or("unknown")),
    };
    crate::report::verified::write_mark(dir, &mark)
}
