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
    fn fewer_than_two_differences_give_no_interval() {
        assert_eq!(simultaneous_interval(&[0.3], 1, 0.05), None);
        assert_eq!(simultaneous_interval(&[], 3, 0.05), None);
        assert_eq!(simultaneous_interval(&[0.1, 0.2], 0, 0.05), None);
    }
}
