//! The contact-physics validation study (`graspbench physics-check`): the grasp's friction
//! and forces against their closed-form answers, as a physics engine is validated.
//!
//! - **load**: boxes of increasing mass lifted with the scene's grip; the mass where the
//!   grasp stops holding (bisection) against Coulomb's μ·(F₁ + F₂)/(g + a), `a` the lift
//!   profile's peak acceleration; the slip during the lift and the hold at fractions of it;
//! - **incline**: a box on a fixed slab whose gravity is turned slowly (equivalent to tilting
//!   the slab); the angle where it starts to slide (bisection) against atan μ;
//! - **grip**: the finger-force readout against the commanded grip; a resting object's
//!   contact force against m·g;
//! - **rotation**: a box held off its centre of mass (a torque about the closing axis)
//!   against the torsional limit of rapier's twist-friction model (see [`twist_lever_m`]).
//!
//! Every trial is deterministic (no random draws), so the study's numbers do not depend on
//! the thread count.

pub use crate::trial::LiftProfile;
pub use agreement::{AgreementTest, Disagreement, AGREEMENT_BOUND, AGREEMENT_OBJECTS};
pub use engine::EngineResults;
pub use grip::{GripRow, RestRow};
pub use incline::{incline_creep, InclineRow};
pub use load::{LoadTest, SlipRow, STEP_ACCEL_M_S2};
pub use review::{FrictionRow, ReadoutRow, ReviewTests, SettleRow};
pub use rotation::{continuum_lever_m, twist_lever_m, RotationTest, TURN_LIMIT_DEG};

mod agreement;
mod engine;
mod grip;
mod incline;
mod load;
mod review;
mod rotation;

use crate::scene::spec::SceneSpec;
use crate::scene::{Mount, Placement, Primitive};
use crate::shape::ActionFrame;
use crate::trial::{PreparedTrial, TrialReport};
use grip::{grip_test, rest_test};
use incline::incline_test;
use load::load_test;
use rayon::prelude::*;
use rotation::rotation_test;
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s² (the scene's).
pub const G: f64 = crate::scene::GRAVITY_M_S2;

/// The box every test holds: 40 mm high, 60 mm across the closing axis, 100 mm long.
pub const TEST_BOX_MM: [f64; 3] = [40.0, 60.0, 100.0];

/// How big the study is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhysicsCheckConfig {
    /// Bisection steps of each threshold (the bracket shrinks by 2^steps).
    pub bisect_steps: usize,
    /// Fractions of the Coulomb limit at which the load test measures the slip.
    pub load_fractions: Vec<f64>,
    /// Friction coefficients of the incline test.
    pub incline_mu: Vec<f64>,
    /// Commanded grip forces of the grip test, N.
    pub grip_forces_n: Vec<f64>,
    /// Masses of the resting-force test, kg.
    pub rest_masses_kg: Vec<f64>,
    /// Offset of the grasp from the box's centre of mass along its length, m (rotation test).
    pub rotation_offset_m: f64,
    /// The approaches' θ of the review's agreement test, degrees (a scene with a `[physics]`
    /// table only: a v1 run records none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub agreement_thetas_deg: Vec<f64>,
    /// The approaches' φ of the agreement test, degrees.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub agreement_phis_deg: Vec<f64>,
}

impl PhysicsCheckConfig {
    /// The study as `graspbench physics-check` runs it.
    pub fn full() -> Self {
        PhysicsCheckConfig {
            bisect_steps: 8,
            load_fractions: vec![0.1, 0.25, 0.5, 0.75, 0.9],
            incline_mu: vec![0.3, 0.6, 0.9],
            grip_forces_n: vec![2.0, 5.0, 10.0, 15.0, 20.0, 30.0],
            rest_masses_kg: vec![0.1, 0.2, 0.5, 1.0, 2.0],
            rotation_offset_m: 0.03,
            agreement_thetas_deg: vec![0.0, 22.5, 45.0, 67.5, 90.0],
            agreement_phis_deg: (0..9).map(|k| 10.0 * f64::from(k)).collect(),
        }
    }

    /// A reduced size for the tests: fewer bisection steps and rows, the same criteria.
    pub fn reduced() -> Self {
        PhysicsCheckConfig {
            bisect_steps: 5,
            load_fractions: vec![0.5],
            incline_mu: vec![0.3, 0.6, 0.9],
            grip_forces_n: vec![5.0, 20.0],
            rest_masses_kg: vec![0.5],
            rotation_offset_m: 0.03,
            agreement_thetas_deg: vec![0.0, 45.0, 90.0],
            agreement_phis_deg: vec![0.0, 40.0, 80.0],
        }
    }
}

/// The whole study's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhysicsCheck {
    /// Its size.
    pub config: PhysicsCheckConfig,
    /// The load test.
    pub load: LoadTest,
    /// The incline test, one row per μ.
    pub incline: Vec<InclineRow>,
    /// The grip readout, one row per commanded force.
    pub grip: Vec<GripRow>,
    /// The resting contact force, one row per mass.
    pub rest: Vec<RestRow>,
    /// The rotation test.
    pub rotation: RotationTest,
    /// The tests of issue 31, run on a scene with a `[physics]` table only (absent for a v1
    /// scene, and then not written either).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub review: Option<ReviewTests>,
}

/// One criterion of [`PhysicsCheck::check`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Criterion {
    /// What is checked.
    pub name: String,
    /// The measured value against its bound, in words.
    pub detail: String,
    /// Whether it holds.
    pub pass: bool,
}

/// The slip at half the Coulomb limit that the issue accepts (MuJoCo's at the same fraction), mm.
pub const HALF_LIMIT_SLIP_MM: f64 = 1.2;

impl PhysicsCheck {
    /// Runs every test in scene `spec`, the independent parts in parallel.
    pub fn run(spec: &SceneSpec, config: &PhysicsCheckConfig) -> Self {
        let ((load, rotation), (incline, (grip, rest))) = rayon::join(
            || rayon::join(|| load_test(spec, config), || rotation_test(spec, config)),
            || {
                rayon::join(
                    || config.incline_mu.par_iter().map(|&mu| incline_test(spec, mu, config.bisect_steps)).collect(),
                    || rayon::join(|| grip_test(spec, &config.grip_forces_n), || rest_test(spec, &config.rest_masses_kg)),
                )
            },
        );
        let review = (!spec.physics.is_v1()).then(|| ReviewTests::run(spec, config));
        let mut config = config.clone();
        if spec.physics.is_v1() {
            // A v1 scene runs no review: its results keep their form.
            config.agreement_thetas_deg.clear();
            config.agreement_phis_deg.clear();
        }
        PhysicsCheck { config, load, incline, grip, rest, rotation, review }
    }

    /// The study's criteria: the drop threshold within 10% of Coulomb's (with the lift's
    /// acceleration); the slip at half the limit at most [`HALF_LIMIT_SLIP_MM`]; the sliding
    /// angle within 2° of atan μ; the grip readout within 5% of the command; the resting
    /// contact force within 2% of m·g; the torsional threshold within 25% of rapier's model;
    /// with a `[physics]` table, the review's (`review.rs`).
    pub fn check(&self) -> Vec<Criterion> {
        let mut out = Vec::new();
        let l = &self.load;
        out.push(Criterion {
            name: "load: drop threshold".into(),
            detail: format!(
                "{:.3} kg held against Coulomb's {:.3} kg with a = {:.1} m/s² ({:+.1}%, bound ±10%)",
                l.threshold_kg,
                l.coulomb_kg,
                l.lift_accel_m_s2,
                100.0 * l.threshold_error()
            ),
            pass: l.threshold_error().abs() <= 0.10,
        });
        for s in l.slips.iter().filter(|s| (s.fraction - 0.5).abs() < 1e-9) {
            out.push(Criterion {
                name: "load: slip at half the limit".into(),
                detail: format!(
                    "{:.2} mm in the lift, {:.2} mm to the check (bound {HALF_LIMIT_SLIP_MM} mm)",
                    s.lift_slip_mm, s.total_slip_mm
                ),
                pass: s.outcome == "Success" && s.total_slip_mm <= HALF_LIMIT_SLIP_MM,
            });
        }
        for r in &self.incline {
            out.push(Criterion {
                name: format!("incline: μ = {}", r.mu),
                detail: format!("slides at {:.2}° against atan μ = {:.2}° (bound ±2°)", r.slide_deg, r.predicted_deg),
                pass: (r.slide_deg - r.predicted_deg).abs() <= 2.0,
            });
        }
        for r in &self.grip {
            let worst = r.readout_n.iter().map(|f| (f / r.commanded_n - 1.0).abs()).fold(0.0, f64::max);
            out.push(Criterion {
                name: format!("grip: {} N commanded", r.commanded_n),
                detail: format!("readout {:.2} N, {:.2} N (bound ±5%)", r.readout_n[0], r.readout_n[1]),
                pass: worst <= 0.05,
            });
        }
        for r in &self.rest {
            out.push(Criterion {
                name: format!("rest: {} kg", r.mass_kg),
                detail: format!("contact force {:.4} N against m·g = {:.4} N (bound ±2%)", r.contact_n, r.weight_n),
                pass: (r.contact_n / r.weight_n - 1.0).abs() <= 0.02,
            });
        }
        out.push(rotation_criterion(&self.rotation));
        out.extend(self.review.iter().flat_map(review::criteria));
        out
    }
}

/// The rotation test's criterion: the torsional threshold within 25% of rapier's twist model,
/// or, with the pads' patch model, within 10% of the continuum patch's.
fn rotation_criterion(rot: &RotationTest) -> Criterion {
    let (model, bound) = if rot.patch_model { (rot.continuum_kg, 0.10) } else { (rot.predicted_kg, 0.25) };
    Criterion {
        name: "rotation: torsional threshold".into(),
        detail: if rot.patch_model {
            format!(
                "{:.3} kg held {:.0} mm off-centre against the continuum patch {:.3} kg (rapier's twist model {:.3} kg; bound ±10% of the patch)",
                rot.threshold_kg,
                rot.offset_m * 1e3,
                rot.continuum_kg,
                rot.predicted_kg
            )
        } else {
            format!(
                "{:.3} kg held {:.0} mm off-centre against rapier's twist model {:.3} kg (continuum patch {:.3} kg; bound ±25% of the model)",
                rot.threshold_kg,
                rot.offset_m * 1e3,
                rot.predicted_kg,
                rot.continuum_kg
            )
        },
        pass: (rot.threshold_kg / model - 1.0).abs() <= bound,
    }
}

/// The friction coefficient rapier gives the pads on the test box (the scene's
/// `physics.pad_friction_combine`: the Max rule in v1).
pub fn pad_mu(spec: &SceneSpec) -> f64 {
    spec.physics.pad_friction_combine.combine(spec.gripper.pad_friction, spec.object.friction)
}

/// One grasp of the test box from above, on a free gripper (the gripper's physics alone), the
/// scene's `[object] mass_kg` set to `mass_kg`, aiming `offset_m` along the box's length from
/// its centre.
pub fn box_trial(spec: &SceneSpec, mass_kg: f64, offset_m: f64) -> TrialReport {
    let mut spec = spec.clone();
    spec.object.mass_kg = mass_kg;
    let [h, w, l] = TEST_BOX_MM.map(|v| v * 1e-3);
    let object = Primitive::Box { h, w, l };
    let placement = Placement { xy_m: [0.0, 0.0], yaw_rad: spec.object.yaw_deg.to_radians() };
    let prepared = PreparedTrial::new(&spec, &object, &placement);
    let mut frame: ActionFrame = prepared.true_frame();
    // The box's length (its y axis) is perpendicular to w in the plane.
    let (s, c) = frame.w_yaw_rad.sin_cos();
    frame.centroid_m[0] -= s * offset_m;
    frame.centroid_m[1] += c * offset_m;
    prepared.grasp(0.0, 0.0, &frame, Mount::Free, None)
}

/// Bisection of a monotone predicate on `[lo, hi]` (`ok(lo)` assumed true, `ok(hi)` false):
/// the final bracket after `steps` halvings.
fn bisect(mut lo: f64, mut hi: f64, steps: usize, ok: &dyn Fn(f64) -> bool) -> [f64; 2] {
    for _ in 0..steps {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    [lo, hi]
}

/// A grasp holds the box when the trial succeeds with the box lifted and it slipped less than
/// this in the grasp, m. (A box over the limit of the lift's acceleration slips while the lift
/// accelerates and is caught again as it slows down: it was not held, though not dropped.)
pub const HOLD_SLIP_M: f64 = 0.005;

/// The lift's peak acceleration in `spec`, m/s² (a scene without a lift profile lifts with a
/// velocity step: [`STEP_ACCEL_M_S2`]; `run::run_physics_check` refuses such a scene).
pub fn lift_accel(spec: &SceneSpec) -> f64 {
    LiftProfile::of(&spec.trial).map_or(STEP_ACCEL_M_S2, |p| p.peak_accel_m_s2())
}

fn held(r: &TrialReport, spec: &SceneSpec) -> bool {
    r.outcome.is_success() && r.lift_m > 0.5 * spec.trial.lift_height_m && r.slip_m < HOLD_SLIP_M
}
