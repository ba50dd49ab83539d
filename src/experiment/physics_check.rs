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

use crate::scene::spec::SceneSpec;
use crate::scene::{configure_integration, Mount, Placement, Primitive};
use crate::shape::ActionFrame;
pub use crate::trial::LiftProfile;
use crate::trial::{PreparedTrial, TrialReport};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s²: the scene's ([`crate::scene::GRAVITY_M_S2`]).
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
        }
    }
}

/// One slip measurement of the load test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlipRow {
    /// Fraction of the Coulomb limit.
    pub fraction: f64,
    /// Mass of the box, kg.
    pub mass_kg: f64,
    /// The trial's outcome.
    pub outcome: String,
    /// Slip relative to the fingers from the end of the close to the end of the lift, mm.
    pub lift_slip_mm: f64,
    /// ... to the end of the hold (the check), mm.
    pub total_slip_mm: f64,
}

/// The load test's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadTest {
    /// The combined friction coefficient of pad and box (rapier's Max rule).
    pub mu: f64,
    /// Commanded force of each finger, N.
    pub grip_n: f64,
    /// The lift's peak acceleration, m/s².
    pub lift_accel_m_s2: f64,
    /// Coulomb's limit with the lift's acceleration: μ·(F₁ + F₂)/(g + a), kg.
    pub coulomb_kg: f64,
    /// Coulomb's limit at rest, μ·(F₁ + F₂)/g, kg.
    pub coulomb_rest_kg: f64,
    /// The heaviest box held (bisection's lower end), kg.
    pub threshold_kg: f64,
    /// The bisection's bracket [held, not held], kg.
    pub bracket_kg: [f64; 2],
    /// Slip at fractions of the limit.
    pub slips: Vec<SlipRow>,
    /// The same with the lift's velocity as a step ([`STEP_ACCEL_M_S2`]: the lift before the
    /// trapezoidal profile), at the same masses: where the creep came from.
    #[serde(default)]
    pub step_slips: Vec<SlipRow>,
}

/// A lift acceleration that reaches any lift speed within one physics step: the velocity
/// step of the straight-line lift the trial had before its trapezoidal profile, m/s².
pub const STEP_ACCEL_M_S2: f64 = 1e5;

impl LoadTest {
    /// The threshold's error relative to Coulomb, a fraction (negative: drops early).
    pub fn threshold_error(&self) -> f64 {
        self.threshold_kg / self.coulomb_kg - 1.0
    }
}

/// One friction coefficient of the incline test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InclineRow {
    /// Friction coefficient of both the slab and the box.
    pub mu: f64,
    /// atan μ, degrees.
    pub predicted_deg: f64,
    /// The smallest tilt at which the box slid (bisection's upper end), degrees.
    pub slide_deg: f64,
    /// The bisection's bracket [stuck, slid], degrees.
    pub bracket_deg: [f64; 2],
    /// How far the box crept at the largest tilt it held, mm.
    pub creep_mm: f64,
}

/// One commanded grip of the grip test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GripRow {
    /// Commanded force of each finger, N.
    pub commanded_n: f64,
    /// Each finger's readout at the check (the box lifted), N.
    pub readout_n: [f64; 2],
    /// The trial's outcome.
    pub outcome: String,
}

/// One mass of the resting-force test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RestRow {
    /// Mass of the box, kg.
    pub mass_kg: f64,
    /// m·g, N.
    pub weight_n: f64,
    /// The box's contact force on the pad after settling, N.
    pub contact_n: f64,
}

/// The rotation test's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RotationTest {
    /// Offset of the grasp from the centre of mass, along the box's length, m.
    pub offset_m: f64,
    /// The twist lever arm of rapier's model for the pad's contact patch, m.
    pub twist_lever_m: f64,
    /// The mean lever arm of a uniformly pressed patch (a continuum model), m.
    pub continuum_lever_m: f64,
    /// rapier's torsional limit: m = μ·(F₁ + F₂)·r_twist / ((g + a)·d), kg.
    pub predicted_kg: f64,
    /// The same with the continuum lever arm, kg.
    pub continuum_kg: f64,
    /// The heaviest box held without turning more than [`TURN_LIMIT_DEG`], kg.
    pub threshold_kg: f64,
    /// The bisection's bracket, kg.
    pub bracket_kg: [f64; 2],
}

/// A box that turned more than this in the grasp counts as not held by the rotation test, deg.
pub const TURN_LIMIT_DEG: f64 = 5.0;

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
        PhysicsCheck { config: config.clone(), load, incline, grip, rest, rotation }
    }

    /// The study's criteria: the drop threshold within 10% of Coulomb's (with the lift's
    /// acceleration); the slip at half the limit at most [`HALF_LIMIT_SLIP_MM`]; the sliding
    /// angle within 2° of atan μ; the grip readout within 5% of the command; the resting
    /// contact force within 2% of m·g; the torsional threshold within 25% of rapier's model.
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
        let rot = &self.rotation;
        out.push(Criterion {
            name: "rotation: torsional threshold".into(),
            detail: format!(
                "{:.3} kg held {:.0} mm off-centre against rapier's twist model {:.3} kg (continuum patch {:.3} kg; bound ±25% of the model)",
                rot.threshold_kg,
                rot.offset_m * 1e3,
                rot.predicted_kg,
                rot.continuum_kg
            ),
            pass: (rot.threshold_kg / rot.predicted_kg - 1.0).abs() <= 0.25,
        });
        out
    }
}

/// The friction coefficient rapier gives the pads on the test box (their Max rule).
pub fn pad_mu(spec: &SceneSpec) -> f64 {
    spec.gripper.pad_friction.max(spec.object.friction)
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

fn load_test(spec: &SceneSpec, config: &PhysicsCheckConfig) -> LoadTest {
    let mu = pad_mu(spec);
    let grip = spec.gripper.grip_force_n;
    let a = lift_accel(spec);
    let coulomb = mu * 2.0 * grip / (G + a);
    let bracket = bisect(0.5 * coulomb, 2.0 * coulomb, config.bisect_steps, &|m| held(&box_trial(spec, m, 0.0), spec));
    let slip_rows = |spec: &SceneSpec| -> Vec<SlipRow> {
        config
            .load_fractions
            .par_iter()
            .map(|&fraction| {
                let r = box_trial(spec, fraction * coulomb, 0.0);
                SlipRow {
                    fraction,
                    mass_kg: fraction * coulomb,
                    outcome: r.outcome.name().into(),
                    lift_slip_mm: r.lift_slip_m * 1e3,
                    total_slip_mm: r.slip_m * 1e3,
                }
            })
            .collect()
    };
    let slips = slip_rows(spec);
    let mut stepped = spec.clone();
    stepped.trial.lift_accel_m_s2 = Some(STEP_ACCEL_M_S2);
    let step_slips = slip_rows(&stepped);
    LoadTest {
        mu,
        grip_n: grip,
        lift_accel_m_s2: a,
        coulomb_kg: coulomb,
        coulomb_rest_kg: mu * 2.0 * grip / G,
        threshold_kg: bracket[0],
        bracket_kg: bracket,
        slips,
        step_slips,
    }
}

/// The contact patch of a pad on the test box grasped from above: the finger's width along
/// the box's length, and from the finger tips (at the aim point, `grasp_depth_m` below the
/// centroid) up to the box's top, m.
fn pad_patch_m(spec: &SceneSpec) -> [f64; 2] {
    let width = spec.gripper.finger_width_mm * 1e-3;
    let height = (TEST_BOX_MM[0] * 1e-3 / 2.0 + spec.trial.grasp_depth_m).min(spec.gripper.finger_length_mm * 1e-3);
    [width, height]
}

/// The twist lever arm rapier's `Simplified` friction model gives a flat patch: its twist
/// limit is μ·Σ Nₖ·dₖ over the manifold's points, dₖ their distance from the friction centre;
/// a face-on-face manifold has the patch's four corners with equal normal impulses at rest, so
/// the limit is μ·N times the half-diagonal of the patch.
pub fn twist_lever_m(patch_m: [f64; 2]) -> f64 {
    0.5 * patch_m[0].hypot(patch_m[1])
}

/// The mean distance from the centre of a uniformly pressed `a`×`b` rectangle: the
/// continuum model's torsional lever arm (μ·N times it is the patch's pivoting friction).
pub fn continuum_lever_m(patch_m: [f64; 2]) -> f64 {
    // Numerical mean over a fine grid (closed forms exist but are unwieldy for a ≠ b).
    let n = 200;
    let [a, b] = patch_m;
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            let x = ((i as f64 + 0.5) / n as f64 - 0.5) * a;
            let y = ((j as f64 + 0.5) / n as f64 - 0.5) * b;
            sum += x.hypot(y);
        }
    }
    sum / (n * n) as f64
}

fn rotation_test(spec: &SceneSpec, config: &PhysicsCheckConfig) -> RotationTest {
    let mu = pad_mu(spec);
    let grip = spec.gripper.grip_force_n;
    let a = lift_accel(spec);
    let d = config.rotation_offset_m;
    let patch = pad_patch_m(spec);
    let (r_twist, r_cont) = (twist_lever_m(patch), continuum_lever_m(patch));
    let predicted = mu * 2.0 * grip * r_twist / ((G + a) * d);
    let continuum = mu * 2.0 * grip * r_cont / ((G + a) * d);
    let ok = |m: f64| {
        let r = box_trial(spec, m, d);
        held(&r, spec) && r.turned_in_grasp_deg < TURN_LIMIT_DEG
    };
    let bracket = bisect(0.25 * predicted, 2.0 * predicted, config.bisect_steps, &ok);
    RotationTest {
        offset_m: d,
        twist_lever_m: r_twist,
        continuum_lever_m: r_cont,
        predicted_kg: predicted,
        continuum_kg: continuum,
        threshold_kg: bracket[0],
        bracket_kg: bracket,
    }
}

fn grip_test(spec: &SceneSpec, forces: &[f64]) -> Vec<GripRow> {
    forces
        .par_iter()
        .map(|&f| {
            let mut s = spec.clone();
            s.gripper.grip_force_n = f;
            let r = box_trial(&s, spec.object.mass_kg, 0.0);
            GripRow { commanded_n: f, readout_n: r.finger_forces_n, outcome: r.outcome.name().into() }
        })
        .collect()
}

/// Settling time of the resting-force test, s (the pad's spring under 2 kg rings for tenths of
/// a second).
const REST_SETTLE_S: f64 = 1.5;

fn rest_test(spec: &SceneSpec, masses: &[f64]) -> Vec<RestRow> {
    masses
        .par_iter()
        .map(|&m| {
            let mut s = spec.clone();
            s.object.mass_kg = m;
            s.trial.settle_s = REST_SETTLE_S;
            let [h, w, l] = TEST_BOX_MM.map(|v| v * 1e-3);
            let prepared = PreparedTrial::new(&s, &Primitive::Box { h, w, l }, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 });
            let scene = prepared.scene();
            let dt = f64::from(scene.world.integration_parameters.dt);
            let contact: f64 =
                scene.world.narrow_phase.contact_pairs_with(scene.object.1).map(|p| f64::from(p.total_impulse_magnitude()) / dt).sum();
            RestRow { mass_kg: m, weight_n: m * G, contact_n: contact }
        })
        .collect()
}

/// Incline timing: the tilt grows at this rate, then holds for [`INCLINE_HOLD_S`].
const INCLINE_RATE_DEG_S: f64 = 20.0;
const INCLINE_HOLD_S: f64 = 1.0;
/// A box that moved more than this along the slope slid, m.
const SLID_M: f64 = 0.001;

/// How far the test box on a fixed slab (both of friction `mu`) moves while gravity turns
/// slowly from vertical to `tilt_deg` about the x axis and holds there, m.
pub fn incline_creep(spec: &SceneSpec, mu: f64, tilt_deg: f64) -> f64 {
    use rapier3d::prelude::*;
    let mut world = PhysicsWorld::new();
    configure_integration(&mut world.integration_parameters, spec);
    let [h, w, l] = TEST_BOX_MM.map(|v| (v * 1e-3) as f32);
    world.insert_collider(ColliderBuilder::cuboid(0.5, 0.5, 0.025).translation(Vector::new(0.0, 0.0, -0.025)).friction(mu as f32), None);
    let body = world.insert_body(RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 0.0, h / 2.0 + 0.0002)).can_sleep(false));
    world.insert_collider(
        ColliderBuilder::cuboid(w / 2.0, l / 2.0, h / 2.0).mass(spec.object.mass_kg as f32).friction(mu as f32),
        Some(body),
    );
    let dt = spec.integration.dt_s;
    let gravity = |deg: f64| {
        let (s, c) = deg.to_radians().sin_cos();
        Vector::new(0.0, (-G * s) as f32, (-G * c) as f32)
    };
    world.gravity = gravity(0.0);
    for _ in 0..(0.2 / dt) as usize {
        world.step();
    }
    let start = crate::math::from_vector(world.bodies[body].translation());
    let ramp = (tilt_deg / INCLINE_RATE_DEG_S / dt).ceil().max(1.0) as usize;
    for k in 1..=ramp {
        world.gravity = gravity(tilt_deg * k as f64 / ramp as f64);
        world.step();
    }
    for _ in 0..(INCLINE_HOLD_S / dt) as usize {
        world.step();
    }
    (crate::math::from_vector(world.bodies[body].translation()) - start).norm()
}

fn incline_test(spec: &SceneSpec, mu: f64, steps: usize) -> InclineRow {
    let predicted = mu.atan().to_degrees();
    // Bracket ±10° around the prediction, bisected twice as finely as the load (cheap worlds).
    let bracket = bisect((predicted - 10.0).max(0.0), predicted + 10.0, steps + 3, &|deg| incline_creep(spec, mu, deg) < SLID_M);
    InclineRow {
        mu,
        predicted_deg: predicted,
        slide_deg: bracket[1],
        bracket_deg: bracket,
        creep_mm: incline_creep(spec, mu, bracket[0]) * 1e3,
    }
}

/// Another engine's numbers on the same tests (MuJoCo's, written by
/// `benches/mujoco/physics_check.py`), read for the report to put beside rapier's. Every part
/// is optional: an engine that cannot run a test leaves it out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EngineResults {
    /// The engine and its version (`mujoco 4.1.0`).
    pub engine: String,
    /// Its load test.
    #[serde(default)]
    pub load: Option<LoadTest>,
    /// Its incline test.
    #[serde(default)]
    pub incline: Vec<InclineRow>,
    /// Its grip readout.
    #[serde(default)]
    pub grip: Vec<GripRow>,
    /// Its rotation test.
    #[serde(default)]
    pub rotation: Option<RotationTest>,
}

impl EngineResults {
    /// Reads an engine's results file; the error names the file.
    pub fn read(path: &std::path::Path) -> crate::error::Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| crate::error::Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| crate::error::Error::Results {
            path: path.to_path_buf(),
            reason: format!("not an engine's physics-check results: {e}"),
        })
    }
}
