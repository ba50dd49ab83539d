//! The leaderboard: benchmark runs of one task definition ranked by mean hit rate, each
//! learner with the paired 95% interval of its per-epoch difference from IE-ID3 (learners in
//! a run meet the same objects epoch by epoch, so the difference pairs).

use super::aggregates::{self, RowAggregates};
use super::plot::draw::write_both;
use super::plot::model::{label, Figure, IntervalFigure, IntervalRow, INK, LINE_SIZE, MID_GRAY, VERMILLION};
use crate::error::{Error, Result};
use crate::experiment::{mean_ci95, BenchSummary};
use crate::learn::LearnerSpec;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One row of the leaderboard.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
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
    /// IQM, bootstrap intervals, probabilities of improvement, detectable differences.
    #[serde(flatten)]
    pub aggregates: RowAggregates,
    /// Per epoch, its hit rate (`None`: failed), for the aggregates and the profiles.
    #[serde(skip)]
    pub(crate) per_epoch: Vec<Option<f64>>,
}

/// A ranked table of learners on one task.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Leaderboard {
    /// The task's id.
    pub task: String,
    /// The hash of its definition.
    pub task_hash: String,
    /// Rows, best mean hit rate first.
    pub rows: Vec<Row>,
    /// The task's master seed: the bootstrap streams' (not written; the hash fixes it).
    #[serde(skip)]
    pub(crate) seed: u64,
}

/// Reads the runs' `summary.json` files; they must share one task definition (id and hash).
pub fn leaderboard(runs: &[PathBuf]) -> Result<Leaderboard> {
    let mut board: Option<Leaderboard> = None;
    for dir in runs {
        let summary = read_summary(dir)?;
        let board = board.get_or_insert_with(|| Leaderboard {
            task: summary.task.clone(),
            task_hash: summary.task_hash.clone(),
            rows: Vec::new(),
            seed: summary.seed,
        });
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
    aggregates::attach(&mut board);
    Ok(board)
}

/// A benchmark run's `summary.json`.
pub(crate) fn read_summary(dir: &Path) -> Result<BenchSummary> {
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
                aggregates: RowAggregates::default(),
                per_epoch: score.per_epoch_hit_rate.clone(),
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
        out.push_str(&aggregates::markdown(self));
        out
    }
}

/// Writes the leaderboard as `md` (Markdown) and, beside it with the same stem, `.json` and
/// the figure as `.svg` and `.png`, each atomically. Returns the paths written.
pub fn write_leaderboard(board: &Leaderboard, md: &Path) -> Result<Vec<PathBuf>> {
    let dir = md.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    crate::files::write_atomic(md, board.markdown().as_bytes())?;
    let json_path = md.with_extension("json");
    let json = serde_json::to_string_pretty(board).map_err(|e| Error::Results { path: json_path.clone(), reason: e.to_string() })?;
    crate::files::write_atomic(&json_path, (json + "\n").as_bytes())?;
    let stem = md.file_stem().and_then(|s| s.to_str()).unwrap_or("leaderboard");
    let [svg, png] = write_both(dir, stem, LINE_SIZE, &board.figure())?;
    let mut written = vec![md.to_path_buf(), json_path, dir.join(svg), dir.join(png)];
    written.extend(aggregates::write_profile(board, dir, stem)?);
    Ok(written)
}

impl Leaderboard {
    /// The ranking as a figure: per learner its mean hit rate and 95% interval over epochs,
    /// best first, with IE-ID3's mean as a dashed reference line.
    fn figure(&self) -> Figure {
        let color = |key: &str| match key {
            LearnerSpec::IE_ID3 => INK,
            LearnerSpec::RANDOM => VERMILLION,
            _ => MID_GRAY,
        };
        let rows = self
            .rows
            .iter()
            .map(|r| IntervalRow {
                label: label(&r.learner).to_string(),
                value: r.mean_hit_rate,
                lo: r.hit_rate_ci95[0],
                hi: r.hit_rate_ci95[1],
                color: color(&r.learner),
            })
            .collect();
        let ie = self.rows.iter().find(|r| r.learner == LearnerSpec::IE_ID3).map(|r| r.mean_hit_rate);
        let hash = &self.task_hash[..self.task_hash.len().min(12)];
        Figure::Intervals(IntervalFigure {
            title: format!("Leaderboard: {}", self.task),
            note: format!("mean hit rate over epochs with its 95% interval; dashed: IE-ID3 · task hash {hash}"),
            legend: Vec::new(),
            x_label: "mean hit rate".into(),
            x_range: 0.0..1.02,
            rows,
            reference: ie,
        })
    }
}
