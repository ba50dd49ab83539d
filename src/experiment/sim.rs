//! The section 3.4 simulation study as data: its parameters and `check()`, the rules each
//! epoch follows, and its (learner, epoch) pairs run in parallel on the current pool.

use super::epoch::{run_epoch_with, EpochResult, Protocol};
use crate::error::Result;
use crate::learn::{LearnerParams, LearnerSpec};
use crate::objects::{ObjectSource, RandomBoxes};
use crate::oracle::{GraspOracle, KinematicOracle, OracleReading, OracleSpec, Perception};
use crate::scene::{Mount, SceneSpec};
use crate::shape::{ActionLevel, PerceptLevel};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The section 3.4 simulation study as data.
///
/// It serialises in the layout of the run manifests (the kinematic model under `oracle`, and
/// the physics oracle, when it grades, under `physics` beside it), so the committed reference
/// manifests read back as the studies that made them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "SimStudyRecord", from = "SimStudyRecord")]
pub struct SimStudy {
    /// Master seed of every random stream.
    pub seed: u64,
    /// Independent epochs per learner (200 in the paper).
    pub epochs: usize,
    /// Interactions per epoch (300 in the paper). For open loop one interaction is one
    /// cycle of an exploration and a test action.
    pub interactions: usize,
    /// An object is replaced after this many interactions (10 in the paper)...
    pub max_attempts_per_object: usize,
    /// ...or after this many consecutive successes of the counted attempts (5).
    pub successes_to_retire: usize,
    /// Interactions counted in the classification test (250 in the paper).
    pub classification_window: usize,
    /// Learners compared.
    pub learners: Vec<LearnerSpec>,
    /// Their shared settings.
    pub learner_params: LearnerParams,
    /// The oracle that grades the grasps: the section 3.4 kinematic model, or the rapier trial.
    pub oracle: OracleSpec,
    /// The object distribution.
    pub objects: RandomBoxes,
}

impl Default for SimStudy {
    fn default() -> Self {
        SimStudy {
            seed: 1,
            epochs: 200,
            interactions: 300,
            max_attempts_per_object: 10,
            successes_to_retire: 5,
            classification_window: 250,
            learners: LearnerSpec::paper(),
            learner_params: LearnerParams::default(),
            oracle: OracleSpec::Kinematic(KinematicOracle::default()),
            objects: RandomBoxes::default(),
        }
    }
}

/// What the physics oracle grasps when a study names no other object source.
pub const RANDOM_BOXES_LABEL: &str = "random boxes of section 3.4";

/// [`SimStudy`] as the manifests write it.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct SimStudyRecord {
    seed: u64,
    epochs: usize,
    interactions: usize,
    max_attempts_per_object: usize,
    successes_to_retire: usize,
    classification_window: usize,
    learners: Vec<LearnerSpec>,
    learner_params: LearnerParams,
    /// The kinematic model (for a physics study, the scene's, unused by the grading).
    oracle: KinematicOracle,
    objects: RandomBoxes,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    physics: Option<PhysicsRecord>,
}

/// The physics oracle's part of a [`SimStudyRecord`].
#[derive(Debug, Clone, Serialize, Deserialize)]
struct PhysicsRecord {
    scene: Box<SceneSpec>,
    mount: Mount,
    perception: Perception,
    /// The percept level (left out at the default, so the records written before the
    /// levels read and write as they were).
    #[serde(default, skip_serializing_if = "PerceptLevel::is_extents")]
    percept: PerceptLevel,
    /// The action level (left out at the default).
    #[serde(default, skip_serializing_if = "ActionLevel::is_approach")]
    action: ActionLevel,
    /// What it grasps, for a reader (a run on other objects than the study's own says so).
    objects: String,
}

impl From<SimStudy> for SimStudyRecord {
    fn from(s: SimStudy) -> Self {
        let (oracle, physics) = match s.oracle {
            OracleSpec::Kinematic(k) => (k, None),
            OracleSpec::Physics { scene, mount, perception, percept, action } => (
                KinematicOracle::from_scene(&scene, OracleReading::default()),
                Some(PhysicsRecord { scene, mount, perception, percept, action, objects: RANDOM_BOXES_LABEL.into() }),
            ),
        };
        SimStudyRecord {
            seed: s.seed,
            epochs: s.epochs,
            interactions: s.interactions,
            max_attempts_per_object: s.max_attempts_per_object,
            successes_to_retire: s.successes_to_retire,
            classification_window: s.classification_window,
            learners: s.learners,
            learner_params: s.learner_params,
            oracle,
            objects: s.objects,
            physics,
        }
    }
}

impl From<SimStudyRecord> for SimStudy {
    fn from(r: SimStudyRecord) -> Self {
        let oracle = match r.physics {
            None => OracleSpec::Kinematic(r.oracle),
            Some(p) => {
                OracleSpec::Physics { scene: p.scene, mount: p.mount, perception: p.perception, percept: p.percept, action: p.action }
            }
        };
        SimStudy {
            seed: r.seed,
            epochs: r.epochs,
            interactions: r.interactions,
            max_attempts_per_object: r.max_attempts_per_object,
            successes_to_retire: r.successes_to_retire,
            classification_window: r.classification_window,
            learners: r.learners,
            learner_params: r.learner_params,
            oracle,
            objects: r.objects,
        }
    }
}

impl SimStudy {
    /// Rejects configurations that cannot run, naming the field.
    pub fn check(&self) -> crate::Result<()> {
        let bad = |name: &str, value: String, expected: &str| {
            Err(crate::Error::InvalidParam { name: name.into(), value, expected: expected.into() })
        };
        if self.epochs == 0 {
            return bad("epochs", "0".into(), "at least 1");
        }
        if self.interactions == 0 {
            return bad("interactions", "0".into(), "at least 1");
        }
        if self.learners.is_empty() {
            return bad("learners", "none".into(), "at least one learner");
        }
        self.learner_params.check()?;
        if self.classification_window > self.interactions {
            return bad("classification_window", self.classification_window.to_string(), "at most the number of interactions");
        }
        Ok(())
    }

    /// The rules each epoch follows.
    pub fn protocol(&self) -> Protocol {
        Protocol {
            seed: self.seed,
            interactions: self.interactions,
            max_attempts_per_object: self.max_attempts_per_object,
            successes_to_retire: self.successes_to_retire,
            classification_probe: true,
            independent_test: true,
            schedule: None,
            learner_params: self.learner_params,
        }
    }

    /// Runs every (learner, epoch) pair in parallel on the current rayon pool, calling
    /// `progress` once per finished interaction. Results are ordered by learner, then epoch;
    /// the first failed epoch is the error.
    pub fn run(&self, progress: &(dyn Fn() + Sync)) -> Result<Vec<EpochResult>> {
        self.run_on(self.oracle.build().as_ref(), &self.objects, progress)
    }

    /// [`run`](Self::run) with another oracle and object source than the study's own
    /// (a mesh folder instead of the random boxes).
    pub fn run_on(&self, oracle: &dyn GraspOracle, objects: &dyn ObjectSource, progress: &(dyn Fn() + Sync)) -> Result<Vec<EpochResult>> {
        self.run_each(oracle, objects, progress).into_iter().collect()
    }

    /// Every (learner, epoch) pair's own result, failed epochs included: a learner that fails
    /// loses its epoch and nothing else. Ordered by learner, then epoch.
    pub fn run_each(&self, oracle: &dyn GraspOracle, objects: &dyn ObjectSource, progress: &(dyn Fn() + Sync)) -> Vec<Result<EpochResult>> {
        let jobs: Vec<(&LearnerSpec, u32)> = self.learners.iter().flat_map(|k| (0..self.epochs as u32).map(move |e| (k, e))).collect();
        let protocol = self.protocol();
        jobs.par_iter().map(|&(kind, epoch)| run_epoch_with(&protocol, kind, epoch, oracle, objects, progress)).collect()
    }

    /// Total number of interactions over all learners and epochs (the progress bar's length).
    pub fn total_interactions(&self) -> u64 {
        (self.learners.len() * self.epochs * self.interactions) as u64
    }
}
