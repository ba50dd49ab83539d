//! The scene file's `[physics]` table: the contact model and the tests of rest that a grasp
//! reviewer asked for (issue 31), each a field whose absence is the behaviour of the v1
//! scenes and tasks. `scenes/lab.toml` has no `[physics]` table (the v1 tasks embed it and
//! keep their hashes); `scenes/lab-v2.toml` turns every field on.

use rapier3d::prelude::CoefficientCombineRule;
use serde::{Deserialize, Serialize};

/// The `[physics]` table. Its [`Default`] is the v1 physics, and a scene whose table is the
/// default serialises without it (so a v1 scene, and a task embedding one, keeps its form).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsSpec {
    /// Which contact points the force readouts (the guards, the success check, the trial's
    /// JSON, the recordings) add up.
    pub force_readout: ForceReadout,
    /// How the finger pads' friction combines with the object's.
    pub pad_friction_combine: FrictionCombine,
    /// The settle ends once every dynamic body's fastest point is slower than this, m/s, and the
    /// glide through free space only runs while every body but the carriers (the gripper and
    /// the arm) is that slow. 0 (absent, v1): the settle is the trial's `settle_s`, and the
    /// glide runs whatever moves.
    pub rest_speed_m_s: f64,
    /// The longest settle with a rest speed, s (a body still moving then is left moving, and
    /// the glide waits for it).
    pub max_settle_s: f64,
    /// Angular damping of the object while it rests on its support, 1/s: the rolling resistance
    /// that stops a lying cylinder (rapier 0.36 has no rolling-resistance coefficient, so
    /// rapier's angular damping stands in for it; the close removes it, so it never acts in the
    /// grasp). 0 (v1): none.
    pub rolling_damping_per_s: f64,
    /// The object's rolling-resistance lever arm on its support, m: until the close, a torque
    /// of at most this times its weight opposes its roll, and stops it ([`crate::scene::Scene::resist_rolling`];
    /// rapier's angular damping alone leaves a lying cylinder rolling). 0 (v1): none.
    pub rolling_resistance_m: f64,
    /// A success also needs the object lifted by at least this fraction of the trial's
    /// `lift_height_m` at the check. 0 (v1): the finger forces alone decide.
    pub held_min_lift_fraction: f64,
    /// A success also needs the object to have slipped less than this in the grasp (from the
    /// end of the close to the check), m. 0 (v1): not tested.
    pub held_max_slip_m: f64,
    /// A success also needs the object to have turned less than this in the grasp, degrees.
    /// 0 (v1): not tested.
    pub held_max_turn_deg: f64,
    /// A failed grasp whose fingers both touched the object is named by where the object is at
    /// the check, before any other test: on the pad or the table it is `Dropped`, or `Toppled`
    /// if it lies on another face than it settled on. false (v1): `ApproachCollision` and
    /// `EmptyClose` are tested first, and `Dropped` is a lift under 1 cm.
    pub outcome_by_support: bool,
    /// The glide through free space also ends before a tick in which any point of the gripper
    /// or the arm would travel farther than the glide's clearance less rapier's contact
    /// prediction distance (so no contact can begin unseen within a glided tick). false (v1):
    /// the clearance alone.
    pub glide_travel_bound: bool,
    /// An arm link that presses on the object ends the trial as `LinkCollision` (a kinematic
    /// link pushes with unbounded force). false (v1): the link pushes on, unreported.
    pub link_object_collision: bool,
    /// Once both fingers hold, a centring servo on the difference of their travels keeps the
    /// jaws centred on the palm as a parallel gripper's linkage does: each finger's force is
    /// the grip ∓ half of k·(s₀ − s₁) + c·(ṡ₀ − ṡ₁), N/m. 0 (v1): the two force-saturated
    /// fingers are independent, and fingers and object can drift along the closing axis.
    pub centring_stiffness_n_per_m: f64,
    /// The centring servo's damping c, N·s/m.
    pub centring_damping_n_s_per_m: f64,
    /// The slip is measured in the pads' plane (across the closing axis) rather than in all
    /// three directions. false (v1): all three, the jaws' drift included.
    pub slip_in_pad_plane: bool,
    /// The pads' torsional friction is a uniformly pressed patch's rather than rapier's
    /// four-corner bound (about 1.8 times stronger on a square patch): a contact modification
    /// hook pulls the pads' solver contacts toward their centroid ([`crate::scene::PatchTwist`]).
    /// false (v1): rapier's.
    pub pad_twist_patch: bool,
    /// Static friction in the grasp: once both fingers hold, a joint pins the object to the
    /// palm (but along the closing axis) while the pads' friction can carry its load, and
    /// releases it to rapier's friction when it cannot (`trial/anchor.rs`). rapier's friction
    /// alone creeps a little every step, so the turn and slip in the grasp depended on the
    /// held step. false (v1): rapier's friction alone.
    pub grip_anchor: bool,
}

impl PhysicsSpec {
    /// Whether this is the v1 physics (every field absent).
    pub fn is_v1(&self) -> bool {
        *self == PhysicsSpec::default()
    }

    /// Every numeric field with whether it is valid, named as in the file: all must be finite
    /// and not negative, a rest speed needs a positive settle cap.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        let fields = [
            ("physics.rest_speed_m_s", self.rest_speed_m_s),
            ("physics.max_settle_s", self.max_settle_s),
            ("physics.rolling_damping_per_s", self.rolling_damping_per_s),
            ("physics.rolling_resistance_m", self.rolling_resistance_m),
            ("physics.held_min_lift_fraction", self.held_min_lift_fraction),
            ("physics.held_max_slip_m", self.held_max_slip_m),
            ("physics.held_max_turn_deg", self.held_max_turn_deg),
            ("physics.centring_stiffness_n_per_m", self.centring_stiffness_n_per_m),
            ("physics.centring_damping_n_s_per_m", self.centring_damping_n_s_per_m),
        ];
        for (name, v) in fields {
            if !v.is_finite() || v < 0.0 {
                return Err((name.into(), format!("{v} must be a finite number, 0 or more")));
            }
        }
        if self.rolling_resistance_m > MAX_ROLLING_LEVER_M {
            return Err((
                "physics.rolling_resistance_m".into(),
                format!("{} must be at most {MAX_ROLLING_LEVER_M} m (a lever arm of the contact's size)", self.rolling_resistance_m),
            ));
        }
        if self.held_min_lift_fraction > 1.0 {
            return Err(("physics.held_min_lift_fraction".into(), format!("{} must be at most 1", self.held_min_lift_fraction)));
        }
        if self.rest_speed_m_s > 0.0 && !(self.max_settle_s > 0.0 && self.max_settle_s <= MAX_SETTLE_S) {
            return Err((
                "physics.max_settle_s".into(),
                format!("{} must be more than 0 and at most {MAX_SETTLE_S} with a rest speed", self.max_settle_s),
            ));
        }
        Ok(())
    }
}

/// The longest rolling-resistance lever arm a scene may ask for, m.
const MAX_ROLLING_LEVER_M: f64 = 0.01;

/// The longest settle a scene may ask for, s.
const MAX_SETTLE_S: f64 = 10.0;

/// Which contact points a force readout adds up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceReadout {
    /// Every point of the pair's solver manifolds (rapier's `total_impulse_magnitude`; v1).
    /// rapier writes impulses only to the points it solves (at most four a manifold), so the
    /// others keep the impulse of the last step they were solved in.
    #[default]
    AllPoints,
    /// The points the solver solved in the last step: each solver contact's manifold point.
    SolvedContacts,
}

/// How the pads' friction combines with the object's (rapier's combine rules, set on the pads,
/// whose rule takes priority over the object's `Average`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionCombine {
    /// The larger of the two (v1): every object below the pads' friction grips as the pads.
    #[default]
    Max,
    /// √(μ_pad·μ_object): the object's own friction changes its grip.
    GeometricMean,
}

impl FrictionCombine {
    /// The rapier rule that combines this way.
    pub fn rule(self) -> CoefficientCombineRule {
        match self {
            FrictionCombine::Max => CoefficientCombineRule::Max,
            FrictionCombine::GeometricMean => CoefficientCombineRule::GeometricMean,
        }
    }

    /// The combined coefficient of a pad of friction `pad` on an object of friction `object`,
    /// in f64: what rapier computes in f32 with the pad's [`rule`](Self::rule), which takes
    /// priority over the object's default `Average` (a unit test compares the two).
    pub fn combine(self, pad: f64, object: f64) -> f64 {
        match self {
            FrictionCombine::Max => pad.max(object),
            FrictionCombine::GeometricMean => (pad.max(0.0) * object.max(0.0)).sqrt(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_combined_friction_is_rapiers() {
        for rule in [FrictionCombine::Max, FrictionCombine::GeometricMean] {
            for (pad, object) in [(0.9, 0.3), (0.9, 0.8), (0.9, 1.2), (0.5, 0.0)] {
                let rapier = CoefficientCombineRule::combine(pad as f32, object as f32, rule.rule(), CoefficientCombineRule::Average);
                assert!((rule.combine(pad, object) - f64::from(rapier)).abs() < 1e-6, "{rule:?} {pad} {object}");
            }
        }
        assert!((FrictionCombine::GeometricMean.combine(0.9, 0.4) - 0.6).abs() < 1e-12);
    }

    #[test]
    fn the_v2_scene_is_the_default_scene_with_the_physics_on() {
        use crate::scene::spec::SceneSpec;
        let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab-v2.toml"));
        let v2 = SceneSpec::load(path).unwrap();
        assert_eq!(v2.physics.force_readout, ForceReadout::SolvedContacts);
        assert_eq!(v2.physics.pad_friction_combine, FrictionCombine::GeometricMean);
        assert!(v2.physics.rest_speed_m_s > 0.0 && !v2.physics.is_v1());
        let lab = SceneSpec::embedded();
        assert!(lab.physics.is_v1());
        assert_eq!(v2.trial.hold_s, 1.0);
        assert_eq!((v2.integration.held_dt_s, lab.integration.held_dt_s), (Some(0.004), Some(0.006)));
        let mut back = SceneSpec { physics: PhysicsSpec::default(), ..v2 };
        back.trial.hold_s = lab.trial.hold_s;
        back.integration.held_dt_s = lab.integration.held_dt_s;
        assert_eq!(back, lab);
        // A v1 scene serialises without the table (the v1 tasks' hashes).
        assert!(!serde_json::to_string(&lab).unwrap().contains("physics"));
    }

    #[test]
    fn the_default_is_v1_and_bad_values_name_their_field() {
        assert!(PhysicsSpec::default().is_v1());
        let bad = PhysicsSpec { rest_speed_m_s: 1e-4, max_settle_s: 0.0, ..PhysicsSpec::default() };
        assert_eq!(bad.check().unwrap_err().0, "physics.max_settle_s");
        let nan = PhysicsSpec { rolling_damping_per_s: f64::NAN, ..PhysicsSpec::default() };
        assert_eq!(nan.check().unwrap_err().0, "physics.rolling_damping_per_s");
    }
}
