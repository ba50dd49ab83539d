//! The clairvoyant ceiling: a learner that knows the task's [`SuccessRule`] and picks an
//! action the rule says succeeds. A leaderboard normalises scores between random and it.
//!
//! Two searches, by the rule's cost. A cheap rule (the kinematic model) is tried on up to
//! `candidates` uniform actions. A costly one (the physics trial, told per object and
//! placement through [`Learner::foresee`]) states an [`evaluation budget`](SuccessRule::evaluation_budget):
//! the search walks the centres of a coarse grid of the action space, then of a grid twice
//! as fine, within it. Either search ends at the first certain success.

use super::context::SuccessRule;
use super::{Action, ActionSpace, Learner, LearnerError, Outcome, Percept};
use crate::seed::ExpRng;
use std::sync::Arc;

/// Searches the action space against a rule of success: the task's, or the one the protocol
/// reveals for each object as it lies.
pub struct Clairvoyant {
    rule: Option<Arc<dyn SuccessRule>>,
    candidates: usize,
    foresight: bool,
    observed: usize,
    /// The last action chosen and its success probability, so that the protocol's
    /// `predict` of it costs no second evaluation.
    last: Option<(Action, f64)>,
}

impl Clairvoyant {
    /// A learner that consults `rule`, trying at most `candidates` actions per choice.
    pub fn new(rule: Arc<dyn SuccessRule>, candidates: usize) -> Self {
        Clairvoyant { rule: Some(rule), candidates: candidates.max(1), foresight: false, observed: 0, last: None }
    }

    /// A learner told each object's rule by the protocol before each choice (the physics
    /// ceiling); `rule`, where the task has one, serves until the first is told.
    pub fn foreseeing(rule: Option<Arc<dyn SuccessRule>>, candidates: usize) -> Self {
        Clairvoyant { rule, candidates: candidates.max(1), foresight: true, observed: 0, last: None }
    }

    fn rule(&self, op: &str) -> Result<&Arc<dyn SuccessRule>, LearnerError> {
        self.rule.as_ref().ok_or_else(|| LearnerError::call(op, "the oracle told no rule of success before the choice"))
    }

    fn choose(&mut self, op: &str, space: &ActionSpace, percept: &Percept, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let rule = Arc::clone(self.rule(op)?);
        let best = match rule.evaluation_budget() {
            Some(budget) => grid_search(rule.as_ref(), percept, space, budget),
            None => self.random_search(rule.as_ref(), percept, space, rng),
        };
        self.last = Some(best.clone());
        Ok(best.0)
    }

    /// Tries up to `candidates` uniform actions and takes the first with the highest success
    /// probability.
    fn random_search(&self, rule: &dyn SuccessRule, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> (Action, f64) {
        let mut best = (space.sample(rng), f64::NEG_INFINITY);
        for i in 0..self.candidates {
            let action = if i == 0 { best.0.clone() } else { space.sample(rng) };
            let p = rule.success_probability(percept, &action);
            if p > best.1 {
                best = (action, p);
            }
            if best.1 >= 1.0 {
                break;
            }
        }
        best
    }
}

/// The first action of the highest success probability among the centres of a grid of `n`
/// cells per attribute and then of `2n`, `n` the largest with `n^d + (2n)^d ≤ budget` (at
/// least one cell): a fixed, seed-free order, ending at the first certain success.
pub fn grid_search(rule: &dyn SuccessRule, percept: &Percept, space: &ActionSpace, budget: usize) -> (Action, f64) {
    let d = u32::try_from(space.dim()).unwrap_or(u32::MAX);
    let cost = |n: usize| n.saturating_pow(d).saturating_add((2 * n).saturating_pow(d));
    let mut n = 1;
    while cost(n + 1) <= budget {
        n += 1;
    }
    let mut best: Option<(Action, f64)> = None;
    for cells in [n, 2 * n] {
        for action in grid_centres(space, cells) {
            let p = rule.success_probability(percept, &action);
            if best.as_ref().is_none_or(|b| p > b.1) {
                best = Some((action, p));
            }
            if best.as_ref().is_some_and(|b| b.1 >= 1.0) {
                return best.expect("invariant: set above");
            }
        }
    }
    best.unwrap_or_else(|| (Action(space.low.clone()), 0.0))
}

/// The centres of a grid of `cells` cells per attribute over `space`, the first attribute
/// varying slowest.
fn grid_centres(space: &ActionSpace, cells: usize) -> impl Iterator<Item = Action> + '_ {
    let d = space.dim();
    let total = cells.saturating_pow(u32::try_from(d).unwrap_or(u32::MAX));
    (0..total).map(move |mut k| {
        let mut values = vec![0.0; d];
        for i in (0..d).rev() {
            let cell = k % cells;
            k /= cells;
            values[i] = space.low[i] + (cell as f64 + 0.5) / cells as f64 * (space.high[i] - space.low[i]);
        }
        Action(values)
    })
}

impl Learner for Clairvoyant {
    fn name(&self) -> &str {
        "clairvoyant"
    }

    fn select(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        self.choose("select", space, percept, rng)
    }

    fn observe(&mut self, _percept: &Percept, _action: &Action, _outcome: Outcome) -> Result<(), LearnerError> {
        self.observed += 1;
        Ok(())
    }

    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        match &self.last {
            Some((chosen, p)) if chosen == action => Ok(*p),
            _ => Ok(self.rule("predict")?.success_probability(percept, action)),
        }
    }

    fn exploit(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        self.choose("exploit", space, percept, rng)
    }

    fn n_observed(&self) -> usize {
        self.observed
    }

    fn wants_foresight(&self) -> bool {
        self.foresight
    }

    fn foresee(&mut self, rule: Arc<dyn SuccessRule>) {
        self.rule = Some(rule);
        self.last = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Purpose, SeedStream};

    /// Succeeds below a = 1 only.
    struct Narrow;
    impl SuccessRule for Narrow {
        fn success_probability(&self, _percept: &Percept, action: &Action) -> f64 {
            f64::from(u8::from(action.0[0] < 1.0))
        }
    }

    #[test]
    fn finds_the_narrow_success_region() {
        let space = ActionSpace::new(&[("a", 0.0, 100.0)]);
        let mut l = Clairvoyant::new(Arc::new(Narrow), 1000);
        let mut rng = SeedStream::new(4).stream(0, Purpose::Learner);
        let p = Percept(vec![]);
        let hits = (0..100).filter(|_| l.select(&p, &space, &mut rng).unwrap().0[0] < 1.0).count();
        // Missing 1% of the space 1000 times in a row has probability 0.99^1000 ≈ 4e-5.
        assert_eq!(hits, 100);
        assert_eq!(l.predict(&p, &Action(vec![0.5])), Ok(1.0));
    }

    /// Succeeds only where a ∈ [65, 75) and b ∈ [5, 15), counting its calls.
    struct Costly(std::sync::atomic::AtomicUsize);
    impl SuccessRule for Costly {
        fn success_probability(&self, _percept: &Percept, action: &Action) -> f64 {
            self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            f64::from(u8::from((65.0..75.0).contains(&action.0[0]) && (5.0..15.0).contains(&action.0[1])))
        }
        fn evaluation_budget(&self) -> Option<usize> {
            Some(45)
        }
    }

    fn calls(rule: &Costly) -> usize {
        rule.0.load(std::sync::atomic::Ordering::Relaxed)
    }

    #[test]
    fn a_costly_rule_is_searched_on_a_refined_grid_within_its_budget() {
        let mut l = Clairvoyant::foreseeing(None, 1000);
        let mut rng = SeedStream::new(4).stream(0, Purpose::Learner);
        let p = Percept(vec![]);
        let space = ActionSpace::new(&[("a", 0.0, 120.0), ("b", 0.0, 120.0)]);
        assert!(l.select(&p, &space, &mut rng).is_err(), "no rule told yet");
        // Budget 45 in two attributes: 3 × 3 centres (20, 60, 100), then 6 × 6 (10, 30, …,
        // 110). The success cell holds no coarse centre and the fine centre (70, 10).
        let rule = Arc::new(Costly(0.into()));
        l.foresee(rule.clone());
        let a = l.select(&p, &space, &mut rng).unwrap();
        assert_eq!(a, Action(vec![70.0, 10.0]));
        assert_eq!(calls(&rule), 9 + 3 * 6 + 1, "the coarse grid, then the fine one up to its first success");
        assert_eq!(l.predict(&p, &a), Ok(1.0));
        assert_eq!(calls(&rule), 28, "the choice's prediction is remembered, not evaluated again");
        // Out of the space's reach, the search spends its whole budget and fails.
        let rule = Arc::new(Costly(0.into()));
        l.foresee(rule.clone());
        let far = ActionSpace::new(&[("a", 100.0, 200.0), ("b", 100.0, 200.0)]);
        let a = l.select(&p, &far, &mut rng).unwrap();
        assert_eq!((calls(&rule), l.predict(&p, &a)), (45, Ok(0.0)));
    }
}
