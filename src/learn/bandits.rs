//! Bandit baselines beside the paper's: Thompson sampling over the same tree's feasible
//! leaves, and UCB1 over a fixed grid of action cells per percept cell. Both draw only from
//! the learner's stream.

use super::id3::Id3Params;
use super::ie_id3::{choose_leaf, Choice, SelectRule, TreeLearner, TreeModel};
use super::{Action, ActionSpace, Learner, LearnerError, Outcome, Percept};
use crate::seed::ExpRng;
use rand::Rng;
use rand_distr::{Beta, Distribution};
use std::collections::HashMap;

/// Thompson sampling's rule: each feasible leaf draws a success probability from its Beta
/// posterior `Beta(a + x, b + n − x)`; the action is drawn uniformly in the leaf with the
/// highest draw. The chance that a leaf's draw is the highest has no closed form, so the
/// propensity is unknown.
#[derive(Debug, Clone, Copy)]
pub struct ThompsonRule {
    prior: (f64, f64),
}

impl SelectRule for ThompsonRule {
    fn name(&self) -> &'static str {
        "thompson_tree"
    }

    fn select(&mut self, model: &TreeModel, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Choice, LearnerError> {
        let leaves = model.feasible(percept, space);
        let (a, b) = self.prior;
        let mut scores = Vec::with_capacity(leaves.len());
        for leaf in &leaves {
            let n = model.tree().nodes()[leaf.node];
            let posterior = Beta::new(a + f64::from(n.positives), b + f64::from(n.negatives))
                .map_err(|e| LearnerError::call("select", format!("Beta posterior: {e}")))?;
            scores.push(posterior.sample(rng));
        }
        let choice = choose_leaf(&leaves, &scores, space, rng);
        Ok(Choice { propensity: None, ..choice })
    }
}

/// Thompson sampling on the IE-ID3 tree; predictions and the greedy choice are the tree's,
/// as for IE-ID3.
pub type ThompsonTree = TreeLearner<ThompsonRule>;

impl ThompsonTree {
    /// A fresh learner with Beta prior `(a, b)` (both positive) on every leaf.
    pub fn new(tree: Id3Params, prior: (f64, f64), percept_names: &[String], space: &ActionSpace) -> Self {
        TreeLearner::with_rule(ThompsonRule { prior }, tree, percept_names, space)
    }
}

/// Settings of [`UcbGrid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UcbGridParams {
    /// Action cells per action attribute (the grid has `bins^dim` cells).
    pub bins: usize,
    /// Width of a percept cell in every perceptual attribute, in its units.
    pub percept_cell: f64,
    /// The exploration constant `c` of `mean + c·sqrt(ln t / n)`.
    pub c: f64,
}

/// Successes and tries of one action cell.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Arm {
    successes: u32,
    tries: u32,
}

impl Arm {
    /// The Laplace estimate `(x + 1)/(n + 2)` (0.5 untried).
    fn mean(self) -> f64 {
        (f64::from(self.successes) + 1.0) / (f64::from(self.tries) + 2.0)
    }
}

/// UCB1 (Auer, Cesa-Bianchi and Fischer 2002) per percept cell over a fixed grid of action
/// cells: untried cells first, then the highest `mean + c·sqrt(ln t / n)`; ties uniformly at
/// random; the action uniform inside the chosen cell. No generalisation between cells.
#[derive(Debug, Clone)]
pub struct UcbGrid {
    params: UcbGridParams,
    space: ActionSpace,
    cells: HashMap<Vec<i64>, Vec<Arm>>,
    observed: usize,
    propensity: Option<f64>,
}

impl UcbGrid {
    /// A fresh learner over `space`.
    pub fn new(params: UcbGridParams, space: &ActionSpace) -> Self {
        UcbGrid { params, space: space.clone(), cells: HashMap::new(), observed: 0, propensity: None }
    }

    fn n_arms(&self) -> usize {
        self.params.bins.pow(self.space.dim() as u32)
    }

    fn percept_cell(&self, percept: &Percept) -> Vec<i64> {
        percept.0.iter().map(|v| (v / self.params.percept_cell).floor() as i64).collect()
    }

    /// The grid cell holding `action`.
    fn arm_of(&self, action: &Action) -> usize {
        let bins = self.params.bins;
        action.0.iter().enumerate().fold(0, |index, (i, &a)| {
            let (lo, hi) = (self.space.low[i], self.space.high[i]);
            let k = if hi > lo { (((a - lo) / (hi - lo)) * bins as f64).floor() as usize } else { 0 };
            index * bins + k.min(bins - 1)
        })
    }

    /// The box of grid cell `arm`.
    fn arm_box(&self, arm: usize) -> (Vec<f64>, Vec<f64>) {
        let bins = self.params.bins;
        let dim = self.space.dim();
        let mut k = vec![0usize; dim];
        let mut rest = arm;
        for i in (0..dim).rev() {
            k[i] = rest % bins;
            rest /= bins;
        }
        let edge = |i: usize, j: usize| self.space.low[i] + (self.space.high[i] - self.space.low[i]) * j as f64 / bins as f64;
        ((0..dim).map(|i| edge(i, k[i])).collect(), (0..dim).map(|i| edge(i, k[i] + 1)).collect())
    }

    /// Draws uniformly in one of the arms scoring highest.
    fn choose(&mut self, scores: &[f64], rng: &mut ExpRng) -> Action {
        let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let tied: Vec<usize> = (0..scores.len()).filter(|&i| scores[i] == best).collect();
        let arm = if tied.len() == 1 { tied[0] } else { tied[rng.random_range(0..tied.len())] };
        let (low, high) = self.arm_box(arm);
        self.propensity = self.space.uniform_density_in(&low, &high).map(|d| d / tied.len() as f64);
        self.space.sample_in(&low, &high, rng)
    }

    fn arms(&self, percept: &Percept) -> Vec<Arm> {
        self.cells.get(&self.percept_cell(percept)).cloned().unwrap_or_else(|| vec![Arm::default(); self.n_arms()])
    }
}

impl Learner for UcbGrid {
    fn name(&self) -> &str {
        "ucb_grid"
    }

    fn select(&mut self, percept: &Percept, _space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let arms = self.arms(percept);
        let t: u32 = arms.iter().map(|a| a.tries).sum();
        let c = self.params.c;
        let scores: Vec<f64> = arms
            .iter()
            .map(|a| {
                if a.tries == 0 {
                    f64::INFINITY
                } else {
                    f64::from(a.successes) / f64::from(a.tries) + c * (f64::from(t).ln() / f64::from(a.tries)).sqrt()
                }
            })
            .collect();
        Ok(self.choose(&scores, rng))
    }

    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) -> Result<(), LearnerError> {
        let arm = self.arm_of(action);
        let n_arms = self.n_arms();
        let cell = self.cells.entry(self.percept_cell(percept)).or_insert_with(|| vec![Arm::default(); n_arms]);
        cell[arm].tries += 1;
        cell[arm].successes += u32::from(outcome.is_success());
        self.observed += 1;
        Ok(())
    }

    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        Ok(self.arms(percept)[self.arm_of(action)].mean())
    }

    fn exploit(&mut self, percept: &Percept, _space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let scores: Vec<f64> = self.arms(percept).iter().map(|a| a.mean()).collect();
        Ok(self.choose(&scores, rng))
    }

    fn propensity(&self) -> Option<f64> {
        self.propensity
    }

    fn n_observed(&self) -> usize {
        self.observed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Purpose, SeedStream};

    fn space() -> ActionSpace {
        ActionSpace::new(&[("theta_deg", 0.0, 90.0), ("phi_deg", 0.0, 90.0)])
    }

    #[test]
    fn ucb_tries_every_cell_then_exploits_the_good_one() {
        let params = UcbGridParams { bins: 3, percept_cell: 10.0, c: 0.5 };
        let mut l = UcbGrid::new(params, &space());
        let mut rng = SeedStream::new(1).stream(0, Purpose::Learner);
        let p = Percept(vec![42.0]);
        let mut seen = std::collections::BTreeSet::new();
        for _ in 0..9 {
            let a = l.select(&p, &space(), &mut rng).unwrap();
            assert!((l.propensity().unwrap() * 900.0 - 1.0 / (9 - seen.len()) as f64).abs() < 1e-9);
            seen.insert(l.arm_of(&a));
            // Only the cell θ < 30, φ < 30 succeeds.
            l.observe(&p, &a, Outcome::from_success(l.arm_of(&a) == 0)).unwrap();
        }
        assert_eq!(seen.len(), 9);
        for _ in 0..20 {
            let a = l.select(&p, &space(), &mut rng).unwrap();
            l.observe(&p, &a, Outcome::from_success(l.arm_of(&a) == 0)).unwrap();
        }
        let greedy = l.exploit(&p, &space(), &mut rng).unwrap();
        assert!(greedy.0[0] < 30.0 && greedy.0[1] < 30.0, "{greedy:?}");
        assert!(l.predict(&p, &greedy).unwrap() > 0.5);
        // Another percept cell knows nothing.
        assert_eq!(l.predict(&Percept(vec![55.0]), &greedy).unwrap(), 0.5);
    }

    #[test]
    fn thompson_prefers_the_leaf_that_succeeds() {
        let unpruned = Id3Params { prune_confidence: None, ..Id3Params::default() };
        let mut l = ThompsonTree::new(unpruned, (1.0, 1.0), &["p".into()], &space());
        let p = Percept(vec![0.0]);
        for i in 0..40 {
            let theta = f64::from(i % 20) * 4.5;
            l.observe(&p, &Action(vec![theta, 10.0]), Outcome::from_success(theta > 45.0)).unwrap();
        }
        let mut rng = SeedStream::new(2).stream(0, Purpose::Learner);
        let high = (0..100).filter(|_| l.select(&p, &space(), &mut rng).unwrap().0[0] > 45.0).count();
        assert!(high > 90, "{high}");
    }
}
