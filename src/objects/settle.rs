//! The drop test: an object placed on the foam pad by [`Scene::build`] must come to rest within
//! a few seconds, without jitter, and the report says how it rests.

use super::MeshObject;
use crate::scene::{Placement, Scene, SceneSpec};
use nalgebra::Vector3;
use serde::Serialize;

/// Below this speed the object is at rest, m/s.
pub const REST_SPEED_M_S: f64 = 0.001;
/// Below this rotation rate the object is at rest, rad/s (1°/s).
pub const REST_SPIN_RAD_S: f64 = 0.017_453_3;
/// The final window over which the object must stay at rest, s.
pub const REST_WINDOW_S: f64 = 0.5;

/// How an object came to rest on the pad.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettleReport {
    /// At rest over the final window: slower than 1 mm/s and 1°/s throughout, and its pose
    /// changed by under 0.1 mm and 0.1°.
    pub settled: bool,
    /// From this time on it stayed slower than 1 mm/s and 1°/s, s.
    pub rest_time_s: f64,
    /// Highest speed in the final window, mm/s.
    pub late_max_speed_mm_s: f64,
    /// Highest rotation rate in the final window, °/s.
    pub late_max_spin_deg_s: f64,
    /// How far the object moved over the final window, mm.
    pub late_drift_mm: f64,
    /// How far it turned over the final window, degrees.
    pub late_turn_deg: f64,
    /// The resting tilt: the angle between the object's z axis and the vertical, degrees.
    pub tilt_deg: f64,
    /// The resting yaw: the object's w axis from the world x axis, degrees.
    pub yaw_deg: f64,
    /// Height of the object-frame origin above the pad's top face at rest, mm.
    pub origin_height_mm: f64,
    /// Half the object's height h, mm (the origin height when it rests as placed).
    pub half_height_mm: f64,
    /// The span of a trial that needs the object still, s: from the end of the scene's
    /// `trial.settle_s` (where the trial starts moving the gripper) to the approach's end
    /// (`settle_s + move_s + standoff_m / approach_speed_m_s`), where the fingers close.
    pub trial_window_s: [f64; 2],
    /// Highest speed over that span, mm/s.
    pub trial_max_speed_mm_s: f64,
    /// Highest rotation rate over that span, °/s.
    pub trial_max_spin_deg_s: f64,
}

impl SettleReport {
    /// Whether the object stays at rest (slower than 1 mm/s and 1°/s) over the span of a
    /// trial that needs it still: what `trial` meets, whether or not it moves later (a round
    /// section balanced on an edge may roll away after a second).
    pub fn still_for_a_trial(&self) -> bool {
        self.trial_max_speed_mm_s < REST_SPEED_M_S * 1000.0 && self.trial_max_spin_deg_s < REST_SPIN_RAD_S.to_degrees()
    }
}

/// The span of a trial of `spec` that needs the object still, s (see
/// [`SettleReport::trial_window_s`]).
fn trial_window(spec: &SceneSpec) -> [f64; 2] {
    let t = &spec.trial;
    [t.settle_s, t.settle_s + t.move_s + t.standoff_m / t.approach_speed_m_s]
}

/// Drops `object` on the pad of `spec` (at the pad's centre, yaw 0; the scene applies the
/// object's own mass and friction) and steps the world for `seconds`.
pub fn settle(spec: &SceneSpec, object: &MeshObject, seconds: f64) -> SettleReport {
    settle_at(spec, object, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 }, seconds)
}

/// [`settle`] with the object placed at `placement`.
pub fn settle_at(spec: &SceneSpec, object: &MeshObject, placement: &Placement, seconds: f64) -> SettleReport {
    let mut scene = Scene::build(spec, object, placement);
    crate::math::flush_denormals();
    let dt = spec.integration.dt_s;
    let steps = (seconds / dt).ceil().max(1.0) as usize;
    let window = ((REST_WINDOW_S / dt).round() as usize).clamp(1, steps);
    let (mut rest_step, mut late_speed, mut late_spin) = (0, 0.0f64, 0.0f64);
    let (mut trial_speed, mut trial_spin) = (0.0f64, 0.0f64);
    let trial_window_s = trial_window(spec);
    let mut window_start = scene.object_pose();
    for step in 0..steps {
        if step == steps - window {
            window_start = scene.object_pose();
        }
        scene.world.step();
        let body = &scene.world.bodies[scene.object.0];
        let speed = f64::from(body.linvel().length());
        let spin = f64::from(body.angvel().length());
        if speed >= REST_SPEED_M_S || spin >= REST_SPIN_RAD_S || !speed.is_finite() || !spin.is_finite() {
            rest_step = step + 1;
        }
        if step >= steps - window {
            late_speed = late_speed.max(speed);
            late_spin = late_spin.max(spin);
        }
        let t = (step + 1) as f64 * dt;
        if t > trial_window_s[0] && t <= trial_window_s[1] {
            trial_speed = trial_speed.max(speed);
            trial_spin = trial_spin.max(spin);
        }
    }
    let pose = scene.object_pose();
    let drift = (pose.translation.vector - window_start.translation.vector).norm();
    let turn = pose.rotation.angle_to(&window_start.rotation);
    let up = pose.rotation * Vector3::z();
    let across = pose.rotation * Vector3::x();
    let foam = &scene.world.bodies[scene.foam.0];
    let pad_top = f64::from(foam.translation().z) + spec.foam.size_m[2] / 2.0;
    let finite = pose.translation.vector.iter().all(|c| c.is_finite());
    SettleReport {
        settled: finite && late_speed < REST_SPEED_M_S && late_spin < REST_SPIN_RAD_S && drift < 1e-4 && turn < 0.1f64.to_radians(),
        rest_time_s: rest_step as f64 * dt,
        late_max_speed_mm_s: late_speed * 1000.0,
        late_max_spin_deg_s: late_spin.to_degrees(),
        late_drift_mm: drift * 1000.0,
        late_turn_deg: turn.to_degrees(),
        tilt_deg: up.z.clamp(-1.0, 1.0).acos().to_degrees(),
        yaw_deg: across.y.atan2(across.x).to_degrees(),
        origin_height_mm: (pose.translation.vector.z - pad_top) * 1000.0,
        half_height_mm: scene.object_extents[0] * 500.0,
        trial_window_s,
        trial_max_speed_mm_s: trial_speed * 1000.0,
        trial_max_spin_deg_s: trial_spin.to_degrees(),
    }
}
