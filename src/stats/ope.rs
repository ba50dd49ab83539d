//! Off-policy estimators of a target policy's hit rate from logged trials: inverse propensity
//! scoring (IPS), self-normalised IPS (SNIPS) and doubly robust (DR), with 95% normal
//! intervals and the effective sample size.
//!
//! Each logged trial i gives a reward `r_i` (1 for a successful grasp), an importance weight
//! `w_i` and a reward model's predictions. For discrete actions `w_i = π(a_i | x_i) /
//! μ(a_i | x_i)`, the target's probability of the logged action over the logger's. For
//! continuous actions (graspbench's approach angles) a policy's chance of repeating a logged
//! action exactly is nil, and the weight is kernel-smoothed (Kallus and Zhou, *Policy
//! Evaluation and Optimization with Continuous Treatments*, AISTATS 2018):
//! `w_i = K_h(ã_i − a_i) / μ(a_i | x_i)`, `ã_i` the target's action on `x_i` and `μ` the
//! logged propensity density ([`gaussian_kernel`], [`kernel_bandwidth`]).
//!
//! - IPS: `V = mean(w_i r_i)`; its interval from the terms' standard error.
//! - SNIPS: `V = Σ w_i r_i / Σ w_i`; interval by the delta method,
//!   `se = √(Σ w_i² (r_i − V)²) / Σ w_i`.
//! - DR: `V = mean(q̂(x_i, ã_i) + w_i (r_i − q̂(x_i, a_i)))`, `q̂` a reward model fitted
//!   apart from the evaluated trials; unbiased when either the weights or the model are right.
//! - The effective sample size `(Σ w_i)² / Σ w_i²`: how many on-policy trials the weighted
//!   log is worth.

use super::aggregate::Estimate;
use serde::{Deserialize, Serialize};
use statrs::distribution::{Continuous, ContinuousCDF, Normal};

/// One logged trial, ready for the estimators.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OffPolicySample {
    /// The observed reward (1 success, 0 failure).
    pub reward: f64,
    /// The importance weight (see the module's documentation).
    pub weight: f64,
    /// The reward model's prediction for the logged action.
    pub model_logged: f64,
    /// The reward model's prediction for the target's action.
    pub model_target: f64,
}

/// The three estimates of one target policy's value from one log.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OffPolicyEstimate {
    /// Logged trials used.
    pub n: usize,
    /// Inverse propensity scoring, with its 95% normal interval.
    pub ips: Estimate,
    /// Self-normalised IPS.
    pub snips: Estimate,
    /// Doubly robust.
    pub doubly_robust: Estimate,
    /// The weights' effective sample size, `(Σ w)² / Σ w²`.
    pub effective_sample_size: f64,
}

/// The estimates of the target's value over `samples` (NaN everywhere when there is none).
pub fn off_policy(samples: &[OffPolicySample]) -> OffPolicyEstimate {
    let ips: Vec<f64> = samples.iter().map(|s| s.weight * s.reward).collect();
    let dr: Vec<f64> = samples.iter().map(|s| s.model_target + s.weight * (s.reward - s.model_logged)).collect();
    let weights: Vec<f64> = samples.iter().map(|s| s.weight).collect();
    OffPolicyEstimate {
        n: samples.len(),
        ips: mean_with_interval(&ips),
        snips: self_normalised(samples),
        doubly_robust: mean_with_interval(&dr),
        effective_sample_size: effective_sample_size(&weights),
    }
}

/// `(Σ w)² / Σ w²`: the number of unweighted samples with the same variance of a mean.
pub fn effective_sample_size(weights: &[f64]) -> f64 {
    let sum: f64 = weights.iter().sum();
    let squares: f64 = weights.iter().map(|w| w * w).sum();
    sum * sum / squares
}

/// z of a two-sided 95% normal interval.
fn z95() -> f64 {
    Normal::standard().inverse_cdf(0.975)
}

/// The mean of `terms` with mean ± z·sd/√n.
fn mean_with_interval(terms: &[f64]) -> Estimate {
    let n = terms.len() as f64;
    let mean = terms.iter().sum::<f64>() / n;
    let sd = (terms.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let half = z95() * sd / n.sqrt();
    Estimate { value: mean, ci95: [mean - half, mean + half] }
}

/// SNIPS with its delta-method interval.
fn self_normalised(samples: &[OffPolicySample]) -> Estimate {
    let total: f64 = samples.iter().map(|s| s.weight).sum();
    let value = samples.iter().map(|s| s.weight * s.reward).sum::<f64>() / total;
    let spread = samples.iter().map(|s| (s.weight * (s.reward - value)).powi(2)).sum::<f64>().sqrt() / total;
    let half = z95() * spread;
    Estimate { value, ci95: [value - half, value + half] }
}

/// The product Gaussian kernel at `target − logged` with bandwidths `h`, renormalised to the
/// action box `[low, high]` (its mass outside the box, where no action is ever logged, is put
/// back, so a target acting near a bound is not biased downwards): per attribute
/// `φ((ã − a)/h) / h / (Φ((high − ã)/h) − Φ((low − ã)/h))`.
pub fn gaussian_kernel(target: &[f64], logged: &[f64], h: &[f64], low: &[f64], high: &[f64]) -> f64 {
    let normal = Normal::standard();
    (0..target.len())
        .map(|j| {
            let inside = normal.cdf((high[j] - target[j]) / h[j]) - normal.cdf((low[j] - target[j]) / h[j]);
            normal.pdf((target[j] - logged[j]) / h[j]) / h[j] / inside
        })
        .product()
}

/// The bandwidth rule: per action attribute `h_j = σ_j · n^(−1/(d+4))`, σ_j the standard
/// deviation of the `n` logged actions' attribute j and d their dimension (Scott's rule: the
/// rate of the MSE-optimal bandwidth of a second-order kernel that Kallus and Zhou derive,
/// `h ∝ n^(−1/(d+4))`, with the scale of the logged actions).
pub fn kernel_bandwidth(actions: &[Vec<f64>]) -> Vec<f64> {
    let n = actions.len() as f64;
    let d = actions.first().map_or(0, Vec::len);
    (0..d)
        .map(|j| {
            let column: Vec<f64> = actions.iter().map(|a| a[j]).collect();
            super::power::sample_sd(&column) * n.powf(-1.0 / (d as f64 + 4.0))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(reward: f64, weight: f64, model_logged: f64, model_target: f64) -> OffPolicySample {
        OffPolicySample { reward, weight, model_logged, model_target }
    }

    #[test]
    fn a_hand_computed_log() {
        // Three contexts, two actions, a uniform logger (μ = 1/2). The target takes action 1
        // on every context. Logged: (a=1, r=1), (a=0, r=0), (a=1, r=0). Weights π/μ = 2, 0, 2.
        // A reward model q̂(x, 1) = 0.6 and q̂(x, 0) = 0.2 everywhere.
        let log = [sample(1.0, 2.0, 0.6, 0.6), sample(0.0, 0.0, 0.2, 0.6), sample(0.0, 2.0, 0.6, 0.6)];
        let e = off_policy(&log);
        // IPS = (2·1 + 0 + 2·0) / 3 = 2/3.
        assert!((e.ips.value - 2.0 / 3.0).abs() < 1e-15);
        // SNIPS = 2 / (2 + 0 + 2) = 1/2.
        assert!((e.snips.value - 0.5).abs() < 1e-15);
        // DR = mean(0.6 + 2(1 − 0.6), 0.6 + 0, 0.6 + 2(0 − 0.6)) = mean(1.4, 0.6, −0.6) = 7/15.
        assert!((e.doubly_robust.value - 7.0 / 15.0).abs() < 1e-15);
        // ESS = 4² / 8 = 2.
        assert_eq!(e.effective_sample_size, 2.0);
        // IPS terms 2, 0, 0: sd = √(4/3), se = √(4/9) = 2/3, half-width 1.96 · 2/3.
        let half = z95() * 2.0 / 3.0;
        assert!((e.ips.ci95[1] - (2.0 / 3.0 + half)).abs() < 1e-12);
        // SNIPS delta method: √(2²(1 − ½)² + 0 + 2²(0 − ½)²) / 4 = √2 / 4.
        assert!((e.snips.ci95[0] - (0.5 - z95() * 2f64.sqrt() / 4.0)).abs() < 1e-12);
    }

    #[test]
    fn on_policy_weights_give_the_plain_mean() {
        // The target equals the logger: weights 1, every estimator the sample mean.
        let log: Vec<_> = [1.0, 0.0, 1.0, 1.0].iter().map(|&r| sample(r, 1.0, 0.5, 0.5)).collect();
        let e = off_policy(&log);
        for v in [e.ips.value, e.snips.value, e.doubly_robust.value] {
            assert!((v - 0.75).abs() < 1e-15);
        }
        assert_eq!(e.effective_sample_size, 4.0);
    }

    #[test]
    fn the_kernel_integrates_to_one_inside_the_box() {
        // Riemann sum over [0, 90]² of the renormalised kernel around a target near a corner.
        let (h, low, high) = ([4.0, 6.0], [0.0, 0.0], [90.0, 90.0]);
        let step = 0.25;
        let mut mass = 0.0;
        for i in 0..360 {
            for j in 0..360 {
                let a = [(i as f64 + 0.5) * step, (j as f64 + 0.5) * step];
                mass += gaussian_kernel(&[1.0, 88.0], &a, &h, &low, &high) * step * step;
            }
        }
        assert!((mass - 1.0).abs() < 1e-3, "{mass}");
    }

    #[test]
    fn bandwidth_follows_scotts_rule() {
        // 16 actions in one attribute with sd s: h = s · 16^(−1/5).
        let actions: Vec<Vec<f64>> = (0..16).map(|i| vec![f64::from(i)]).collect();
        let s = super::super::power::sample_sd(&(0..16).map(f64::from).collect::<Vec<_>>());
        assert!((kernel_bandwidth(&actions)[0] - s * 16f64.powf(-0.2)).abs() < 1e-12);
    }
}
