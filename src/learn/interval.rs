//! Interval estimation (Kaelbling 1990): confidence bounds on a leaf's success probability.
//!
//! The paper's equation (2) is meant to be the Wilson score interval but is misprinted: its
//! denominator reads `1 + z²/(2n)` where Wilson has `1 + z²/n`, and its square root holds
//! `x/n²·(1 − x/n)` where Wilson has `(x/n)(1 − x/n)·n/n² = p̂(1 − p̂)/n` after the `z/√n`
//! factor is taken inside (the printed form is off by a factor of n). We implement the true
//! Wilson (1927) interval:
//!
//! ```text
//! P± = ( p̂ + z²/(2n) ± z·sqrt( p̂(1 − p̂)/n + z²/(4n²) ) ) / ( 1 + z²/n ),   p̂ = x/n
//! ```
//! with `z = z_{α/2}`, the standard normal deviate exceeded with probability α/2.

use statrs::distribution::{ContinuousCDF, Normal};

/// `z_{α/2}`: the deviate a standard normal variable exceeds with probability `α/2`.
///
/// ```
/// let z = graspbench::learn::z_two_sided(0.05);
/// assert!((z - 1.959964).abs() < 1e-6);
/// ```
pub fn z_two_sided(alpha: f64) -> f64 {
    let normal = Normal::standard();
    normal.inverse_cdf(1.0 - alpha / 2.0)
}

/// The Wilson score interval `(P−, P+)` for `successes` out of `n` at deviate `z`.
/// With no data (`n = 0`) the interval is the whole `[0, 1]`.
pub fn wilson_interval(successes: u32, n: u32, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let n = f64::from(n);
    let p = f64::from(successes) / n;
    let z2 = z * z;
    let centre = p + z2 / (2.0 * n);
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let denom = 1.0 + z2 / n;
    (((centre - half) / denom).max(0.0), ((centre + half) / denom).min(1.0))
}

/// The Wilson upper bound `P+` for `successes` out of `n` at deviate `z`.
///
/// ```
/// use graspbench::learn::wilson_upper;
/// // No data: anything is possible.
/// assert_eq!(wilson_upper(0, 0, 1.5), 1.0);
/// // x = n: the bound is 1.
/// assert!((wilson_upper(4, 4, 1.5) - 1.0).abs() < 1e-12);
/// ```
pub fn wilson_upper(successes: u32, n: u32, z: f64) -> f64 {
    wilson_interval(successes, n, z).1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_for_the_papers_alpha() {
        // α = 0.125 → z_{0.0625} = Φ⁻¹(0.9375) = 1.5341 (normal tables).
        assert!((z_two_sided(0.125) - 1.534_120_5).abs() < 1e-6);
    }

    #[test]
    fn wilson_hand_computed() {
        // x = 3, n = 10, z = 1.96: p̂ = 0.3, z² = 3.8416,
        // centre = 0.3 + 0.19208 = 0.49208, half = 1.96·sqrt(0.021 + 0.009604) = 0.342883,
        // denom = 1.38416 → (0.107788, 0.603227) — the textbook Wilson interval for 3/10.
        let (lo, hi) = wilson_interval(3, 10, 1.96);
        assert!((lo - 0.107_789).abs() < 1e-5, "{lo}");
        assert!((hi - 0.603_227).abs() < 1e-5, "{hi}");
    }

    #[test]
    fn wilson_edge_cases() {
        let z = 1.534_12;
        // x = 0: upper = z²/(n + z²) (the square root reduces to z/(2n)).
        let n = 5.0;
        assert!((wilson_upper(0, 5, z) - z * z / (n + z * z)).abs() < 1e-12);
        // x = n: upper is exactly 1, lower = n/(n + z²).
        let (lo, hi) = wilson_interval(5, 5, z);
        assert!((hi - 1.0).abs() < 1e-12);
        assert!((lo - n / (n + z * z)).abs() < 1e-12);
        // Upper bound shrinks toward p̂ with more data at the same rate.
        assert!(wilson_upper(10, 20, z) < wilson_upper(1, 2, z));
        assert!(wilson_upper(500, 1000, z) > 0.5);
    }
}
