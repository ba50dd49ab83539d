//! Oracles decide whether a grasp succeeds. Every protocol runs on any [`GraspOracle`]: the
//! kinematic clearance model of the paper's section 3.4 now, the rapier trial later.

pub use clearance::band_extent;
pub use kinematic::{KinematicOracle, OracleReading, RandomBoxes};
pub use physics::{Perception, PhysicsOracle};

mod clearance;
mod kinematic;
mod physics;

use crate::learn::{Action, ActionSpace, Outcome, Percept};
use crate::seed::ExpRng;
use serde::{Deserialize, Serialize};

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

/// A stream of objects for a protocol (the random boxes of section 3.4, the paper's six...).
pub trait ObjectSource: Send + Sync {
    /// The next object, drawn from `rng`.
    fn next_object(&self, rng: &mut ExpRng) -> ObjectDims;
}

/// The result of one grasp attempt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Attempt {
    /// Success or failure.
    pub outcome: Outcome,
    /// The object's extent along the finger-closing axis, mm (the quantity the kinematic
    /// oracle compares with the gripper span).
    pub closing_extent_mm: f64,
}

/// Decides grasp outcomes and says what the robot perceives of an object.
pub trait GraspOracle: Send + Sync {
    /// Names of the perceptual attributes, with units.
    fn percept_names(&self) -> Vec<String>;
    /// The allowed actions.
    fn action_space(&self) -> ActionSpace;
    /// What the robot perceives of `object`.
    fn perceive(&self, object: &ObjectDims, rng: &mut ExpRng) -> Percept;
    /// Tries `action` on `object`.
    fn attempt(&self, object: &ObjectDims, action: &Action, rng: &mut ExpRng) -> Attempt;
}
