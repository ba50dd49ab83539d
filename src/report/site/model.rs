//! What the site is made of, read from run folders: benchmark runs grouped into one
//! leaderboard per task definition, with each run's task and (where present) trials; and
//! study runs (`paper sim`, `paper lab` …) with their figures.

use super::trials::{read_run_trials, LearnerTrials};
use crate::error::{Error, Result};
use crate::experiment::{BenchSummary, Task};
use crate::report::{leaderboard, Leaderboard, LeaderboardRow};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Every run given to the site.
#[derive(Debug, Clone)]
pub struct SiteRuns {
    /// One per task definition (id and hash), in the order first given.
    pub tasks: Vec<TaskRuns>,
    /// Study runs, in the order given.
    pub studies: Vec<StudyRun>,
}

/// The benchmark runs of one task definition.
#[derive(Debug, Clone)]
pub struct TaskRuns {
    /// The definition (the first run's `task.json`).
    pub task: Task,
    /// Its leaderboard over the runs.
    pub board: Leaderboard,
    /// The runs, in the order given.
    pub runs: Vec<PathBuf>,
    /// Each run's summary, in the same order.
    pub summaries: Vec<BenchSummary>,
    /// Each run's `trials.csv` read per learner, in the same order (`None`: the run kept none).
    pub trials: Vec<Option<BTreeMap<String, LearnerTrials>>>,
}

/// A study run folder: its study's name, its report and figures.
#[derive(Debug, Clone)]
pub struct StudyRun {
    /// The folder.
    pub dir: PathBuf,
    /// The manifest's `study` (`sim`, `lab`, `perception` …).
    pub study: String,
    /// The manifest's command line.
    pub command: Vec<String>,
    /// The SVG figures in the folder, by file name.
    pub figures: Vec<String>,
}

impl TaskRuns {
    /// The page's stem: the task id and the first 12 hex digits of its hash.
    pub fn stem(&self) -> String {
        format!("{}-{}", super::slug(&self.task.id), &self.board.task_hash[..self.board.task_hash.len().min(12)])
    }

    /// The path inside the site of `row`'s learner page: `learners/<task stem>/<learner>.html`
    /// (the task page, the object pages and the learner page itself link to it).
    pub fn learner_page(&self, row: &LeaderboardRow) -> String {
        format!("learners/{}/{}.html", self.stem(), super::slug(&row.learner))
    }

    /// The summary holding `learner`'s results for `run`, if any.
    pub fn summary_of(&self, run: &Path) -> Option<&BenchSummary> {
        self.runs.iter().position(|r| r == run).map(|i| &self.summaries[i])
    }

    /// The attempts of `row`'s learner in its run's `trials.csv`, where the run kept one.
    pub fn trials_of(&self, row: &LeaderboardRow) -> Option<&LearnerTrials> {
        let i = self.runs.iter().position(|r| *r == row.run)?;
        self.trials[i].as_ref()?.get(&row.learner)
    }
}

/// Reads `runs`: a folder whose `summary.json` is a benchmark summary is a benchmark run,
/// one with a `manifest.json` otherwise a study run; anything else is an error naming it.
pub fn read_runs(runs: &[PathBuf]) -> Result<SiteRuns> {
    if runs.is_empty() {
        return Err(Error::InvalidParam { name: "runs".into(), value: "none".into(), expected: "at least one run folder".into() });
    }
    let mut bench: Vec<(String, Vec<PathBuf>)> = Vec::new();
    let mut studies = Vec::new();
    for dir in runs {
        match bench_key(dir)? {
            Some(key) => match bench.iter_mut().find(|(k, _)| *k == key) {
                Some((_, dirs)) => dirs.push(dir.clone()),
                None => bench.push((key, vec![dir.clone()])),
            },
            None => studies.push(study_run(dir)?),
        }
    }
    let tasks = bench.into_iter().map(|(_, dirs)| task_runs(dirs)).collect::<Result<_>>()?;
    Ok(SiteRuns { tasks, studies })
}

/// `task hash` of a benchmark run, `None` for another kind of run folder.
fn bench_key(dir: &Path) -> Result<Option<String>> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::Results { path: path.clone(), reason: format!("not JSON: {e}") })?;
    if value.get("task_hash").is_none() {
        return Ok(None);
    }
    let summary: BenchSummary =
        serde_json::from_value(value).map_err(|e| Error::Results { path, reason: format!("not a benchmark summary: {e}") })?;
    Ok(Some(format!("{} {}", summary.task, summary.task_hash)))
}

fn task_runs(runs: Vec<PathBuf>) -> Result<TaskRuns> {
    let board = leaderboard(&runs)?;
    let path = runs[0].join("task.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let task: Task = serde_json::from_str(&text).map_err(|e| Error::Results { path: path.clone(), reason: format!("not a task: {e}") })?;
    if task.hash() != board.task_hash {
        return Err(Error::Results {
            path,
            reason: format!("its hash {} is not the summary's task hash {}", task.hash(), board.task_hash),
        });
    }
    let summaries = runs.iter().map(|r| crate::report::leaderboard::read_summary(r)).collect::<Result<_>>()?;
    let trials = runs.iter().map(|r| read_run_trials(&r.join("trials.csv"))).collect::<Result<_>>()?;
    Ok(TaskRuns { task, board, runs, summaries, trials })
}

fn study_run(dir: &Path) -> Result<StudyRun> {
    let path = dir.join("manifest.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let manifest: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::Results { path: path.clone(), reason: format!("not JSON: {e}") })?;
    let study = manifest
        .get("study")
        .and_then(|s| s.as_str())
        .ok_or_else(|| Error::Results { path: path.clone(), reason: "no `study` field: not a run folder's manifest".into() })?;
    let command = manifest
        .get("command")
        .and_then(|c| c.as_array())
        .map_or_else(Vec::new, |c| c.iter().filter_map(|w| w.as_str().map(String::from)).collect());
    let mut figures: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    figures.sort();
    Ok(StudyRun { dir: dir.to_path_buf(), study: study.to_string(), command, figures })
}

/// The task's objects in words, read from its definition's `objects` field (a list of names,
/// the ranges of random boxes, or a suite's size and splits).
pub(crate) fn objects_phrase(task: &Task) -> String {
    if let Some(suite) = task.suite() {
        let [train, similar, novel] = crate::objects::suite::Split::ALL.map(|s| suite.split(s).count());
        return format!(
            "{} objects of the suite {} ({train} train, {similar} test_similar, {novel} test_novel)",
            suite.objects.len(),
            suite.folder
        );
    }
    let study = serde_json::to_value(&task.study).unwrap_or_default();
    match study.get("objects") {
        Some(serde_json::Value::Array(names)) => {
            names.iter().map(|n| n.as_str().map_or_else(|| n.to_string(), String::from)).collect::<Vec<_>>().join(", ")
        }
        Some(serde_json::Value::Object(fields)) => {
            let parts: Vec<String> = fields.iter().map(|(k, v)| format!("{k} {}", range(v))).collect();
            format!("random boxes: {}", parts.join(", "))
        }
        Some(other) => other.to_string(),
        None => "—".into(),
    }
}

/// `[a, b]` as `a–b`, anything else as its JSON.
fn range(v: &serde_json::Value) -> String {
    match v.as_array().map(Vec::as_slice) {
        Some([a, b]) => format!("{a}–{b}"),
        _ => v.to_string(),
    }
}
impl StudyRun {
    /// The page's stem: the folder's path made a file name.
    pub fn stem(&self) -> String {
        super::slug(&self.dir.display().to_string())
    }
}
