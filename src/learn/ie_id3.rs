//! IE-ID3 (section 2 of the paper): an ID3 tree over the joint perception–action space,
//! rebuilt from all exemplars after every trial, and Interval Estimation over the leaves
//! that the current percept can reach.

use super::id3::{FeasibleLeaf, GrowingTree, Id3Params, Tree};
use super::interval::{wilson_upper, z_two_sided};
use super::{Action, ActionSpace, Dataset, Learner, LearnerError, Outcome, Percept, Role};
use crate::seed::ExpRng;
use rand::Rng;

/// Exemplars plus the tree fitted to all of them; shared by IE-ID3 and open loop.
#[derive(Debug, Clone)]
pub struct TreeModel {
    params: Id3Params,
    n_percept: usize,
    data: Dataset,
    /// The unpruned tree with its nodes' rows, updated along each new exemplar's path.
    grown: GrowingTree,
    tree: Tree,
}

impl TreeModel {
    /// An empty model over `percept_names` followed by the action space's names.
    pub fn new(params: Id3Params, percept_names: &[String], space: &ActionSpace) -> Self {
        let names: Vec<String> = percept_names.iter().chain(&space.names).cloned().collect();
        let data = Dataset::new(names);
        let tree = params.fit(&data);
        TreeModel { params, n_percept: percept_names.len(), data, grown: params.growing(), tree }
    }

    /// Adds (P, A, O) and rebuilds the tree from all exemplars, as in the paper: the tree
    /// is the full rebuild's, node for node, but only the nodes on the new exemplar's path
    /// are searched again ([`Id3Params::refit`]). Non-finite values are refused by the
    /// dataset; protocols validate before calling.
    pub fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) {
        let row: Vec<f64> = percept.0.iter().chain(&action.0).copied().collect();
        if self.data.push(&row, outcome.is_success()).is_ok() {
            self.tree = self.params.refit(&mut self.grown, &self.data);
        }
    }

    /// The current tree.
    pub fn tree(&self) -> &Tree {
        &self.tree
    }

    /// Exemplars so far.
    pub fn len(&self) -> usize {
        self.data.len()
    }

    /// `true` before the first exemplar.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The raw success rate of the leaf containing (P, A); 0.5 with no data.
    pub fn predict(&self, percept: &Percept, action: &Action) -> f64 {
        let row: Vec<f64> = percept.0.iter().chain(&action.0).copied().collect();
        self.tree.predict(&row)
    }

    /// The leaves the current percept can reach, inside the action space.
    pub fn feasible(&self, percept: &Percept, space: &ActionSpace) -> Vec<FeasibleLeaf> {
        debug_assert_eq!(percept.0.len(), self.n_percept);
        self.tree.feasible_leaves(&percept.0, &space.low, &space.high)
    }

    /// Draws an action in the feasible leaf that maximises `score(successes, n)`, ties broken
    /// uniformly at random; the whole space when the tree is empty. Returns the action and
    /// its propensity (the density of that draw).
    pub fn choose_by(&self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng, score: impl Fn(u32, u32) -> f64) -> Choice {
        let leaves = self.feasible(percept, space);
        let scores: Vec<f64> = leaves
            .iter()
            .map(|l| {
                let n = self.tree.nodes()[l.node];
                score(n.positives, n.count())
            })
            .collect();
        choose_leaf(&leaves, &scores, space, rng)
    }

    /// The greedy choice: the feasible leaf with the highest raw success rate `x/n`.
    pub fn greedy(&self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Choice {
        self.choose_by(percept, space, rng, |x, n| f64::from(x) / f64::from(n.max(1)))
    }
}

/// An action and the density with which it was drawn (`None` where it has none).
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// The action.
    pub action: Action,
    /// Its propensity.
    pub propensity: Option<f64>,
}

/// Draws an action uniformly in the leaf with the highest of `scores` (one per leaf), ties
/// broken uniformly at random; uniformly over the whole space when there are no leaves.
pub fn choose_leaf(leaves: &[FeasibleLeaf], scores: &[f64], space: &ActionSpace, rng: &mut ExpRng) -> Choice {
    if leaves.is_empty() {
        return Choice { action: space.sample(rng), propensity: space.uniform_density_in(&space.low, &space.high) };
    }
    let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tied: Vec<&FeasibleLeaf> = leaves.iter().zip(scores).filter(|(_, &s)| s == best).map(|(l, _)| l).collect();
    let pick = if tied.len() == 1 { tied[0] } else { tied[rng.random_range(0..tied.len())] };
    let propensity = space.uniform_density_in(&pick.low, &pick.high).map(|d| d / tied.len() as f64);
    Choice { action: space.sample_in(&pick.low, &pick.high, rng), propensity }
}

/// Parameters of IE-ID3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IeId3Params {
    /// Interval-estimation confidence α (the paper's 0.125); the bound uses `z_{α/2}`.
    pub alpha: f64,
    /// The tree builder and its pruning (the paper's α = 0.025).
    pub tree: Id3Params,
}

impl Default for IeId3Params {
    fn default() -> Self {
        IeId3Params { alpha: 0.125, tree: Id3Params::default() }
    }
}

/// How a tree learner chooses its next action; everything else (learning, prediction, the
/// greedy choice) is the shared [`TreeLearner`]'s.
pub trait SelectRule: Send {
    /// The learner's name.
    fn name(&self) -> &'static str;
    /// The attempts of one interaction.
    fn schedule(&self) -> &'static [Role] {
        &[Role::Learn]
    }
    /// The next action on `percept` given the current `model`, with its propensity.
    fn select(&mut self, model: &TreeModel, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Choice, LearnerError>;
}

/// A learner over an ID3 tree of the joint space, rebuilt after every exemplar: it predicts
/// with the raw rate of the leaf and exploits the leaf with the highest raw rate; its
/// [`SelectRule`] decides how it explores.
#[derive(Debug, Clone)]
pub struct TreeLearner<R> {
    rule: R,
    model: TreeModel,
    propensity: Option<f64>,
}

impl<R: SelectRule> TreeLearner<R> {
    /// A fresh learner choosing by `rule` on a tree built by `tree`.
    pub fn with_rule(rule: R, tree: Id3Params, percept_names: &[String], space: &ActionSpace) -> Self {
        TreeLearner { rule, model: TreeModel::new(tree, percept_names, space), propensity: None }
    }

    /// The current tree and exemplars.
    pub fn model(&self) -> &TreeModel {
        &self.model
    }

    fn take(&mut self, choice: Choice) -> Action {
        self.propensity = choice.propensity;
        choice.action
    }
}

impl<R: SelectRule> Learner for TreeLearner<R> {
    fn name(&self) -> &str {
        self.rule.name()
    }

    fn schedule(&self) -> &[Role] {
        self.rule.schedule()
    }

    fn select(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let choice = self.rule.select(&self.model, percept, space, rng)?;
        Ok(self.take(choice))
    }

    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) -> Result<(), LearnerError> {
        self.model.observe(percept, action, outcome);
        Ok(())
    }

    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        Ok(self.model.predict(percept, action))
    }

    fn exploit(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let choice = self.model.greedy(percept, space, rng);
        Ok(self.take(choice))
    }

    fn propensity(&self) -> Option<f64> {
        self.propensity
    }

    fn n_observed(&self) -> usize {
        self.model.len()
    }
}

/// IE-ID3's rule: the feasible leaf with the highest Wilson upper bound at `z`.
#[derive(Debug, Clone, Copy)]
pub struct IntervalEstimation {
    z: f64,
}

impl SelectRule for IntervalEstimation {
    fn name(&self) -> &'static str {
        "ie_id3"
    }

    fn select(&mut self, model: &TreeModel, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Choice, LearnerError> {
        let z = self.z;
        Ok(model.choose_by(percept, space, rng, |x, n| wilson_upper(x, n, z)))
    }
}

/// The IE-ID3 learner: select the feasible leaf with the highest Wilson upper bound.
pub type IeId3 = TreeLearner<IntervalEstimation>;

impl IeId3 {
    /// A fresh learner for percepts named `percept_names` and actions in `space`.
    pub fn new(params: IeId3Params, percept_names: &[String], space: &ActionSpace) -> Self {
        TreeLearner::with_rule(IntervalEstimation { z: z_two_sided(params.alpha) }, params.tree, percept_names, space)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Purpose, SeedStream};

    fn space() -> ActionSpace {
        ActionSpace::new(&[("a", 0.0, 10.0)])
    }

    #[test]
    fn no_data_samples_the_whole_space() {
        let mut l = IeId3::new(IeId3Params::default(), &["p".into()], &space());
        let mut rng = SeedStream::new(1).stream(0, Purpose::Learner);
        let draws: Vec<f64> = (0..200).map(|_| l.select(&Percept(vec![0.0]), &space(), &mut rng).unwrap().0[0]).collect();
        assert!(draws.iter().all(|&a| (0.0..=10.0).contains(&a)));
        assert!(draws.iter().any(|&a| a < 1.0) && draws.iter().any(|&a| a > 9.0));
    }

    #[test]
    fn prefers_an_unexplored_leaf_where_greedy_exploits() {
        // Conflicting rows make an unsplittable leaf at a = 2 with 4 successes in 10
        // (raw 0.40, Wilson upper at z = 1.534: 0.634); one failure at a = 8 makes the leaf
        // (5, 10] with raw 0 but upper z²/(1 + z²) = 0.702. IE explores (5, 10]; greedy
        // exploits [0, 5].
        let unpruned = Id3Params { prune_confidence: None, ..Id3Params::default() };
        let mut l = IeId3::new(IeId3Params { tree: unpruned, ..IeId3Params::default() }, &["p".into()], &space());
        let p = Percept(vec![0.0]);
        for i in 0..10 {
            l.observe(&p, &Action(vec![2.0]), Outcome::from_success(i < 4)).unwrap();
        }
        l.observe(&p, &Action(vec![8.0]), Outcome::Failure).unwrap();
        assert_eq!(l.model().tree().n_leaves(), 2);
        let mut rng = SeedStream::new(2).stream(0, Purpose::Learner);
        for _ in 0..50 {
            let explored = l.select(&p, &space(), &mut rng).unwrap().0[0];
            assert!(explored > 5.0 && explored <= 10.0, "{explored}");
            let exploited = l.exploit(&p, &space(), &mut rng).unwrap().0[0];
            assert!((0.0..=5.0).contains(&exploited), "{exploited}");
        }
    }

    #[test]
    fn draws_stay_inside_the_chosen_leaf() {
        let mut l = IeId3::new(IeId3Params::default(), &["p".into()], &space());
        let p = Percept(vec![0.0]);
        for i in 0..20 {
            let a = f64::from(i) * 0.5;
            l.observe(&p, &Action(vec![a]), Outcome::from_success(a > 6.0)).unwrap();
        }
        // Tree: a <= 6.25 fails (13 rows), a > 6.25 succeeds (7 rows): greedy and IE both
        // pick the success leaf.
        let mut rng = SeedStream::new(3).stream(0, Purpose::Learner);
        for _ in 0..50 {
            assert!(l.select(&p, &space(), &mut rng).unwrap().0[0] > 6.25);
            // One leaf (6.25, 10]: the draw's density is 1/3.75 per unit of a.
            assert!((l.propensity().unwrap() - 1.0 / 3.75).abs() < 1e-12);
            assert!(l.exploit(&p, &space(), &mut rng).unwrap().0[0] > 6.25);
        }
        assert_eq!(l.predict(&p, &Action(vec![8.0])), Ok(1.0));
        assert_eq!(l.predict(&p, &Action(vec![1.0])), Ok(0.0));
    }
}
