//! The leaderboard: benchmark runs of one task definition ranked by mean hit rate, each
//! learner with the paired 95% interval of its per-epoch difference from IE-ID3 (learners in
//! a run meet the same object stream epoch by epoch, so the difference pairs; in simulation
//! the objects' retirement depends on outcomes, so the streams part after the first few
//! interactions and pairing narrows the interval by little).
//!
//! A failed epoch scores 0 ([`crate::experiment::score`]'s rule) everywhere here, and its
//! count stands beside the score. Fewer than two paired epochs give no interval and no
//! verdict. Verdicts ("beats", "is behind") rest on the simultaneous (Bonferroni) 95%
//! intervals over the board's comparisons with IE-ID3, never on the unadjusted ones, and each
//! comparison prints its minimum detectable difference (paired t-test, level 0.05, power 0.8).

use super::aggregates::{self, RowAggregates};
use super::plot::draw::write_both;
use super::plot::model::{label, Figure, IntervalFigure, IntervalRow, INK, LINE_SIZE, MID_GRAY, VERMILLION};
use crate::error::{Error, Result};
use crate::experiment::{counted, mean_ci95, BenchSummary, LearnerScore};
use crate::learn::LearnerSpec;
use crate::stats::simultaneous_interval;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One row of the leaderboard.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    /// The learner's key.
    pub learner: String,
    /// The run folder it comes from (the first, where several hold the same results).
    pub run: PathBuf,
    /// Every run folder holding this learner's results (identical results of one task
    /// definition are one row).
    pub runs: Vec<PathBuf>,
    /// Its mean hit rate (`null` when every epoch failed).
    pub mean_hit_rate: f64,
    /// 95% interval over epochs.
    pub hit_rate_ci95: [f64; 2],
    /// Normalised score, `(learner − random) / (clairvoyant − random)`, where the runs ranked
    /// together hold both references (in any of their folders).
    pub normalized_score: Option<f64>,
    /// Mean and 95% paired interval of (learner − IE-ID3) per epoch, where the runs hold
    /// IE-ID3 (in any folder: one task definition meets the same objects epoch by epoch).
    pub versus_ie_id3: Option<(f64, [f64; 2])>,
    /// The simultaneous 95% interval of (learner − IE-ID3) over the board's comparisons
    /// ([`crate::stats::simultaneous_interval`]): what the verdicts rest on.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub versus_ie_id3_simultaneous: Option<[f64; 2]>,
    /// Failed epochs (each scored 0).
    pub failed_epochs: usize,
    /// Epochs its run loaded from a checkpoint (`--resume`) rather than ran in one go.
    #[serde(skip_serializing_if = "is_zero")]
    pub resumed_epochs: usize,
    /// Epochs of the task.
    pub epochs: usize,
    /// Why `normalized_score` is empty, when it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normalized_note: Option<String>,
    /// Why `versus_ie_id3` is empty, when it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub versus_note: Option<String>,
    /// IQM, bootstrap intervals, probabilities of improvement, detectable differences.
    #[serde(flatten)]
    pub aggregates: RowAggregates,
    /// Whether every folder of the row carries the mark of an accepted `graspbench verify`
    /// for its very `summary.json` ([`super::verified`]).
    pub verified: bool,
    /// Per epoch, its hit rate (`None`: failed), for the aggregates and the profiles.
    #[serde(skip)]
    pub(crate) per_epoch: Vec<Option<f64>>,
    /// On a suite task: per split, per object and the generalisation gap.
    #[serde(flatten)]
    pub suite: Option<crate::experiment::SuiteScores>,
    /// The per-epoch differences from IE-ID3 (failed epochs scored 0), where paired.
    #[serde(skip)]
    pub(crate) versus_diffs: Option<Vec<f64>>,
}

impl Row {
    /// Whether every epoch failed, so there is no score to rank.
    pub fn failed(&self) -> bool {
        self.failed_epochs >= self.epochs
    }
}

/// A ranked table of learners on one task.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Leaderboard {
    /// The task's id.
    pub task: String,
    /// The hash of its definition.
    pub task_hash: String,
    /// Rows, best mean hit rate first (learners whose every epoch failed last).
    pub rows: Vec<Row>,
    /// Comparisons with IE-ID3 the simultaneous intervals cover.
    pub comparisons: usize,
    /// The task's master seed: the bootstrap streams' (not written; the hash fixes it).
    #[serde(skip)]
    pub(crate) seed: u64,
}

/// One learner's results as read from a run folder.
struct Entry {
    learner: String,
    runs: Vec<PathBuf>,
    score: LearnerScore,
    resumed_epochs: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Reads the runs' `summary.json` files; they must share one task definition (id and hash).
/// A learner found in several folders with the same results is one row; with different
/// results (another build, say) each keeps a row of its own, its folder named.
pub fn leaderboard(runs: &[PathBuf]) -> Result<Leaderboard> {
    let mut head: Option<(String, String, usize, u64)> = None;
    let mut entries: Vec<Entry> = Vec::new();
    for dir in runs {
        let summary = read_summary(dir)?;
        summary.check_scores().map_err(|reason| Error::Results {
            path: dir.join("summary.json"),
            reason: format!("{reason}: its scores do not follow from its epochs, so it is not ranked"),
        })?;
        let (task, hash, _, _) =
            head.get_or_insert_with(|| (summary.task.clone(), summary.task_hash.clone(), summary.epochs, summary.seed));
        if (summary.task.as_str(), summary.task_hash.as_str()) != (task.as_str(), hash.as_str()) {
            return Err(Error::Results {
                path: dir.clone(),
                reason: format!(
                    "task {} (hash {}) is not the task of the first run, {} (hash {}); scores of different definitions are never ranked together",
                    summary.task, summary.task_hash, task, hash
                ),
            });
        }
        for (key, score) in summary.learners {
            match entries.iter_mut().find(|e| e.learner == key && same_results(&e.score, &score)) {
                Some(same) => same.runs.push(dir.clone()),
                None => entries.push(Entry { learner: key, runs: vec![dir.clone()], score, resumed_epochs: summary.resumed_epochs }),
            }
        }
    }
    let (task, task_hash, epochs, seed) =
        head.ok_or_else(|| Error::InvalidParam { name: "runs".into(), value: "none".into(), expected: "at least one run folder".into() })?;
    let mut rows = rows_of(&entries, epochs);
    rows.sort_by(|a, b| a.failed().cmp(&b.failed()).then(b.mean_hit_rate.total_cmp(&a.mean_hit_rate)));
    let comparisons = rows.iter().filter(|r| r.versus_ie_id3.is_some()).count();
    for r in &mut rows {
        r.versus_ie_id3_simultaneous = r.versus_diffs.as_deref().and_then(|d| simultaneous_interval(d, comparisons, 0.05));
    }
    let mut board = Leaderboard { task, task_hash, rows, comparisons, seed };
    aggregates::attach(&mut board);
    Ok(board)
}

/// Whether two folders' scores of one learner are the same results: the same epochs' hit
/// rates and failures. What is derived from the other learners of a folder (the normalised
/// score, the probabilities of improvement) may differ and is recomputed over all folders.
fn same_results(a: &LearnerScore, b: &LearnerScore) -> bool {
    a.per_epoch_hit_rate == b.per_epoch_hit_rate && a.failed_epochs == b.failed_epochs && a.failures == b.failures
}

/// A benchmark run's `summary.json`.
pub(crate) fn read_summary(dir: &Path) -> Result<BenchSummary> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::Results { path, reason: format!("not a benchmark summary: {e}") })
}

/// The one entry of `key` usable as a reference: present once and without a failed epoch.
fn reference<'a>(entries: &'a [Entry], key: &str) -> std::result::Result<&'a Entry, String> {
    let found: Vec<&Entry> = entries.iter().filter(|e| e.learner == key).collect();
    match found.as_slice() {
        [] => Err(format!("no `{key}` in these runs")),
        [one] if one.score.failed_epochs == 0 => Ok(one),
        [_] => Err(format!("`{key}` has failed epochs")),
        _ => Err(format!("`{key}` has different results in different folders")),
    }
}

fn rows_of(entries: &[Entry], epochs: usize) -> Vec<Row> {
    let ie = reference(entries, LearnerSpec::IE_ID3);
    let bounds = reference(entries, LearnerSpec::RANDOM).and_then(|r| reference(entries, "clairvoyant").map(|c| (r, c)));
    let bounds = bounds.map(|(r, c)| (r.score.mean_hit_rate, c.score.mean_hit_rate)).and_then(|(random, ceiling)| {
        if ceiling > random {
            Ok((random, ceiling))
        } else {
            Err("the ceiling (`clairvoyant`) is not above `random`".to_string())
        }
    });
    entries
        .iter()
        .map(|e| {
            let score = &e.score;
            let failed = score.failed_epochs >= epochs;
            let diffs: std::result::Result<Vec<f64>, String> = match &ie {
                _ if e.learner == LearnerSpec::IE_ID3 => Err("the reference itself".into()),
                _ if failed => Err("every epoch failed".into()),
                Err(why) => Err(why.clone()),
                Ok(ie) => paired_diffs(&score.per_epoch_hit_rate, &ie.score.per_epoch_hit_rate),
            };
            let versus = diffs.as_ref().map(|d| (d.iter().sum::<f64>() / d.len() as f64, mean_ci95(d))).map_err(Clone::clone);
            let (mean, ci) = counted_mean(score);
            let normalized = match &bounds {
                _ if failed => Err("every epoch failed".to_string()),
                Ok((random, ceiling)) => Ok((counted_mean(score).0 - random) / (ceiling - random)),
                Err(why) => Err(format!("{why}, so no range to normalise by")),
            };
            Row {
                learner: e.learner.clone(),
                run: e.runs[0].clone(),
                runs: e.runs.clone(),
                mean_hit_rate: mean,
                hit_rate_ci95: ci,
                normalized_score: normalized.as_ref().ok().copied(),
                versus_ie_id3: versus.as_ref().ok().copied(),
                versus_ie_id3_simultaneous: None,
                failed_epochs: score.failed_epochs,
                resumed_epochs: e.resumed_epochs,
                epochs,
                normalized_note: normalized.err(),
                versus_note: versus.err(),
                aggregates: RowAggregates::default(),
                verified: e.runs.iter().all(|d| super::verified::is_verified(d)),
                per_epoch: score.per_epoch_hit_rate.clone(),
                suite: score.suite.clone(),
                versus_diffs: diffs.ok(),
            }
        })
        .collect()
}

/// The per-epoch differences `a − b` over every epoch, a failed one scored 0; fewer than two
/// epochs give no interval, so no verdict.
fn paired_diffs(a: &[Option<f64>], b: &[Option<f64>]) -> std::result::Result<Vec<f64>, String> {
    if a.len() < 2 || a.len() != b.len() {
        return Err(format!("{} paired epochs: no interval and no verdict below two", a.len().min(b.len())));
    }
    Ok(counted(a).iter().zip(counted(b)).map(|(a, b)| a - b).collect())
}

/// A score's mean and 95% interval with every failed epoch scored 0: the summary's own
/// numbers where no epoch failed (or where it was written under that rule), else recomputed.
fn counted_mean(score: &LearnerScore) -> (f64, [f64; 2]) {
    if score.per_epoch_hit_rate.iter().all(Option::is_some) {
        return (score.mean_hit_rate, score.hit_rate_ci95);
    }
    let all = score.counted_hit_rates();
    (all.iter().sum::<f64>() / all.len().max(1) as f64, mean_ci95(&all))
}

/// A learner's mean hit rate and interval as a cell: `0.736 [0.709, 0.763]`, `failed (all
/// 20 epochs)` when no epoch completed (never `NaN`), no interval below two epochs, and the
/// failed epochs (scored 0) named beside the score.
pub fn hit_rate_cell(mean: f64, ci95: [f64; 2], failed_epochs: usize, epochs: usize) -> String {
    if failed_epochs >= epochs || !mean.is_finite() {
        return format!("failed (all {failed_epochs} epochs)");
    }
    let [lo, hi] = ci95;
    let cell = if lo.is_finite() && hi.is_finite() && epochs >= 2 {
        format!("{mean:.3} [{lo:.3}, {hi:.3}]")
    } else {
        format!("{mean:.3} (one epoch: no interval)")
    };
    match failed_epochs {
        0 => cell,
        n => format!("{cell}, {n} of {epochs} epochs failed (scored 0)"),
    }
}

/// Footnotes numbered in order of first use, the same reason sharing its number.
#[derive(Default)]
struct Notes(Vec<String>);

impl Notes {
    /// `— [n]` for `reason`.
    fn dash(&mut self, reason: &str) -> String {
        let n = match self.0.iter().position(|r| r == reason) {
            Some(i) => i + 1,
            None => {
                self.0.push(reason.to_string());
                self.0.len()
            }
        };
        format!("— [{n}]")
    }
}

impl Leaderboard {
    /// The table in Markdown, every "—" footnoted with its reason, with a sentence per
    /// learner whose interval against IE-ID3 excludes zero.
    pub fn markdown(&self) -> String {
        let mut out = format!("# Leaderboard: {}\n\nTask definition hash `{}`.\n\n", self.task, self.task_hash);
        out.push_str("| rank | learner | mean hit rate (95% CI) | normalised | − IE-ID3 (paired 95% CI) | failed epochs | run |\n");
        out.push_str("|---|---|---|---|---|---|---|\n");
        let mut notes = Notes::default();
        for (i, r) in self.rows.iter().enumerate() {
            let normalized = match (r.normalized_score, &r.normalized_note) {
                (Some(v), _) => format!("{v:.3}"),
                (None, note) => notes.dash(note.as_deref().unwrap_or("not computed")),
            };
            let versus = match (r.versus_ie_id3, &r.versus_note) {
                (Some((d, [lo, hi])), _) => format!("{d:+.3} [{lo:+.3}, {hi:+.3}]"),
                (None, note) => notes.dash(note.as_deref().unwrap_or("not computed")),
            };
            let mut runs: Vec<String> = r.runs.iter().map(|p| p.display().to_string()).collect();
            if r.resumed_epochs > 0 {
                runs.push(notes.dash(&format!(
                    "resumed: {} epochs of its run were loaded from a checkpoint of the same configuration, its failed epochs rerun by the same learner build",
                    r.resumed_epochs
                )));
            }
            let _ = writeln!(
                out,
                "| {} | `{}` | {} | {normalized} | {versus} | {} | {} |",
                i + 1,
                r.learner,
                hit_rate_cell(r.mean_hit_rate, r.hit_rate_ci95, r.failed_epochs, r.epochs),
                r.failed_epochs,
                runs.join(", ")
            );
        }
        out.push('\n');
        for (n, reason) in notes.0.iter().enumerate() {
            let _ = writeln!(out, "[{}] {reason}.  ", n + 1);
        }
        if !notes.0.is_empty() {
            out.push('\n');
        }
        if self.rows.iter().any(|r| r.versus_ie_id3.is_some()) {
            let _ = writeln!(out, "{}\n", super::wording::BENCH_PAIRING);
        }
        out.push_str(&self.verdicts());
        let suites: Vec<_> = self.rows.iter().filter_map(|r| r.suite.as_ref().map(|s| (r.learner.as_str(), s))).collect();
        out.push_str(&super::leaderboard_splits::markdown(&suites));
        out.push_str(&aggregates::markdown(self));
        out
    }
}

impl Leaderboard {
    /// One sentence per comparison with IE-ID3, its verdict from the simultaneous interval,
    /// with the minimum detectable difference beside it.
    fn verdicts(&self) -> String {
        let mut out = String::new();
        if self.comparisons > 0 {
            let _ = writeln!(
                out,
                "Verdicts rest on simultaneous 95% intervals over the {} comparisons with IE-ID3 (Bonferroni: each at {:.4}); \
                 \"detectable\" is the difference the paired epochs detect with 80% power at level 0.05.\n",
                self.comparisons,
                1.0 - 0.05 / self.comparisons as f64
            );
        }
        for r in &self.rows {
            let Some((_, [lo, hi])) = r.versus_ie_id3 else { continue };
            let mdd = r.aggregates.versus_ie_id3_mdd.map_or("—".to_string(), |m| format!("{m:.3}"));
            let Some([slo, shi]) = r.versus_ie_id3_simultaneous else { continue };
            let verdict = if slo > 0.0 {
                "beats IE-ID3"
            } else if shi < 0.0 {
                "is behind IE-ID3"
            } else {
                "is not distinguishable from IE-ID3"
            };
            let _ = writeln!(
                out,
                "- `{}` {verdict} (simultaneous 95% interval [{slo:+.3}, {shi:+.3}]; unadjusted [{lo:+.3}, {hi:+.3}]; detectable {mdd}).",
                r.learner
            );
        }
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
    /// best first (a learner whose every epoch failed has no bar), with IE-ID3's mean as a dashed reference line.
    fn figure(&self) -> Figure {
        let color = |key: &str| match key {
            LearnerSpec::IE_ID3 => INK,
            LearnerSpec::RANDOM => VERMILLION,
            _ => MID_GRAY,
        };
        let rows = self
            .rows
            .iter()
            .filter(|r| !r.failed())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_learner_whose_every_epoch_failed_reads_failed_never_nan() {
        assert_eq!(hit_rate_cell(f64::NAN, [f64::NAN, f64::NAN], 3, 3), "failed (all 3 epochs)");
        assert_eq!(hit_rate_cell(0.0, [f64::NAN, f64::NAN], 3, 3), "failed (all 3 epochs)");
        assert_eq!(hit_rate_cell(0.5, [0.4, 0.6], 1, 3), "0.500 [0.400, 0.600], 1 of 3 epochs failed (scored 0)");
        assert_eq!(hit_rate_cell(0.5, [0.4, 0.6], 0, 3), "0.500 [0.400, 0.600]");
        assert_eq!(hit_rate_cell(0.5, [f64::NAN, f64::NAN], 0, 1), "0.500 (one epoch: no interval)");
    }
}
