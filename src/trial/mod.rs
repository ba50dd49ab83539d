//! The grasp trial (the paper's section 3.1 and figure 6): settle the object, move to a
//! stand-off, approach the visual centroid along (θ, φ) with a guard, close each finger
//! until it meets a force threshold or the 5 mm minimum, lift, hold, and check the normal
//! force on both fingers.
//!
//! A trial is staged ([`PreparedTrial`]): the object is placed and settles first, so the
//! scene can be scanned exactly as it will be grasped; then [`PreparedTrial::grasp`] builds
//! the carrier and the gripper and runs the phases (`phases.rs`: transit, guarded approach,
//! guarded close, lift, hold, check), ending in a [`TrialReport`] with its [`TrialOutcome`]
//! (`outcome.rs`).

pub use lift::LiftProfile;
pub use load_ramp::{coulomb_break_m_s2, quality_of, ramp_steps, ramp_top_m_s2, DEFAULT_SLIP_M, RAMP_S};
pub use outcome::{snake_case, OutcomeFilter, TrialOutcome, TrialReport};
pub use replay::{MeshRole, Replay, ReplayContact, ReplayFrame, ReplayMesh};

mod anchor;
mod glide;
mod health;
mod judge;
mod lift;
mod load_ramp;
mod outcome;
mod phases;
mod preshape;
mod replay;

use crate::math::Iso;
use crate::scene::spec::SceneSpec;
use crate::scene::{at_rest, ArmRig, Carrier, CarrierStop, FreeGripper, Gripper, Mount, ObjectGeometry, Placement, Scene};
use crate::shape::{approach_rotation, ActionFrame, GraspAction};
use health::body_health;
use nalgebra::{Translation3, Vector3};
use outcome::{report, Measured};
use phases::{Run, Stop};
use replay::Recorder;
use std::time::Instant;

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
        let (steps, invalid) = if spec.physics.rest_speed_m_s > 0.0 {
            settle_to_rest(&mut scene, spec)
        } else {
            let steps = (spec.trial.settle_s / spec.integration.dt_s).ceil().max(1.0) as usize;
            (steps, settle(&mut scene, steps, spec.trial.max_body_speed_m_s).err())
        };
        PreparedTrial { spec, scene, steps, settle_wall_s: started.elapsed().as_secs_f64(), invalid }
    }

    /// How long the object was left to settle, s (the scene's `settle_s`, or until it came to
    /// rest with a `physics.rest_speed_m_s`).
    pub fn settled_s(&self) -> f64 {
        self.steps as f64 * self.spec.integration.dt_s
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
    /// closes, lifts and checks. `replay`, when given, receives the trial's meshes and its
    /// state every few steps ([`Replay`]).
    pub fn grasp(self, theta_deg: f64, phi_deg: f64, frame: &ActionFrame, mount: Mount, replay: Option<&mut Replay>) -> TrialReport {
        self.grasp_action(&GraspAction::approach(theta_deg, phi_deg), frame, mount, replay)
    }

    /// [`grasp`](Self::grasp) with an action of any level: the approach aims at the grasp
    /// point `action.offset_mm` along `frame`'s l axis, and a preshape opens the fingers to
    /// its opening before the close and holds its grip force (`preshape.rs`). The paper's
    /// action ([`GraspAction::approach`]) runs the very trial [`grasp`](Self::grasp) always did.
    pub fn grasp_action(self, action: &GraspAction, frame: &ActionFrame, mount: Mount, replay: Option<&mut Replay>) -> TrialReport {
        let started = Instant::now();
        let PreparedTrial { spec, mut scene, steps, settle_wall_s, invalid } = self;
        let preshaped = preshape::preshaped_scene(spec, action);
        let spec = preshaped.as_ref().unwrap_or(spec);
        let t = &spec.trial;
        // The grasp frame: finger tips `grasp_depth_m` past the aimed point along the approach.
        let rotation = approach_rotation(frame.w_yaw_rad, action.theta_deg, action.phi_deg);
        let approach = rotation * Vector3::z();
        let centroid = preshape::aim_point(frame, action);
        let grasp = Iso::from_parts(Translation3::from(centroid + approach * t.grasp_depth_m), rotation);
        let pregrasp = Iso::from_parts(Translation3::from(grasp.translation.vector - approach * t.standoff_m), rotation);
        let mut carrier: Box<dyn Carrier> = match mount {
            Mount::Arm => Box::new(ArmRig::build(&mut scene.world, &spec.grasp_arm, &spec.gripper, scene.table)),
            Mount::Free => Box::new(FreeGripper),
        };
        let start = carrier.start_pose(&pregrasp);
        let gripper = Gripper::build(&mut scene.world, &spec.gripper, &spec.physics, &start);
        let recorder = replay.map(|out| Recorder::new(out, &scene.world, &scene, &gripper, carrier.parts()));
        let settled = scene.object_pose();
        let link_colliders = if spec.physics.link_object_collision {
            carrier.parts().bodies.iter().flat_map(|(_, b)| scene.world.bodies[*b].colliders().to_vec()).collect()
        } else {
            Vec::new()
        };
        let mut run = Run {
            spec,
            scene,
            gripper,
            carrier: carrier.as_mut(),
            pose: start,
            steps,
            dt_s: spec.integration.dt_s,
            sim_s: steps as f64 * spec.integration.dt_s,
            trace: Vec::new(),
            recorder,
            phase: "transit",
            rest_z: settled.translation.z,
            held_at: None,
            previous: start,
            glide: None,
            glide_waits: false,
            glided: 0,
            link_colliders,
            centring: None,
            anchor: None,
        };
        let result = match invalid {
            Some(reason) => Err(Stop::Invalid(format!("while settling: {reason}"))),
            None => run.grasp_phases(&settled, &pregrasp, &grasp),
        };
        let mut report = match result {
            Ok(r) => r,
            Err(stop) => {
                run.end_glide();
                let outcome = match stop {
                    Stop::Carrier(CarrierStop::Unreachable(reason)) => TrialOutcome::Unreachable { reason },
                    Stop::Carrier(CarrierStop::Collision(reason)) => TrialOutcome::ArmCollision { reason },
                    Stop::Invalid(reason) => TrialOutcome::PhysicsInvalid { reason },
                    Stop::LinkOnObject(reason) => TrialOutcome::LinkCollision { reason },
                };
                report(&run, outcome, Measured::nothing(ActionFrame::of_pose(&settled)))
            }
        };
        report.wall_ms = (settle_wall_s + started.elapsed().as_secs_f64()) * 1e3;
        report
    }
}

/// Steps the scene `steps` times with nothing driven (the object settling on the pad);
/// `Err` with the reason if the object blows up. Not inlined, so that a profile shows the
/// settle as a phase of its own (docs/PERFORMANCE.md).
#[inline(never)]
fn settle(scene: &mut Scene, steps: usize, max_speed: f64) -> Result<(), String> {
    for _ in 0..steps {
        scene.world.step();
        body_health(&scene.world, "object", scene.object.0, max_speed)?;
    }
    Ok(())
}

/// The time step of each phase of a trial in `spec`, s, in the order they run: the transit,
/// the approach and the close step with `dt_s`; the grip's settling after the close (the
/// replay's `close` phase still), the lift and the hold with the held step.
pub fn phase_time_steps(spec: &SceneSpec) -> [(&'static str, f64); 6] {
    let (dt, held) = (spec.integration.dt_s, spec.integration.held_dt());
    [("transit", dt), ("approach", dt), ("close", dt), ("grip", held), ("lift", held), ("hold", held)]
}

/// How long every body must stay slower than the rest speed for the settle to end, s (an
/// object at the top of a bounce, or a pad at the end of its swing, is still for an instant).
const REST_WINDOW_S: f64 = 0.05;

/// Steps the scene with nothing driven until every dynamic body has been slower than the
/// scene's `physics.rest_speed_m_s` for [`REST_WINDOW_S`], or for `physics.max_settle_s`;
/// the steps taken and the reason of a blow-up.
#[inline(never)]
fn settle_to_rest(scene: &mut Scene, spec: &SceneSpec) -> (usize, Option<String>) {
    let p = &spec.physics;
    let dt = spec.integration.dt_s;
    let (max_steps, window) = ((p.max_settle_s / dt).ceil() as usize, (REST_WINDOW_S / dt).ceil() as usize);
    let object = scene.object.0;
    let (mut steps, mut still) = (0, 0);
    let mut invalid = None;
    while steps < max_steps.max(1) && still < window {
        scene.resist_rolling(p.rolling_resistance_m);
        scene.world.step();
        steps += 1;
        if let Err(reason) = body_health(&scene.world, "object", object, spec.trial.max_body_speed_m_s) {
            invalid = Some(reason);
            break;
        }
        still = if at_rest(&scene.world, &[], p.rest_speed_m_s) { still + 1 } else { 0 };
    }
    (steps, invalid)
}

/// Runs one trial: `object` placed at `placement`, settled, then approached along (θ, φ) in
/// degrees in its true action frame, the gripper carried as `mount` says. `replay`, when
/// given, receives the trial's meshes and its state every few steps.
pub fn run_trial(
    spec: &SceneSpec,
    object: &dyn ObjectGeometry,
    placement: &Placement,
    theta_deg: f64,
    phi_deg: f64,
    mount: Mount,
    replay: Option<&mut Replay>,
) -> TrialReport {
    let prepared = PreparedTrial::new(spec, object, placement);
    let frame = prepared.true_frame();
    prepared.grasp(theta_deg, phi_deg, &frame, mount, replay)
}
