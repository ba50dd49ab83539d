//! The parallel-jaw gripper: a kinematic palm carried by the wrist and two dynamic fingers on
//! prismatic impulse joints with force-limited motors (kinematic fingers would squeeze with
//! unbounded force). Each finger's inward travel `s` runs from 0 (fully open) to its limit
//! (the 5 mm minimum opening).
//!
//! Gripper frame (the tool centre point): origin midway between the finger tips, z along
//! the approach (palm → object), x along the closing axis.

use super::contact_force::pair_normal_impulse;
use super::spec::{ForceReadout, GripperSpec, PhysicsSpec};
use super::ARM_GROUP;
use crate::math::{to_pose, Iso};
use nalgebra::{Translation3, Vector3};
use rapier3d::prelude::*;

/// Handles and geometry of a built gripper.
#[derive(Debug, Clone)]
pub struct Gripper {
    /// The palm (kinematic).
    pub palm: RigidBodyHandle,
    /// The palm's collider.
    pub palm_collider: ColliderHandle,
    /// The two fingers, `[-x side, +x side]` (dynamic).
    pub fingers: [RigidBodyHandle; 2],
    /// Their colliders.
    pub finger_colliders: [ColliderHandle; 2],
    /// Their prismatic joints to the palm.
    pub joints: [ImpulseJointHandle; 2],
    /// Palm pose relative to the gripper frame.
    pub palm_offset: Iso,
    /// Largest inward travel of each finger, m.
    pub max_travel_m: f64,
    /// Finger pad half-opening at full open, m.
    half_open_m: f64,
    thickness_m: f64,
    length_m: f64,
    /// Which contact points the force readouts add up (the scene's `physics.force_readout`).
    readout: ForceReadout,
}

/// Motor stiffness of a finger's position servo, N/m (force-based model).
const SERVO_STIFFNESS: f32 = 4000.0;
/// Motor damping of a finger's position servo, N·s/m.
const SERVO_DAMPING: f32 = 40.0;

impl Gripper {
    /// Builds the gripper open, with its frame at `pose` (world); its pads' friction combines
    /// with an object's and its force readouts read contacts as `physics` says.
    pub fn build(world: &mut PhysicsWorld, spec: &GripperSpec, physics: &PhysicsSpec, pose: &Iso) -> Self {
        let mm = 1e-3;
        let half_open = spec.max_opening_mm * mm / 2.0;
        let thickness = spec.finger_thickness_mm * mm;
        let length = spec.finger_length_mm * mm;
        let palm_size = spec.palm_size_mm.map(|v| v * mm);
        let palm_offset =
            Iso::from_parts(Translation3::new(0.0, 0.0, -(length + palm_size[2] / 2.0)), nalgebra::UnitQuaternion::identity());
        let max_travel = (spec.max_opening_mm - spec.min_opening_mm) * mm / 2.0;

        let palm_pose = pose * palm_offset;
        let palm = world.insert_body(RigidBodyBuilder::kinematic_position_based().pose(to_pose(&palm_pose)).can_sleep(false));
        let palm_collider = world.insert_collider(
            ColliderBuilder::cuboid((palm_size[0] / 2.0) as f32, (palm_size[1] / 2.0) as f32, (palm_size[2] / 2.0) as f32).friction(0.5),
            Some(palm),
        );
        let mut fingers = Vec::new();
        let mut colliders = Vec::new();
        let mut joints = Vec::new();
        for side in [-1.0f64, 1.0] {
            // Finger centre in the gripper frame, fully open.
            let centre = Vector3::new(side * (half_open + thickness / 2.0), 0.0, -length / 2.0);
            let finger_pose = pose * Translation3::from(centre);
            let body = world.insert_body(RigidBodyBuilder::dynamic().pose(to_pose(&finger_pose)).can_sleep(false).ccd_enabled(false));
            let volume = thickness * spec.finger_width_mm * mm * length;
            let collider = world.insert_collider(
                ColliderBuilder::cuboid((thickness / 2.0) as f32, (spec.finger_width_mm * mm / 2.0) as f32, (length / 2.0) as f32)
                    .density((spec.finger_mass_kg / volume) as f32)
                    .friction(spec.pad_friction as f32)
                    .friction_combine_rule(physics.pad_friction_combine.rule())
                    .active_hooks(if physics.pad_twist_patch || physics.grip_anchor {
                        ActiveHooks::MODIFY_SOLVER_CONTACTS
                    } else {
                        ActiveHooks::empty()
                    })
                    .collision_groups(InteractionGroups::new(Group::ALL, Group::ALL.difference(ARM_GROUP), InteractionTestMode::And)),
                Some(body),
            );
            // Anchor on the palm: the finger centre expressed in the palm frame.
            let anchor = palm_offset.inverse_transform_point(&centre.into()).coords;
            let inward = Vector::new(-side as f32, 0.0, 0.0);
            let joint = PrismaticJointBuilder::new(inward)
                .local_anchor1(Vector::new(anchor.x as f32, anchor.y as f32, anchor.z as f32))
                .local_anchor2(Vector::ZERO)
                .limits([-0.001, (max_travel + 0.001) as f32])
                .motor_model(MotorModel::ForceBased)
                .motor_position(0.0, SERVO_STIFFNESS, SERVO_DAMPING)
                .motor_max_force(spec.motor_force_limit_n as f32)
                .contacts_enabled(false);
            let handle = world.impulse_joints.insert(palm, body, joint, true);
            fingers.push(body);
            colliders.push(collider);
            joints.push(handle);
        }
        Gripper {
            palm,
            palm_collider,
            fingers: [fingers[0], fingers[1]],
            finger_colliders: [colliders[0], colliders[1]],
            joints: [joints[0], joints[1]],
            palm_offset,
            max_travel_m: max_travel,
            half_open_m: half_open,
            thickness_m: thickness,
            length_m: length,
            readout: physics.force_readout,
        }
    }

    /// Drives the palm so that the gripper frame reaches `pose` at the end of the next step.
    pub fn drive(&self, world: &mut PhysicsWorld, pose: &Iso) {
        let palm_pose = pose * self.palm_offset;
        world.bodies[self.palm].set_next_kinematic_position(to_pose(&palm_pose));
    }

    /// Finger `i`'s centre in the gripper frame, fully open (where its servo holds it
    /// before the close).
    fn open_finger(&self, i: usize) -> Translation3<f64> {
        let side = if i == 0 { -1.0 } else { 1.0 };
        Translation3::new(side * (self.half_open_m + self.thickness_m / 2.0), 0.0, -self.length_m / 2.0)
    }

    /// The palm's and the open fingers' bodies and their poses (world) with the gripper
    /// frame at `pose`: where they are when the gripper moves through free space.
    pub fn open_poses(&self, pose: &Iso) -> [(RigidBodyHandle, Iso); 3] {
        [(self.palm, pose * self.palm_offset), (self.fingers[0], pose * self.open_finger(0)), (self.fingers[1], pose * self.open_finger(1))]
    }

    /// Puts the palm and the open fingers at the gripper frame `pose`, the fingers moving
    /// with the velocity of a gripper that came from `previous` in `dt_s` (the palm is
    /// kinematic: its next drive gives its velocity). For the end of a glide.
    pub fn place_open(&self, world: &mut PhysicsWorld, pose: &Iso, previous: &Iso, dt_s: f64) {
        world.bodies[self.palm].set_position(to_pose(&(pose * self.palm_offset)), true);
        for i in 0..2 {
            let (now, before) = (pose * self.open_finger(i), previous * self.open_finger(i));
            let linvel = (now.translation.vector - before.translation.vector) / dt_s;
            let angvel = (now.rotation * before.rotation.inverse()).scaled_axis() / dt_s;
            let body = &mut world.bodies[self.fingers[i]];
            body.set_position(to_pose(&now), true);
            body.set_linvel(crate::math::to_vector(&linvel), true);
            body.set_angvel(crate::math::to_vector(&angvel), true);
        }
    }

    /// Sets finger `i`'s servo target travel (m) and force limit (N).
    pub fn command(&self, world: &mut PhysicsWorld, i: usize, travel_m: f64, max_force_n: f64) {
        if let Some(j) = world.impulse_joints.get_mut(self.joints[i], true) {
            j.data.set_motor_position(JointAxis::LinX, travel_m as f32, SERVO_STIFFNESS, SERVO_DAMPING);
            j.data.set_motor_max_force(JointAxis::LinX, max_force_n as f32);
        }
    }

    /// Finger `i`'s current inward travel, m, measured from the palm.
    pub fn travel(&self, world: &PhysicsWorld, i: usize) -> f64 {
        let palm = crate::math::from_pose(world.bodies[self.palm].position());
        let finger = crate::math::from_vector(world.bodies[self.fingers[i]].translation());
        let local = (palm * self.palm_offset.inverse()).inverse_transform_point(&finger.into());
        let side = if i == 0 { -1.0 } else { 1.0 };
        self.half_open_m + self.thickness_m / 2.0 - side * local.x
    }

    /// The distance between the finger pads, m.
    pub fn opening(&self, world: &PhysicsWorld) -> f64 {
        2.0 * self.half_open_m - self.travel(world, 0) - self.travel(world, 1)
    }

    /// Which contact points the force readouts add up.
    pub fn readout(&self) -> ForceReadout {
        self.readout
    }

    /// Finger length, m.
    pub fn finger_length(&self) -> f64 {
        self.length_m
    }

    /// The normal force finger `i` exerts on `other` over the last step, N.
    pub fn finger_force_on(&self, world: &PhysicsWorld, i: usize, other: ColliderHandle) -> f64 {
        let dt = f64::from(world.integration_parameters.dt);
        world.narrow_phase.contact_pair(self.finger_colliders[i], other).map_or(0.0, |p| pair_normal_impulse(p, self.readout) / dt)
    }

    /// The total normal force on `collider` from anything outside the gripper, N.
    pub fn external_force(&self, world: &PhysicsWorld, collider: ColliderHandle) -> f64 {
        let dt = f64::from(world.integration_parameters.dt);
        let own = [self.palm_collider, self.finger_colliders[0], self.finger_colliders[1]];
        world
            .narrow_phase
            .contact_pairs_with(collider)
            .filter(|p| !(own.contains(&p.collider1) && own.contains(&p.collider2)))
            .map(|p| pair_normal_impulse(p, self.readout) / dt)
            .sum()
    }
}

/// The axis the fingers of a gripper whose frame is at `pose` close along: the unit vector from
/// the −x finger to the +x finger of the trial's gripper built open there (world frame). What
/// a picture of a grasp must agree with (`shape::closing_axis` is its closed form).
pub fn finger_axis(spec: &GripperSpec, pose: &Iso) -> Vector3<f64> {
    let mut world = PhysicsWorld::new();
    let gripper = Gripper::build(&mut world, spec, &PhysicsSpec::default(), pose);
    let at = |i: usize| crate::math::from_vector(world.bodies[gripper.fingers[i]].translation());
    (at(1) - at(0)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::{approach_rotation, closing_axis};

    #[test]
    fn the_fingers_close_along_the_action_frames_closing_axis() {
        let spec = crate::scene::SceneSpec::embedded().gripper;
        for yaw_deg in [0.0f64, 25.0, -70.0] {
            for theta in [0.0, 30.0, 60.0, 90.0] {
                for phi in [0.0, 30.0, 60.0] {
                    let rotation = approach_rotation(yaw_deg.to_radians(), theta, phi);
                    let pose = Iso::from_parts(Translation3::new(0.1, -0.2, 0.3), rotation);
                    let fingers = finger_axis(&spec, &pose);
                    let closing = Vector3::from(closing_axis(yaw_deg.to_radians(), theta, phi));
                    // f32 body positions: agreement to about 1e-6.
                    assert!((fingers - closing).norm() < 1e-5, "yaw {yaw_deg} θ {theta} φ {phi}: {fingers:?} vs {closing:?}");
                }
            }
        }
    }
}
