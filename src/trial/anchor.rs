//! Static friction in the grasp (the scene's `physics.grip_anchor`): a stick/slip model for
//! the held object. rapier's friction never sticks exactly: a grasped object loaded well
//! inside the friction cone still creeps a little every step, so how far it turns or slips
//! over the lift and the hold depends on the number of steps (issue 31; the eraser at θ
//! 22.5°/φ 10° turned 17° with the 4 ms held step and 6° with 2 ms).
//!
//! While the object sticks, a joint pins it to the palm in every direction but the closing
//! axis (the pads' normals keep that one), and the pads' friction with the object is off
//! (the joint carries what static friction carries). After each step the load on the grip
//! (from the object's change of velocity, gravity and its other contacts: rapier's joint
//! impulses are the last substep's and miss the catch-up with an accelerating palm) is tested
//! against the friction the pads can give: the force in the pads' plane against μ·(N₀ + N₁),
//! the torque about the closing axis against the pads' twist capacity μ·Σ Nₖ·dₖ
//! ([`twist_capacity`], the same bound rapier's twist friction has). Beyond either, or when a
//! finger presses less than the check's force, the object slips: the joint goes and rapier's
//! friction acts, until the object moves with the palm again (slower than [`STICK_SPEED_M_S`]
//! and [`STICK_RATE_RAD_S`] relative to it, and at least [`SLIP_S`] after the release). The
//! torque about the pads' in-plane axes is left to the joint (the pads' normal pressure carries
//! most of it on a flat face).

use crate::math::{from_pose, from_vector, to_pose, Iso};
use crate::scene::{twist_capacity, Gripper};
use nalgebra::{Translation3, Vector3};
use rapier3d::prelude::*;

/// The object sticks again once its centre moves slower than this relative to the palm, m/s.
pub const STICK_SPEED_M_S: f64 = 0.002;
/// ... and it turns slower than this relative to the palm, rad/s.
pub const STICK_RATE_RAD_S: f64 = 0.05;
/// A torque about the closing axis below this never makes the object slip, N·m: the load's
/// estimate from one step's change of velocity is not exact, and a line contact's single solved
/// point has no twist capacity at all (0.1 kg at 1 mm from the axis is 1 mN·m).
pub const TWIST_FLOOR_N_M: f64 = 0.001;
/// The shortest slip before the object may stick again, s.
pub const SLIP_S: f64 = 0.02;

/// The anchor's state in a trial.
#[derive(Debug, Default)]
pub(super) struct GripAnchor {
    /// The joint while the object sticks.
    joint: Option<ImpulseJointHandle>,
    /// Simulated time of the last release, s.
    released_at_s: Option<f64>,
    /// The object's velocity after the last step, m/s.
    velocity: Option<Vector3<f64>>,
    /// The joint came or went in the last update: the next step must update the contacts in
    /// full, so that the pads' friction follows (rapier recycles a resting pair's contacts,
    /// and with them the friction the hook last set).
    refresh: bool,
}

/// What the anchor needs to know of the trial after a step.
pub(super) struct Grip<'a> {
    pub(super) gripper: &'a Gripper,
    pub(super) object: (RigidBodyHandle, ColliderHandle),
    /// The pads' torsion is the uniformly pressed patch's (the scene's `physics.pad_twist_patch`).
    pub(super) patch: bool,
    /// The least finger force of a grip, N (the check's).
    pub(super) min_force_n: f64,
    /// Simulated time, s.
    pub(super) t_s: f64,
}

impl GripAnchor {
    /// Whether the object sticks (the pads' friction with it is then off).
    pub(super) fn sticks(&self) -> bool {
        self.joint.is_some()
    }

    /// Whether the next step must update the contacts in full (and clears it).
    pub(super) fn take_refresh(&mut self) -> bool {
        std::mem::take(&mut self.refresh)
    }

    /// After a step: releases the joint if the grip cannot carry its load, or pins the object
    /// if it moves with the palm.
    pub(super) fn update(&mut self, world: &mut PhysicsWorld, grip: &Grip) {
        let g = grip.gripper;
        let forces = [0, 1].map(|i| g.finger_force_on(world, i, grip.object.1));
        let gripped = forces.iter().all(|&f| f > grip.min_force_n);
        let velocity = from_vector(world.bodies[grip.object.0].linvel());
        match self.joint {
            Some(joint) => {
                if !gripped || !self.within_friction(world, joint, grip, forces) {
                    world.impulse_joints.remove(joint, true);
                    self.joint = None;
                    self.released_at_s = Some(grip.t_s);
                    self.refresh = true;
                }
            }
            None => {
                // The first grip sticks at once (the test above releases it at the next step if
                // the pads cannot carry the load); after a slip, the object sticks again once it
                // moves with the palm.
                let sticks_again = match self.released_at_s {
                    None => true,
                    Some(t) => grip.t_s - t >= SLIP_S - 1e-9 && moves_with_palm(world, g.palm, grip.object.0),
                };
                if gripped && sticks_again {
                    self.joint = Some(pin(world, grip));
                    self.refresh = true;
                }
            }
        }
        self.velocity = Some(velocity);
    }

    /// Whether the load on the grip is inside what the pads' friction can give.
    fn within_friction(&self, world: &PhysicsWorld, joint: ImpulseJointHandle, grip: &Grip, forces: [f64; 2]) -> bool {
        let (Some(j), Some(before)) = (world.impulse_joints.get(joint), self.velocity) else { return true };
        let at =
            from_pose(world.bodies[grip.gripper.palm].position()) * nalgebra::Point3::from(from_vector(j.data.local_frame1.translation));
        let (tangential, twist) = grip_load(world, grip, before, at.coords);
        let mu = pad_friction(world, grip);
        let capacity: f64 = [0, 1].map(|i| twist_capacity(world, grip.gripper.finger_colliders[i], grip.object.1, grip.patch)).iter().sum();
        tangential <= mu * (forces[0] + forces[1]) && twist <= mu * capacity + TWIST_FLOOR_N_M
    }
}

/// The load the pads carry over the last step: the force in the pads' plane and the torque
/// about the closing axis through `at` (the anchor) that move the object as it moved, from its
/// change of velocity (`before`, m/s), gravity, the force applied to it and its contacts with
/// everything but the pads.
/// (rapier's joint impulses are the last substep's, which leaves out the first substep's
/// catch-up with an accelerating palm.)
fn grip_load(world: &PhysicsWorld, grip: &Grip, before: Vector3<f64>, at: Vector3<f64>) -> (f64, f64) {
    let o = &world.bodies[grip.object.0];
    let dt = f64::from(world.integration_parameters.dt);
    let mass = f64::from(o.mass());
    // A force applied to the body (the load ramp's pull, `load_ramp.rs`; none before it) is
    // load the pads need not carry.
    let mut force = mass * ((from_vector(o.linvel()) - before) / dt - from_vector(world.gravity)) - from_vector(o.user_force());
    for pair in world.narrow_phase.contact_pairs_with(grip.object.1) {
        if grip.gripper.finger_colliders.iter().any(|&c| c == pair.collider1 || c == pair.collider2) {
            continue;
        }
        let on_object = from_vector(pair.total_impulse()) / dt;
        force -= if pair.collider2 == grip.object.1 { on_object } else { -on_object };
    }
    let closing = from_pose(world.bodies[grip.gripper.palm].position()).rotation * Vector3::x();
    let tangential = (force - closing * force.dot(&closing)).norm();
    let twist = (from_vector(o.center_of_mass()) - at).cross(&force).dot(&closing).abs();
    (tangential, twist)
}

/// The pads' friction coefficient with the object, combined as rapier combines them.
fn pad_friction(world: &PhysicsWorld, grip: &Grip) -> f64 {
    let (pad, object) = (&world.colliders[grip.gripper.finger_colliders[0]], &world.colliders[grip.object.1]);
    f64::from(CoefficientCombineRule::combine(
        pad.friction(),
        object.friction(),
        pad.friction_combine_rule(),
        object.friction_combine_rule(),
    ))
}

/// Whether the object moves with the palm (its centre and its turn, relative to the palm's).
fn moves_with_palm(world: &PhysicsWorld, palm: RigidBodyHandle, object: RigidBodyHandle) -> bool {
    let (p, o) = (&world.bodies[palm], &world.bodies[object]);
    let centre = from_vector(o.center_of_mass());
    let palm_at = from_vector(p.linvel()) + from_vector(p.angvel()).cross(&(centre - from_vector(p.center_of_mass())));
    let relative = (from_vector(o.linvel()) - palm_at).norm();
    let turn = (from_vector(o.angvel()) - from_vector(p.angvel())).norm();
    relative < STICK_SPEED_M_S && turn < STICK_RATE_RAD_S
}

/// Pins the object to the palm at the centroid of the pads' contacts, the joint's axes the
/// palm's (x the closing axis, left free).
fn pin(world: &mut PhysicsWorld, grip: &Grip) -> ImpulseJointHandle {
    let g = grip.gripper;
    let palm = from_pose(world.bodies[g.palm].position());
    let object = from_pose(world.bodies[grip.object.0].position());
    let at = contact_centroid(world, grip).unwrap_or(object.translation.vector);
    let frame = Iso::from_parts(Translation3::from(at), palm.rotation);
    let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
        .local_frame1(to_pose(&(palm.inverse() * frame)))
        .local_frame2(to_pose(&(object.inverse() * frame)))
        .contacts_enabled(true)
        .build();
    world.impulse_joints.insert(g.palm, grip.object.0, joint, true)
}

/// The centroid of the pads' solved contact points with the object (world), if any.
fn contact_centroid(world: &PhysicsWorld, grip: &Grip) -> Option<Vector3<f64>> {
    let mut points = Vec::new();
    for pad in grip.gripper.finger_colliders {
        let Some(pair) = world.narrow_phase.contact_pair(pad, grip.object.1) else { continue };
        let pose = *world.colliders[pad].position();
        for m in pair.solver_manifolds() {
            points.extend(
                crate::scene::solved_points(m)
                    .map(|p| from_vector(pose.transform_point(if pair.collider1 == pad { p.local_p1 } else { p.local_p2 }))),
            );
        }
    }
    (!points.is_empty()).then(|| points.iter().sum::<Vector3<f64>>() / points.len() as f64)
}
