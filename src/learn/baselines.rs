//! The paper's baselines: open-loop alternating (section 3.4) and uniformly random actions.

use super::id3::Id3Params;
use super::ie_id3::TreeModel;
use super::{Action, ActionSpace, Learner, Outcome, Percept, Role};
use crate::seed::ExpRng;

/// Open-loop alternating learning: each interaction is a random exploration action that is
/// added to the training set, a rebuild of the tree, then a test action drawn in the
/// feasible leaf with the highest raw success rate, which is *not* learned from.
#[derive(Debug, Clone)]
pub struct OpenLoop {
    model: TreeModel,
}

impl OpenLoop {
    /// A fresh learner; `tree` is the same builder and pruning IE-ID3 uses.
    pub fn new(tree: Id3Params, percept_names: &[String], space: &ActionSpace) -> Self {
        OpenLoop { model: TreeModel::new(tree, percept_names, space) }
    }
}

impl Learner for OpenLoop {
    fn name(&self) -> &'static str {
        "open_loop"
    }

    fn schedule(&self) -> &'static [Role] {
        &[Role::Explore, Role::Test]
    }

    /// The exploration action: uniform over the whole space.
    fn select(&mut self, _percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Action {
        space.sample(rng)
    }

    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) {
        self.model.observe(percept, action, outcome);
    }

    fn predict(&self, percept: &Percept, action: &Action) -> f64 {
        self.model.predict(percept, action)
    }

    fn exploit(&self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Action {
        self.model.greedy(percept, space, rng)
    }

    fn n_observed(&self) -> usize {
        self.model.len()
    }
}

/// Uniformly random actions; keeps no model (it predicts 0.5 everywhere, i.e. failure).
#[derive(Debug, Clone, Default)]
pub struct RandomLearner {
    observed: usize,
}

impl Learner for RandomLearner {
    fn name(&self) -> &'static str {
        "random"
    }

    fn select(&mut self, _percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Action {
        space.sample(rng)
    }

    fn observe(&mut self, _percept: &Percept, _action: &Action, _outcome: Outcome) {
        self.observed += 1;
    }

    fn predict(&self, _percept: &Percept, _action: &Action) -> f64 {
        0.5
    }

    fn exploit(&self, _percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Action {
        space.sample(rng)
    }

    fn n_observed(&self) -> usize {
        self.observed
    }
}
