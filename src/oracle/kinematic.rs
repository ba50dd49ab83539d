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
//!
//! With richer levels ([`KinematicOracle::with_levels`]) the same rule grows: a grasp point
//! `s` mm along the long axis shifts the fingers' centre by `s·(e_long·c)` along the closing
//! axis, so the fingers clear the object when `E + 2|s·(e_long·c)| < opening`, and a point
//! beyond the object's end (`|s| ≥ long/2`) closes on nothing (`EmptyClose`); a preshape's
//! opening takes the span's place, and a grip force below the Coulomb hold force
//! `m g / (2 μ)` (the scene's object mass, the larger of the pad's and the object's friction)
//! lets the object slip (`Slipped`). The percept is the true box at the task's level
//! ([`PerceptLevel::of_box`]).

use super::{Attempt, GraspOracle, Sight};
use crate::learn::{Action, ActionSpace, Outcome, Percept, SuccessRule};
use crate::objects::{ObjectDims, ObjectSource, TableObject};
use crate::scene::SceneSpec;
use crate::seed::ExpRng;
use crate::shape::{ActionLevel, PerceptLevel};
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
    /// What the learner is shown (left out of the JSON at the default, so old hashes stay).
    #[serde(default, skip_serializing_if = "PerceptLevel::is_extents")]
    pub percept: PerceptLevel,
    /// What the learner chooses (left out of the JSON at the default).
    #[serde(default, skip_serializing_if = "ActionLevel::is_approach")]
    pub action: ActionLevel,
    /// The smallest grip force that holds the object, N (preshape tasks; `None` elsewhere).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_force_n: Option<f64>,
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
        KinematicOracle {
            reading,
            span_mm: scene.gripper.max_opening_mm,
            theta_max_deg: 90.0,
            phi_max_deg: 90.0,
            percept: PerceptLevel::Extents,
            action: ActionLevel::Approach,
            hold_force_n: None,
        }
    }

    /// The same model at other levels. A preshape level takes its opening range from the
    /// scene's gripper unless it names one, its force range up to the finger motor's limit,
    /// and the hold force from the scene's object and friction (see the module docs).
    pub fn with_levels(self, scene: &SceneSpec, percept: PerceptLevel, action: ActionLevel) -> Self {
        let hold_force_n = matches!(action, ActionLevel::Preshape { .. }).then(|| {
            let mu = scene.gripper.pad_friction.max(scene.object.friction);
            scene.object.mass_kg * crate::scene::GRAVITY_M_S2 / (2.0 * mu)
        });
        KinematicOracle { percept, action, hold_force_n, ..self }
    }

    /// How `action` ends on a box of `object`'s extents: the clearance of the fingers, the
    /// grasp point on the object, the grip force. `(success, mode, closing extent)`.
    fn judge(&self, object: &ObjectDims, action: &Action) -> (bool, &'static str, f64) {
        let a = self.action.read(action);
        let extent = self.closing_extent_mm(object, a.theta_deg, a.phi_deg);
        let opening = a.opening_mm.unwrap_or(self.span_mm);
        let (long, long_axis) = if object.l_mm >= object.w_mm { (object.l_mm, 1) } else { (object.w_mm, 0) };
        let shift = a.offset_mm * self.reading.closing_axis(a.theta_deg, a.phi_deg)[long_axis];
        if a.offset_mm.abs() >= long / 2.0 {
            (false, "EmptyClose", extent)
        } else if extent + 2.0 * shift.abs() >= opening {
            (false, "TooWide", extent)
        } else if a.grip_force_n.is_some_and(|f| f < self.hold_force_n.unwrap_or(0.0)) {
            (false, "Slipped", extent)
        } else {
            (true, "Success", extent)
        }
    }

    /// The quality of a successful `action`: on a preshape level the Coulomb hold margin
    /// `1 − F_hold / F`, the share of the chosen grip force F left over once the object's
    /// weight is held (the physics trial's load ramp measures the same share of a grip's
    /// friction; the model's friction is exact, so this is what the ramp would find on a
    /// centred grasp); 1 at the levels without a grip force, whose model grades no finer than
    /// success.
    pub fn hold_margin(&self, action: &Action) -> f64 {
        match (self.action.read(action).grip_force_n, self.hold_force_n) {
            (Some(force), Some(hold)) if force > 0.0 => (1.0 - hold / force).clamp(0.0, 1.0),
            _ => 1.0,
        }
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
        crate::learn::flat_names(&self.percept.fields())
    }

    fn percept_fields(&self) -> Vec<crate::learn::Field> {
        self.percept.fields()
    }

    fn action_space(&self) -> ActionSpace {
        self.action.space([0.0, self.theta_max_deg], [0.0, self.phi_max_deg])
    }

    /// The kinematic study perceives the true box, at the oracle's percept level.
    fn perceive(&self, object: &TableObject, _rng: &mut ExpRng) -> Sight {
        let d = &object.dims;
        Sight::of_percept(Percept(self.percept.of_box([d.h_mm, d.w_mm, d.l_mm])))
    }

    fn attempt(&self, object: &TableObject, _sight: &Sight, action: &Action, _rng: &mut ExpRng) -> Attempt {
        let (success, mode, extent) = self.judge(&object.dims, action);
        let quality = if success { self.hold_margin(action) } else { 0.0 };
        Attempt { outcome: Outcome::from_success(success), mode, closing_extent_mm: extent, wall_ms: 0.0, quality, detail: None }
    }

    /// The rule as a function of the percept: the extents (or the shape level's semi-axes)
    /// fix the box; a range image or points would have to be measured first, so those levels
    /// offer no rule (no clairvoyant ceiling).
    fn success_rule(&self) -> Option<std::sync::Arc<dyn SuccessRule>> {
        matches!(self.percept, PerceptLevel::Extents | PerceptLevel::Shape)
            .then(|| std::sync::Arc::new(*self) as std::sync::Arc<dyn SuccessRule>)
    }

    fn gripper_span_mm(&self) -> Option<f64> {
        Some(self.span_mm)
    }
}

/// The kinematic study perceives the true (h, w, l), so its rule of success is a function of
/// the percept and the action.
impl SuccessRule for KinematicOracle {
    fn success_probability(&self, percept: &Percept, action: &Action) -> f64 {
        let v = |i: usize| percept.0.get(i).copied().unwrap_or(f64::NAN);
        let dims = match self.percept {
            PerceptLevel::Shape => ObjectDims { h_mm: 2.0 * v(2), w_mm: 2.0 * v(0), l_mm: 2.0 * v(1) },
            _ => ObjectDims { h_mm: v(0), w_mm: v(1), l_mm: v(2) },
        };
        f64::from(u8::from(self.judge(&dims, action).0))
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

    #[test]
    fn richer_levels_add_a_grasp_point_an_opening_and_a_force() {
        let scene = SceneSpec::embedded();
        let pre = ActionLevel::Preshape { offset_max_mm: 45.0, opening_mm: [5.0, 70.0], grip_force_n: [0.5, 40.0] };
        let o = KinematicOracle::default().with_levels(&scene, PerceptLevel::RangeImage, pre);
        let hold = o.hold_force_n.unwrap();
        assert!(hold > 0.0 && hold < 40.0, "{hold}");
        let judge = |a: &[f64]| o.judge(&BOX, &Action(a.to_vec())).1;
        // θ = 0 closes across w = 50 mm; the long axis is l = 85 mm.
        assert_eq!(judge(&[0.0, 0.0, 10.0, 60.0, hold + 1.0]), "Success");
        assert_eq!(judge(&[0.0, 0.0, 43.0, 60.0, hold + 1.0]), "EmptyClose", "past the end (42.5 mm)");
        assert_eq!(judge(&[0.0, 0.0, 0.0, 49.0, hold + 1.0]), "TooWide", "opened narrower than w");
        assert_eq!(judge(&[0.0, 0.0, 0.0, 60.0, hold * 0.5]), "Slipped");
        // The quality is the hold margin: a grip of twice the hold force has half to spare.
        let margin = o.hold_margin(&Action(vec![0.0, 0.0, 10.0, 60.0, 2.0 * hold]));
        assert!((margin - 0.5).abs() < 1e-12, "{margin}");
        assert_eq!(KinematicOracle::default().hold_margin(&Action(vec![0.0, 0.0])), 1.0);
        // θ = 90 closes along l: a shifted point pushes a finger into the object.
        let wide = KinematicOracle { span_mm: 100.0, ..KinematicOracle::default() }.with_levels(
            &scene,
            PerceptLevel::Extents,
            ActionLevel::ApproachPoint { offset_max_mm: 45.0 },
        );
        assert_eq!(wide.judge(&BOX, &Action(vec![90.0, 0.0, 0.0])).1, "Success");
        assert_eq!(wide.judge(&BOX, &Action(vec![90.0, 0.0, 10.0])).1, "TooWide", "85 + 2·10 ≥ 100");
        assert_eq!(o.action_space().dim(), 5);
        assert_eq!(o.percept_names().len(), 2 * 64 * 64);
        assert!(o.success_rule().is_none(), "no rule reads a range image");
        // The default levels leave the serialised oracle (and so every v1 hash) as it was.
        let json = serde_json::to_string(&KinematicOracle::default()).unwrap();
        assert!(!json.contains("percept") && !json.contains("action") && !json.contains("hold"), "{json}");
    }
}
