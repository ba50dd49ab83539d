//! Aggregates of score matrices with stratified bootstrap intervals, as `rliable` (Agarwal et
//! al., *Deep Reinforcement Learning at the Edge of the Statistical Precipice*, NeurIPS 2021)
//! computes them, so its numbers and graspbench's can be compared one for one:
//!
//! - scores come per task (a stratum), one score per run (here: per epoch);
//! - [`mean`] is the mean over tasks of each task's mean; [`iqm`] is the mean of the middle
//!   half of all scores pooled (`scipy.stats.trim_mean(…, 0.25)`: ⌊n/4⌋ cut at each end);
//! - [`probability_of_improvement`] is the mean over tasks of P(X > Y) + ½ P(X = Y) for a
//!   score X of one learner and Y of another on the same task (the Mann–Whitney U over
//!   `n_x n_y`);
//! - [`performance_profile`] is the fraction of all scores strictly above each threshold;
//! - intervals are percentile intervals of the statistic over bootstrap resamples that draw
//!   each task's runs with replacement within the task ([`stratified_bootstrap_ci`]; for two
//!   learners, each learner's runs independently, [`stratified_bootstrap_pair_ci`]), the
//!   percentiles interpolated linearly as `numpy.percentile` does.

use crate::seed::ExpRng;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Bootstrap resamples per interval in the leaderboard and the benchmark summary (rliable's
/// default for performance profiles; its aggregates default to 50,000, which narrows the
/// Monte Carlo error of an interval's ends but not the interval).
pub const BOOTSTRAP_REPS: usize = 2000;

/// A statistic of two learners' score matrices (e.g. [`probability_of_improvement`]).
pub type PairStatistic = dyn Fn(&[Vec<f64>], &[Vec<f64>]) -> f64;

/// A point estimate with its 95% percentile bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The statistic on the data as observed.
    pub value: f64,
    /// Its 95% stratified bootstrap interval.
    pub ci95: [f64; 2],
}

/// The mean over tasks of each task's mean score (rliable's `aggregate_mean`); NaN where a
/// task has no score or there is no task.
pub fn mean(tasks: &[Vec<f64>]) -> f64 {
    if tasks.is_empty() {
        return f64::NAN;
    }
    tasks.iter().map(|t| t.iter().sum::<f64>() / t.len() as f64).sum::<f64>() / tasks.len() as f64
}

/// The interquartile mean of all scores pooled (rliable's `aggregate_iqm`, that is
/// `scipy.stats.trim_mean(scores, 0.25, axis=None)`): sorted, ⌊n/4⌋ dropped from each end,
/// the rest averaged. Robust to a few outlying runs, yet far less noisy than the median. NaN
/// where there are no scores.
pub fn iqm(tasks: &[Vec<f64>]) -> f64 {
    let mut all: Vec<f64> = tasks.iter().flatten().copied().collect();
    iqm_in_place(&mut all)
}

fn iqm_in_place(all: &mut [f64]) -> f64 {
    if all.is_empty() {
        return f64::NAN;
    }
    all.sort_by(f64::total_cmp);
    let cut = all.len() / 4;
    let middle = &all[cut..all.len() - cut];
    middle.iter().sum::<f64>() / middle.len() as f64
}

/// The `q`-th percentile (0–100) of ascending `sorted`, interpolated linearly between the
/// closest ranks as `numpy.percentile` does by default; NaN where `sorted` is empty.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let Some(last) = sorted.len().checked_sub(1) else { return f64::NAN };
    let position = q / 100.0 * last as f64;
    let below = position.floor() as usize;
    let above = (below + 1).min(last);
    let fraction = position - below as f64;
    sorted[below] + (sorted[above] - sorted[below]) * fraction
}

/// P(X > Y) + ½ P(X = Y) averaged over tasks, X a score of `x`'s and Y one of `y`'s on the same
/// task (rliable's `probability_of_improvement`): the chance that the first learner beats the
/// second on a random epoch of a random task. `x` and `y` hold the same tasks in the same
/// order; NaN where a task has no score for either.
pub fn probability_of_improvement(x: &[Vec<f64>], y: &[Vec<f64>]) -> f64 {
    if x.is_empty() || x.len() != y.len() {
        return f64::NAN;
    }
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut sum = 0.0;
    for (tx, ty) in x.iter().zip(y) {
        xs.clone_from(tx);
        ys.clone_from(ty);
        sum += improvement_in_place(&mut xs, &mut ys);
    }
    sum / x.len() as f64
}

/// The Mann–Whitney U of `x` over `y` divided by `n_x n_y`, counting ties as half, in
/// O(n log n): both sorted, then one merge-like pass.
fn improvement_in_place(x: &mut [f64], y: &mut [f64]) -> f64 {
    if x.is_empty() || y.is_empty() {
        return f64::NAN;
    }
    x.sort_by(f64::total_cmp);
    y.sort_by(f64::total_cmp);
    let (mut below, mut not_above) = (0usize, 0usize);
    let mut twice_u = 0usize;
    for &v in x.iter() {
        while below < y.len() && y[below] < v {
            below += 1;
        }
        not_above = not_above.max(below);
        while not_above < y.len() && y[not_above] <= v {
            not_above += 1;
        }
        twice_u += 2 * below + (not_above - below);
    }
    twice_u as f64 / 2.0 / (x.len() * y.len()) as f64
}

/// The fraction of all scores strictly above each threshold in `taus` (rliable's score
/// distribution, the performance profile): a whole distribution rather than one number, so a
/// reader sees where two learners differ.
pub fn performance_profile(tasks: &[Vec<f64>], taus: &[f64]) -> Vec<f64> {
    let all: Vec<f64> = tasks.iter().flatten().copied().collect();
    taus.iter().map(|&tau| all.iter().filter(|&&s| s > tau).count() as f64 / all.len() as f64).collect()
}

/// Draws one stratified resample of `tasks` into `out` (same shape): each task's scores
/// with replacement from that task alone.
fn resample(tasks: &[Vec<f64>], out: &mut [Vec<f64>], rng: &mut ExpRng) {
    for (task, into) in tasks.iter().zip(out.iter_mut()) {
        into.clear();
        into.extend((0..task.len()).map(|_| task[rng.random_range(0..task.len())]));
    }
}

/// The `level` (e.g. 0.95) percentile interval of `statistic` over `reps` stratified
/// bootstrap resamples of `tasks` drawn from `rng` (rliable's `StratifiedBootstrap` with
/// `method="percentile"`). NaN ends where a task has no score.
pub fn stratified_bootstrap_ci(
    tasks: &[Vec<f64>],
    statistic: &dyn Fn(&[Vec<f64>]) -> f64,
    reps: usize,
    level: f64,
    rng: &mut ExpRng,
) -> [f64; 2] {
    if tasks.is_empty() || tasks.iter().any(Vec::is_empty) {
        return [f64::NAN; 2];
    }
    let mut sample = vec![Vec::new(); tasks.len()];
    let replicates = (0..reps)
        .map(|_| {
            resample(tasks, &mut sample, rng);
            statistic(sample.as_slice())
        })
        .collect();
    percentile_interval(replicates, level)
}

/// The `level` percentile interval of `statistic(x, y)` over `reps` resamples that draw `x`'s
/// and `y`'s runs independently, each within its task (rliable's
/// `StratifiedIndependentBootstrap`, used for the probability of improvement).
pub fn stratified_bootstrap_pair_ci(
    x: &[Vec<f64>],
    y: &[Vec<f64>],
    statistic: &PairStatistic,
    reps: usize,
    level: f64,
    rng: &mut ExpRng,
) -> [f64; 2] {
    if x.is_empty() || x.len() != y.len() || x.iter().chain(y).any(Vec::is_empty) {
        return [f64::NAN; 2];
    }
    let (mut sx, mut sy) = (vec![Vec::new(); x.len()], vec![Vec::new(); y.len()]);
    let replicates = (0..reps)
        .map(|_| {
            resample(x, &mut sx, rng);
            resample(y, &mut sy, rng);
            statistic(sx.as_slice(), sy.as_slice())
        })
        .collect();
    percentile_interval(replicates, level)
}

/// The `(1 − level)/2` and `(1 + level)/2` percentiles of the replicates.
fn percentile_interval(mut replicates: Vec<f64>, level: f64) -> [f64; 2] {
    replicates.sort_by(f64::total_cmp);
    let tail = 100.0 * (1.0 - level) / 2.0;
    [percentile(&replicates, tail), percentile(&replicates, 100.0 - tail)]
}

/// Per threshold, the `level` interval of the performance profile over `reps` stratified
/// resamples: the band drawn around each learner's profile.
pub fn performance_profile_band(tasks: &[Vec<f64>], taus: &[f64], reps: usize, level: f64, rng: &mut ExpRng) -> Vec<[f64; 2]> {
    if tasks.is_empty() || tasks.iter().any(Vec::is_empty) {
        return vec![[f64::NAN; 2]; taus.len()];
    }
    let mut sample = vec![Vec::new(); tasks.len()];
    let mut per_tau: Vec<Vec<f64>> = vec![Vec::with_capacity(reps); taus.len()];
    for _ in 0..reps {
        resample(tasks, &mut sample, rng);
        for (values, p) in per_tau.iter_mut().zip(performance_profile(&sample, taus)) {
            values.push(p);
        }
    }
    per_tau.into_iter().map(|v| percentile_interval(v, level)).collect()
}

/// The statistic with its 95% stratified bootstrap interval from `rng`.
pub fn estimate(tasks: &[Vec<f64>], statistic: &dyn Fn(&[Vec<f64>]) -> f64, rng: &mut ExpRng) -> Estimate {
    Estimate { value: statistic(tasks), ci95: stratified_bootstrap_ci(tasks, statistic, BOOTSTRAP_REPS, 0.95, rng) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Purpose, SeedStream};

    fn rng() -> ExpRng {
        SeedStream::new(3).stream(0, Purpose::Bootstrap)
    }

    #[test]
    fn iqm_drops_a_quarter_at_each_end_rounded_down_as_trim_mean_does() {
        // 8 scores: 2 cut at each end, the mean of 3, 4, 5, 6.
        assert_eq!(iqm(&[vec![8.0, 1.0, 3.0, 100.0], vec![4.0, -50.0, 6.0, 5.0]]), 4.5);
        // 5 scores: ⌊5/4⌋ = 1 cut at each end.
        assert_eq!(iqm(&[vec![1.0, 2.0, 3.0, 4.0, 10.0]]), 3.0);
        // 3 scores: nothing cut, the plain mean.
        assert_eq!(iqm(&[vec![1.0, 2.0, 6.0]]), 3.0);
        assert!(iqm(&[]).is_nan());
    }

    #[test]
    fn mean_is_the_mean_of_task_means() {
        assert_eq!(mean(&[vec![1.0, 3.0], vec![10.0]]), 6.0);
    }

    #[test]
    fn percentile_interpolates_like_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        // numpy.percentile([1, 2, 3, 4], [0, 2.5, 50, 97.5, 100]) = 1, 1.075, 2.5, 3.925, 4
        for (q, want) in [(0.0, 1.0), (2.5, 1.075), (50.0, 2.5), (97.5, 3.925), (100.0, 4.0)] {
            assert!((percentile(&v, q) - want).abs() < 1e-12, "{q}");
        }
    }

    #[test]
    fn probability_of_improvement_counts_pairs_and_half_ties() {
        // Pairs (x, y): 2>1, 2=2, 2<3, 4>1, 4>2, 4>3: 4 wins and one tie of 6.
        let p = probability_of_improvement(&[vec![2.0, 4.0]], &[vec![1.0, 2.0, 3.0]]);
        assert!((p - 4.5 / 6.0).abs() < 1e-15);
        // Per task, then averaged: task 1 certain, task 2 a coin.
        let p = probability_of_improvement(&[vec![5.0], vec![1.0, 1.0]], &[vec![0.0], vec![1.0]]);
        assert_eq!(p, 0.75);
        // Identical samples: exactly one half.
        let x = vec![vec![0.1, 0.4, 0.4, 0.9]];
        assert_eq!(probability_of_improvement(&x, &x), 0.5);
    }

    #[test]
    fn probability_of_improvement_agrees_with_counting_every_pair() {
        let mut r = rng();
        for _ in 0..20 {
            let x: Vec<f64> = (0..13).map(|_| f64::from(r.random_range(0..5u8))).collect();
            let y: Vec<f64> = (0..9).map(|_| f64::from(r.random_range(0..5u8))).collect();
            let brute: f64 = x
                .iter()
                .flat_map(|a| {
                    y.iter().map(move |b| {
                        if a > b {
                            1.0
                        } else if a == b {
                            0.5
                        } else {
                            0.0
                        }
                    })
                })
                .sum();
            let fast = probability_of_improvement(std::slice::from_ref(&x), std::slice::from_ref(&y));
            assert!((fast - brute / (x.len() * y.len()) as f64).abs() < 1e-15);
        }
    }

    #[test]
    fn performance_profile_counts_scores_strictly_above() {
        let p = performance_profile(&[vec![0.0, 0.5], vec![0.5, 1.0]], &[-1.0, 0.0, 0.5, 1.0]);
        assert_eq!(p, vec![1.0, 0.75, 0.25, 0.0]);
    }

    #[test]
    fn stratified_bootstrap_never_mixes_tasks_and_is_seeded() {
        // Task 1 always scores 0, task 2 always 1: every resample keeps one of each, so the
        // mean of task means is exactly 0.5 in every resample.
        let tasks = [vec![0.0, 0.0, 0.0], vec![1.0, 1.0]];
        assert_eq!(stratified_bootstrap_ci(&tasks, &mean, 200, 0.95, &mut rng()), [0.5, 0.5]);
        // Same stream, same interval, to the bit; the interval holds the estimate.
        let tasks = [vec![0.2, 0.9, 0.4, 0.7, 0.1, 0.5], vec![0.3, 0.8, 0.6]];
        let a = stratified_bootstrap_ci(&tasks, &iqm, 500, 0.95, &mut rng());
        let b = stratified_bootstrap_ci(&tasks, &iqm, 500, 0.95, &mut rng());
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
        assert!(a[0] < iqm(&tasks) && iqm(&tasks) < a[1]);
        assert!(stratified_bootstrap_ci(&[vec![]], &mean, 10, 0.95, &mut rng())[0].is_nan());
    }

    #[test]
    fn bootstrap_interval_of_a_mean_is_near_the_normal_one() {
        // 400 draws of a uniform on [0, 1): sd 0.2887, the mean's normal 95% half-width
        // 1.96 · 0.2887 / 20 = 0.0283; the percentile interval's must be close.
        let mut r = rng();
        let x: Vec<f64> = (0..400).map(|_| r.random::<f64>()).collect();
        let [lo, hi] = stratified_bootstrap_ci(&[x], &mean, 4000, 0.95, &mut rng());
        assert!(((hi - lo) / 2.0 - 0.0283).abs() < 0.003, "{lo} {hi}");
    }

    #[test]
    fn pair_bootstrap_resamples_each_learner_apart() {
        let x = [vec![1.0, 1.0, 1.0]];
        let y = [vec![0.0, 0.0]];
        assert_eq!(stratified_bootstrap_pair_ci(&x, &y, &probability_of_improvement, 100, 0.95, &mut rng()), [1.0, 1.0]);
        let band = performance_profile_band(&[vec![0.0, 1.0]], &[0.5, 2.0], 200, 0.95, &mut rng());
        assert_eq!(band[1], [0.0, 0.0]);
        assert!(band[0][0] < 0.5 && band[0][1] > 0.5);
    }
}
