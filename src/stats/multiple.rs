//! Intervals that hold together over many comparisons: a leaderboard compares every learner
//! with IE-ID3, so a verdict per comparison at 95% each would, over `m` comparisons, claim
//! some difference that is not there far more often than one time in twenty. The
//! simultaneous (Bonferroni) paired t interval gives each of the `m` comparisons level
//! `1 − α/m`, so all `m` cover their true differences together with probability at least
//! `1 − α`, whatever the dependence between them.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// The paired Student-t interval of the mean of `diffs` at simultaneous level `1 − alpha`
/// over `comparisons` comparisons (each at `1 − alpha / comparisons`); `None` below two
/// differences (no interval, so no verdict) or without a comparison.
pub fn simultaneous_interval(diffs: &[f64], comparisons: usize, alpha: f64) -> Option<[f64; 2]> {
    if diffs.len() < 2 || comparisons == 0 {
        return None;
    }
    let n = diffs.len() as f64;
    let mean = diffs.iter().sum::<f64>() / n;
    let var = diffs.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let t = StudentsT::new(0.0, 1.0, n - 1.0).ok()?;
    let half = t.inverse_cdf(1.0 - alpha / (2.0 * comparisons as f64)) * (var / n).sqrt();
    Some([mean - half, mean + half])
}

/// The simultaneous interval at level `1 − alpha` over `comparisons` comparisons of a mean
/// whose ordinary 95% Student-t interval over `n` samples is `ci95`: the same standard error,
/// the Bonferroni quantile (`None` below two samples, without a comparison, or where
/// `ci95` is not finite).
pub fn simultaneous_from_ci95(ci95: [f64; 2], n: usize, comparisons: usize, alpha: f64) -> Option<[f64; 2]> {
    if n < 2 || comparisons == 0 || !(ci95[0].is_finite() && ci95[1].is_finite()) {
        return None;
    }
    let t = StudentsT::new(0.0, 1.0, n as f64 - 1.0).ok()?;
    let (mid, half95) = ((ci95[0] + ci95[1]) / 2.0, (ci95[1] - ci95[0]) / 2.0);
    let half = half95 / t.inverse_cdf(0.975) * t.inverse_cdf(1.0 - alpha / (2.0 * comparisons as f64));
    Some([mid - half, mid + half])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_comparison_is_the_ordinary_interval_and_more_widen_it() {
        let d = [0.1, 0.3, 0.2, 0.4, 0.0];
        let [lo, hi] = simultaneous_interval(&d, 1, 0.05).unwrap();
        // mean 0.2, sd 0.158, t(0.975, 4) = 2.776: ± 0.196.
        assert!((lo - 0.0037).abs() < 1e-3 && (hi - 0.3963).abs() < 1e-3, "{lo} {hi}");
        let [lo6, hi6] = simultaneous_interval(&d, 6, 0.05).unwrap();
        assert!(lo6 < lo && hi6 > hi);
        // t(1 − 0.05/12, 4) = 4.851 (R: qt(1 - 0.05/12, 4)).
        assert!((hi6 - 0.2 - 4.851 * 0.158_113_9 / 5f64.sqrt()).abs() < 2e-3, "{hi6}");
    }

    #[test]
    fn widening_a_95_interval_is_the_simultaneous_interval_of_its_samples() {
        let d = [0.1, 0.3, 0.2, 0.4, 0.0];
        let ci95 = simultaneous_interval(&d, 1, 0.05).unwrap();
        let direct = simultaneous_interval(&d, 12, 0.05).unwrap();
        let widened = simultaneous_from_ci95(ci95, d.len(), 12, 0.05).unwrap();
        assert!((direct[0] - widened[0]).abs() < 1e-12 && (direct[1] - widened[1]).abs() < 1e-12, "{direct:?} {widened:?}");
        assert_eq!(simultaneous_from_ci95(ci95, 1, 12, 0.05), None);
        assert_eq!(simultaneous_from_ci95([f64::NAN, 1.0], 5, 12, 0.05), None);
    }

    #[test]
    fn fewer_than_two_differences_give_no_interval() {
        assert_eq!(simultaneous_interval(&[0.3], 1, 0.05), None);
        assert_eq!(simultaneous_interval(&[], 3, 0.05), None);
        assert_eq!(simultaneous_interval(&[0.1, 0.2], 0, 0.05), None);
    }
}
