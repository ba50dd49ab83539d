//! The phases of a grasp, one physics step at a time: transit to the stand-off, the guarded
//! approach, the guarded close, the lift and the hold, then the check.

use super::anchor::{Grip, GripAnchor};
use super::glide::{FreeSpace, Mover};
use super::health::body_health;
use super::lift::LiftProfile;
use super::outcome::{report, Judged, Measured, Push, Slips};
use super::replay::{FrameState, Recorder};
use super::TrialReport;
use crate::math::Iso;
use crate::scene::spec::SceneSpec;
use crate::scene::{at_rest, pair_normal_impulse, Carrier, CarrierStop, Gripper, PadHooks, Scene};
use crate::shape::{yaw_of, ActionFrame};
use nalgebra::{Translation3, Vector3};
use rapier3d::prelude::ColliderHandle;

/// A trial in progress.
pub(super) struct Run<'a> {
    pub(super) spec: &'a SceneSpec,
    pub(super) scene: Scene,
    pub(super) gripper: Gripper,
    pub(super) carrier: &'a mut dyn Carrier,
    pub(super) pose: Iso,
    pub(super) steps: usize,
    /// The current time step, s: the scene's `dt_s`, then its `held_dt_s` once both fingers
    /// hold ([`Run::hold_step`]).
    pub(super) dt_s: f64,
    /// Simulated time so far, s (steps of different lengths add up here).
    pub(super) sim_s: f64,
    pub(super) trace: Vec<[f64; 3]>,
    /// Records the replay, when one was asked for.
    pub(super) recorder: Option<Recorder<'a>>,
    /// The phase under way, for the replay.
    pub(super) phase: &'static str,
    /// The object's settled height, m.
    pub(super) rest_z: f64,
    /// The object's centre in the gripper frame at the end of the close (for the slip).
    pub(super) held_at: Option<Vector3<f64>>,
    /// The gripper pose one step before [`Run::pose`] (for the velocity after a glide).
    pub(super) previous: Iso,
    /// What a glide through free space keeps clear of, while the gripper glides (`glide.rs`).
    pub(super) glide: Option<FreeSpace>,
    /// A glide was asked for but something other than the carriers still moves (the scene's
    /// `physics.rest_speed_m_s`): it begins on the first tick at which all is at rest.
    pub(super) glide_waits: bool,
    /// Steps moved by a glide rather than a physics step.
    pub(super) glided: usize,
    /// The arm's link colliders watched for contacts with the object (the scene's
    /// `physics.link_object_collision`; empty without it or without an arm).
    pub(super) link_colliders: Vec<ColliderHandle>,
    /// The fingers' travels at the last step once both hold (the centring servo's state;
    /// `None` before the close ends or without the servo).
    pub(super) centring: Option<[f64; 2]>,
    /// The static-friction anchor once both fingers hold (the scene's `physics.grip_anchor`).
    pub(super) anchor: Option<GripAnchor>,
}

/// Why a phase ended the trial early.
pub(super) enum Stop {
    Carrier(CarrierStop),
    Invalid(String),
    /// An arm link pressed on the object (the scene's `physics.link_object_collision`).
    LinkOnObject(String),
}

// Each phase (`transit`, `approach`, `close`, `lift`, `hold`) is a function of its own that is
// never inlined, so that a callgrind profile gives each its inclusive cost (docs/PERFORMANCE.md).

/// How long the grip settles after the close, before the lift, s.
const GRIP_SETTLE_S: f64 = 0.1;

/// The least impulse a finger must apply to the object over the close and the grip's settling
/// to have touched it (with the scene's `physics.outcome_by_support`), N·s: 10 N (the grip) for 5 ms, a
/// twentieth of the impulse of the grip's settling; a finger that grazed the object does not count.
const TOUCH_N_S: f64 = 0.05;

/// Steps between samples of the force trace and the replay.
const TRACE_EVERY: usize = 5;

impl Run<'_> {
    /// From here on every step is the scene's `held_dt_s` long (the grip has closed: what
    /// follows is the settling of the grip, the lift and the hold, with no new contact to
    /// catch at its first instant). The force readouts divide by the world's step, so they
    /// follow.
    fn hold_step(&mut self) {
        self.dt_s = self.spec.integration.held_dt();
        self.scene.world.integration_parameters.dt = self.dt_s as f32;
    }

    /// Counts one tick of the current time step.
    fn tick(&mut self) {
        self.steps += 1;
        self.sim_s += self.dt_s;
    }

    /// One step with the gripper sent to `pose`: a glide if one is under way and the move
    /// keeps its clearance, a physics step otherwise.
    pub(super) fn step_to(&mut self, pose: Iso) -> Result<(), Stop> {
        if self.glide_waits {
            self.start_glide();
        }
        if self.glide_to(&pose)? {
            return Ok(());
        }
        self.carrier.follow(&mut self.scene.world, &pose).map_err(Stop::Carrier)?;
        self.gripper.drive(&mut self.scene.world, &pose);
        self.centre_jaws();
        if matches!(self.phase, "transit" | "approach") {
            // The object still rests on its support: its rolling resistance acts (`close` ends it).
            self.scene.resist_rolling(self.spec.physics.rolling_resistance_m);
        }
        self.previous = self.pose;
        self.pose = pose;
        let physics = &self.spec.physics;
        let sticks = self.anchor.as_ref().is_some_and(GripAnchor::sticks);
        let recycling = self.scene.world.integration_parameters.contact_recycling;
        if self.anchor.as_mut().is_some_and(GripAnchor::take_refresh) {
            self.scene.world.integration_parameters.contact_recycling = false;
        }
        if physics.pad_twist_patch || sticks {
            let hooks = PadHooks { twist_patch: physics.pad_twist_patch, frictionless_with: sticks.then_some(self.scene.object.1) };
            self.scene.world.step_with_events(&hooks, &());
        } else {
            self.scene.world.step();
        }
        self.scene.world.integration_parameters.contact_recycling = recycling;
        self.tick();
        if let Some(anchor) = self.anchor.as_mut() {
            let grip = Grip {
                gripper: &self.gripper,
                object: self.scene.object,
                patch: physics.pad_twist_patch,
                min_force_n: self.spec.guards.check_n,
                t_s: self.sim_s,
            };
            anchor.update(&mut self.scene.world, &grip);
        }
        self.check_health()?;
        self.check_links()?;
        if self.steps % TRACE_EVERY == 0 {
            let f = self.object_forces();
            self.trace.push([self.sim_s, f[0], f[1]]);
            self.record_frame(f);
        }
        Ok(())
    }

    /// Starts a glide through free space (`glide.rs`) if the scene asks for one: from here
    /// on, steps that keep the gripper and the carrier clear of everything move them without
    /// the physics, until the first that would not.
    fn start_glide(&mut self) {
        let clearance = self.spec.integration.glide_clearance_m;
        if clearance <= 0.0 {
            return;
        }
        let parts = self.carrier.parts();
        let g = &self.gripper;
        let mut moving = vec![g.palm, g.fingers[0], g.fingers[1]];
        moving.extend(parts.bodies.iter().map(|(_, h)| *h));
        let rest = self.spec.physics.rest_speed_m_s;
        self.glide_waits = rest > 0.0 && !at_rest(&self.scene.world, &moving, rest);
        if self.glide_waits {
            return;
        }
        let fixed: Vec<_> = parts.fixed.iter().map(|(_, c)| *c).collect();
        self.glide = Some(FreeSpace::new(&self.scene.world, &moving, &fixed, clearance, self.spec.physics.glide_travel_bound));
    }

    /// The glide's tick to `pose`, if a glide is under way and the move keeps its clearance
    /// (`true`: moved, no physics step); otherwise the glide ends with the bodies placed
    /// where it left them, and `false` tells the caller to step.
    fn glide_to(&mut self, pose: &Iso) -> Result<bool, Stop> {
        let Some(space) = &mut self.glide else { return Ok(false) };
        let reach = self.carrier.reach(pose).map_err(Stop::Carrier)?;
        let gripper = self.gripper.open_poses(pose).map(|(body, pose)| Mover { body, pose, group: 0 });
        let carrier = reach.bodies.iter().map(|&(body, pose)| Mover { body, pose, group: 1 });
        let movers: Vec<Mover> = gripper.into_iter().chain(carrier).collect();
        if !(space.clear(&self.scene.world, &movers) && space.moves_within_bound(&self.scene.world, &movers)) {
            self.end_glide();
            return Ok(false);
        }
        self.carrier.adopt(&reach);
        self.previous = self.pose;
        self.pose = *pose;
        self.tick();
        self.glided += 1;
        if self.steps % TRACE_EVERY == 0 {
            // Nothing touches during a glide: the fingers press on nothing.
            self.trace.push([self.sim_s, 0.0, 0.0]);
            if self.recorder.is_some() {
                self.place_glided();
                self.record_frame([0.0; 2]);
            }
        }
        Ok(true)
    }

    /// Ends a glide, if one is under way: the gripper and the carrier are put where it left
    /// them, the fingers moving with the gripper.
    pub(super) fn end_glide(&mut self) {
        self.glide_waits = false;
        if self.glide.take().is_some() {
            self.place_glided();
        }
    }

    fn place_glided(&mut self) {
        let dt = self.dt_s;
        self.gripper.place_open(&mut self.scene.world, &self.pose, &self.previous, dt);
        self.carrier.place(&mut self.scene.world);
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

    /// The centring servo (the scene's `physics.centring_stiffness_n_per_m`), once both fingers
    /// hold: each finger's force limit the grip ∓ half of k·(s₀ − s₁) + c·(ṡ₀ − ṡ₁), within the
    /// motor's limit, so that the jaws stay centred on the palm.
    fn centre_jaws(&mut self) {
        let Some(last) = self.centring else { return };
        let (w, g, p) = (&mut self.scene.world, &self.gripper, &self.spec.physics);
        let travel = [g.travel(w, 0), g.travel(w, 1)];
        let rate = (travel[0] - travel[1] - (last[0] - last[1])) / self.dt_s;
        let correction = p.centring_stiffness_n_per_m * (travel[0] - travel[1]) + p.centring_damping_n_s_per_m * rate;
        let (grip, limit) = (self.spec.gripper.grip_force_n, self.spec.gripper.motor_force_limit_n);
        for (i, sign) in [(0, -0.5), (1, 0.5)] {
            g.command(w, i, g.max_travel_m, (grip + sign * correction).clamp(0.0, limit.max(grip)));
        }
        self.centring = Some(travel);
    }

    /// How far the jaws' midpoint is off the palm's centre along the closing axis, m.
    pub(super) fn jaw_offset(&self) -> f64 {
        0.5 * (self.gripper.travel(&self.scene.world, 0) - self.gripper.travel(&self.scene.world, 1))
    }

    /// The object's motion in the grasp since `held_at` (its centre in the gripper frame at the
    /// end of the close), m: in the pads' plane with the scene's `physics.slip_in_pad_plane`,
    /// in all three directions otherwise.
    pub(super) fn slip_since(&self, held_at: &Vector3<f64>) -> f64 {
        let mut d = self.object_in_gripper() - held_at;
        if self.spec.physics.slip_in_pad_plane {
            d.x = 0.0;
        }
        d.norm()
    }

    /// With the scene's `physics.link_object_collision`: `Err` when an arm link presses on the
    /// object (a solved contact with a force).
    fn check_links(&self) -> Result<(), Stop> {
        let w = &self.scene.world;
        let readout = self.gripper.readout();
        let object = self.scene.object.1;
        let pressing = |c: &ColliderHandle| w.narrow_phase.contact_pair(*c, object).is_some_and(|p| pair_normal_impulse(p, readout) > 0.0);
        match self.link_colliders.iter().position(pressing) {
            Some(link) => Err(Stop::LinkOnObject(format!("link {} of the arm pressed on the object in the {}", link + 1, self.phase))),
            None => Ok(()),
        }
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
            slip_m: self.held_at.map_or(0.0, |h| self.slip_since(&h)),
        };
        let t_s = self.sim_s;
        if let Some(r) = self.recorder.as_mut() {
            r.frame(&self.scene.world, t_s, state);
        }
    }

    fn steps_for(&self, seconds: f64) -> usize {
        (seconds / self.dt_s).ceil().max(1.0) as usize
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
    #[inline(never)]
    fn close(&mut self) -> Result<[bool; 2], Stop> {
        self.end_glide();
        self.phase = "close";
        // The rolling resistance acts while the object rests on its support, not in the grasp.
        if self.spec.physics.rolling_damping_per_s > 0.0 {
            self.scene.world.bodies[self.scene.object.0].set_angular_damping(0.0);
        }
        let g = self.spec.gripper.clone();
        let guard = self.spec.guards.close_contact_n;
        let max_travel = self.gripper.max_travel_m;
        let mut target = [0.0f64; 2];
        let mut holding = [false; 2];
        let mut touched = [false; 2];
        let mut pressed_n_s = [0.0f64; 2];
        for _ in 0..self.steps_for(self.spec.trial.max_close_s) {
            for i in 0..2 {
                if holding[i] {
                    continue;
                }
                let force = self.gripper.external_force(&self.scene.world, self.gripper.finger_colliders[i]);
                if force > guard {
                    holding[i] = true;
                    touched[i] |= self.gripper.finger_force_on(&self.scene.world, i, self.scene.object.1) > 0.0;
                    self.gripper.command(&mut self.scene.world, i, max_travel, g.grip_force_n);
                } else {
                    target[i] = (target[i] + g.close_speed_m_s * self.dt_s).min(max_travel);
                    self.gripper.command(&mut self.scene.world, i, target[i], g.motor_force_limit_n);
                }
            }
            let bottomed = |i: usize, run: &Self| run.gripper.travel(&run.scene.world, i) >= max_travel - 5e-4;
            if (0..2).all(|i| holding[i] || bottomed(i, self)) {
                break;
            }
            self.step_to(self.pose)?;
            self.note_touches(&mut pressed_n_s);
        }
        // Fingers that did not trip the guard hold the grip force too (they may rest on
        // the object below the threshold).
        for (i, &h) in holding.iter().enumerate() {
            if !h {
                self.gripper.command(&mut self.scene.world, i, max_travel, g.grip_force_n);
            }
        }
        if self.spec.physics.centring_stiffness_n_per_m > 0.0 {
            self.centring = Some([self.gripper.travel(&self.scene.world, 0), self.gripper.travel(&self.scene.world, 1)]);
        }
        self.hold_step();
        if self.spec.physics.grip_anchor {
            self.anchor = Some(GripAnchor::default());
        }
        for _ in 0..self.steps_for(GRIP_SETTLE_S) {
            self.step_to(self.pose)?;
            self.note_touches(&mut pressed_n_s);
        }
        if self.spec.physics.outcome_by_support {
            return Ok(pressed_n_s.map(|p| p >= TOUCH_N_S));
        }
        let f = self.object_forces();
        Ok([touched[0] || f[0] > 0.0, touched[1] || f[1] > 0.0])
    }

    /// With the scene's `physics.outcome_by_support`, adds the impulse each finger applied to
    /// the object in the last step, N·s: a finger touched the object if it pressed on it with
    /// at least [`TOUCH_N_S`] over the close and the grip's settling, a sum that does not
    /// depend on the step (a graze of one step at any force did, when any force counted; v1:
    /// a force at its guard's trip or at the end of the settling).
    fn note_touches(&self, pressed_n_s: &mut [f64; 2]) {
        if self.spec.physics.outcome_by_support {
            for (i, p) in pressed_n_s.iter_mut().enumerate() {
                *p += self.gripper.finger_force_on(&self.scene.world, i, self.scene.object.1) * self.dt_s;
            }
        }
    }

    /// The joint-space move from where the carrier is to the stand-off, one pose per step.
    #[inline(never)]
    fn transit(&mut self, pregrasp: &Iso) -> Result<(), Stop> {
        self.phase = "transit";
        self.start_glide();
        let path = self.carrier.plan_move(pregrasp, self.steps_for(self.spec.trial.move_s)).map_err(Stop::Carrier)?;
        for pose in path {
            self.step_to(pose)?;
        }
        Ok(())
    }

    /// The guarded approach from the stand-off to `grasp`; `true` if the guard stopped it.
    #[inline(never)]
    fn approach(&mut self, grasp: &Iso) -> Result<bool, Stop> {
        self.phase = "approach";
        self.line_to(*grasp, self.spec.trial.approach_speed_m_s, &|r: &Run| r.approach_blocked())
    }

    /// The hold: the gripper still for the scene's hold time before the check.
    #[inline(never)]
    fn hold(&mut self) -> Result<(), Stop> {
        self.phase = "hold";
        self.wait(self.spec.trial.hold_s)
    }

    fn object_in_gripper(&self) -> Vector3<f64> {
        self.pose.inverse_transform_point(&self.scene.object_pose().translation.vector.into()).coords
    }

    fn object_rotation_in_gripper(&self) -> nalgebra::UnitQuaternion<f64> {
        self.pose.rotation.inverse() * self.scene.object_pose().rotation
    }

    /// The lift: the gripper up by the scene's lift height along its trapezoidal velocity
    /// profile (a scene without one: in a straight line at the lift speed from the first
    /// step, as before the profile, step for step).
    #[inline(never)]
    fn lift(&mut self) -> Result<(), Stop> {
        self.phase = "lift";
        let start = self.pose;
        let t = &self.spec.trial;
        let Some(profile) = LiftProfile::of(t) else {
            let top = Iso::from_parts(Translation3::from(start.translation.vector + Vector3::z() * t.lift_height_m), start.rotation);
            self.line_to(top, t.lift_speed_m_s, &|_| false)?;
            return Ok(());
        };
        for height in profile.samples(self.dt_s) {
            let pose = Iso::from_parts(Translation3::from(start.translation.vector + Vector3::z() * height), start.rotation);
            self.step_to(pose)?;
        }
        Ok(())
    }
}

impl Run<'_> {
    /// Move, guarded approach, guarded close, lift, hold and check, from the settled object.
    pub(super) fn grasp_phases(&mut self, settled: &Iso, pregrasp: &Iso, grasp: &Iso) -> Result<TrialReport, Stop> {
        let rest_z = settled.translation.z;
        let settled_height_m = rest_z - self.pad_top_z();
        self.transit(pregrasp)?;
        let stopped = self.approach(grasp)?;
        let before_close = self.scene.object_pose();
        let push = Push {
            distance_m: (before_close.translation.vector - settled.translation.vector).norm(),
            yaw_deg: yaw_of(&before_close).to_degrees() - yaw_of(settled).to_degrees(),
        };
        let touched = self.close()?;
        let turned = yaw_of(&self.scene.object_pose()).to_degrees() - yaw_of(&before_close).to_degrees();
        let held_at = self.object_in_gripper();
        self.held_at = Some(held_at);
        let held_rotation = self.object_rotation_in_gripper();
        self.lift()?;
        let lift_slip_m = self.slip_since(&held_at);
        let offset_before_hold = self.jaw_offset();
        self.hold()?;
        let jaw_drift_m_s = (self.jaw_offset() - offset_before_hold).abs() / self.spec.trial.hold_s;
        let forces = self.object_forces();
        let lift_m = self.scene.object_pose().translation.z - rest_z;
        let slip_m = self.slip_since(&held_at);
        let turned_in_grasp = (held_rotation.inverse() * self.object_rotation_in_gripper()).angle().to_degrees();
        let slips = Slips { lift_m: lift_slip_m, total_m: slip_m, turned_deg: turned_in_grasp };
        let outcome = self.judge(Judged { forces, lift_m, slips, stopped, touched, settled_height_m });
        let settled = ActionFrame::of_pose(settled);
        let mut report = report(self, outcome, Measured { settled, forces, lift_m, slips, stopped, touched, push, turned, jaw_drift_m_s });
        (report.quality, report.quality_steps) = self.quality_after(&report.outcome);
        Ok(report)
    }
}
