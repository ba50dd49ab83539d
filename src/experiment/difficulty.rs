//! How hard an object is to grasp, measured with the trial itself: the success rate of
//! uniformly random actions over a fixed number of seeded trials (EGAD's difficulty, Morrison
//! et al. 2020, with graspbench's physics in place of an analytic grasp metric). The suite
//! builder bins objects by it; a suite's `random_success` is this number.

use crate::objects::TableObject;
use crate::oracle::GraspOracle;
use crate::seed::{Purpose, SeedStream};
use serde::Serialize;
use std::collections::BTreeMap;

/// What `trials` random actions on one object gave.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RandomSuccess {
    /// Trials run.
    pub trials: u32,
    /// Of which succeeded.
    pub successes: u32,
    /// Trials per outcome mode (`Success`, `EmptyClose`...).
    pub modes: BTreeMap<String, u32>,
}

impl RandomSuccess {
    /// The success rate (0 for no trials).
    pub fn rate(&self) -> f64 {
        if self.trials == 0 {
            0.0
        } else {
            f64::from(self.successes) / f64::from(self.trials)
        }
    }
}

/// Runs `trials` trials of `object` on `oracle`, each placed, perceived and grasped with a
/// uniformly random action of the oracle's space. Trial `k` draws from the streams
/// (seed, `job` × 2³² + k, `Oracle` and `Actions`), so an object's difficulty depends only on
/// the seed, its job number and `trials`, not on threads or on the other objects.
pub fn random_success(oracle: &dyn GraspOracle, object: &TableObject, trials: u32, seeds: SeedStream, job: u64) -> RandomSuccess {
    let space = oracle.action_space();
    let mut out = RandomSuccess { trials, successes: 0, modes: BTreeMap::new() };
    for k in 0..trials {
        let stream = (job << 32) | u64::from(k);
        let mut place = seeds.stream(stream, Purpose::Oracle);
        let mut act = seeds.stream(stream, Purpose::Actions);
        let sight = oracle.perceive(object, &mut place);
        let action = space.sample(&mut act);
        let attempt = oracle.attempt(object, &sight, &action, &mut place);
        if attempt.outcome.is_success() {
            out.successes += 1;
        }
        *out.modes.entry(attempt.mode.to_string()).or_default() += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objects::ObjectDims;
    use crate::oracle::KinematicOracle;

    #[test]
    fn a_box_too_wide_both_ways_never_succeeds_and_a_narrow_one_sometimes_does() {
        let oracle = KinematicOracle::default();
        let seeds = SeedStream::new(4);
        let wide = TableObject::boxed(ObjectDims { h_mm: 50.0, w_mm: 90.0, l_mm: 95.0 });
        let r = random_success(&oracle, &wide, 40, seeds, 0);
        assert_eq!((r.trials, r.successes), (40, 0));
        assert_eq!(r.modes.values().sum::<u32>(), 40);
        let narrow = TableObject::boxed(ObjectDims { h_mm: 50.0, w_mm: 40.0, l_mm: 95.0 });
        let r = random_success(&oracle, &narrow, 40, seeds, 1);
        assert!(r.successes > 0 && r.successes < 40, "{r:?}");
        assert_eq!(r, random_success(&oracle, &narrow, 40, seeds, 1), "deterministic");
    }
}
