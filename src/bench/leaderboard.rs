//! The leaderboard: benchmark runs of one task definition ranked by mean hit rate, each
//! learner with the paired 95% interval of its per-epoch difference from IE-ID3 (learners in
//! a run meet the same objects epoch by epoch, so the difference pairs).

use super::BenchSummary;
use crate::error::{Error, Result};
use crate::experiment::mean_ci95;
use crate::learn::LearnerSpec;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One row of the leaderboard.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The learner's key.
    pub learner: String,
    /// The run folder it comes from.
    pub run: PathBuf,
    /// Its mean hit rate and interval.
    pub mean_hit_rate: f64,
    /// 95% interval over epochs.
    pub hit_rate_ci95: [f64; 2],
    /// Normalised score, where the run had both references.
    pub normalized_score: Option<f64>,
    /// Mean and 95% paired interval of (learner − IE-ID3) per epoch, where the run has IE-ID3.
    pub versus_ie_id3: Option<(f64, [f64; 2])>,
    /// Failed epochs.
    pub failed_epochs: usize,
}

/// A ranked table of learners on one task.
#[derive(Debug, Clone, PartialEq)]
pub struct Leaderboard {
    /// The task's id.
    pub task: String,
    /// The hash of its definition.
    pub task_hash: String,
    /// Rows, best mean hit rate first.
    pub rows: Vec<Row>,
}

/// Reads the runs' `summary.json` files; they must share one task definition (id and hash).
pub fn leaderboard(runs: &[PathBuf]) -> Result<Leaderboard> {
    let mut board: Option<Leaderboard> = None;
    for dir in runs {
        let summary = read_summary(dir)?;
        let board =
            board.get_or_insert_with(|| Leaderboard { task: summary.task.clone(), task_hash: summary.task_hash.clone(), rows: Vec::new() });
        if (summary.task.as_str(), summary.task_hash.as_str()) != (board.task.as_str(), board.task_hash.as_str()) {
            return Err(Error::Results {
                path: dir.clone(),
                reason: format!(
                    "task {} (hash {}) is not the task of the first run, {} (hash {}); scores of different definitions are never ranked together",
                    summary.task, summary.task_hash, board.task, board.task_hash
                ),
            });
        }
        board.rows.extend(rows_of(&summary, dir));
    }
    let mut board = board.ok_or_else(|| Error::InvalidParam {
        name: "runs".into(),
        value: "none".into(),
        expected: "at least one run folder".into(),
    })?;
    board.rows.sort_by(|a, b| b.mean_hit_rate.total_cmp(&a.mean_hit_rate));
    Ok(board)
}

fn read_summary(dir: &Path) -> Result<BenchSummary> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::Results { path, reason: format!("not a benchmark summary: {e}") })
}

fn rows_of(summary: &BenchSummary, dir: &Path) -> Vec<Row> {
    let ie = summary.learners.get(LearnerSpec::IE_ID3);
    summary
        .learners
        .iter()
        .map(|(key, score)| {
            let versus_ie_id3 = ie.filter(|_| key != LearnerSpec::IE_ID3).and_then(|ie| {
                let diffs: Vec<f64> =
                    score.per_epoch_hit_rate.iter().zip(&ie.per_epoch_hit_rate).filter_map(|(a, b)| Some((*a)? - (*b)?)).collect();
                (!diffs.is_empty()).then(|| (diffs.iter().sum::<f64>() / diffs.len() as f64, mean_ci95(&diffs)))
            });
            Row {
                learner: key.clone(),
                run: dir.to_path_buf(),
                mean_hit_rate: score.mean_hit_rate,
                hit_rate_ci95: score.hit_rate_ci95,
                normalized_score: score.normalized_score,
                versus_ie_id3,
                failed_epochs: score.failed_epochs,
            }
        })
        .collect()
}

impl Leaderboard {
    /// The table in Markdown, with a sentence per learner whose interval against IE-ID3
    /// excludes zero.
    pub fn markdown(&self) -> String {
        let mut out = format!("# Leaderboard: {}\n\nTask definition hash `{}`.\n\n", self.task, self.task_hash);
        out.push_str("| rank | learner | mean hit rate (95% CI) | normalised | − IE-ID3 (paired 95% CI) | failed epochs | run |\n");
        out.push_str("|---|---|---|---|---|---|---|\n");
        for (i, r) in self.rows.iter().enumerate() {
            let normalized = r.normalized_score.map_or("—".to_string(), |v| format!("{v:.3}"));
            let versus = r.versus_ie_id3.map_or("—".to_string(), |(d, [lo, hi])| format!("{d:+.3} [{lo:+.3}, {hi:+.3}]"));
            let _ = writeln!(
                out,
                "| {} | `{}` | {:.3} [{:.3}, {:.3}] | {normalized} | {versus} | {} | {} |",
                i + 1,
                r.learner,
                r.mean_hit_rate,
                r.hit_rate_ci95[0],
                r.hit_rate_ci95[1],
                r.failed_epochs,
                r.run.display()
            );
        }
        out.push('\n');
        for r in &self.rows {
            if let Some((_, [lo, hi])) = r.versus_ie_id3 {
                let verdict = if lo > 0.0 {
                    "beats IE-ID3"
                } else if hi < 0.0 {
                    "is behind IE-ID3"
                } else {
                    "is not distinguishable from IE-ID3"
                };
                let _ = writeln!(out, "- `{}` {verdict} (paired 95% interval [{lo:+.3}, {hi:+.3}]).", r.learner);
            }
        }
        out
    }
}
