//! One grasp at a time, driven from outside: the task's object stream and retirement rule,
//! the oracle's perception and trial, with the caller choosing each action. This is what a
//! reinforcement-learning environment needs (the Python package's `GraspEnv`: one grasp is
//! one episode); the draws are the protocol loop's own, so for one seed and epoch the
//! episodes are the `learn` attempts of [`run_epoch_with`](super::run_epoch_with) for a
//! learner with a one-attempt schedule that chose the same actions.

use super::stream::{ObjectStream, Retirement};
use crate::error::{Error, Result};
use crate::learn::{check_action, Action, ActionSpace};
use crate::objects::{ObjectSource, TableObject};
use crate::oracle::{Attempt, GraspOracle, Sight};
use crate::seed::{ExpRng, Purpose, SeedStream};
use std::sync::Arc;

/// One finished grasp.
#[derive(Debug, Clone)]
pub struct Episode {
    /// The interaction within the epoch (0-based).
    pub interaction: u32,
    /// The object's index within the epoch's stream.
    pub object_index: u32,
    /// The object grasped (its true extents).
    pub object: TableObject,
    /// What the robot saw of it (the percept, where it lay).
    pub sight: Sight,
    /// The action tried.
    pub action: Action,
    /// How it went.
    pub attempt: Attempt,
    /// Whether the object was retired after this grasp (the next episode shows another).
    pub retired: bool,
}

/// A task's grasps one by one, for a caller that picks the actions.
pub struct GraspSession {
    oracle: Arc<dyn GraspOracle>,
    objects: Arc<dyn ObjectSource>,
    rule: Retirement,
    space: ActionSpace,
    stream: ObjectStream,
    rng: ExpRng,
    interaction: u32,
    pending: Option<Sight>,
}

impl GraspSession {
    /// A session on `oracle` and `objects` under `rule`, at the start of epoch `epoch` of
    /// master seed `seed`.
    pub fn new(oracle: Arc<dyn GraspOracle>, objects: Arc<dyn ObjectSource>, rule: Retirement, seed: u64, epoch: u32) -> Self {
        let space = oracle.action_space();
        let (stream, rng) = Self::streams(objects.as_ref(), rule, seed, epoch);
        GraspSession { oracle, objects, rule, space, stream, rng, interaction: 0, pending: None }
    }

    /// The epoch's object stream and oracle stream, as the protocol loop draws them.
    fn streams(objects: &dyn ObjectSource, rule: Retirement, seed: u64, epoch: u32) -> (ObjectStream, ExpRng) {
        let seeds = SeedStream::new(seed);
        let e = u64::from(epoch);
        (ObjectStream::new(objects, seeds.stream(e, Purpose::Objects), rule), seeds.stream(e, Purpose::Oracle))
    }

    /// Starts epoch `epoch` of master seed `seed` afresh (its first object, nothing seen).
    pub fn restart(&mut self, seed: u64, epoch: u32) {
        (self.stream, self.rng) = Self::streams(self.objects.as_ref(), self.rule, seed, epoch);
        self.interaction = 0;
        self.pending = None;
    }

    /// The allowed actions.
    pub fn action_space(&self) -> &ActionSpace {
        &self.space
    }

    /// The names of the percept's attributes.
    pub fn percept_names(&self) -> Vec<String> {
        self.oracle.percept_names()
    }

    /// The percept's fields with their shapes and units ([`crate::learn::Field`]).
    pub fn percept_fields(&self) -> Vec<crate::learn::Field> {
        self.oracle.percept_fields()
    }

    /// The grading oracle's gripper opening, mm ([`GraspOracle::gripper_span_mm`]).
    pub fn gripper_span_mm(&self) -> Option<f64> {
        self.oracle.gripper_span_mm()
    }

    /// The object on the table.
    pub fn object(&self) -> &TableObject {
        self.stream.object()
    }

    /// Puts the current object on the table and perceives it, once per grasp: asking again
    /// before [`grasp`](Self::grasp) returns the same sight.
    pub fn present(&mut self) -> &Sight {
        let (oracle, object, rng) = (&self.oracle, self.stream.object(), &mut self.rng);
        self.pending.get_or_insert_with(|| oracle.perceive(object, rng))
    }

    /// Tries `action` on the presented object (presenting it first if needed), applies the
    /// retirement rule and moves to the next interaction. An object that was not perceived
    /// is not grasped: the attempt is a `PerceptionFailed` failure, as in the protocol loop.
    /// An action outside the space is an error and changes nothing.
    pub fn grasp(&mut self, action: &Action) -> Result<Episode> {
        check_action(&self.space, action).map_err(|reason| Error::InvalidParam {
            name: "action".into(),
            value: format!("{:?}", action.0),
            expected: reason,
        })?;
        self.present();
        let sight = self.pending.take().expect("invariant: present() left a sight");
        let object = self.stream.object().clone();
        let attempt = match sight.failure {
            Some(_) => Attempt::perception_failed(),
            None => self.oracle.attempt(&object, &sight, action, &mut self.rng),
        };
        self.stream.counted(attempt.outcome.is_success());
        let object_index = self.stream.index();
        let retired = self.stream.end_interaction(self.objects.as_ref());
        let interaction = self.interaction;
        self.interaction += 1;
        Ok(Episode { interaction, object_index, object, sight, action: action.clone(), attempt, retired })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{run_epoch, Protocol, RecordKind};
    use crate::learn::{LearnerParams, LearnerSpec, Role};
    use crate::objects::RandomBoxes;
    use crate::oracle::KinematicOracle;

    fn protocol() -> Protocol {
        Protocol {
            seed: 7,
            interactions: 40,
            max_attempts_per_object: 10,
            successes_to_retire: 5,
            classification_probe: true,
            independent_test: true,
            schedule: None,
            learner_params: LearnerParams::default(),
        }
    }

    #[test]
    fn episodes_replay_the_protocol_loops_learn_attempts() {
        let p = protocol();
        let spec = LearnerSpec::parse("ie_id3").unwrap();
        let epoch = run_epoch(&p, &spec, 2, &KinematicOracle::default(), &RandomBoxes::default()).unwrap();
        let mut session =
            GraspSession::new(Arc::new(KinematicOracle::default()), Arc::new(RandomBoxes::default()), p.retirement(), p.seed, 2);
        let learn: Vec<_> = epoch.records.iter().filter(|r| r.kind == RecordKind::Attempt(Role::Learn)).collect();
        assert_eq!(learn.len(), p.interactions);
        for r in learn {
            assert_eq!(session.present().percept, r.percept);
            let e = session.grasp(&r.action).unwrap();
            assert_eq!((e.interaction, e.object_index, e.object.dims), (r.interaction, r.object, r.dims));
            assert_eq!((e.attempt.outcome.is_success(), e.attempt.mode), (r.success, &*r.mode));
        }
    }

    #[test]
    fn a_bad_action_is_an_error_that_changes_nothing() {
        let mut session =
            GraspSession::new(Arc::new(KinematicOracle::default()), Arc::new(RandomBoxes::default()), protocol().retirement(), 1, 0);
        let before = session.present().clone();
        let e = session.grasp(&Action(vec![120.0, 0.0])).unwrap_err().to_string();
        assert_eq!(e, "invalid action = [120.0, 0.0]: expected action theta_deg = 120 is outside [0, 90]");
        assert!(session.grasp(&Action(vec![1.0])).is_err());
        assert_eq!(session.present(), &before);
        assert_eq!(session.grasp(&Action(vec![0.0, 0.0])).unwrap().interaction, 0);
        session.restart(1, 0);
        assert_eq!(session.present(), &before);
    }
}
