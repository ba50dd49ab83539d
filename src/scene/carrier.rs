//! What carries the gripper through the world: the grasping PUMA 560 ([`super::ArmRig`]) or
//! nothing at all ([`FreeGripper`]), chosen by a [`Mount`].

use crate::math::Iso;
use serde::Serialize;

/// What carries the gripper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Mount {
    /// The grasping PUMA 560 of the scene: reach, joint limits and link collisions count.
    #[default]
    Arm,
    /// A free-flying gripper that starts at the stand-off (isolates the gripper's physics).
    Free,
}

/// Why a carrier cannot follow.
#[derive(Debug, Clone, PartialEq)]
pub enum CarrierStop {
    /// The pose is out of reach (workspace, joint limits, a branch jump).
    Unreachable(String),
    /// The carrier hit the table.
    Collision(String),
}

/// Drives the gripper through the world: the PUMA arm, or nothing (a free-flying gripper).
pub trait Carrier {
    /// Where the gripper is before the move to the stand-off.
    fn start_pose(&self, pregrasp: &Iso) -> Iso;
    /// Gripper poses for the move from where the carrier is to `pregrasp`, one per step.
    fn plan_move(&mut self, pregrasp: &Iso, steps: usize) -> Result<Vec<Iso>, CarrierStop>;
    /// Puts the carrier where the gripper must be at `pose` after the next step.
    fn follow(&mut self, world: &mut rapier3d::prelude::PhysicsWorld, pose: &Iso) -> Result<(), CarrierStop>;
    /// Where the carrier's bodies would be with the gripper at `pose`, worked out with the
    /// same reach checks as [`follow`](Self::follow) but without touching the world (a
    /// glide through free space; none for a free-flying gripper).
    fn reach(&self, _pose: &Iso) -> Result<Reach, CarrierStop> {
        Ok(Reach::default())
    }
    /// Takes the configuration of `reach` (from [`reach`](Self::reach)) as the carrier's own,
    /// without touching the world.
    fn adopt(&mut self, _reach: &Reach) {}
    /// Puts the carrier's bodies where its configuration says, at rest (after a glide).
    fn place(&mut self, _world: &mut rapier3d::prelude::PhysicsWorld) {}
    /// The carrier's own bodies and fixed colliders, named, for a replay to draw (none for a
    /// free-flying gripper).
    fn parts(&self) -> CarrierParts {
        CarrierParts::default()
    }
}

/// Where a carrier would be with the gripper at some pose ([`Carrier::reach`]).
#[derive(Debug, Clone, Default)]
pub struct Reach {
    /// The joint positions, rad (empty for a free-flying gripper).
    pub joints: Vec<f64>,
    /// Each of the carrier's moving bodies and its pose there (world).
    pub bodies: Vec<(rapier3d::prelude::RigidBodyHandle, Iso)>,
}

/// What a carrier puts in the world, by name: its moving bodies (the arm's links) and its
/// fixed colliders (the pedestal).
#[derive(Debug, Clone, Default)]
pub struct CarrierParts {
    /// Moving bodies, in a fixed order.
    pub bodies: Vec<(String, rapier3d::prelude::RigidBodyHandle)>,
    /// Colliders fixed in the world.
    pub fixed: Vec<(String, rapier3d::prelude::ColliderHandle)>,
}

/// A gripper without an arm: it starts at the pre-grasp pose and goes wherever it is sent.
#[derive(Debug, Clone, Copy, Default)]
pub struct FreeGripper;

impl Carrier for FreeGripper {
    fn start_pose(&self, pregrasp: &Iso) -> Iso {
        *pregrasp
    }
    fn plan_move(&mut self, pregrasp: &Iso, _steps: usize) -> Result<Vec<Iso>, CarrierStop> {
        Ok(vec![*pregrasp])
    }
    fn follow(&mut self, _world: &mut rapier3d::prelude::PhysicsWorld, _pose: &Iso) -> Result<(), CarrierStop> {
        Ok(())
    }
}
