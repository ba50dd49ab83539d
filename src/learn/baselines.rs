//! The paper's baselines: open-loop alternating (section 3.4) and uniformly random actions.

use super::id3::Id3Params;
use super::ie_id3::{Choice, SelectRule, TreeLearner, TreeModel};
use super::{Action, ActionSpace, Learner, LearnerError, Outcome, Percept, Role};
use crate::seed::ExpRng;

/// Open loop's rule: a random exploration action, uniform over the whole space.
#[derive(Debug, Clone, Copy, Default)]
pub struct UniformExploration;

impl SelectRule for UniformExploration {
    fn name(&self) -> &'static str {
        "open_loop"
    }

    fn schedule(&self) -> &'static [Role] {
        &[Role::Explore, Role::Test]
    }

    fn select(&mut self, _model: &TreeModel, _percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Choice, LearnerError> {
        Ok(uniform(space, rng))
    }
}

/// A uniform draw over the whole space with its density.
fn uniform(space: &ActionSpace, rng: &mut ExpRng) -> Choice {
    let propensity = space.uniform_density_in(&space.low, &space.high);
    Choice { action: space.sample(rng), propensity }
}

/// Open-loop alternating learning: each interaction is a random exploration action that is
/// added to the training set, a rebuild of the tree, then a test action drawn in the
/// feasible leaf with the highest raw success rate, which is *not* learned from.
pub type OpenLoop = TreeLearner<UniformExploration>;

impl OpenLoop {
    /// A fresh learner; `tree` is the same builder and pruning IE-ID3 uses.
    pub fn new(tree: Id3Params, percept_names: &[String], space: &ActionSpace) -> Self {
        TreeLearner::with_rule(UniformExploration, tree, percept_names, space)
    }
}

/// Uniformly random actions; keeps no model (it predicts 0.5 everywhere, i.e. failure).
#[derive(Debug, Clone, Default)]
pub struct RandomLearner {
    observed: usize,
    propensity: Option<f64>,
}

impl RandomLearner {
    fn draw(&mut self, space: &ActionSpace, rng: &mut ExpRng) -> Action {
        let choice = uniform(space, rng);
        self.propensity = choice.propensity;
        choice.action
    }
}

impl Learner for RandomLearner {
    fn name(&self) -> &str {
        "random"
    }

    fn select(&mut self, _percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        Ok(self.draw(space, rng))
    }

    fn observe(&mut self, _percept: &Percept, _action: &Action, _outcome: Outcome) -> Result<(), LearnerError> {
        self.observed += 1;
        Ok(())
    }

    fn predict(&mut self, _percept: &Percept, _action: &Action) -> Result<f64, LearnerError> {
        Ok(0.5)
    }

    fn exploit(&mut self, _percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        Ok(self.draw(space, rng))
    }

    fn propensity(&self) -> Option<f64> {
        self.propensity
    }

    fn n_observed(&self) -> usize {
        self.observed
    }
}
