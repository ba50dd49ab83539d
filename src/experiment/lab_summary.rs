//! The laboratory experiment's summary: per object and condition, the cumulative success
//! probability over runs with its intervals, beside the paper's numbers.

use super::lab::LabStudy;
use super::lab_shape::{compare_shape, ShapeComparison};
use super::lab_trial::LabTrial;
use super::metrics::{mean_ci95, mean_var, median, prediction_interval95, run_range95};
use crate::oracle::Perception;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The paper's cumulative success probabilities (learning, random) of section 3.3. The eraser
/// and the screwdriver are reported only as "similar to the stapler".
pub const PAPER_CUMULATIVE: [(&str, f64, f64); 4] =
    [("balsa_block", 0.83, 0.43), ("flashlight", 0.67, 0.23), ("stapler", 0.83, 0.40), ("spool", 0.80, 0.27)];

/// One condition on one object, over runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabConditionSummary {
    /// The condition's key.
    pub learner: String,
    /// The cumulative success probability: successes over trials, averaged over runs.
    pub cumulative: f64,
    /// 95% Student-t interval of `cumulative` over runs.
    pub ci95: [f64; 2],
    /// 95% Student-t prediction interval for one more run's cumulative probability. It
    /// assumes normal runs and can pass 0 or 1; the report uses `run_range95` instead.
    pub run_pi95: [f64; 2],
    /// The 2.5 and 97.5 percentiles of `per_run`: where the middle 95% of our single runs
    /// lie (the paper reports one run per object, so its values are set against this).
    #[serde(default)]
    pub run_range95: [f64; 2],
    /// Each run's cumulative success probability.
    pub per_run: Vec<f64>,
    /// The windowed hit rate averaged over runs: entry k covers trials k..k+window (1-based
    /// trial k+1 in the paper's words).
    pub hit_rate: Vec<f64>,
    /// 95% interval of the mean hit rate at each window position.
    pub hit_rate_ci95: Vec<[f64; 2]>,
    /// How the trials ended: outcome name → count over all runs.
    pub outcomes: BTreeMap<String, usize>,
}

/// One object of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabObjectSummary {
    /// True (h, w, l), mm.
    pub true_hwl_mm: [f64; 3],
    /// Mean perceived (h, w, l) over every trial, mm.
    pub seen_hwl_mm: [f64; 3],
    /// Standard deviation of the perceived (h, w, l) over trials, mm.
    pub seen_hwl_sd_mm: [f64; 3],
    /// Median distance of the perceived centroid from the true one, mm.
    pub median_centroid_error_mm: Option<f64>,
    /// Median angle between the perceived and the true w axis, degrees.
    pub median_yaw_error_deg: Option<f64>,
    /// Trials whose superquadric fit failed (their percept was the points' bounding box).
    pub fit_failures: usize,
    /// The learning condition.
    pub learning: LabConditionSummary,
    /// The random-approach condition.
    pub random: LabConditionSummary,
    /// `learning.cumulative − random.cumulative` where both conditions hold the same runs;
    /// otherwise the mean of the per-run differences over the runs both hold.
    pub difference: f64,
    /// 95% paired Student-t interval of the difference: run i of both conditions meets the
    /// same placements and scans, so the per-run differences are the samples, the runs
    /// matched on their index ([`matched_runs`]).
    pub difference_ci95: [f64; 2],
    /// Run indices held by only one of the learning and the random condition, left out of
    /// the paired difference (empty, and then not written, where every run pairs).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unpaired_runs: Vec<u32>,
    /// The paper's (learning, random), where it reports them.
    pub paper: Option<[f64; 2]>,
    /// The learning condition with the shape attributes (with the study's shape comparison on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learning_shape: Option<LabConditionSummary>,
    /// With against without the shape attributes (with the shape comparison on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape_comparison: Option<ShapeComparison>,
}

/// The whole study's summary (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabSummary {
    /// Master seed.
    pub seed: u64,
    /// Runs per object and condition.
    pub runs: usize,
    /// Trials per run.
    pub trials: usize,
    /// Hit-rate window.
    pub window: usize,
    /// Per object, in the study's order.
    pub objects: BTreeMap<String, LabObjectSummary>,
    /// The objects' order in the study.
    pub object_order: Vec<String>,
    /// Wall time of the trials, s.
    pub wall_s: f64,
    /// Grasp trials (each with its perception) run in this session per second of `wall_s`.
    pub trials_per_s: f64,
    /// Jobs (runs of one condition on one object) loaded from a checkpoint rather than run.
    pub resumed_jobs: usize,
    /// What the learner perceived (`scan` or `truth`).
    pub perception: Perception,
    /// Worker threads.
    pub threads: usize,
    /// The shard folders a `graspbench merge` joined into this run (0, and then not written:
    /// run in one process). For a merge `wall_s` is the shards' wall times summed and
    /// `trials_per_s` is per second of that sum, whatever ran side by side.
    #[serde(default, skip_serializing_if = "super::run_in_one_process")]
    pub merged_shards: usize,
}

/// Per run, its successes over its trials.
fn success_rates(runs: &[Vec<&LabTrial>]) -> Vec<f64> {
    runs.iter().map(|r| r.iter().filter(|t| t.success).count() as f64 / r.len().max(1) as f64).collect()
}

/// The runs of two conditions (each as [`by_run`] groups them) matched on the run index:
/// the runs of `a` and of `b` whose index both hold, in index order, and the indices only
/// one of them holds. Pairing by position would silently compare run i with run i + 1
/// wherever a run is missing.
pub fn matched_runs<'a>(a: &[Vec<&'a LabTrial>], b: &[Vec<&'a LabTrial>]) -> (Vec<Vec<&'a LabTrial>>, Vec<Vec<&'a LabTrial>>, Vec<u32>) {
    let index = |runs: &[Vec<&'a LabTrial>]| -> BTreeMap<u32, Vec<&'a LabTrial>> {
        runs.iter().filter_map(|r| r.first().map(|t| (t.run, r.clone()))).collect()
    };
    let (mut a, mut b) = (index(a), index(b));
    let unpaired: Vec<u32> = a.keys().filter(|k| !b.contains_key(k)).chain(b.keys().filter(|k| !a.contains_key(k))).copied().collect();
    for k in &unpaired {
        a.remove(k);
        b.remove(k);
    }
    let mut unpaired = unpaired;
    unpaired.sort_unstable();
    (a.into_values().collect(), b.into_values().collect(), unpaired)
}

/// Summarises one condition: `runs[i]` is run i's trials in order.
fn summarize_condition(learner: &str, runs: &[Vec<&LabTrial>], window: usize) -> LabConditionSummary {
    let per_run = success_rates(runs);
    let (cumulative, _) = mean_var(&per_run);
    let trials = runs.iter().map(Vec::len).min().unwrap_or(0);
    let positions = if trials >= window { trials - window + 1 } else { 0 };
    let windowed = |k: usize| -> Vec<f64> {
        runs.iter().map(|r| r[k..k + window].iter().filter(|t| t.success).count() as f64 / window as f64).collect()
    };
    let hit_rate = (0..positions).map(|k| mean_var(&windowed(k)).0).collect();
    let hit_rate_ci95 = (0..positions).map(|k| mean_ci95(&windowed(k))).collect();
    let mut outcomes = BTreeMap::new();
    for t in runs.iter().flatten() {
        *outcomes.entry(t.outcome.clone()).or_insert(0) += 1;
    }
    LabConditionSummary {
        learner: learner.to_string(),
        cumulative,
        ci95: mean_ci95(&per_run),
        run_pi95: prediction_interval95(&per_run),
        run_range95: run_range95(&per_run),
        per_run,
        hit_rate,
        hit_rate_ci95,
        outcomes,
    }
}

/// Groups `trials` of one object and condition by run, each run in trial order.
fn by_run<'a>(trials: &[&'a LabTrial]) -> Vec<Vec<&'a LabTrial>> {
    let mut runs: BTreeMap<u32, Vec<&LabTrial>> = BTreeMap::new();
    for t in trials {
        runs.entry(t.run).or_default().push(t);
    }
    runs.into_values()
        .map(|mut r| {
            r.sort_by_key(|t| t.trial);
            r
        })
        .collect()
}

/// Summarises every object of the study from all its trials. `objects` gives the order.
/// The perception statistics come from the learning and the random condition's trials (the
/// shape condition's scans are the same ones again).
pub fn summarize_lab(study: &LabStudy, objects: &[String], trials: &[LabTrial], wall_s: f64, threads: usize) -> LabSummary {
    let learning_key = study.learning_key();
    let random_key = study.conditions.get(1).map_or("random", |k| k.key());
    let shape_key = study.shape_comparison.then(|| study.condition_key(study.conditions.len()));
    let mut out = BTreeMap::new();
    for name in objects {
        let all: Vec<&LabTrial> = trials.iter().filter(|t| &t.object == name).collect();
        let of = |key: &str| by_run(&all.iter().copied().filter(|t| t.condition == key).collect::<Vec<_>>());
        let mine: Vec<&LabTrial> = all.iter().copied().filter(|t| t.condition == learning_key || t.condition == random_key).collect();
        let learning_runs = of(learning_key);
        let random_runs = of(random_key);
        let learning = summarize_condition(learning_key, &learning_runs, study.window);
        let random = summarize_condition(random_key, &random_runs, study.window);
        let shape_runs = shape_key.as_deref().map(|k| (k, of(k)));
        let learning_shape = shape_runs.as_ref().map(|(k, runs)| summarize_condition(k, runs, study.window));
        let shape_comparison = shape_runs.as_ref().map(|(k, runs)| {
            let (without, with, _) = matched_runs(&learning_runs, runs);
            compare_shape((learning_key, &without), (k, &with), study.trials, study.window)
        });
        let (l_paired, r_paired, unpaired_runs) = matched_runs(&learning_runs, &random_runs);
        let paired: Vec<f64> = success_rates(&l_paired).iter().zip(success_rates(&r_paired)).map(|(a, b)| a - b).collect();
        let [lo, hi] = mean_ci95(&paired);
        let difference = if unpaired_runs.is_empty() { learning.cumulative - random.cumulative } else { mean_var(&paired).0 };
        let column = |f: fn(&LabTrial) -> f64| mine.iter().map(|t| f(t)).collect::<Vec<f64>>();
        let stats = [column(|t| t.seen_h_mm), column(|t| t.seen_w_mm), column(|t| t.seen_l_mm)].map(|c| mean_var(&c));
        let first = mine.first();
        out.insert(
            name.clone(),
            LabObjectSummary {
                true_hwl_mm: first.map_or([f64::NAN; 3], |t| [t.true_h_mm, t.true_w_mm, t.true_l_mm]),
                seen_hwl_mm: stats.map(|s| s.0),
                seen_hwl_sd_mm: stats.map(|s| s.1.sqrt()),
                median_centroid_error_mm: median(mine.iter().filter_map(|t| t.centroid_error_mm).collect()),
                median_yaw_error_deg: median(mine.iter().filter_map(|t| t.yaw_error_deg).collect()),
                fit_failures: mine.iter().filter(|t| t.fitted == Some(false)).count(),
                difference,
                difference_ci95: [lo, hi],
                unpaired_runs,
                paper: PAPER_CUMULATIVE.iter().find(|p| p.0 == name).map(|p| [p.1, p.2]),
                learning,
                random,
                learning_shape,
                shape_comparison,
            },
        );
    }
    LabSummary {
        seed: study.seed,
        runs: study.runs,
        trials: study.trials,
        window: study.window,
        objects: out,
        object_order: objects.to_vec(),
        wall_s,
        trials_per_s: trials.len() as f64 / wall_s.max(1e-9),
        resumed_jobs: 0,
        perception: study.perception,
        threads,
        merged_shards: 0,
    }
}
