//! The phases of a grasp, one physics step at a time: transit to the stand-off, the guarded
//! approach, the guarded close, the lift and the hold, then the check.

use super::lift::LiftProfile;
use super::outcome::{report, Measured, Push, Slips};
use super::replay::{FrameState, Recorder};
use super::{TrialOutcome, TrialReport};
use crate::math::{from_vector, Iso};
use crate::scene::spec::SceneSpec;
use crate::scene::{Carrier, CarrierStop, Gripper, Scene};
use crate::shape::{yaw_of, ActionFrame};
use nalgebra::{Translation3, Vector3};

/// A trial in progress.
pub(super) struct Run<'a> {
    pub(super) spec: &'a SceneSpec,
    pub(super) scene: Scene,
    pub(super) gripper: Gripper,
    pub(super) carrier: &'a mut dyn Carrier,
    pub(super) pose: Iso,
    pub(super) steps: usize,
    pub(super) trace: Vec<[f64; 3]>,
    /// Records the replay, when one was asked for.
    pub(super) recorder: Option<Recorder<'a>>,
    /// The phase under way, for the replay.
    pub(super) phase: &'static str,
    /// The object's settled height, m.
    pub(super) rest_z: f64,
    /// The object's centre in the gripper frame at the end of the close (for the slip).
    pub(super) held_at: Option<Vector3<f64>>,
}

/// Why a phase ended the trial early.
pub(super) enum Stop {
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
            self.record_frame(f);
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

    fn record_frame(&mut self, finger_forces_n: [f64; 2]) {
        if self.recorder.is_none() {
            return;
        }
        let state = FrameState {
            phase: self.phase,
            finger_forces_n,
            opening_m: self.gripper.opening(&self.scene.world),
            lift_m: self.scene.object_pose().translation.z - self.rest_z,
            slip_m: self.held_at.map_or(0.0, |h| (self.object_in_gripper() - h).norm()),
        };
        let t_s = self.steps as f64 * self.dt();
        if let Some(r) = self.recorder.as_mut() {
            r.frame(&self.scene.world, t_s, state);
        }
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

    fn object_rotation_in_gripper(&self) -> nalgebra::UnitQuaternion<f64> {
        self.pose.rotation.inverse() * self.scene.object_pose().rotation
    }

    /// Lifts the gripper by the scene's lift height along its trapezoidal velocity profile
    /// (a scene without one: in a straight line at the lift speed from the first step, as
    /// before the profile, step for step).
    fn lift(&mut self) -> Result<(), Stop> {
        let start = self.pose;
        let t = &self.spec.trial;
        let Some(profile) = LiftProfile::of(t) else {
            let top = Iso::from_parts(Translation3::from(start.translation.vector + Vector3::z() * t.lift_height_m), start.rotation);
            self.line_to(top, t.lift_speed_m_s, &|_| false)?;
            return Ok(());
        };
        for height in profile.samples(self.dt()) {
            let pose = Iso::from_parts(Translation3::from(start.translation.vector + Vector3::z() * height), start.rotation);
            self.step_to(pose)?;
        }
        Ok(())
    }
}

impl Run<'_> {
    /// Move, guarded approach, guarded close, lift, hold and check, from the settled object.
    pub(super) fn grasp_phases(&mut self, settled: &Iso, pregrasp: &Iso, grasp: &Iso) -> Result<TrialReport, Stop> {
        let t = &self.spec.trial;
        let rest_z = settled.translation.z;
        let path = self.carrier.plan_move(pregrasp, self.steps_for(t.move_s)).map_err(Stop::Carrier)?;
        self.phase = "transit";
        for pose in path {
            self.step_to(pose)?;
        }
        self.phase = "approach";
        let stopped = self.line_to(*grasp, t.approach_speed_m_s, &|r: &Run| r.approach_blocked())?;
        let before_close = self.scene.object_pose();
        let push = Push {
            distance_m: (before_close.translation.vector - settled.translation.vector).norm(),
            yaw_deg: yaw_of(&before_close).to_degrees() - yaw_of(settled).to_degrees(),
        };
        self.phase = "close";
        let touched = self.close()?;
        let turned = yaw_of(&self.scene.object_pose()).to_degrees() - yaw_of(&before_close).to_degrees();
        let held_at = self.object_in_gripper();
        self.held_at = Some(held_at);
        let held_rotation = self.object_rotation_in_gripper();
        self.phase = "lift";
        self.lift()?;
        let lift_slip_m = (self.object_in_gripper() - held_at).norm();
        self.phase = "hold";
        self.wait(t.hold_s)?;
        let forces = self.object_forces();
        let lift_m = self.scene.object_pose().translation.z - rest_z;
        let slip_m = (self.object_in_gripper() - held_at).norm();
        let turned_in_grasp = (held_rotation.inverse() * self.object_rotation_in_gripper()).angle().to_degrees();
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
        let slips = Slips { lift_m: lift_slip_m, total_m: slip_m, turned_deg: turned_in_grasp };
        Ok(report(self, outcome, Measured { settled, forces, lift_m, slips, stopped, touched, push, turned }))
    }
}

/// `Err` with the reason when the body `handle` (called `name`) has a non-finite state or
/// moves faster than `max_speed` m/s.
pub(super) fn body_health(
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
