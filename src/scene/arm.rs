//! The grasping arm in the world: a PUMA 560 whose links are kinematic capsules placed from
//! the joint angles every step, so an arm that sweeps into the object pushes it, and one
//! that meets the table is seen. It carries the gripper (it is the trial's [`Carrier`]).

use super::spec::{ArmSpec, GripperSpec};
use super::{body_type, interacts, Carrier, CarrierParts, CarrierStop, Reach, ARM_GROUP};
use crate::math::{to_pose, Iso};
use crate::robot::{JointMove, Puma560};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rapier3d::parry::bounding_volume::{Aabb, BoundingVolume};
use rapier3d::prelude::*;
use std::cell::Cell;

/// Largest joint change between two steps of a Cartesian path before it counts as a jump
/// to another IK branch, rad.
const MAX_JOINT_STEP_RAD: f64 = 0.25;

/// How near a link may come to anything it could touch before it is simulated, m (beyond
/// what that thing can travel in the step): ten times rapier's contact prediction distance
/// in the lab scene, and more than a link moves in a step. A scene of a larger length unit
/// gets twice its prediction distance instead ([`link_margin`]).
const LINK_MARGIN_M: f32 = 0.02;

/// The margin of the link gate in `world`: [`LINK_MARGIN_M`], or twice rapier's contact
/// prediction distance where that is more, so that no contact can begin on a disabled link
/// whatever the scene's length unit.
fn link_margin(world: &PhysicsWorld) -> f32 {
    LINK_MARGIN_M.max(2.0 * world.integration_parameters.prediction_distance())
}

/// The colliders in `world` an arm link could touch: rapier computes contacts between them
/// and a kinematic link (collision groups, active collision types), the links themselves,
/// the pedestal and sensors aside.
fn touchable_by_links(world: &PhysicsWorld, links: &[ColliderHandle], pedestal: ColliderHandle) -> Vec<ColliderHandle> {
    // Every link has the same collision groups and active collision types.
    let link = &world.colliders[links[0]];
    let touches = |c: &Collider| interacts(link, RigidBodyType::KinematicPositionBased, c, body_type(world, c));
    world.colliders.iter().filter(|(h, c)| !links.contains(h) && *h != pedestal && !c.is_sensor() && touches(c)).map(|(h, _)| h).collect()
}

/// The box that collider `h` stays within over the next step of `dt_s`: its box now,
/// loosened by how far its body's velocity takes any of its points in that time.
fn reach_in_a_step(world: &PhysicsWorld, h: ColliderHandle, dt_s: f32) -> Aabb {
    let c = &world.colliders[h];
    let aabb = c.compute_aabb();
    let Some(body) = c.parent().map(|b| &world.bodies[b]) else { return aabb };
    let radius = aabb.half_extents().length() + (aabb.center() - body.center_of_mass()).length();
    aabb.loosened((body.linvel().length() + body.angvel().length() * radius) * dt_s)
}

/// A PUMA 560 in the scene.
pub struct ArmRig {
    /// The kinematics (base in the world, tool = the gripper frame on the flange).
    pub puma: Puma560,
    /// The current joint positions, rad.
    pub q: [f64; 6],
    /// One kinematic body per moving link 1..6, posed at DH frame i.
    links: Vec<RigidBodyHandle>,
    link_colliders: Vec<ColliderHandle>,
    pedestal: ColliderHandle,
    table: ColliderHandle,
    /// The last IK problem solved (gripper pose, joints it started from) and its answer:
    /// a gripper held still asks the same question every step (the close, the hold).
    last_solve: Cell<Option<Solved>>,
    /// The joints the links were last sent to with [`Carrier::follow`]: a still arm keeps
    /// its links where they are (no kinematic target to set, and nothing for rapier to
    /// update), as they would stay anyway.
    placed: Option<[u64; 6]>,
    /// The joint-space move to the stand-off, tick by tick: the gripper pose of each tick
    /// (forward kinematics of its joints), the joints themselves and the link frames, so
    /// that following the move takes the planned joints instead of solving the IK of their
    /// own pose again, and places the links without their forward kinematics again.
    plan: Vec<Waypoint>,
    /// The plan's tick asked for last (a tick may be asked for twice: by a glide, then by
    /// the step that ends it).
    plan_tick: Cell<usize>,
    /// What the links could touch, listed at the first step (when the scene is complete).
    touchable: Option<Vec<ColliderHandle>>,
    /// Whether each link's body is simulated ([`ArmRig::place_links`]).
    live: [bool; 6],
    /// The links' poses at the current joints (world), as last sent.
    link_poses: [Pose; 6],
    /// Where each of `touchable` can be within the step ([`reach_in_a_step`]), kept between
    /// steps so that the step loop does not allocate.
    reaches: Vec<Aabb>,
}

/// One tick of a planned joint-space move ([`ArmRig::plan`]).
#[derive(Debug, Clone, Copy)]
struct Waypoint {
    /// The gripper pose (world).
    pose: Iso,
    /// The joints, rad.
    q: [f64; 6],
    /// The DH frames 0..6 at `q` (world), as [`Puma560::link_frames`] gives them.
    frames: [Iso; 7],
}

/// One IK problem and its answer ([`ArmRig::solve`]).
#[derive(Debug, Clone, Copy)]
struct Solved {
    /// The gripper pose asked for.
    pose: Iso,
    /// The joints it started from, rad.
    from: [f64; 6],
    /// The answer, rad.
    q: [f64; 6],
}

/// Whether two poses are the same to the bit (so that IK on them gives the same answer:
/// `==` would take −0 for +0, which `atan2` tells apart).
fn same_bits(a: &Iso, b: &Iso) -> bool {
    let bits = |p: &Iso| {
        let (t, r) = (p.translation.vector, p.rotation.coords);
        [t.x, t.y, t.z, r.x, r.y, r.z, r.w].map(f64::to_bits)
    };
    bits(a) == bits(b)
}

/// The gripper frame (tool centre point) in the flange frame: along the flange z axis, past
/// the flange offset, the palm and the fingers.
pub fn tool_transform(gripper: &GripperSpec) -> Iso {
    let reach = (gripper.flange_offset_mm + gripper.palm_size_mm[2] + gripper.finger_length_mm) * 1e-3;
    Iso::from_parts(Translation3::new(0.0, 0.0, reach), UnitQuaternion::identity())
}

impl ArmRig {
    /// Builds the arm at its home configuration. `table` is watched for arm collisions.
    pub fn build(world: &mut PhysicsWorld, spec: &ArmSpec, gripper: &GripperSpec, table: ColliderHandle) -> Self {
        let base = Iso::from_parts(
            Translation3::new(spec.base_xyz_m[0], spec.base_xyz_m[1], spec.base_xyz_m[2]),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), spec.base_yaw_deg.to_radians()),
        );
        let puma = Puma560::new().base(base).tool(tool_transform(gripper));
        let q = spec.home_deg.map(f64::to_radians);
        let frames = puma.link_frames(&q);
        let r = spec.link_radius_m as f32;
        // The pedestal: from the floor up to the shoulder.
        let floor_z = -0.75f32;
        let b = spec.base_xyz_m.map(|v| v as f32);
        // The links never test contacts with it: the lower ones always touch it, and nothing
        // reads those contacts (the arm's own fixed part, like a joint's housing).
        let pedestal = world.insert_collider(
            ColliderBuilder::capsule_z((b[2] - floor_z) / 2.0, r)
                .translation(Vector::new(b[0], b[1], (b[2] + floor_z) / 2.0))
                .collision_groups(InteractionGroups::new(Group::ALL, Group::ALL.difference(ARM_GROUP), InteractionTestMode::And)),
            None,
        );
        let mut links = Vec::new();
        let mut link_colliders = Vec::new();
        for (i, row) in puma.dh().iter().enumerate() {
            let body = world.insert_body(RigidBodyBuilder::kinematic_position_based().pose(to_pose(&frames[i + 1])));
            // The previous frame's origin is fixed in this link's frame: (−a, −d·sin α, −d·cos α).
            let back = Vector::new(-row.a as f32, (-row.d * row.alpha.sin()) as f32, (-row.d * row.alpha.cos()) as f32);
            let shape = if back.length() > 1e-6 {
                ColliderBuilder::capsule_from_endpoints(Vector::ZERO, back, r)
            } else {
                ColliderBuilder::ball(r * 0.9)
            };
            let collider = world.insert_collider(
                shape
                    .active_collision_types(ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED)
                    .collision_groups(InteractionGroups::new(ARM_GROUP, Group::ALL, InteractionTestMode::And)),
                Some(body),
            );
            links.push(body);
            link_colliders.push(collider);
        }
        ArmRig {
            puma,
            q,
            links,
            link_colliders,
            pedestal,
            table,
            last_solve: Cell::new(None),
            placed: None,
            plan: Vec::new(),
            plan_tick: Cell::new(0),
            touchable: None,
            live: [true; 6],
            link_poses: std::array::from_fn(|i| to_pose(&frames[i + 1])),
            reaches: Vec::new(),
        }
    }

    /// The gripper pose at the current joints (world).
    pub fn gripper_pose(&self) -> Iso {
        self.puma.world_pose(&self.q)
    }

    /// Sends the links toward their poses at the current joints (`moved`: the joints changed
    /// since the last call), each simulated only while it is near something it could touch.
    ///
    /// A link farther than [`link_margin`] from everything it could touch, beyond how far
    /// that thing can travel in the step, can have no contact in the step (rapier predicts
    /// contacts 2 mm ahead in the lab scene), so its body is disabled and only posed; the
    /// first step it comes nearer, it is enabled where it stands. Rapier then keeps neither its
    /// broad-phase entry nor its body in the step (six kinematic links cost more than a tenth
    /// of a held step), and nothing it computes changes. Checked every step, the arm still or
    /// not, since the object can move toward a still arm.
    fn place_links(&mut self, world: &mut PhysicsWorld, moved: bool) {
        if moved {
            let frames = self.puma.link_frames(&self.q);
            self.link_poses = std::array::from_fn(|i| to_pose(&frames[i + 1]));
        }
        let dt = world.integration_parameters.dt;
        let margin = link_margin(world);
        let touchable = self.touchable.get_or_insert_with(|| touchable_by_links(world, &self.link_colliders, self.pedestal));
        self.reaches.clear();
        self.reaches.extend(touchable.iter().map(|&h| reach_in_a_step(world, h, dt)));
        for (i, &h) in self.links.iter().enumerate() {
            let pose = self.link_poses[i];
            let aabb = world.colliders[self.link_colliders[i]].shape().compute_aabb(&pose).loosened(margin);
            let near = self.reaches.iter().any(|o| aabb.intersects(o));
            let body = &mut world.bodies[h];
            let enabled = near && !self.live[i];
            if near != self.live[i] {
                body.set_enabled(near);
                self.live[i] = near;
            }
            if near && (moved || enabled) {
                body.set_next_kinematic_position(pose);
            } else if !near && moved {
                body.set_position(pose, false);
            }
        }
    }

    /// Whether a link touches the table.
    fn hits_table(&self, world: &PhysicsWorld) -> Option<usize> {
        self.link_colliders.iter().position(|&c| world.narrow_phase.contact_pair(c, self.table).is_some_and(|p| p.has_any_active_contact()))
    }
}

impl ArmRig {
    /// The joints for the gripper at `pose`: the planned move's own where `pose` is one of its
    /// ticks, else the IK solution nearest the current joints; `Err` if none is within the
    /// limits or it is a jump to another branch.
    fn solve(&self, pose: &Iso) -> Result<[f64; 6], CarrierStop> {
        match self.planned(pose) {
            Some(w) => self.checked_step(w.q, pose),
            None => self.solve_ik(pose),
        }
    }

    /// [`solve`](Self::solve) for a pose off the planned move: the IK (or the memo of the
    /// last identical question).
    fn solve_ik(&self, pose: &Iso) -> Result<[f64; 6], CarrierStop> {
        let start = self.q.map(f64::to_bits);
        if let Some(last) = self.last_solve.get() {
            if same_bits(&last.pose, pose) && last.from.map(f64::to_bits) == start {
                return Ok(last.q);
            }
        }
        let q = self.puma.nearest_solution(&self.puma.to_base(pose), &self.q).ok_or_else(|| {
            CarrierStop::Unreachable(format!(
                "no joint solution within the limits for the gripper at ({:.3}, {:.3}, {:.3}) m",
                pose.translation.x, pose.translation.y, pose.translation.z
            ))
        })?;
        let q = self.checked_step(q, pose)?;
        self.last_solve.set(Some(Solved { pose: *pose, from: self.q, q }));
        Ok(q)
    }

    /// `q` if it is no jump from the current joints to another IK branch.
    fn checked_step(&self, q: [f64; 6], pose: &Iso) -> Result<[f64; 6], CarrierStop> {
        let jump = q.iter().zip(&self.q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        if jump > MAX_JOINT_STEP_RAD {
            return Err(CarrierStop::Unreachable(format!(
                "the path needs a {jump:.2} rad joint jump (another IK branch) at ({:.3}, {:.3}, {:.3}) m",
                pose.translation.x, pose.translation.y, pose.translation.z
            )));
        }
        Ok(q)
    }

    /// The planned tick of the move at `pose`, if `pose` is (to the bit) the pose of the tick
    /// asked for last or of the one after it.
    fn planned(&self, pose: &Iso) -> Option<&Waypoint> {
        let tick = self.plan_tick.get();
        let found = (tick..(tick + 2).min(self.plan.len())).find(|&k| same_bits(&self.plan[k].pose, pose))?;
        self.plan_tick.set(found);
        Some(&self.plan[found])
    }
}

impl Carrier for ArmRig {
    fn start_pose(&self, _pregrasp: &Iso) -> Iso {
        self.gripper_pose()
    }

    fn plan_move(&mut self, pregrasp: &Iso, steps: usize) -> Result<Vec<Iso>, CarrierStop> {
        let goal = self
            .puma
            .nearest_solution(&self.puma.to_base(pregrasp), &self.q)
            .ok_or_else(|| CarrierStop::Unreachable("the stand-off pose is outside the arm's workspace or joint limits".into()))?;
        let joint_move = JointMove::new(self.q, goal, 1.0).map_err(|e| CarrierStop::Unreachable(e.to_string()))?;
        self.plan = (1..=steps)
            .map(|k| {
                let q = joint_move.sample(k as f64 / steps as f64);
                let (pose, frames) = self.puma.world_pose_and_link_frames(&q);
                Waypoint { pose, q, frames }
            })
            .collect();
        self.plan_tick.set(0);
        Ok(self.plan.iter().map(|w| w.pose).collect())
    }

    fn follow(&mut self, world: &mut PhysicsWorld, pose: &Iso) -> Result<(), CarrierStop> {
        if let Some(link) = self.hits_table(world) {
            return Err(CarrierStop::Collision(format!("link {} of the arm hit the table", link + 1)));
        }
        self.q = self.solve(pose)?;
        let q = Some(self.q.map(f64::to_bits));
        let moved = self.placed != q;
        self.place_links(world, moved);
        self.placed = q;
        Ok(())
    }

    fn reach(&self, pose: &Iso) -> Result<Reach, CarrierStop> {
        let (q, frames) = match self.planned(pose) {
            Some(w) => (self.checked_step(w.q, pose)?, w.frames),
            None => {
                let q = self.solve_ik(pose)?;
                (q, self.puma.link_frames(&q))
            }
        };
        Ok(Reach { joints: q.to_vec(), bodies: self.links.iter().enumerate().map(|(i, &h)| (h, frames[i + 1])).collect() })
    }

    fn adopt(&mut self, reach: &Reach) {
        if let Ok(q) = <[f64; 6]>::try_from(reach.joints.as_slice()) {
            self.q = q;
        }
    }

    fn place(&mut self, world: &mut PhysicsWorld) {
        self.placed = None;
        let frames = self.puma.link_frames(&self.q);
        for (i, &h) in self.links.iter().enumerate() {
            world.bodies[h].set_position(to_pose(&frames[i + 1]), true);
        }
    }

    fn parts(&self) -> CarrierParts {
        CarrierParts {
            bodies: self.links.iter().enumerate().map(|(i, &h)| (format!("link_{}", i + 1), h)).collect(),
            fixed: vec![("pedestal".into(), self.pedestal)],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::spec::SceneSpec;

    #[test]
    fn a_repeated_ik_question_gets_the_answer_a_fresh_solve_gives() {
        let spec = SceneSpec::embedded();
        let mut world = PhysicsWorld::new();
        let table = world.insert_collider(ColliderBuilder::cuboid(0.6, 0.45, 0.025), None);
        let mut rig = ArmRig::build(&mut world, &spec.grasp_arm, &spec.gripper, table);
        let pose = Translation3::new(0.01, -0.02, -0.05) * rig.gripper_pose();
        for _ in 0..4 {
            let fresh = rig.puma.nearest_solution(&rig.puma.to_base(&pose), &rig.q).unwrap();
            let q = rig.solve(&pose).unwrap();
            assert_eq!(q.map(f64::to_bits), fresh.map(f64::to_bits));
            // The second time from the same joints the memo answers.
            assert_eq!(rig.solve(&pose).unwrap().map(f64::to_bits), fresh.map(f64::to_bits));
            rig.q = q;
        }
        assert!(rig.last_solve.get().is_some());
    }

    #[test]
    fn a_link_is_simulated_only_while_something_it_could_touch_is_near() {
        let spec = SceneSpec::embedded();
        let mut world = PhysicsWorld::new();
        let table = world.insert_collider(ColliderBuilder::cuboid(0.6, 0.45, 0.025).translation(Vector::new(0.0, 0.0, -5.0)), None);
        let mut rig = ArmRig::build(&mut world, &spec.grasp_arm, &spec.gripper, table);
        let far = Vector::new(5.0, 5.0, 5.0);
        let ball = world.insert_body(RigidBodyBuilder::dynamic().translation(far).gravity_scale(0.0));
        let ball_collider = world.insert_collider(ColliderBuilder::ball(0.02), Some(ball));
        let home = rig.gripper_pose();
        rig.follow(&mut world, &home).unwrap();
        assert_eq!(rig.live, [false; 6], "nothing near the arm at home but its pedestal");
        assert!(rig.links.iter().all(|&h| !world.bodies[h].is_enabled()));

        // The ball just beside the forearm's capsule (link 3 ends at the wrist centre).
        let wrist = world.bodies[rig.links[3]].translation();
        world.bodies[ball].set_translation(wrist + Vector::new(0.0, 0.0, spec.grasp_arm.link_radius_m as f32 + 0.021), true);
        // (A step moves the ball's collider with its body, as every step of a trial does.)
        world.step();
        rig.follow(&mut world, &home).unwrap();
        assert!(rig.live[3] && world.bodies[rig.links[3]].is_enabled(), "{:?}", rig.live);
        assert!(!rig.live[0], "the base link is far from the wrist: {:?}", rig.live);
        world.step();
        assert!(world.narrow_phase.contact_pair(rig.link_colliders[3], ball_collider).is_some(), "the enabled link is in the physics");

        world.bodies[ball].set_translation(far, true);
        world.bodies[ball].set_linvel(Vector::ZERO, true);
        world.step();
        rig.follow(&mut world, &home).unwrap();
        assert_eq!(rig.live, [false; 6], "the ball gone, the links are only posed again");
    }

    #[test]
    fn the_link_gate_keeps_clear_of_rapiers_contact_prediction_at_any_length_unit() {
        let mut world = PhysicsWorld::new();
        world.integration_parameters.length_unit = 0.1;
        assert_eq!(link_margin(&world), LINK_MARGIN_M, "the lab scene: 2 mm prediction");
        world.integration_parameters.length_unit = 5.0;
        let predicted = world.integration_parameters.prediction_distance();
        assert!(predicted > LINK_MARGIN_M && link_margin(&world) == 2.0 * predicted);
    }
}
