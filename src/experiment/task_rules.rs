//! What a task version fixes beyond its study, so that a score cannot be bought: the
//! schedule of every interaction (which attempts are made, counted, learned from and retire
//! an object), the same for every learner, and the held-out evaluation seeds a "beats"
//! verdict must replicate on. The v1 rules are the v1 tasks' (each learner's own schedule,
//! no evaluation seeds); [`Task`](super::Task) leaves them out of its JSON, so the v1 tasks'
//! definitions and hashes stay byte for byte what they were.

use crate::learn::Role;
use serde::{Deserialize, Serialize};

/// A task version's rules of play.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TaskRules {
    /// The attempts of every interaction, the same for every learner whatever it declares
    /// (`None`: each learner's own schedule, the v1 rule under which relabelling `learn` as
    /// `explore` bought uncounted attempts). With no `test` attempt in it, every learner also
    /// makes the same uncounted greedy probe each interaction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<Vec<Role>>,
    /// Master seeds held out for evaluation, apart from the task's public development seed: a
    /// run of the task with one of them (`--seed`) replicates the development run's verdicts.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub evaluation_seeds: Vec<u64>,
}

impl TaskRules {
    /// The v1 rules: each learner's own schedule, no evaluation seeds.
    pub fn v1() -> TaskRules {
        TaskRules::default()
    }

    /// The v2 rules: one counted, learned-from attempt per interaction for every learner (the
    /// uncounted greedy probe beside it), and the evaluation seed 1 000 002 (the development
    /// seed stays the task's own, 1).
    pub fn v2() -> TaskRules {
        TaskRules { schedule: Some(vec![Role::Learn]), evaluation_seeds: vec![1_000_002] }
    }

    /// Whether these are the v1 rules (left out of a task's JSON and hash).
    pub fn is_v1(&self) -> bool {
        *self == TaskRules::v1()
    }

    /// The schedule a learner declaring `own` plays under these rules.
    pub fn schedule_for(&self, own: &[Role]) -> Vec<Role> {
        self.schedule.clone().unwrap_or_else(|| own.to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{run_epoch, EpochResult, Protocol};
    use crate::learn::{Action, ActionSpace, Learner, LearnerContext, LearnerError, LearnerParams, LearnerSpec, Outcome, Percept};
    use crate::objects::RandomBoxes;
    use crate::oracle::KinematicOracle;
    use crate::seed::ExpRng;
    use std::sync::Arc;

    /// IE-ID3 declaring `roles` as its schedule: the relabelling of issue 32.
    struct Relabelled(Box<dyn Learner>, Vec<Role>);

    impl Learner for Relabelled {
        fn name(&self) -> &str {
            "relabelled"
        }
        fn schedule(&self) -> &[Role] {
            &self.1
        }
        fn select(&mut self, p: &Percept, s: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
            self.0.select(p, s, rng)
        }
        fn observe(&mut self, p: &Percept, a: &Action, o: Outcome) -> Result<(), LearnerError> {
            self.0.observe(p, a, o)
        }
        fn predict(&mut self, p: &Percept, a: &Action) -> Result<f64, LearnerError> {
            self.0.predict(p, a)
        }
        fn exploit(&mut self, p: &Percept, s: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
            self.0.exploit(p, s, rng)
        }
        fn n_observed(&self) -> usize {
            self.0.n_observed()
        }
    }

    fn relabelled(role: Role) -> LearnerSpec {
        LearnerSpec::custom(
            "relabelled",
            Arc::new(move |ctx: &LearnerContext| {
                let inner = LearnerSpec::parse("ie_id3").expect("a built-in").build(ctx)?;
                Ok(Box::new(Relabelled(inner, vec![role])) as Box<dyn Learner>)
            }),
        )
    }

    fn epoch(rules: &TaskRules, role: Role) -> EpochResult {
        let protocol = Protocol {
            seed: 1,
            interactions: 120,
            max_attempts_per_object: 10,
            successes_to_retire: 5,
            classification_probe: true,
            independent_test: false,
            learner_params: LearnerParams::default(),
            schedule: rules.schedule.clone(),
        };
        run_epoch(&protocol, &relabelled(role), 0, &KinematicOracle::default(), &RandomBoxes::default()).unwrap()
    }

    fn objects(e: &EpochResult) -> u32 {
        e.records.iter().map(|r| r.object).max().unwrap_or(0) + 1
    }

    #[test]
    fn relabelling_learn_as_explore_buys_nothing_under_the_v2_rules() {
        // Under the v1 rules the relabelled learner keeps its objects longer (explore attempts
        // never retire one): another epoch, with fewer objects.
        let (learn, explore) = (epoch(&TaskRules::v1(), Role::Learn), epoch(&TaskRules::v1(), Role::Explore));
        assert!(objects(&explore) < objects(&learn), "{} vs {}", objects(&explore), objects(&learn));
        // Under the v2 rules the task's schedule is played whatever the learner declares.
        let (learn, explore) = (epoch(&TaskRules::v2(), Role::Learn), epoch(&TaskRules::v2(), Role::Explore));
        assert_eq!(learn.hit, explore.hit);
        assert_eq!(learn.greedy, explore.greedy);
        assert_eq!(objects(&learn), objects(&explore));
    }

    #[test]
    fn v1_rules_serialise_to_nothing_and_v2_fixes_the_schedule() {
        assert!(TaskRules::v1().is_v1());
        assert_eq!(serde_json::to_string(&TaskRules::v1()).unwrap(), "{}");
        let v2 = TaskRules::v2();
        assert!(!v2.is_v1());
        assert_eq!(v2.schedule_for(&[Role::Explore]), vec![Role::Learn]);
        assert_eq!(TaskRules::v1().schedule_for(&[Role::Explore, Role::Test]), vec![Role::Explore, Role::Test]);
        let back: TaskRules = serde_json::from_str(&serde_json::to_string(&v2).unwrap()).unwrap();
        assert_eq!(back, v2);
    }
}
