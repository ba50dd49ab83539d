//! Oracles decide whether a grasp succeeds. Every protocol runs on any [`GraspOracle`]: the
//! kinematic clearance model of the paper's section 3.4, or the rapier grasp trial.

pub use clearance::band_extent;
pub use kinematic::{KinematicOracle, OracleReading, RandomBoxes};
pub use physics::{Perception, PhysicsOracle, ScanPercept};

mod clearance;
mod kinematic;
mod physics;

use crate::learn::{Action, ActionSpace, Outcome, Percept, SuccessRule};
use crate::scene::{ObjectGeometry, Placement};
use crate::seed::ExpRng;
use crate::trial::ActionFrame;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// An object presented to the learner, described by its true extents.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObjectDims {
    /// Vertical extent h, mm.
    pub h_mm: f64,
    /// Horizontal extent w along the object's x axis (the fingers close across it at θ = 0), mm.
    pub w_mm: f64,
    /// Horizontal extent l along the object's y axis, mm.
    pub l_mm: f64,
}

/// An object put on the table for a protocol: its true extents and, for the physics oracle,
/// its shape. Cheap to clone (the shape is shared).
#[derive(Clone)]
pub struct TableObject {
    /// A name for results (`box`, `stapler`).
    pub name: Arc<str>,
    /// The true extents.
    pub dims: ObjectDims,
    /// The shape the physics trial grasps; `None` stands for a box of `dims`.
    pub geometry: Option<Arc<dyn ObjectGeometry>>,
}

impl std::fmt::Debug for TableObject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TableObject").field("name", &self.name).field("dims", &self.dims).finish_non_exhaustive()
    }
}

impl TableObject {
    /// A box of the given extents (the objects of section 3.4).
    pub fn boxed(dims: ObjectDims) -> Self {
        TableObject { name: Arc::from("box"), dims, geometry: None }
    }

    /// An object with a shape of its own (a mesh, a primitive).
    pub fn shaped(name: &str, geometry: Arc<dyn ObjectGeometry>) -> Self {
        let [h, w, l] = geometry.extents().map(|v| v * 1e3);
        TableObject { name: Arc::from(name), dims: ObjectDims { h_mm: h, w_mm: w, l_mm: l }, geometry: Some(geometry) }
    }
}

/// A stream of objects for a protocol (the random boxes of section 3.4, the paper's six...).
pub trait ObjectSource: Send + Sync {
    /// The next object, drawn from `rng`.
    fn next_object(&self, rng: &mut ExpRng) -> TableObject;
}

/// The result of one grasp attempt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
}

impl Sight {
    /// A sight with only a percept (oracles without a scene).
    pub fn of_percept(percept: Percept) -> Self {
        Sight { percept, placement: Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 }, frame: None, true_frame: None, fitted: None }
    }
}

/// Decides grasp outcomes and says what the robot perceives of an object.
pub trait GraspOracle: Send + Sync {
    /// Names of the perceptual attributes, with units.
    fn percept_names(&self) -> Vec<String>;
    /// The allowed actions.
    fn action_space(&self) -> ActionSpace;
    /// Puts `object` on the table and perceives it.
    fn perceive(&self, object: &TableObject, rng: &mut ExpRng) -> Sight;
    /// Tries `action` on `object`, placed and seen as `sight` says.
    fn attempt(&self, object: &TableObject, sight: &Sight, action: &Action, rng: &mut ExpRng) -> Attempt;
    /// The rule of success as a function of what the learner perceives, where one exists
    /// (for the clairvoyant ceiling); `None` for oracles whose outcome the percept does not fix.
    fn success_rule(&self) -> Option<Arc<dyn SuccessRule>> {
        None
    }
}
