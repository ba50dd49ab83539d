//! The grasp trial (the paper's section 3.1 and figure 6): settle the object, move to a
//! stand-off, approach the visual centroid along (θ, φ) with a guard, close each finger
//! until it meets a force threshold or the 5 mm minimum, lift, hold, and check the normal
//! force on both fingers.

use crate::math::{from_pose, from_vector, Iso};
use crate::scene::spec::SceneSpec;
use crate::scene::{ArmRig, Gripper, ObjectGeometry, Placement, Scene};
use crate::shape::axis_angle;
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use serde::Serialize;
use std::time::Instant;

/// How a trial ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "outcome")]
pub enum TrialOutcome {
    /// Both fingers press the lifted object harder than the check threshold.
    Success,
    /// The arm cannot reach a pose on the path (the phase and the reason).
    Unreachable {
        /// Why.
        reason: String,
    },
    /// The approach was stopped by a collision of the palm or a finger, and no grasp followed.
    ApproachCollision,
    /// An arm link hit the table (which link, and where).
    ArmCollision {
        /// What hit what.
        reason: String,
    },
    /// The fingers closed on nothing.
    EmptyClose,
    /// The object was gripped but moved in the grasp and was not held at the check.
    Slipped,
    /// The object was gripped but fell back during the lift or hold.
    Dropped,
    /// The simulation broke down (NaN, a quarantined body, a runaway velocity).
    PhysicsInvalid {
        /// What went wrong.
        reason: String,
    },
}

impl TrialOutcome {
    /// The outcome's name (`Success`, `EmptyClose`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            TrialOutcome::Success => "Success",
            TrialOutcome::Unreachable { .. } => "Unreachable",
            TrialOutcome::ApproachCollision => "ApproachCollision",
            TrialOutcome::ArmCollision { .. } => "ArmCollision",
            TrialOutcome::EmptyClose => "EmptyClose",
            TrialOutcome::Slipped => "Slipped",
            TrialOutcome::Dropped => "Dropped",
            TrialOutcome::PhysicsInvalid { .. } => "PhysicsInvalid",
        }
    }
    /// `true` for a successful grasp.
    pub fn is_success(&self) -> bool {
        *self == TrialOutcome::Success
    }
}

/// Everything measured in a trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialReport {
    /// How it ended.
    #[serde(flatten)]
    pub outcome: TrialOutcome,
    /// Normal force of each finger on the object at the check, N.
    pub finger_forces_n: [f64; 2],
    /// Distance between the finger pads at the check, m.
    pub final_gap_m: f64,
    /// Rise of the object's centre from its settled height, m.
    pub lift_m: f64,
    /// Motion of the object relative to the gripper from the end of the close to the check, m.
    pub slip_m: f64,
    /// Whether the guarded approach stopped early.
    pub approach_stopped_early: bool,
    /// How far the object's centre moved before the fingers closed (pushed by the arm or the
    /// approaching gripper), m.
    pub pushed_m: f64,
    /// How far the object turned about the vertical before the fingers closed, degrees.
    pub pushed_yaw_deg: f64,
    /// How far the object turned about the vertical while the fingers closed (a squeeze
    /// aligning it with the jaws), degrees.
    pub turned_in_close_deg: f64,
    /// Whether each finger touched the object while closing.
    pub touched: [bool; 2],
    /// The true action frame of the object once it had settled, before the gripper came.
    pub settled_frame: ActionFrame,
    /// Simulated time, s.
    pub sim_s: f64,
    /// Physics steps taken.
    pub steps: usize,
    /// Wall time of the trial, ms.
    pub wall_ms: f64,
    /// Finger forces on the object over time: `[t_s, left_n, right_n]`, every few steps.
    pub force_trace: Vec<[f64; 3]>,
}

/// One frame of a replay: the time and every body's pose `[x, y, z, qw, qx, qy, qz]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayFrame {
    /// Simulated time, s.
    pub t_s: f64,
    /// Body name → pose.
    pub bodies: Vec<(String, [f64; 7])>,
}

/// The gripper's orientation for approach (θ, φ) in an object frame whose yaw is `yaw_rad`:
/// starting straight down with the fingers closing along the object's w axis, then
/// `Rz(θ)·Rx(φ)` in the object frame (the kinematic oracle's default reading).
pub fn approach_rotation(yaw_rad: f64, theta_deg: f64, phi_deg: f64) -> UnitQuaternion<f64> {
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta_deg.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), phi_deg.to_radians())
        * down
}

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

/// A trial in progress.
struct Run<'a> {
    spec: &'a SceneSpec,
    scene: Scene,
    gripper: Gripper,
    carrier: &'a mut dyn Carrier,
    pose: Iso,
    steps: usize,
    trace: Vec<[f64; 3]>,
    replay: Option<&'a mut Vec<ReplayFrame>>,
}

/// Why a phase ended the trial early.
enum Stop {
    Carrier(CarrierStop),
    Invalid(String),
}

/// Steps between samples of the force trace and the replay.
const TRACE_EVERY: usize = 5;

impl Run<'_> {
    fn dt(&self) -> f64 {
        self.spec.integration.dt_s
    }

    /// One physics step with the gripper sent to `pose`.
    fn step_to(&mut self, pose: Iso) -> Result<(), Stop> {
        self.carrier.follow(&mut self.scene.world, &pose).map_err(Stop::Carrier)?;
        self.gripper.drive(&mut self.scene.world, &pose);
        self.pose = pose;
        self.scene.world.step();
        self.steps += 1;
        self.check_health()?;
        if self.steps % TRACE_EVERY == 0 {
            let f = self.object_forces();
            self.trace.push([self.steps as f64 * self.dt(), f[0], f[1]]);
            self.record_frame();
        }
        Ok(())
    }

    fn object_forces(&self) -> [f64; 2] {
        let o = self.scene.object.1;
        [self.gripper.finger_force_on(&self.scene.world, 0, o), self.gripper.finger_force_on(&self.scene.world, 1, o)]
    }

    fn check_health(&self) -> Result<(), Stop> {
        let w = &self.scene.world;
        if !w.quarantine().is_empty() {
            return Err(Stop::Invalid(format!("{} body(ies) quarantined after a non-finite state", w.quarantine().bodies().len())));
        }
        let max_speed = self.spec.trial.max_body_speed_m_s;
        for (name, h) in
            [("object", self.scene.object.0), ("left finger", self.gripper.fingers[0]), ("right finger", self.gripper.fingers[1])]
        {
            body_health(w, name, h, max_speed).map_err(Stop::Invalid)?;
        }
        Ok(())
    }

    fn record_frame(&mut self) {
        let Some(frames) = self.replay.as_deref_mut() else { return };
        let w = &self.scene.world;
        let named = [
            ("object", self.scene.object.0),
            ("foam", self.scene.foam.0),
            ("palm", self.gripper.palm),
            ("finger_left", self.gripper.fingers[0]),
            ("finger_right", self.gripper.fingers[1]),
        ];
        let bodies = named
            .iter()
            .map(|(n, h)| {
                let p = from_pose(w.bodies[*h].position());
                let t = p.translation.vector;
                let q = p.rotation.quaternion();
                (n.to_string(), [t.x, t.y, t.z, q.w, q.i, q.j, q.k])
            })
            .collect();
        frames.push(ReplayFrame { t_s: self.steps as f64 * self.spec.integration.dt_s, bodies });
    }

    fn steps_for(&self, seconds: f64) -> usize {
        (seconds / self.dt()).ceil().max(1.0) as usize
    }

    /// Holds the gripper still for `seconds`.
    fn wait(&mut self, seconds: f64) -> Result<(), Stop> {
        for _ in 0..self.steps_for(seconds) {
            self.step_to(self.pose)?;
        }
        Ok(())
    }

    /// Straight line to `target` at `speed`; stops early (returning `true`) when `guard` says so.
    fn line_to(&mut self, target: Iso, speed: f64, guard: &dyn Fn(&Self) -> bool) -> Result<bool, Stop> {
        let start = self.pose;
        let distance = (target.translation.vector - start.translation.vector).norm();
        let n = self.steps_for(distance / speed);
        for k in 1..=n {
            let s = k as f64 / n as f64;
            let pose = start.lerp_slerp(&target, s);
            self.step_to(pose)?;
            if guard(self) {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// The guarded approach's test: the palm or a finger pushed by anything but the gripper.
    fn approach_blocked(&self) -> bool {
        let w = &self.scene.world;
        let g = &self.gripper;
        let limit = self.spec.guards.approach_contact_n;
        [g.palm_collider, g.finger_colliders[0], g.finger_colliders[1]].iter().any(|&c| g.external_force(w, c) > limit)
    }

    /// Guarded close: each finger moves in until its contact force exceeds the threshold
    /// (then holds the grip force) or it reaches the minimum opening.
    fn close(&mut self) -> Result<[bool; 2], Stop> {
        let g = self.spec.gripper.clone();
        let guard = self.spec.guards.close_contact_n;
        let max_travel = self.gripper.max_travel_m;
        let mut target = [0.0f64; 2];
        let mut holding = [false; 2];
        let mut touched = [false; 2];
        for _ in 0..self.steps_for(self.spec.trial.max_close_s) {
            for i in 0..2 {
                if holding[i] {
                    continue;
                }
                let force = self.gripper.external_force(&self.scene.world, self.gripper.finger_colliders[i]);
                if force > guard {
                    holding[i] = true;
                    touched[i] = self.gripper.finger_force_on(&self.scene.world, i, self.scene.object.1) > 0.0;
                    self.gripper.command(&mut self.scene.world, i, max_travel, g.grip_force_n);
                } else {
                    target[i] = (target[i] + g.close_speed_m_s * self.dt()).min(max_travel);
                    self.gripper.command(&mut self.scene.world, i, target[i], g.motor_force_limit_n);
                }
            }
            let bottomed = |i: usize, run: &Self| run.gripper.travel(&run.scene.world, i) >= max_travel - 5e-4;
            if (0..2).all(|i| holding[i] || bottomed(i, self)) {
                break;
            }
            self.step_to(self.pose)?;
        }
        // Fingers that did not trip the guard hold the grip force too (they may rest on
        // the object below the threshold).
        for (i, &h) in holding.iter().enumerate() {
            if !h {
                self.gripper.command(&mut self.scene.world, i, max_travel, g.grip_force_n);
            }
        }
        self.wait(0.1)?;
        let f = self.object_forces();
        Ok([touched[0] || f[0] > 0.0, touched[1] || f[1] > 0.0])
    }

    fn object_in_gripper(&self) -> Vector3<f64> {
        self.pose.inverse_transform_point(&self.scene.object_pose().translation.vector.into()).coords
    }
}

/// The object-centred action frame of section 3.1: θ is measured from the object's w axis,
/// φ from the vertical, and the approach aims at the visual centroid. The trial takes it
/// from the caller, so that a protocol can aim with what the scanner saw rather than with
/// the true pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ActionFrame {
    /// The point the approach aims at (the visual centroid), world frame, m.
    pub centroid_m: [f64; 3],
    /// Yaw of the w axis about the world z axis, rad (at θ = 0 the fingers close along it).
    pub w_yaw_rad: f64,
}

impl ActionFrame {
    /// The frame of an object at `pose`: its origin and the yaw of its x (w) axis.
    pub fn of_pose(pose: &Iso) -> Self {
        let t = pose.translation.vector;
        // An axis, like a fitted one.
        ActionFrame { centroid_m: [t.x, t.y, t.z], w_yaw_rad: axis_angle(yaw_of(pose)) }
    }

    /// The same frame with its w axis turned a quarter turn (to the object's y axis): the
    /// canonical frame of an object whose x extent is the longer one, since the canonical w
    /// is the shorter horizontal extent.
    pub fn turned_quarter(&self) -> Self {
        ActionFrame { w_yaw_rad: axis_angle(self.w_yaw_rad + std::f64::consts::FRAC_PI_2), ..*self }
    }

    /// How far this frame is from `truth`: the centroid distance (m) and the angle between
    /// the two w axes (degrees, in [0, 90]; an axis has no direction).
    pub fn error_to(&self, truth: &ActionFrame) -> (f64, f64) {
        let d = Vector3::from(self.centroid_m) - Vector3::from(truth.centroid_m);
        let yaw = wrap_deg((self.w_yaw_rad - truth.w_yaw_rad).to_degrees()).abs();
        (d.norm(), if yaw > 90.0 { 180.0 - yaw } else { yaw })
    }
}

/// A trial whose object has been placed and has settled on the pad, waiting for its action.
/// Between [`PreparedTrial::new`] and [`PreparedTrial::grasp`] the scene can be scanned
/// (the gripper and the arm are not in it yet), which is how the protocols perceive the
/// object exactly as it will be grasped.
pub struct PreparedTrial<'a> {
    spec: &'a SceneSpec,
    scene: Scene,
    steps: usize,
    settle_wall_s: f64,
    invalid: Option<String>,
}

impl<'a> PreparedTrial<'a> {
    /// Builds the scene with `object` at `placement` and lets it settle for the scene's
    /// `settle_s`. A blow-up while settling is kept and reported by [`grasp`](Self::grasp).
    pub fn new(spec: &'a SceneSpec, object: &dyn ObjectGeometry, placement: &Placement) -> Self {
        crate::math::flush_denormals();
        let started = Instant::now();
        let mut scene = Scene::build(spec, object, placement);
        let steps = (spec.trial.settle_s / spec.integration.dt_s).ceil().max(1.0) as usize;
        let mut invalid = None;
        for _ in 0..steps {
            scene.world.step();
            if let Err(reason) = body_health(&scene.world, "object", scene.object.0, spec.trial.max_body_speed_m_s) {
                invalid = Some(reason);
                break;
            }
        }
        PreparedTrial { spec, scene, steps, settle_wall_s: started.elapsed().as_secs_f64(), invalid }
    }

    /// The settled scene (for the scanner).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The true action frame of the settled object.
    pub fn true_frame(&self) -> ActionFrame {
        ActionFrame::of_pose(&self.scene.object_pose())
    }

    /// Carries the gripper (on `mount`) to approach along (θ, φ) in degrees in `frame`,
    /// closes, lifts and checks. `replay`, when given, receives body poses every few steps.
    pub fn grasp(
        self,
        theta_deg: f64,
        phi_deg: f64,
        frame: &ActionFrame,
        mount: Mount,
        replay: Option<&mut Vec<ReplayFrame>>,
    ) -> TrialReport {
        let started = Instant::now();
        let PreparedTrial { spec, mut scene, steps, settle_wall_s, invalid } = self;
        let t = &spec.trial;
        // The grasp frame: finger tips `grasp_depth_m` past the aimed centroid along the approach.
        let rotation = approach_rotation(frame.w_yaw_rad, theta_deg, phi_deg);
        let approach = rotation * Vector3::z();
        let centroid = Vector3::from(frame.centroid_m);
        let grasp = Iso::from_parts(Translation3::from(centroid + approach * t.grasp_depth_m), rotation);
        let pregrasp = Iso::from_parts(Translation3::from(grasp.translation.vector - approach * t.standoff_m), rotation);
        let mut carrier: Box<dyn Carrier> = match mount {
            Mount::Arm => Box::new(ArmRig::build(&mut scene.world, &spec.grasp_arm, &spec.gripper, scene.table)),
            Mount::Free => Box::new(FreeGripper),
        };
        let start = carrier.start_pose(&pregrasp);
        let gripper = Gripper::build(&mut scene.world, &spec.gripper, &start);
        let mut run = Run { spec, scene, gripper, carrier: carrier.as_mut(), pose: start, steps, trace: Vec::new(), replay };
        let settled = run.scene.object_pose();
        let result = match invalid {
            Some(reason) => Err(Stop::Invalid(format!("while settling: {reason}"))),
            None => run.grasp_phases(&settled, &pregrasp, &grasp),
        };
        let mut report = match result {
            Ok(r) => r,
            Err(stop) => {
                let outcome = match stop {
                    Stop::Carrier(CarrierStop::Unreachable(reason)) => TrialOutcome::Unreachable { reason },
                    Stop::Carrier(CarrierStop::Collision(reason)) => TrialOutcome::ArmCollision { reason },
                    Stop::Invalid(reason) => TrialOutcome::PhysicsInvalid { reason },
                };
                report(&run, outcome, Measured::nothing(ActionFrame::of_pose(&settled)))
            }
        };
        report.wall_ms = (settle_wall_s + started.elapsed().as_secs_f64()) * 1e3;
        report
    }
}

impl Run<'_> {
    /// Move, guarded approach, guarded close, lift, hold and check, from the settled object.
    fn grasp_phases(&mut self, settled: &Iso, pregrasp: &Iso, grasp: &Iso) -> Result<TrialReport, Stop> {
        let t = &self.spec.trial;
        let rest_z = settled.translation.z;
        let path = self.carrier.plan_move(pregrasp, self.steps_for(t.move_s)).map_err(Stop::Carrier)?;
        for pose in path {
            self.step_to(pose)?;
        }
        let stopped = self.line_to(*grasp, t.approach_speed_m_s, &|r: &Run| r.approach_blocked())?;
        let before_close = self.scene.object_pose();
        let push = Push {
            distance_m: (before_close.translation.vector - settled.translation.vector).norm(),
            yaw_deg: yaw_of(&before_close).to_degrees() - yaw_of(settled).to_degrees(),
        };
        let touched = self.close()?;
        let turned = yaw_of(&self.scene.object_pose()).to_degrees() - yaw_of(&before_close).to_degrees();
        let held_at = self.object_in_gripper();
        let lift = Iso::from_parts(Translation3::from(self.pose.translation.vector + Vector3::z() * t.lift_height_m), self.pose.rotation);
        self.line_to(lift, t.lift_speed_m_s, &|_| false)?;
        self.wait(t.hold_s)?;
        let forces = self.object_forces();
        let lift_m = self.scene.object_pose().translation.z - rest_z;
        let slip_m = (self.object_in_gripper() - held_at).norm();
        let success = forces.iter().all(|&f| f > self.spec.guards.check_n);
        let outcome = if success {
            TrialOutcome::Success
        } else if stopped {
            TrialOutcome::ApproachCollision
        } else if !touched.iter().any(|&x| x) {
            TrialOutcome::EmptyClose
        } else if lift_m < 0.01 {
            TrialOutcome::Dropped
        } else {
            TrialOutcome::Slipped
        };
        let settled = ActionFrame::of_pose(settled);
        Ok(report(self, outcome, Measured { settled, forces, lift_m, slip_m, stopped, touched, push, turned }))
    }
}

/// Runs one trial: `object` placed at `placement`, settled, then approached along (θ, φ) in
/// degrees in its true action frame, the gripper carried as `mount` says. `replay`, when
/// given, receives body poses every few steps.
pub fn run_trial(
    spec: &SceneSpec,
    object: &dyn ObjectGeometry,
    placement: &Placement,
    theta_deg: f64,
    phi_deg: f64,
    mount: Mount,
    replay: Option<&mut Vec<ReplayFrame>>,
) -> TrialReport {
    let prepared = PreparedTrial::new(spec, object, placement);
    let frame = prepared.true_frame();
    prepared.grasp(theta_deg, phi_deg, &frame, mount, replay)
}

/// `Err` with the reason when the body `handle` (called `name`) has a non-finite state or
/// moves faster than `max_speed` m/s.
fn body_health(
    world: &rapier3d::prelude::PhysicsWorld,
    name: &str,
    handle: rapier3d::prelude::RigidBodyHandle,
    max_speed: f64,
) -> Result<(), String> {
    let b = &world.bodies[handle];
    let v = from_vector(b.linvel());
    let p = from_vector(b.translation());
    if !(v.iter().all(|x| x.is_finite()) && p.iter().all(|x| x.is_finite())) {
        return Err(format!("NaN in the {name}'s state"));
    }
    if v.norm() > max_speed {
        return Err(format!("runaway {name}: {:.1} m/s", v.norm()));
    }
    Ok(())
}

/// How far the object moved before the close.
#[derive(Debug, Clone, Copy, Default)]
struct Push {
    distance_m: f64,
    yaw_deg: f64,
}

/// What the phases measured (all zero when a phase stopped the trial).
#[derive(Debug, Clone, Copy)]
struct Measured {
    settled: ActionFrame,
    forces: [f64; 2],
    lift_m: f64,
    slip_m: f64,
    stopped: bool,
    touched: [bool; 2],
    push: Push,
    turned: f64,
}

impl Measured {
    /// What a trial stopped before its check measured: only where the object settled.
    fn nothing(settled: ActionFrame) -> Self {
        Measured {
            settled,
            forces: [0.0; 2],
            lift_m: 0.0,
            slip_m: 0.0,
            stopped: false,
            touched: [false; 2],
            push: Push::default(),
            turned: 0.0,
        }
    }
}

/// An angle in degrees wrapped into [−180, 180).
fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

/// Rotation about the vertical of a pose's x axis, rad.
fn yaw_of(pose: &Iso) -> f64 {
    let x = pose.rotation * Vector3::x();
    x.y.atan2(x.x)
}

fn report(run: &Run, outcome: TrialOutcome, m: Measured) -> TrialReport {
    TrialReport {
        outcome,
        finger_forces_n: m.forces,
        final_gap_m: run.gripper.opening(&run.scene.world),
        lift_m: m.lift_m,
        slip_m: m.slip_m,
        approach_stopped_early: m.stopped,
        pushed_m: m.push.distance_m,
        pushed_yaw_deg: wrap_deg(m.push.yaw_deg),
        turned_in_close_deg: wrap_deg(m.turned),
        touched: m.touched,
        settled_frame: m.settled,
        sim_s: run.steps as f64 * run.spec.integration.dt_s,
        steps: run.steps,
        wall_ms: 0.0,
        force_trace: run.trace.clone(),
    }
}
