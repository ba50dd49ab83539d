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
///
/// **Exact endpoints.** At `x = n` the upper bound is 1 and at `x = 0` the lower bound is 0
/// exactly (the square root reduces to `z²/(2n)` and cancels the centre's offset), but the
/// floating-point formula misses by one ulp for about a quarter of the counts (`1 − 2⁻⁵³`
/// at n = 3, 6, 7, ... for the paper's z). Interval estimation breaks ties between leaves by
/// comparing bounds with `==`, so these two cases are returned exactly: every pure-success
/// leaf has upper bound exactly `1.0`, every pure-failure leaf lower bound exactly `0.0`,
/// whatever its count. Every other bound is the formula's value, clamped to `[0, 1]`.
pub fn wilson_interval(successes: u32, n: u32, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let pure_success = successes >= n;
    let (x, n) = (f64::from(successes), f64::from(n));
    let p = x / n;
    let z2 = z * z;
    let centre = p + z2 / (2.0 * n);
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let denom = 1.0 + z2 / n;
    let lower = if successes == 0 { 0.0 } else { ((centre - half) / denom).max(0.0) };
    let upper = if pure_success { 1.0 } else { ((centre + half) / denom).min(1.0) };
    (lower, upper)
}

/// The Wilson upper bound `P+` for `successes` out of `n` at deviate `z`.
///
/// ```
/// use graspbench::learn::wilson_upper;
/// // No data: anything is possible.
/// assert_eq!(wilson_upper(0, 0, 1.5), 1.0);
/// // x = n: the bound is exactly 1, whatever n.
/// assert_eq!(wilson_upper(4, 4, 1.5), 1.0);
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
    }

    #[test]
    fn wilson_at_half_matches_the_closed_form() {
        // p̂ = ½: the square root is sqrt(1/(4n) + z²/(4n²)) = sqrt(n + z²)/(2n), so
        // P± = (n/2 + z²/2 ± z·sqrt(n + z²)/2) / (n + z²).
        let z = 1.534_12;
        for n in [2u32, 10, 1000] {
            let nf = f64::from(n);
            let exact = |sign: f64| (nf / 2.0 + z * z / 2.0 + sign * z * (nf + z * z).sqrt() / 2.0) / (nf + z * z);
            let (lo, hi) = wilson_interval(n / 2, n, z);
            assert!((lo - exact(-1.0)).abs() < 1e-12 && (hi - exact(1.0)).abs() < 1e-12, "n = {n}: ({lo}, {hi})");
        }
    }

    #[test]
    fn pure_leaves_have_exact_bounds_at_every_count() {
        // Mathematically P+ = 1 at x = n and P− = 0 at x = 0 for every n; the plain formula
        // gives 1 − 2⁻⁵³ for 249 of these 1000 counts at the paper's z, which made pure
        // leaves lose interval-estimation ties to rounding.
        let z = z_two_sided(0.125);
        let off: Vec<u32> = (1..=1000u32).filter(|&n| wilson_upper(n, n, z) != 1.0).collect();
        assert!(off.is_empty(), "P+ ≠ 1.0 at x = n for n = {off:?}");
        let off: Vec<u32> = (1..=1000u32).filter(|&n| wilson_interval(0, n, z).0 != 0.0).collect();
        assert!(off.is_empty(), "P− ≠ 0.0 at x = 0 for n = {off:?}");
    }
}
