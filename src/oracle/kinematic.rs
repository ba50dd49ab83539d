//! The paper's section 3.4 simulation: a box is graspable from approach (θ, φ) when its
//! extent along the gripper's finger-closing axis is below the finger span.
//!
//! The paper says the gripper is moved by "rotation(θ, z) followed by rotation(φ, x)" without
//! saying where the fingers start or whether the rotations compose intrinsically. The
//! readings offered (object frame: x along w, y along l, z along h, up):
//!
//! * [`OracleReading::RzRxW`] (default): the gripper starts approaching straight down with
//!   its fingers closing along w, and `R = Rz(θ)·Rx(φ)`, so the closing axis is
//!   `(cos θ, sin θ, 0)` and the extent is `w·cos θ + l·sin θ`. φ and h never matter: they
//!   are irrelevant attributes the tree must learn to ignore (consistent with figure 15,
//!   which plots θ against l).
//! * [`OracleReading::RzRxL`]: the same rotations with the fingers initially closing along l:
//!   axis `(−sin θ cos φ, cos θ cos φ, sin φ)`.
//! * [`OracleReading::RxRzW`]: fingers along w, extrinsic order `R = Rx(φ)·Rz(θ)`:
//!   axis `(cos θ, sin θ cos φ, sin θ sin φ)`.
//!
//! The extent of a box along a unit axis `c` is `w|c_x| + l|c_y| + h|c_z|`; the grasp
//! succeeds when it is strictly below the span.

use super::{Attempt, GraspOracle, Sight};
use crate::learn::{Action, ActionSpace, Outcome, Percept, SuccessRule};
use crate::objects::{ObjectDims, ObjectSource, TableObject};
use crate::scene::SceneSpec;
use crate::seed::ExpRng;
use serde::{Deserialize, Serialize};

/// How the paper's rotation sentence is read; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum OracleReading {
    /// `Rz(θ)·Rx(φ)`, fingers initially closing along w (default).
    #[default]
    RzRxW,
    /// `Rz(θ)·Rx(φ)`, fingers initially closing along l.
    RzRxL,
    /// `Rx(φ)·Rz(θ)` (extrinsic order), fingers initially closing along w.
    RxRzW,
}

impl OracleReading {
    /// Every reading, default first.
    pub const ALL: [OracleReading; 3] = [OracleReading::RzRxW, OracleReading::RzRxL, OracleReading::RxRzW];

    /// The name used on the command line and in results.
    pub fn key(self) -> &'static str {
        match self {
            OracleReading::RzRxW => "rz-rx-w",
            OracleReading::RzRxL => "rz-rx-l",
            OracleReading::RxRzW => "rx-rz-w",
        }
    }

    /// The finger-closing axis in the object frame (x = w, y = l, z = h) for approach angles
    /// in degrees.
    pub fn closing_axis(self, theta_deg: f64, phi_deg: f64) -> [f64; 3] {
        let (st, ct) = theta_deg.to_radians().sin_cos();
        let (sp, cp) = phi_deg.to_radians().sin_cos();
        match self {
            OracleReading::RzRxW => [ct, st, 0.0],
            OracleReading::RzRxL => [-st * cp, ct * cp, sp],
            OracleReading::RxRzW => [ct, st * cp, st * sp],
        }
    }
}

/// The section 3.4 gripper model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KinematicOracle {
    /// Which reading of the paper's rotations.
    pub reading: OracleReading,
    /// Maximum finger span, mm (70 in the paper).
    pub span_mm: f64,
    /// Upper bound of θ, degrees (θ ∈ [0, 90]).
    pub theta_max_deg: f64,
    /// Upper bound of φ, degrees (φ ∈ [0, 90]).
    pub phi_max_deg: f64,
}

impl Default for KinematicOracle {
    /// The default reading with the built-in scene's gripper ([`KinematicOracle::from_scene`]).
    fn default() -> Self {
        KinematicOracle::from_scene(&SceneSpec::embedded(), OracleReading::default())
    }
}

impl KinematicOracle {
    /// The section 3.4 model of the gripper in `scene`: its span is the scene file's
    /// `gripper.max_opening_mm`, the one source of that number, so a scene with another
    /// gripper changes the kinematic study as it changes the physics. θ and φ range over the
    /// paper's [0°, 90°].
    pub fn from_scene(scene: &SceneSpec, reading: OracleReading) -> Self {
        KinematicOracle { reading, span_mm: scene.gripper.max_opening_mm, theta_max_deg: 90.0, phi_max_deg: 90.0 }
    }

    /// The object's extent along the closing axis, mm.
    pub fn closing_extent_mm(&self, object: &ObjectDims, theta_deg: f64, phi_deg: f64) -> f64 {
        let c = self.reading.closing_axis(theta_deg, phi_deg);
        object.w_mm * c[0].abs() + object.l_mm * c[1].abs() + object.h_mm * c[2].abs()
    }

    /// The fraction of uniformly random (object, action) pairs that succeed, estimated from
    /// `samples` draws.
    pub fn random_success_rate(&self, objects: &dyn ObjectSource, samples: usize, rng: &mut ExpRng) -> f64 {
        let space = self.action_space();
        let hits = (0..samples)
            .filter(|_| {
                let o = objects.next_object(rng);
                let a = space.sample(rng);
                self.closing_extent_mm(&o.dims, a.0[0], a.0[1]) < self.span_mm
            })
            .count();
        hits as f64 / samples.max(1) as f64
    }
}

impl GraspOracle for KinematicOracle {
    fn percept_names(&self) -> Vec<String> {
        vec!["h_mm".into(), "w_mm".into(), "l_mm".into()]
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::new(&[("theta_deg", 0.0, self.theta_max_deg), ("phi_deg", 0.0, self.phi_max_deg)])
    }

    /// The kinematic study perceives the true extents.
    fn perceive(&self, object: &TableObject, _rng: &mut ExpRng) -> Sight {
        let d = &object.dims;
        Sight::of_percept(Percept(vec![d.h_mm, d.w_mm, d.l_mm]))
    }

    fn attempt(&self, object: &TableObject, _sight: &Sight, action: &Action, _rng: &mut ExpRng) -> Attempt {
        let extent = self.closing_extent_mm(&object.dims, action.0[0], action.0[1]);
        let success = extent < self.span_mm;
        Attempt {
            outcome: Outcome::from_success(success),
            mode: if success { "Success" } else { "TooWide" },
            closing_extent_mm: extent,
            wall_ms: 0.0,
            detail: None,
        }
    }

    fn success_rule(&self) -> Option<std::sync::Arc<dyn SuccessRule>> {
        Some(std::sync::Arc::new(*self))
    }

    fn gripper_span_mm(&self) -> Option<f64> {
        Some(self.span_mm)
    }
}

/// The kinematic study perceives the true (h, w, l), so its rule of success is a function of
/// the percept and the action.
impl SuccessRule for KinematicOracle {
    fn success_probability(&self, percept: &Percept, action: &Action) -> f64 {
        let dims = ObjectDims { h_mm: percept.0[0], w_mm: percept.0[1], l_mm: percept.0[2] };
        f64::from(u8::from(self.closing_extent_mm(&dims, action.0[0], action.0[1]) < self.span_mm))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOX: ObjectDims = ObjectDims { h_mm: 80.0, w_mm: 50.0, l_mm: 85.0 };

    #[test]
    fn default_reading_ignores_phi_and_h() {
        let o = KinematicOracle::default();
        // θ = 0: extent is w = 50 < 70 whatever φ.
        for phi in [0.0, 30.0, 90.0] {
            assert!((o.closing_extent_mm(&BOX, 0.0, phi) - 50.0).abs() < 1e-9);
        }
        // θ = 90: extent is l = 85.
        assert!((o.closing_extent_mm(&BOX, 90.0, 45.0) - 85.0).abs() < 1e-9);
        // θ = 30: 50·cos 30° + 85·sin 30° = 43.30 + 42.5 = 85.80.
        assert!((o.closing_extent_mm(&BOX, 30.0, 0.0) - 85.801_27).abs() < 1e-4);
    }

    #[test]
    fn other_readings_use_phi_and_h() {
        let l = KinematicOracle { reading: OracleReading::RzRxL, ..KinematicOracle::default() };
        // Fingers along l at θ = φ = 0; along h at φ = 90.
        assert!((l.closing_extent_mm(&BOX, 0.0, 0.0) - 85.0).abs() < 1e-9);
        assert!((l.closing_extent_mm(&BOX, 0.0, 90.0) - 80.0).abs() < 1e-9);
        let x = KinematicOracle { reading: OracleReading::RxRzW, ..KinematicOracle::default() };
        // θ = 90, φ = 90: axis (0, 0, 1) → h.
        assert!((x.closing_extent_mm(&BOX, 90.0, 90.0) - 80.0).abs() < 1e-9);
    }
}
