//! The clairvoyant ceiling: a learner that knows the task's [`SuccessRule`] and picks an
//! action the rule says succeeds. A leaderboard normalises scores between random and it.

use super::context::SuccessRule;
use super::{Action, ActionSpace, Learner, LearnerError, Outcome, Percept};
use crate::seed::ExpRng;
use std::sync::Arc;

/// Tries up to `candidates` uniform actions against the rule and takes the first with the
/// highest success probability (the first certain success ends the search).
pub struct Clairvoyant {
    rule: Arc<dyn SuccessRule>,
    candidates: usize,
    observed: usize,
}

impl Clairvoyant {
    /// A learner that consults `rule`, trying at most `candidates` actions per choice.
    pub fn new(rule: Arc<dyn SuccessRule>, candidates: usize) -> Self {
        Clairvoyant { rule, candidates: candidates.max(1), observed: 0 }
    }

    fn choose(&self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Action {
        let mut best = (f64::NEG_INFINITY, space.sample(rng));
        for i in 0..self.candidates {
            let action = if i == 0 { best.1.clone() } else { space.sample(rng) };
            let p = self.rule.success_probability(percept, &action);
            if p > best.0 {
                best = (p, action);
            }
            if best.0 >= 1.0 {
                break;
            }
        }
        best.1
    }
}

impl Learner for Clairvoyant {
    fn name(&self) -> &str {
        "clairvoyant"
    }

    fn select(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        Ok(self.choose(percept, space, rng))
    }

    fn observe(&mut self, _percept: &Percept, _action: &Action, _outcome: Outcome) -> Result<(), LearnerError> {
        self.observed += 1;
        Ok(())
    }

    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        Ok(self.rule.success_probability(percept, action))
    }

    fn exploit(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        Ok(self.choose(percept, space, rng))
    }

    fn n_observed(&self) -> usize {
        self.observed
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
}
