//! Oracles decide whether a grasp succeeds. Every protocol runs on any [`GraspOracle`]: the
//! kinematic clearance model of the paper's section 3.4, or the rapier grasp trial.

pub use clearance::band_extent;
pub use kinematic::{KinematicOracle, OracleReading};
pub use physics::{Perception, PhysicsOracle, ScanPercept};
pub use replaying::{RecordedTrial, ReplaySelection, ReplayingOracle};
pub use spec::OracleSpec;

mod clearance;
mod kinematic;
mod physics;
mod physics_levels;
mod replaying;
mod spec;

use crate::learn::{Action, ActionSpace, Outcome, Percept, SuccessRule};
use crate::objects::TableObject;
use crate::scene::Placement;
use crate::seed::ExpRng;
use crate::shape::ActionFrame;
use crate::trial::TrialReport;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The result of one grasp attempt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attempt {
    /// Success or failure.
    pub outcome: Outcome,
    /// How it ended, by name (`Success`, or a failure mode such as `EmptyClose`).
    pub mode: &'static str,
    /// The object's extent along the finger-closing axis, mm (the quantity the kinematic
    /// oracle compares with the gripper span; NaN where an oracle does not compute it).
    pub closing_extent_mm: f64,
    /// Wall time of the attempt, ms (0 for the kinematic oracle).
    pub wall_ms: f64,
    /// The grasp's quality in [0, 1]: the physics trial's load ramp (`trial/load_ramp.rs`),
    /// the kinematic model's Coulomb hold margin on a preshape task, the outcome as 0 or 1
    /// where an oracle grades nothing finer; 0 for a failure.
    #[serde(default)]
    pub quality: f64,
    /// Everything the physics trial measured (finger forces, lift, slip, where the object
    /// settled), for callers that show one trial in detail (the Python environment's `info`);
    /// `None` for oracles without a trial and for attempts never made.
    #[serde(skip)]
    pub detail: Option<Arc<TrialReport>>,
}

impl Attempt {
    /// The attempt that was never made because the object was not perceived.
    pub fn perception_failed() -> Self {
        Attempt {
            outcome: Outcome::Failure,
            mode: PERCEPTION_FAILED,
            closing_extent_mm: f64::NAN,
            wall_ms: 0.0,
            quality: 0.0,
            detail: None,
        }
    }

    /// The attempt a physics trial made, its report kept as the detail.
    pub fn of_trial(report: TrialReport) -> Self {
        Attempt {
            outcome: Outcome::from_success(report.outcome.is_success()),
            mode: report.outcome.name(),
            closing_extent_mm: f64::NAN,
            wall_ms: report.wall_ms,
            quality: report.quality,
            detail: Some(Arc::new(report)),
        }
    }
}

/// What the robot saw of an object as it was put on the table for one attempt. The oracle
/// makes it in [`GraspOracle::perceive`] and gets it back in [`GraspOracle::attempt`], so an
/// attempt grasps the object exactly as it was seen.
#[derive(Debug, Clone, PartialEq)]
pub struct Sight {
    /// The learner's percept.
    pub percept: Percept,
    /// Where the object was put on the pad.
    pub placement: Placement,
    /// The action frame the robot aims with (the fitted one when perceiving by scan);
    /// `None` where the true frame is used (oracles without a scene, or true perception).
    pub frame: Option<ActionFrame>,
    /// The object's true action frame, to measure the perception's error.
    pub true_frame: Option<ActionFrame>,
    /// Whether the superquadric fit succeeded (`None` without a scan); where it failed the
    /// percept is the bounding box of the scanned points.
    pub fitted: Option<bool>,
    /// Why nothing was perceived (the sweep failed, or it saw no object): then the percept is
    /// NaN, no grasp is tried, and the protocol records a [`PERCEPTION_FAILED`] attempt that
    /// no learner learns from, instead of aiming at the true pose.
    pub failure: Option<String>,
}

/// The mode of an attempt whose object was not perceived ([`Sight::failure`]): no grasp was
/// tried, and it counts as a failed attempt.
pub const PERCEPTION_FAILED: &str = "PerceptionFailed";

impl Sight {
    /// A sight with only a percept (oracles without a scene).
    pub fn of_percept(percept: Percept) -> Self {
        Sight {
            percept,
            placement: Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 },
            frame: None,
            true_frame: None,
            fitted: None,
            failure: None,
        }
    }
}

/// Decides grasp outcomes and says what the robot perceives of an object.
pub trait GraspOracle: Send + Sync {
    /// Names of the perceptual attributes, with units: one per value of a percept (an array
    /// field's values as `name[i,j]`).
    fn percept_names(&self) -> Vec<String>;
    /// The percept's fields with their shapes and units, in the order of its values; scalar
    /// fields named by [`percept_names`](Self::percept_names) unless the oracle shows arrays.
    fn percept_fields(&self) -> Vec<crate::learn::Field> {
        crate::learn::scalar_fields(&self.percept_names())
    }
    /// The allowed actions.
    fn action_space(&self) -> ActionSpace;
    /// Puts `object` on the table and perceives it.
    fn perceive(&self, object: &TableObject, rng: &mut ExpRng) -> Sight;
    /// Tries `action` on `object`, placed and seen as `sight` says.
    fn attempt(&self, object: &TableObject, sight: &Sight, action: &Action, rng: &mut ExpRng) -> Attempt;
    /// [`attempt`](Self::attempt), told which attempt of its job this is: `index` is the
    /// position of the record it becomes among its epoch's records (the protocol loop calls
    /// this). Oracles that keep something per attempt ([`ReplayingOracle`]) override it; the
    /// outcome never depends on `index`.
    fn attempt_at(&self, index: u32, object: &TableObject, sight: &Sight, action: &Action, rng: &mut ExpRng) -> Attempt {
        let _ = index;
        self.attempt(object, sight, action, rng)
    }
    /// The rule of success as a function of what the learner perceives, where one exists
    /// (for the clairvoyant ceiling); `None` for oracles whose outcome the percept does not fix.
    fn success_rule(&self) -> Option<Arc<dyn SuccessRule>> {
        None
    }
    /// Whether the oracle has a rule of success per object as it lies
    /// ([`situation_rule`](Self::situation_rule)), where the percept alone does not fix the
    /// outcome: the ceiling of a physics task.
    fn foresees(&self) -> bool {
        false
    }
    /// The rule of success of `object` placed and seen as `sight` (the same trial an attempt
    /// would run, candidate by candidate), for the clairvoyant ceiling; `None` where the
    /// oracle has none ([`foresees`](Self::foresees)).
    fn situation_rule(&self, object: &TableObject, sight: &Sight) -> Option<Arc<dyn SuccessRule>> {
        let _ = (object, sight);
        None
    }
    /// The gripper's full opening, mm, where the oracle has a gripper (renderers draw the
    /// jaws at it); `None` for oracles without one.
    fn gripper_span_mm(&self) -> Option<f64> {
        None
    }
}
