//! How many epochs a comparison needs, and what difference a given number of epochs can see.
//!
//! Both concern the two-sided paired t-test of a mean per-epoch difference (learners of one
//! run meet the same objects epoch by epoch, so their differences pair) with standard
//! deviation `sd` of the per-epoch differences. With `n` epochs, level α and power 1 − β,
//! the smallest difference detected is `(t(1 − α/2, n − 1) + t(1 − β, n − 1)) · sd / √n`
//! (the usual approximation to the non-central t, which neglects the far tail; it is exact
//! to a few per cent above ten epochs), quantiles from statrs' Student t.

use crate::error::{Error, Result};
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

/// The sample standard deviation (n − 1 in the denominator); NaN below two values.
pub fn sample_sd(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// The minimum difference of means that `epochs` paired epochs detect at two-sided `level`
/// (e.g. 0.05) with probability `power` (e.g. 0.8), given the per-epoch differences' `sd`.
/// NaN below two epochs.
pub fn minimum_detectable_difference(sd: f64, epochs: usize, level: f64, power: f64) -> f64 {
    if epochs < 2 {
        return f64::NAN;
    }
    let Ok(t) = StudentsT::new(0.0, 1.0, (epochs - 1) as f64) else { return f64::NAN };
    (t.inverse_cdf(1.0 - level / 2.0) + t.inverse_cdf(power)) * sd / (epochs as f64).sqrt()
}

/// The fewest paired epochs (at least 2) whose [`minimum_detectable_difference`] is at most
/// `delta`. Errors name the flag: `delta` and `sd` must be positive and finite, `level` and
/// `power` inside (0, 1).
pub fn epochs_needed(sd: f64, delta: f64, level: f64, power: f64) -> Result<usize> {
    check("delta", delta, delta.is_finite() && delta > 0.0, "a positive difference of hit rates")?;
    check("sd", sd, sd.is_finite() && sd > 0.0, "a positive, finite standard deviation (a run with two or more epochs that differ)")?;
    check("level", level, level > 0.0 && level < 1.0, "a significance level in (0, 1), e.g. 0.05")?;
    check("power", power, power > 0.0 && power < 1.0, "a power in (0, 1), e.g. 0.8")?;
    // Start from the normal approximation (a lower bound), then walk up to the t answer.
    let z = Normal::standard();
    let normal = ((z.inverse_cdf(1.0 - level / 2.0) + z.inverse_cdf(power)) * sd / delta).powi(2);
    let mut n = (normal.floor() as usize).max(2);
    while minimum_detectable_difference(sd, n, level, power) > delta {
        n += 1;
    }
    Ok(n)
}

fn check(name: &str, value: f64, ok: bool, expected: &str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidParam { name: name.into(), value: value.to_string(), expected: expected.into() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textbook_sample_sizes() {
        // A one-sd effect at α = 0.05 and 80% power: the normal approximation gives
        // (1.960 + 0.842)² = 7.85, the paired t-test 10 (G*Power and R's power.t.test,
        // type = "paired", say 9.94 → 10; the one-tail approximation used here agrees).
        assert_eq!(epochs_needed(1.0, 1.0, 0.05, 0.8).unwrap(), 10);
        // Half an sd: power.t.test says 33.4 → 34.
        assert_eq!(epochs_needed(1.0, 0.5, 0.05, 0.8).unwrap(), 34);
        // The sample size scales with (sd / delta)²: a fifth of an sd needs about 25 × 7.85.
        let n = epochs_needed(0.1, 0.02, 0.05, 0.8).unwrap();
        assert!((197..=201).contains(&n), "{n}");
    }

    #[test]
    fn the_detectable_difference_at_the_needed_epochs_is_the_asked_one() {
        let n = epochs_needed(0.05, 0.01, 0.05, 0.9).unwrap();
        assert!(minimum_detectable_difference(0.05, n, 0.05, 0.9) <= 0.01);
        assert!(minimum_detectable_difference(0.05, n - 1, 0.05, 0.9) > 0.01);
        assert!(minimum_detectable_difference(0.05, 1, 0.05, 0.9).is_nan());
    }

    #[test]
    fn bad_flags_are_named() {
        let e = epochs_needed(1.0, 0.0, 0.05, 0.8).unwrap_err().to_string();
        assert!(e.contains("delta"), "{e}");
        let e = epochs_needed(1.0, 0.1, 0.05, 1.2).unwrap_err().to_string();
        assert!(e.contains("power"), "{e}");
        let e = epochs_needed(0.0, 0.1, 0.05, 0.8).unwrap_err().to_string();
        assert!(e.contains("sd"), "{e}");
    }

    #[test]
    fn sample_sd_uses_n_minus_one() {
        assert_eq!(sample_sd(&[1.0, 3.0]), 2f64.sqrt());
        assert!(sample_sd(&[1.0]).is_nan());
    }
}
