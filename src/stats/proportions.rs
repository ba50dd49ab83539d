//! Intervals of proportions: the Wilson score interval of one, and Newcombe's hybrid score
//! interval of the difference of two independent ones (Newcombe 1998, method 10), which
//! keeps its coverage near 95% where the Wald interval does not (small counts, rates near 0
//! or 1).

/// The normal quantile of a two-sided 95% interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The 95% Wilson score interval of `ok` successes in `n` trials (`None` without trials).
pub fn wilson95(ok: usize, n: usize) -> Option<[f64; 2]> {
    if n == 0 || ok > n {
        return None;
    }
    let (p, n, z2) = (ok as f64 / n as f64, n as f64, Z95 * Z95);
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some([centre - half, centre + half])
}

/// Newcombe's 95% interval of `ok_a / n_a − ok_b / n_b`, two independent proportions
/// (`None` where either has no trials).
pub fn difference95(ok_a: usize, n_a: usize, ok_b: usize, n_b: usize) -> Option<[f64; 2]> {
    let ([la, ua], [lb, ub]) = (wilson95(ok_a, n_a)?, wilson95(ok_b, n_b)?);
    let (pa, pb) = (ok_a as f64 / n_a as f64, ok_b as f64 / n_b as f64);
    let d = pa - pb;
    let lower = d - ((pa - la).powi(2) + (ub - pb).powi(2)).sqrt();
    let upper = d + ((ua - pa).powi(2) + (pb - lb).powi(2)).sqrt();
    Some([lower, upper])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newcombes_worked_examples() {
        // Newcombe (1998), table II: 56/70 − 48/80 → [0.0524, 0.3339]; 9/10 − 3/10 → [0.1705, 0.8090].
        let [lo, hi] = difference95(56, 70, 48, 80).unwrap();
        assert!((lo - 0.0524).abs() < 5e-4 && (hi - 0.3339).abs() < 5e-4, "{lo} {hi}");
        let [lo, hi] = difference95(9, 10, 3, 10).unwrap();
        assert!((lo - 0.1705).abs() < 5e-4 && (hi - 0.8090).abs() < 5e-4, "{lo} {hi}");
    }

    #[test]
    fn wilson_of_a_proportion_and_none_without_trials() {
        // Newcombe (1998) table I (single proportions, method 3): 81/263 → [0.2553, 0.3662].
        let [lo, hi] = wilson95(81, 263).unwrap();
        assert!((lo - 0.2553).abs() < 5e-4 && (hi - 0.3662).abs() < 5e-4, "{lo} {hi}");
        assert_eq!(wilson95(0, 0), None);
        assert_eq!(difference95(1, 2, 0, 0), None);
    }
}
