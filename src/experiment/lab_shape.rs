//! The laboratory experiment with and without section 4.1's shape attributes: per object,
//! the learning condition on the paper's three extents against the same learner on the
//! extents and the scan's ε1, ε2 and concavity, paired run by run (both meet the same
//! placements and scans), and the paper's φ < 30° region of the spool both ways.

use super::lab_trial::{LabTrial, LOW_PHI_LIMIT_DEG};
use super::metrics::{mean_ci95, mean_var};
use serde::{Deserialize, Serialize};

/// One measure of both learning conditions over runs, and their paired difference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairedDifference {
    /// Mean over runs without the shape attributes.
    pub without: f64,
    /// Mean over runs with them.
    pub with: f64,
    /// `with − without`.
    pub difference: f64,
    /// 95% Student-t interval of the mean of the per-run differences (run i of both
    /// conditions shares its placements and scans).
    pub difference_ci95: [f64; 2],
}

impl PairedDifference {
    /// The paired comparison of per-run values `without[i]` and `with[i]` (the shorter list
    /// decides the number of pairs).
    pub fn of(without: &[f64], with: &[f64]) -> Self {
        let n = without.len().min(with.len());
        let diffs: Vec<f64> = without[..n].iter().zip(&with[..n]).map(|(a, b)| b - a).collect();
        let (w, _) = mean_var(&without[..n]);
        let (s, _) = mean_var(&with[..n]);
        PairedDifference { without: w, with: s, difference: s - w, difference_ci95: mean_ci95(&diffs) }
    }
}

/// Successes among the trials on one side of the φ limit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PhiRegion {
    /// Successful trials.
    pub successes: usize,
    /// Trials.
    pub trials: usize,
}

impl PhiRegion {
    fn of<'a>(trials: impl Iterator<Item = &'a LabTrial>) -> Self {
        trials.fold(PhiRegion::default(), |r, t| PhiRegion { successes: r.successes + usize::from(t.success), trials: r.trials + 1 })
    }

    /// Successes over trials (NaN where there are none).
    pub fn rate(self) -> f64 {
        if self.trials == 0 {
            f64::NAN
        } else {
            self.successes as f64 / self.trials as f64
        }
    }
}

/// The paper's low-elevation region (section 3.3: on the spool, φ < 30° succeeds) for both
/// learning conditions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LowPhiComparison {
    /// The limit, degrees ([`LOW_PHI_LIMIT_DEG`]).
    pub limit_deg: f64,
    /// First trial (0-based) of the late part of each run: the last third.
    pub late_from_trial: u32,
    /// Per run, the share of its late trials at φ below the limit; means and paired difference.
    pub late_share: PairedDifference,
    /// Every run pooled: trials below the limit, without the shape attributes.
    pub without_below: PhiRegion,
    /// Trials at or above the limit, without.
    pub without_above: PhiRegion,
    /// Trials below the limit, with the shape attributes.
    pub with_below: PhiRegion,
    /// Trials at or above the limit, with.
    pub with_above: PhiRegion,
}

/// With against without the shape attributes on one object (`summary.json`'s
/// `shape_comparison`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapeComparison {
    /// The condition without the shape attributes (`ie_id3`).
    pub without: String,
    /// The condition with them (`ie_id3_shape`).
    pub with: String,
    /// Pairs of runs compared.
    pub runs: usize,
    /// The cumulative success probability (successes over a run's trials).
    pub cumulative: PairedDifference,
    /// The hit rate of the last sliding window (the last `window` trials of a run).
    pub final_hit_rate: PairedDifference,
    /// The φ < 30° region.
    pub low_phi: LowPhiComparison,
    /// Mean of ε1, ε2 and the concavity the shape condition perceived, over every trial
    /// with a finite percept.
    pub shape_mean: [f64; 3],
    /// Standard deviation of the same over every trial.
    pub shape_sd: [f64; 3],
    /// Mean over runs of each run's own standard deviation of ε1, ε2 and the concavity: how
    /// much the attributes vary for the one learner of a run, which meets only one object.
    pub shape_within_run_sd: [f64; 3],
    /// Trials present in both conditions (same run, same trial index).
    pub paired_trials: usize,
    /// Of those, the trials whose perceived (h, w, l) are bit for bit the same in both (the
    /// same scan): all of them where the pairing holds.
    pub same_extents_trials: usize,
    /// Of those, the trials where both chose the same (θ, φ), bit for bit.
    pub same_action_trials: usize,
}

/// Counts of the trials paired by (run, trial): (pairs, same extents, same action).
fn paired_counts(without: &[Vec<&LabTrial>], with: &[Vec<&LabTrial>]) -> (usize, usize, usize) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    let mut counts = (0, 0, 0);
    for (a, b) in without.iter().zip(with) {
        for (x, y) in a.iter().zip(b).filter(|(x, y)| x.run == y.run && x.trial == y.trial) {
            counts.0 += 1;
            counts.1 += usize::from(bits(&[x.seen_h_mm, x.seen_w_mm, x.seen_l_mm]) == bits(&[y.seen_h_mm, y.seen_w_mm, y.seen_l_mm]));
            counts.2 += usize::from(bits(&[x.theta_deg, x.phi_deg]) == bits(&[y.theta_deg, y.phi_deg]));
        }
    }
    counts
}

/// Per run, successes over trials.
fn cumulative_per_run(runs: &[Vec<&LabTrial>]) -> Vec<f64> {
    runs.iter().map(|r| r.iter().filter(|t| t.success).count() as f64 / r.len().max(1) as f64).collect()
}

/// Per run, the hit rate of its last `window` trials (all of them if fewer).
fn final_window_per_run(runs: &[Vec<&LabTrial>], window: usize) -> Vec<f64> {
    runs.iter()
        .map(|r| {
            let tail = &r[r.len().saturating_sub(window)..];
            tail.iter().filter(|t| t.success).count() as f64 / tail.len().max(1) as f64
        })
        .collect()
}

/// Per run, the share of trials from `from` on at φ below the limit.
fn late_low_share_per_run(runs: &[Vec<&LabTrial>], from: u32) -> Vec<f64> {
    runs.iter()
        .map(|r| {
            let late: Vec<&&LabTrial> = r.iter().filter(|t| t.trial >= from).collect();
            late.iter().filter(|t| t.phi_deg < LOW_PHI_LIMIT_DEG).count() as f64 / late.len().max(1) as f64
        })
        .collect()
}

/// The pooled successes of `runs` below and at or above the φ limit.
fn regions(runs: &[Vec<&LabTrial>]) -> (PhiRegion, PhiRegion) {
    let all = || runs.iter().flatten().copied();
    (PhiRegion::of(all().filter(|t| t.phi_deg < LOW_PHI_LIMIT_DEG)), PhiRegion::of(all().filter(|t| t.phi_deg >= LOW_PHI_LIMIT_DEG)))
}

/// The shape attribute `i` (0: ε1, 1: ε2, 2: concavity) of a trial, where finite.
fn attribute(t: &LabTrial, i: usize) -> Option<f64> {
    [t.eps1, t.eps2, t.concavity][i].filter(|v| v.is_finite())
}

/// Means, overall sds and mean within-run sds of the shape attributes in `runs`.
fn attribute_stats(runs: &[Vec<&LabTrial>]) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let all = |i: usize| -> Vec<f64> { runs.iter().flatten().filter_map(|t| attribute(t, i)).collect() };
    let within = |i: usize| -> f64 {
        let sds: Vec<f64> = runs
            .iter()
            .map(|r| r.iter().filter_map(|t| attribute(t, i)).collect::<Vec<f64>>())
            .filter(|v| !v.is_empty())
            .map(|v| mean_var(&v).1.sqrt())
            .collect();
        mean_var(&sds).0
    };
    let stats = [0, 1, 2].map(|i| mean_var(&all(i)));
    (stats.map(|s| s.0), stats.map(|s| s.1.sqrt()), [0, 1, 2].map(within))
}

/// The comparison of the condition `without` (its runs, each in trial order) against
/// `with`, the same learner with the shape attributes; `trials` per run and the hit-rate
/// `window` as in the study. Run i of both must be the same run index.
pub fn compare_shape(without: (&str, &[Vec<&LabTrial>]), with: (&str, &[Vec<&LabTrial>]), trials: usize, window: usize) -> ShapeComparison {
    let late_from_trial = (trials * 2 / 3) as u32;
    let (without_below, without_above) = regions(without.1);
    let (with_below, with_above) = regions(with.1);
    let (shape_mean, shape_sd, shape_within_run_sd) = attribute_stats(with.1);
    let (paired_trials, same_extents_trials, same_action_trials) = paired_counts(without.1, with.1);
    ShapeComparison {
        without: without.0.to_string(),
        with: with.0.to_string(),
        runs: without.1.len().min(with.1.len()),
        cumulative: PairedDifference::of(&cumulative_per_run(without.1), &cumulative_per_run(with.1)),
        final_hit_rate: PairedDifference::of(&final_window_per_run(without.1, window), &final_window_per_run(with.1, window)),
        low_phi: LowPhiComparison {
            limit_deg: LOW_PHI_LIMIT_DEG,
            late_from_trial,
            late_share: PairedDifference::of(
                &late_low_share_per_run(without.1, late_from_trial),
                &late_low_share_per_run(with.1, late_from_trial),
            ),
            without_below,
            without_above,
            with_below,
            with_above,
        },
        shape_mean,
        shape_sd,
        shape_within_run_sd,
        paired_trials,
        same_extents_trials,
        same_action_trials,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(run: u32, k: u32, phi: f64, success: bool, concavity: Option<f64>) -> LabTrial {
        LabTrial {
            object: "spool".into(),
            condition: "c".into(),
            run,
            trial: k,
            true_h_mm: 60.0,
            true_w_mm: 60.0,
            true_l_mm: 70.0,
            seen_h_mm: 60.0,
            seen_w_mm: 60.0,
            seen_l_mm: 70.0,
            centroid_error_mm: None,
            yaw_error_deg: None,
            fitted: Some(true),
            theta_deg: 0.0,
            phi_deg: phi,
            predicted: 0.5,
            success,
            outcome: if success { "Success".into() } else { "ApproachCollision".into() },
            eps1: concavity.map(|_| 0.5),
            eps2: concavity.map(|_| 1.0),
            concavity,
        }
    }

    fn refs(runs: &[Vec<LabTrial>]) -> Vec<Vec<&LabTrial>> {
        runs.iter().map(|v| v.iter().collect()).collect()
    }

    #[test]
    fn paired_differences_are_with_minus_without() {
        // Differences 0.1, 0.3: mean 0.2, s = 0.1414, t(0.975, 1) = 12.706, half 12.706·0.1 = 1.2706.
        let p = PairedDifference::of(&[0.5, 0.5], &[0.6, 0.8]);
        assert!((p.difference - 0.2).abs() < 1e-12 && (p.with - 0.7).abs() < 1e-12 && p.without == 0.5);
        assert!((p.difference_ci95[0] - (0.2 - 1.2706)).abs() < 1e-3 && (p.difference_ci95[1] - (0.2 + 1.2706)).abs() < 1e-3);
    }

    #[test]
    fn the_comparison_counts_runs_windows_and_the_low_region() {
        // Three trials per run, window 2, late part from trial 2 (= 3·2/3).
        // without: run 0 = (10° ok, 40° fail, 40° fail), run 1 = (10° fail, 10° ok, 40° ok)
        // with:    run 0 = (10° ok, 10° ok, 10° ok),     run 1 = (40° fail, 10° ok, 10° fail)
        let without = vec![
            vec![trial(0, 0, 10.0, true, None), trial(0, 1, 40.0, false, None), trial(0, 2, 40.0, false, None)],
            vec![trial(1, 0, 10.0, false, None), trial(1, 1, 10.0, true, None), trial(1, 2, 40.0, true, None)],
        ];
        let with = vec![
            vec![trial(0, 0, 10.0, true, Some(0.2)), trial(0, 1, 10.0, true, Some(0.2)), trial(0, 2, 10.0, true, Some(0.2))],
            vec![trial(1, 0, 40.0, false, Some(0.4)), trial(1, 1, 10.0, true, Some(0.4)), trial(1, 2, 10.0, false, Some(f64::NAN))],
        ];
        let (a, b) = (refs(&without), refs(&with));
        let c = compare_shape(("ie_id3", &a), ("ie_id3_shape", &b), 3, 2);
        assert_eq!((c.without.as_str(), c.with.as_str(), c.runs), ("ie_id3", "ie_id3_shape", 2));
        // Cumulative: without 1/3, 2/3 → 0.5; with 1, 1/3 → 2/3.
        assert!((c.cumulative.without - 0.5).abs() < 1e-12 && (c.cumulative.with - 2.0 / 3.0).abs() < 1e-12);
        // Last window (trials 1, 2): without 0, 1 → 0.5; with 1, 0.5 → 0.75.
        assert!((c.final_hit_rate.without - 0.5).abs() < 1e-12 && (c.final_hit_rate.with - 0.75).abs() < 1e-12);
        // Late (trial 2) share below 30°: without 0, 0 → 0; with 1, 1 → 1, with a zero-width interval.
        assert_eq!(c.low_phi.late_from_trial, 2);
        assert_eq!(c.low_phi.late_share.difference_ci95, [1.0, 1.0]);
        // Pooled regions: without below 10°×3 (2 ok), above 40°×3 (1 ok); with below 5 (4 ok), above 1 (0 ok).
        assert_eq!(c.low_phi.without_below, PhiRegion { successes: 2, trials: 3 });
        assert_eq!(c.low_phi.without_above, PhiRegion { successes: 1, trials: 3 });
        assert_eq!(c.low_phi.with_below, PhiRegion { successes: 4, trials: 5 });
        assert_eq!(c.low_phi.with_above, PhiRegion { successes: 0, trials: 1 });
        // Concavity: the NaN is left out; 0.2 ×3 and 0.4 ×2 → mean 0.28; within runs 0 and 0.
        assert!((c.shape_mean[2] - 0.28).abs() < 1e-12);
        assert!(c.shape_within_run_sd[2].abs() < 1e-12);
        assert!(c.shape_sd[2] > 0.09);
        // Six pairs, all with the same extents. θ is 0 throughout; φ without/with is run 0:
        // 10/10, 40/10, 40/10 and run 1: 10/40, 10/10, 40/10, so two pairs chose the same action.
        assert_eq!((c.paired_trials, c.same_extents_trials, c.same_action_trials), (6, 6, 2));
    }
}
