//! The leaderboard's aggregates beside its means: per learner the interquartile mean and the
//! mean with stratified bootstrap intervals and the probability of improvement over every
//! other learner (rliable's definitions, [`crate::stats`]); per comparison with IE-ID3 the
//! minimum detectable difference and whether the interval separates the two; and the
//! performance profiles (the fraction of epochs above each hit rate) as a figure.

use super::leaderboard::Leaderboard;
use super::plot::draw::write_both;
use super::plot::model::{Band, Curve, Figure, LegendEntry, ProfileFigure, ACCENTS, INK, LINE_SIZE, MID_GRAY, VERMILLION};
use crate::error::Result;
use crate::experiment::counted;
use crate::learn::LearnerSpec;
use crate::stats::{
    epochs_needed, learner_aggregates, minimum_detectable_difference, performance_profile, performance_profile_band, sample_sd, stream_for,
    Estimate, BOOTSTRAP_REPS,
};
use plotters::style::Color;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The significance level and power of the minimum detectable differences.
pub const LEVEL: f64 = 0.05;
/// See [`LEVEL`].
pub const POWER: f64 = 0.8;

/// A leaderboard row's aggregates (flattened into the row's JSON).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct RowAggregates {
    /// Interquartile mean of the per-epoch hit rates.
    pub iqm: f64,
    /// Its 95% stratified bootstrap interval (over epochs).
    pub iqm_ci95: [f64; 2],
    /// The 95% stratified bootstrap interval of the mean hit rate.
    pub mean_ci95_bootstrap: [f64; 2],
    /// Per other row (its learner, with ` @ run` where a learner appears twice), the
    /// probability that this learner's epoch scores higher, with its 95% interval.
    pub probability_of_improvement: BTreeMap<String, Estimate>,
    /// The difference from IE-ID3 its run's epochs detect at level 0.05 with power 0.8
    /// (paired t-test on the per-epoch differences), where the run has IE-ID3.
    pub versus_ie_id3_mdd: Option<f64>,
    /// Whether the simultaneous 95% interval against IE-ID3 (the verdicts') excludes zero.
    pub versus_ie_id3_separable: Option<bool>,
    /// Where it does not: the paired epochs that would detect the observed difference.
    pub versus_ie_id3_epochs_needed: Option<usize>,
}

/// Each row's name in the aggregates: the learner, with its run where the key is not unique.
fn names(board: &Leaderboard) -> Vec<String> {
    let count = |key: &str| board.rows.iter().filter(|r| r.learner == key).count();
    board
        .rows
        .iter()
        .map(|r| if count(&r.learner) > 1 { format!("{} @ {}", r.learner, r.run.display()) } else { r.learner.clone() })
        .collect()
}

/// Fills every row's aggregates from its per-epoch hit rates, seeded by the task's seed.
pub(crate) fn attach(board: &mut Leaderboard) {
    let names = names(board);
    let per_epoch: Vec<Vec<Option<f64>>> = board.rows.iter().map(|r| r.per_epoch.clone()).collect();
    let seed = board.seed;
    // A failed epoch scores 0 here as everywhere on the board.
    let scores: BTreeMap<String, Vec<Vec<f64>>> = names.iter().zip(&per_epoch).map(|(n, e)| (n.clone(), vec![counted(e)])).collect();
    let mut table = learner_aggregates(&scores, seed);
    let ie_of = |run: &Path| board.rows.iter().position(|r| r.learner == LearnerSpec::IE_ID3 && r.run == run);
    let ies: Vec<Option<usize>> = board.rows.iter().map(|r| ie_of(&r.run)).collect();
    for (i, row) in board.rows.iter_mut().enumerate() {
        let Some(a) = table.remove(&names[i]) else { continue };
        let mut agg = RowAggregates {
            iqm: a.iqm,
            iqm_ci95: a.iqm_ci95,
            mean_ci95_bootstrap: a.mean_ci95_bootstrap,
            probability_of_improvement: a.probability_of_improvement,
            ..RowAggregates::default()
        };
        if let (Some((d, [lo, hi])), Some(_), Some(diffs)) = (row.versus_ie_id3, ies[i], row.versus_diffs.as_ref()) {
            let sd = sample_sd(diffs);
            // Separable where the verdict is: by the simultaneous interval over the board's comparisons.
            let [lo, hi] = row.versus_ie_id3_simultaneous.unwrap_or([lo, hi]);
            let separable = lo > 0.0 || hi < 0.0;
            agg.versus_ie_id3_mdd = Some(minimum_detectable_difference(sd, diffs.len(), LEVEL, POWER)).filter(|m| m.is_finite());
            agg.versus_ie_id3_separable = Some(separable);
            agg.versus_ie_id3_epochs_needed = (!separable).then(|| epochs_needed(sd, d.abs(), LEVEL, POWER).ok()).flatten();
        }
        row.aggregates = agg;
    }
}

/// The Markdown section under the ranking: the aggregates table, the comparisons the
/// intervals cannot separate, and the probability-of-improvement matrix.
pub(crate) fn markdown(board: &Leaderboard) -> String {
    let mut out = format!(
        "\n## Aggregates\n\nInterquartile mean (IQM: the mean of the middle half of the epochs) and mean of the per-epoch hit rates, \
         with 95% stratified bootstrap intervals over epochs ({BOOTSTRAP_REPS} resamples, seeded by the task); the minimum \
         difference from IE-ID3 the run's epochs detect (paired t-test, level {LEVEL}, power {POWER}).\n\n"
    );
    out.push_str("| learner | IQM (95% CI) | mean (bootstrap 95% CI) | − IE-ID3 | minimum detectable |\n|---|---|---|---|---|\n");
    for r in &board.rows {
        let a = &r.aggregates;
        let versus = match (r.versus_ie_id3, a.versus_ie_id3_separable) {
            (Some((d, _)), Some(true)) => format!("{d:+.3}"),
            (Some((d, _)), _) => format!("{d:+.3} (not separable)"),
            _ => "—".into(),
        };
        let mdd = a.versus_ie_id3_mdd.map_or("—".into(), |m| format!("{m:.3}"));
        let [il, ih] = a.iqm_ci95;
        let [ml, mh] = a.mean_ci95_bootstrap;
        let _ = writeln!(
            out,
            "| `{}` | {:.3} [{il:.3}, {ih:.3}] | {:.3} [{ml:.3}, {mh:.3}] | {versus} | {mdd} |",
            r.learner, a.iqm, r.mean_hit_rate
        );
    }
    out.push('\n');
    for r in board.rows.iter().filter(|r| r.aggregates.versus_ie_id3_separable == Some(false)) {
        let (d, _) = r.versus_ie_id3.unwrap_or_default();
        let need = r
            .aggregates
            .versus_ie_id3_epochs_needed
            .map_or(String::new(), |n| format!("; about {n} paired epochs would detect {:.3}", d.abs()));
        let mdd = r.aggregates.versus_ie_id3_mdd.unwrap_or(f64::NAN);
        let _ = writeln!(
            out,
            "- `{}` against IE-ID3: the interval is too wide to separate them (observed {d:+.3}, detectable {mdd:.3}{need}).",
            r.learner
        );
    }
    out.push_str(&improvement_matrix(board));
    out
}

/// P(row learner > column learner) with its interval, one row per learner.
fn improvement_matrix(board: &Leaderboard) -> String {
    let names = names(board);
    let mut out = String::from("\nProbability of improvement, P(row > column) on a random epoch (ties half), 95% interval:\n\n| |");
    for n in &names {
        let _ = write!(out, " `{n}` |");
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(names.len()));
    out.push('\n');
    for (r, name) in board.rows.iter().zip(&names) {
        let _ = write!(out, "| `{name}` |");
        for other in &names {
            match r.aggregates.probability_of_improvement.get(other) {
                Some(e) => {
                    let _ = write!(out, " {:.2} [{:.2}, {:.2}] |", e.value, e.ci95[0], e.ci95[1]);
                }
                None => out.push_str(" — |"),
            }
        }
        out.push('\n');
    }
    out
}

/// The thresholds of the performance profiles: hit rates 0, 0.01, …, 1.
fn taus() -> Vec<f64> {
    (0..=100).map(|i| f64::from(i) / 100.0).collect()
}

/// Writes `<stem>-profile.svg` and `.png` into `dir`: per learner, the fraction of its
/// epochs whose hit rate is above each threshold, with a 95% bootstrap band. Returns the
/// paths written.
pub(crate) fn write_profile(board: &Leaderboard, dir: &Path, stem: &str) -> Result<Vec<PathBuf>> {
    let taus = taus();
    let seed = board.seed;
    let palette = [INK, VERMILLION, ACCENTS[0], ACCENTS[1], ACCENTS[2], ACCENTS[3], MID_GRAY];
    let (mut curves, mut bands, mut legend) = (Vec::new(), Vec::new(), Vec::new());
    for ((name, row), color) in names(board).iter().zip(&board.rows).zip(palette.iter().cycle()) {
        let tasks = vec![counted(&row.per_epoch)];
        let band = performance_profile_band(&tasks, &taus, BOOTSTRAP_REPS, 0.95, &mut stream_for(seed, &format!("profile:{name}")));
        bands.push(Band { lo: band.iter().map(|b| b[0]).collect(), hi: band.iter().map(|b| b[1]).collect(), color: color.mix(0.15) });
        curves.push(Curve { points: performance_profile(&tasks, &taus), color: color.to_rgba(), width: 2, dashed: false });
        legend.push(LegendEntry::line(name.clone(), *color, 2, false));
    }
    let figure = Figure::Profile(ProfileFigure {
        title: format!("Performance profiles: {}", board.task),
        note: format!("fraction of epochs with a hit rate above τ; bands: 95% bootstrap intervals ({BOOTSTRAP_REPS} resamples)"),
        legend,
        x_label: "hit rate τ".into(),
        y_label: "fraction of epochs above τ".into(),
        taus,
        bands,
        curves,
    });
    let profile = format!("{stem}-profile");
    let [svg, png] = write_both(dir, &profile, LINE_SIZE, &figure)?;
    Ok(vec![dir.join(svg), dir.join(png)])
}

/// The aggregates of learners across several tasks: strata = tasks, one run per task.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AcrossTasks {
    /// The tasks (one run each), in the order given.
    pub tasks: Vec<String>,
    /// Whether per-epoch scores were normalised, `(hit − random) / (clairvoyant − random)`
    /// with the task's reference means, or raw hit rates.
    pub normalized: bool,
    /// The master seed of the bootstrap streams (the first run's).
    pub seed: u64,
    /// Per learner present in every run: the mean of task means and the aggregates.
    pub learners: BTreeMap<String, AcrossTasksRow>,
}

/// One learner across tasks.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AcrossTasksRow {
    /// The mean over tasks of its mean per-epoch score.
    pub mean: f64,
    /// IQM, intervals and probabilities of improvement.
    #[serde(flatten)]
    pub aggregates: crate::stats::LearnerAggregates,
}

/// Reads one benchmark run per task and aggregates every learner that ran in all of them,
/// on normalised scores (`normalized`; each run needs `random` and `clairvoyant` without a
/// failed epoch) or on raw hit rates. Errors name the run.
pub fn across_tasks(runs: &[PathBuf], normalized: bool) -> Result<AcrossTasks> {
    let summaries = runs.iter().map(|r| super::leaderboard::read_summary(r).map(|s| (r, s))).collect::<Result<Vec<_>>>()?;
    let Some((_, first)) = summaries.first() else {
        return Err(crate::Error::InvalidParam { name: "runs".into(), value: "none".into(), expected: "at least one run folder".into() });
    };
    let seed = first.seed;
    let mut tasks: Vec<String> = Vec::new();
    let mut scores: BTreeMap<String, Vec<Vec<f64>>> = BTreeMap::new();
    for (k, (dir, s)) in summaries.iter().enumerate() {
        if tasks.contains(&s.task) {
            return Err(crate::Error::Results {
                path: (*dir).clone(),
                reason: format!("a second run of task {}: give one run per task", s.task),
            });
        }
        tasks.push(s.task.clone());
        let (offset, scale) = if normalized { reference_scale(dir, s)? } else { (0.0, 1.0) };
        for (key, l) in &s.learners {
            let per_task = scores.entry(key.clone()).or_default();
            if per_task.len() == k {
                per_task.push(l.per_epoch_hit_rate.iter().flatten().map(|h| (h - offset) / scale).collect());
            }
        }
    }
    scores.retain(|_, per_task| per_task.len() == tasks.len());
    let means: BTreeMap<String, f64> = scores.iter().map(|(k, t)| (k.clone(), crate::stats::mean(t))).collect();
    let learners = learner_aggregates(&scores, seed)
        .into_iter()
        .map(|(k, aggregates)| (k.clone(), AcrossTasksRow { mean: means[&k], aggregates }))
        .collect();
    Ok(AcrossTasks { tasks, normalized, seed, learners })
}

/// `(random, clairvoyant − random)` of a run, for normalised scores.
fn reference_scale(dir: &Path, s: &crate::experiment::BenchSummary) -> Result<(f64, f64)> {
    let reference = |key: &str| s.learners.get(key).filter(|l| l.failed_epochs == 0).map(|l| l.mean_hit_rate);
    match (reference(LearnerSpec::RANDOM), reference("clairvoyant")) {
        (Some(random), Some(ceiling)) if ceiling > random => Ok((random, ceiling - random)),
        _ => Err(crate::Error::Results {
            path: dir.join("summary.json"),
            reason: format!(
                "task {}: normalised scores need random and clairvoyant, complete and apart; use raw hit rates (--raw)",
                s.task
            ),
        }),
    }
}
