//! A kernel-smoothed Beta learner in the style of Montesano and Lopes (2012), the
//! radial-basis mapping with confidence intervals that the paper's section 4.3 proposes:
//! every exemplar adds its outcome, weighted by a Gaussian kernel of its distance in the
//! joint perception–action space, to a Beta posterior at the query point. The learner picks
//! the candidate action with the highest upper confidence bound.

use super::interval::z_two_sided;
use super::{Action, ActionSpace, Learner, LearnerError, Outcome, Percept};
use crate::seed::ExpRng;

/// Settings of [`KernelBeta`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelBetaParams {
    /// Kernel width over each action attribute, as a fraction of its range.
    pub bandwidth: f64,
    /// Kernel width over each perceptual attribute, in its units.
    pub percept_bandwidth: f64,
    /// Confidence of the upper bound: `mean + z_{α/2}·sd` of the Beta posterior.
    pub alpha: f64,
    /// Uniform candidate actions scored per choice.
    pub candidates: usize,
}

/// The kernel Beta learner: posterior `Beta(1 + Σ k·y, 1 + Σ k·(1 − y))` at a point.
#[derive(Debug, Clone)]
pub struct KernelBeta {
    params: KernelBetaParams,
    z: f64,
    /// Per joint attribute, the inverse of its kernel width.
    inv_width: Vec<f64>,
    /// Exemplars as scaled joint vectors with their outcome.
    data: Vec<(Vec<f64>, bool)>,
}

impl KernelBeta {
    /// A fresh learner for percepts named `percept_names` and actions in `space`.
    pub fn new(params: KernelBetaParams, percept_names: &[String], space: &ActionSpace) -> Self {
        let percept = percept_names.iter().map(|_| 1.0 / params.percept_bandwidth);
        let action = (0..space.dim()).map(|i| {
            let range = space.high[i] - space.low[i];
            if range > 0.0 {
                1.0 / (params.bandwidth * range)
            } else {
                0.0
            }
        });
        KernelBeta { params, z: z_two_sided(params.alpha), inv_width: percept.chain(action).collect(), data: Vec::new() }
    }

    fn scaled(&self, percept: &Percept, action: &Action) -> Vec<f64> {
        percept.0.iter().chain(&action.0).zip(&self.inv_width).map(|(v, s)| v * s).collect()
    }

    /// The posterior's (α, β) at (P, A).
    fn posterior(&self, percept: &Percept, action: &Action) -> (f64, f64) {
        let x = self.scaled(percept, action);
        self.data.iter().fold((1.0, 1.0), |(a, b), (row, success)| {
            let d2: f64 = row.iter().zip(&x).map(|(r, q)| (r - q).powi(2)).sum();
            let k = (-0.5 * d2).exp();
            if *success {
                (a + k, b)
            } else {
                (a, b + k)
            }
        })
    }

    /// The candidate action with the highest `score(α, β)`; the first on ties.
    fn best_candidate(&self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng, score: impl Fn(f64, f64) -> f64) -> Action {
        let mut best: Option<(f64, Action)> = None;
        for _ in 0..self.params.candidates.max(1) {
            let action = space.sample(rng);
            let (a, b) = self.posterior(percept, &action);
            let s = score(a, b);
            if best.as_ref().is_none_or(|(top, _)| s > *top) {
                best = Some((s, action));
            }
        }
        best.map_or_else(|| space.sample(rng), |(_, a)| a)
    }
}

impl Learner for KernelBeta {
    fn name(&self) -> &str {
        "kernel_beta"
    }

    fn select(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let z = self.z;
        Ok(self.best_candidate(percept, space, rng, |a, b| {
            let n = a + b;
            a / n + z * (a * b / (n * n * (n + 1.0))).sqrt()
        }))
    }

    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) -> Result<(), LearnerError> {
        let row = self.scaled(percept, action);
        self.data.push((row, outcome.is_success()));
        Ok(())
    }

    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        let (a, b) = self.posterior(percept, action);
        Ok(a / (a + b))
    }

    fn exploit(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        Ok(self.best_candidate(percept, space, rng, |a, b| a / (a + b)))
    }

    fn n_observed(&self) -> usize {
        self.data.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Purpose, SeedStream};

    #[test]
    fn the_posterior_follows_nearby_outcomes() {
        let space = ActionSpace::new(&[("a", 0.0, 10.0)]);
        let params = KernelBetaParams { bandwidth: 0.1, percept_bandwidth: 10.0, alpha: 0.125, candidates: 32 };
        let mut l = KernelBeta::new(params, &["p".into()], &space);
        let p = Percept(vec![0.0]);
        assert_eq!(l.predict(&p, &Action(vec![5.0])), Ok(0.5));
        for i in 0..20 {
            let a = f64::from(i) * 0.5;
            l.observe(&p, &Action(vec![a]), Outcome::from_success(a > 6.0)).unwrap();
        }
        assert!(l.predict(&p, &Action(vec![9.0])).unwrap() > 0.8);
        assert!(l.predict(&p, &Action(vec![1.0])).unwrap() < 0.2);
        let mut rng = SeedStream::new(3).stream(0, Purpose::Learner);
        for _ in 0..20 {
            assert!(l.exploit(&p, &space, &mut rng).unwrap().0[0] > 6.0);
        }
    }
}
