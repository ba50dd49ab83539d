//! General statistics, in one place for every study and report: mean and variance, the
//! Student-t quantile and intervals (of a mean, of a difference, of the next value), the
//! range and percentile rank of runs, the median.

use statrs::distribution::{ContinuousCDF, StudentsT};
use statrs::statistics::{Data, OrderStatistics};

/// Mean and sample variance.
pub(crate) fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 { x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0) } else { 0.0 };
    (mean, var)
}

/// The `p` quantile of Student's t with `df` degrees of freedom (`df >= 1`): the one place
/// the interval helpers of the experiments (this two-sample interval, the laboratory
/// experiment's one-sample intervals) take their critical value from.
pub(crate) fn t_quantile(df: f64, p: f64) -> f64 {
    StudentsT::new(0.0, 1.0, df).expect("invariant: df >= 1").inverse_cdf(p)
}

/// The two-sample Student-t confidence interval (pooled variance, `n₁ + n₂ − 2` degrees of
/// freedom) for `mean(a) − mean(b)` at confidence `1 − alpha`.
///
/// ```
/// use graspbench::experiment::student_t_interval;
/// let (lo, hi) = student_t_interval(&[3.0, 4.0, 5.0], &[1.0, 2.0, 3.0], 0.05);
/// // diff = 2, pooled s² = 1, se = sqrt(2/3) = 0.8165, t(0.975, 4) = 2.7764 → 2 ± 2.2669.
/// assert!((lo + 0.266_9).abs() < 1e-3 && (hi - 4.266_9).abs() < 1e-3);
/// ```
pub fn student_t_interval(a: &[f64], b: &[f64], alpha: f64) -> (f64, f64) {
    let (ma, va) = mean_var(a);
    let (mb, vb) = mean_var(b);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let df = na + nb - 2.0;
    if df < 1.0 {
        return (f64::NAN, f64::NAN);
    }
    let pooled = ((na - 1.0) * va + (nb - 1.0) * vb) / df;
    let se = (pooled * (1.0 / na + 1.0 / nb)).sqrt();
    let t = t_quantile(df, 1.0 - alpha / 2.0);
    let diff = ma - mb;
    (diff - t * se, diff + t * se)
}

/// mean ± t(0.975, n−1)·s·√`scale(n)` over the samples `x` (a point where there is one).
fn t_interval95(x: &[f64], scale: fn(f64) -> f64) -> [f64; 2] {
    let (mean, var) = mean_var(x);
    if x.len() < 2 {
        return [mean, mean];
    }
    let n = x.len() as f64;
    let t = t_quantile(n - 1.0, 0.975);
    let half = t * (var * scale(n)).sqrt();
    [mean - half, mean + half]
}

/// The 95% Student-t interval of the mean of `x` (a point where there is one sample).
pub fn mean_ci95(x: &[f64]) -> [f64; 2] {
    t_interval95(x, |n| 1.0 / n)
}

/// The 95% Student-t prediction interval for one more sample like `x`:
/// mean ± t(0.975, n−1)·s·√(1 + 1/n) (a point where there is one sample).
pub fn prediction_interval95(x: &[f64]) -> [f64; 2] {
    t_interval95(x, |n| 1.0 + 1.0 / n)
}

/// The 2.5 and 97.5 percentiles of `x` (statrs' median-unbiased quantiles): the middle 95%
/// of the samples, always inside their range. NaN where `x` is empty.
///
/// ```
/// use graspbench::experiment::run_range95;
/// let runs: Vec<f64> = (0..=40).map(|k| f64::from(k) / 40.0).collect();
/// let [lo, hi] = run_range95(&runs);
/// assert!(lo >= 0.0 && lo < 0.05 && hi > 0.95 && hi <= 1.0);
/// ```
pub fn run_range95(x: &[f64]) -> [f64; 2] {
    let mut data = Data::new(x.to_vec());
    [data.quantile(0.025), data.quantile(0.975)]
}

/// The percentile rank of `value` among `x`: the percentage of samples below it, ties
/// counting half. NaN where `x` is empty.
///
/// ```
/// use graspbench::experiment::percentile_rank;
/// assert_eq!(percentile_rank(0.5, &[0.2, 0.5, 0.7, 0.9]), 37.5);
/// assert_eq!(percentile_rank(1.0, &[0.2, 0.5]), 100.0);
/// ```
pub fn percentile_rank(value: f64, x: &[f64]) -> f64 {
    let below = x.iter().filter(|&&v| v < value).count() as f64;
    let ties = x.iter().filter(|&&v| v == value).count() as f64;
    100.0 * (below + ties / 2.0) / x.len() as f64
}

pub(crate) fn median(mut x: Vec<f64>) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    x.sort_by(f64::total_cmp);
    let n = x.len();
    Some(if n % 2 == 1 { x[n / 2] } else { (x[n / 2 - 1] + x[n / 2]) / 2.0 })
}
