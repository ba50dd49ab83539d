//! The tests of issue 31 (physics a grasp reviewer accepts), run on a scene with a `[physics]`
//! table (`scenes/lab-v2.toml`); a v1 scene runs none of them, so its results keep their form.
//!
//! - **readouts**: the finger-force readout against the commanded grip where the v1 sum over
//!   every manifold point read up to +159%: a mesh object from above and tilted, a box at φ 60°;
//! - **settle**: a lying cylinder settles before the glide (the glided trial and the stepped
//!   one agree, and it does not roll before the close);
//! - **drift**: the jaws' midpoint during the hold (fingers and object sliding together along
//!   the closing axis), the held box's and the tilted eraser's;
//! - **friction**: the drop threshold of boxes of two friction coefficients against Coulomb
//!   with the pads' combined μ;
//! - **agreement**: the outcomes against the no-glide reference at `dt_s` (`agreement.rs`).

use super::agreement::{self, object, AgreementTest};
use super::load::drop_threshold;
use super::{pad_mu, PhysicsCheckConfig};
use crate::scene::spec::SceneSpec;
use crate::scene::{Mount, Placement, Primitive};
use crate::trial::{run_trial, PreparedTrial};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One readout case: an object grasped at (θ, φ) with the scene's grip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReadoutRow {
    /// The object, as `--object` names it.
    pub object: String,
    /// The approach's θ and φ, degrees.
    pub theta_phi_deg: [f64; 2],
    /// Commanded force of each finger, N.
    pub commanded_n: f64,
    /// Each finger's readout at the check, N (zero when the trial could not run).
    pub readout_n: [f64; 2],
    /// The trial's outcome, or why the object could not be loaded.
    pub outcome: String,
    /// How fast the jaws' midpoint moved along the closing axis during the hold, mm/s.
    pub jaw_drift_mm_s: f64,
    /// The slip from the end of the close to the check, mm.
    pub slip_mm: f64,
}

/// The lying cylinder's settle and its trial with the arm, glided and stepped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SettleRow {
    /// The object.
    pub object: String,
    /// How long it took to come to rest, s.
    pub settle_s: f64,
    /// The longest settle the scene allows, s.
    pub max_settle_s: f64,
    /// How far it moved from its settled pose before the close, with the glide and with every
    /// tick stepped, mm.
    pub moved_before_close_mm: [f64; 2],
    /// Steps moved by the glide in the glided trial.
    pub glided_steps: usize,
    /// The outcomes of the glided and the stepped trial.
    pub outcomes: [String; 2],
}

/// One friction coefficient of the friction test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrictionRow {
    /// The box's own friction coefficient.
    pub object_mu: f64,
    /// The pads' combined coefficient on it (the scene's `physics.pad_friction_combine`).
    pub combined_mu: f64,
    /// Coulomb's limit with the combined μ and the lift's acceleration, kg.
    pub coulomb_kg: f64,
    /// The heaviest box held (bisection's lower end), kg.
    pub threshold_kg: f64,
    /// The bisection's bracket [held, not held], kg.
    pub bracket_kg: [f64; 2],
}

/// The review's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReviewTests {
    /// The readout cases.
    pub readouts: Vec<ReadoutRow>,
    /// The drift cases (the jaws' drift in the hold).
    pub drift: Vec<ReadoutRow>,
    /// The lying cylinder.
    pub settle: SettleRow,
    /// The friction test, one row per coefficient.
    pub friction: Vec<FrictionRow>,
    /// The agreement test (absent when the study's grid is empty).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agreement: Option<AgreementTest>,
}

/// The readout cases: (object, θ, φ). The balsa block from above read 11.36 N for 10 N with
/// the v1 readout, the box at φ 60° 12.36 N. (The eraser at φ 80°, 25.9 N in v1, is no case:
/// there its lower finger also presses the pad, so its force on the eraser is rightly less
/// than the command.)
pub const READOUT_CASES: [(&str, f64, f64); 3] = [("balsa_block", 0.0, 0.0), ("eraser", 0.0, 0.0), ("box:40x60x100", 0.0, 60.0)];
/// The drift cases: (object, θ, φ). The box drifted 0.66 mm/s with the 6 ms held step, the
/// eraser at φ 30° 3.9 mm/s.
pub const DRIFT_CASES: [(&str, f64, f64); 2] = [("box:40x60x100", 0.0, 0.0), ("eraser", 0.0, 30.0)];
/// The jaws' drift's bound, mm/s.
pub const DRIFT_BOUND_MM_S: f64 = 0.2;
/// The object of the settle test: it rolled 7.5 mm before the close when stepped, 0 mm glided.
pub const SETTLE_OBJECT: &str = "cylinder:30x120";
/// The friction coefficients of the friction test.
pub const FRICTION_MU: [f64; 2] = [0.3, 0.8];
/// The readout's bound, a fraction of the command.
pub const READOUT_BOUND: f64 = 0.02;
/// How far the lying cylinder may move before the close, mm.
pub const SETTLE_MOVE_MM: f64 = 0.5;

impl ReviewTests {
    /// Runs the review's tests in `spec` at the study's size (its bisection steps and agreement grid).
    pub fn run(spec: &SceneSpec, config: &PhysicsCheckConfig) -> Self {
        let steps = config.bisect_steps;
        let grasps = |cases: &[(&str, f64, f64)]| cases.par_iter().map(|&(o, t, p)| readout(spec, o, t, p)).collect();
        let ((readouts, drift), (settle, friction)) = rayon::join(
            || rayon::join(|| grasps(&READOUT_CASES), || grasps(&DRIFT_CASES)),
            || rayon::join(|| settle_test(spec), || FRICTION_MU.par_iter().map(|&mu| friction_row(spec, mu, steps)).collect()),
        );
        let [thetas, phis] = [&config.agreement_thetas_deg, &config.agreement_phis_deg];
        let agreement = (!thetas.is_empty() && !phis.is_empty()).then(|| AgreementTest::run(spec, thetas, phis));
        ReviewTests { readouts, drift, settle, friction, agreement }
    }
}

fn centred(spec: &SceneSpec) -> Placement {
    Placement { xy_m: [0.0, 0.0], yaw_rad: spec.object.yaw_deg.to_radians() }
}

fn readout(spec: &SceneSpec, name: &str, theta: f64, phi: f64) -> ReadoutRow {
    let row = |readout_n, outcome, jaw_drift_m_s: f64, slip_m: f64| ReadoutRow {
        object: name.into(),
        theta_phi_deg: [theta, phi],
        commanded_n: spec.gripper.grip_force_n,
        readout_n,
        outcome,
        jaw_drift_mm_s: jaw_drift_m_s * 1e3,
        slip_mm: slip_m * 1e3,
    };
    match object(name) {
        Ok(o) => {
            let r = run_trial(spec, &o, &centred(spec), theta, phi, Mount::Free, None);
            row(r.finger_forces_n, r.outcome.name().into(), r.jaw_drift_m_s, r.slip_m)
        }
        Err(e) => row([0.0; 2], e, 0.0, 0.0),
    }
}

fn settle_test(spec: &SceneSpec) -> SettleRow {
    let cylinder = Primitive::parse(SETTLE_OBJECT).expect("invariant: a valid primitive");
    let settle_s = PreparedTrial::new(spec, &cylinder, &centred(spec)).settled_s();
    let mut stepped = spec.clone();
    stepped.integration.glide_clearance_m = 0.0;
    let [glided, stepped] = [spec, &stepped].map(|s| run_trial(s, &cylinder, &centred(s), 0.0, 0.0, Mount::Arm, None));
    SettleRow {
        object: cylinder.name(),
        settle_s,
        max_settle_s: spec.physics.max_settle_s,
        moved_before_close_mm: [glided.pushed_m * 1e3, stepped.pushed_m * 1e3],
        glided_steps: glided.glided_steps,
        outcomes: [glided.outcome.name().into(), stepped.outcome.name().into()],
    }
}

fn friction_row(spec: &SceneSpec, mu: f64, steps: usize) -> FrictionRow {
    let mut s = spec.clone();
    s.object.friction = mu;
    let (coulomb, bracket) = drop_threshold(&s, steps);
    FrictionRow { object_mu: mu, combined_mu: pad_mu(&s), coulomb_kg: coulomb, threshold_kg: bracket[0], bracket_kg: bracket }
}

/// The review's criteria (see the module's documentation).
pub fn criteria(r: &ReviewTests) -> Vec<super::Criterion> {
    let mut out = Vec::new();
    for row in &r.readouts {
        let worst = row.readout_n.iter().map(|f| (f / row.commanded_n - 1.0).abs()).fold(0.0, f64::max);
        out.push(super::Criterion {
            name: format!("readout: {} at θ {}°, φ {}°", row.object, row.theta_phi_deg[0], row.theta_phi_deg[1]),
            detail: format!(
                "{:.3} N, {:.3} N for {} N ({}; bound ±{:.0}%)",
                row.readout_n[0],
                row.readout_n[1],
                row.commanded_n,
                row.outcome,
                READOUT_BOUND * 100.0
            ),
            pass: row.outcome == "Success" && worst <= READOUT_BOUND,
        });
    }
    for row in &r.drift {
        out.push(super::Criterion {
            name: format!("drift: {} at θ {}°, φ {}°", row.object, row.theta_phi_deg[0], row.theta_phi_deg[1]),
            detail: format!(
                "the jaws drift {:.3} mm/s in the hold, slip {:.2} mm ({}; bound {DRIFT_BOUND_MM_S} mm/s)",
                row.jaw_drift_mm_s, row.slip_mm, row.outcome
            ),
            pass: row.outcome == "Success" && row.jaw_drift_mm_s < DRIFT_BOUND_MM_S,
        });
    }
    let s = &r.settle;
    out.push(super::Criterion {
        name: format!("settle: a lying {}", s.object),
        detail: format!(
            "at rest after {:.3} s (cap {} s); moved {:.3} mm glided, {:.3} mm stepped before the close (bound {SETTLE_MOVE_MM} mm); {} / {}",
            s.settle_s, s.max_settle_s, s.moved_before_close_mm[0], s.moved_before_close_mm[1], s.outcomes[0], s.outcomes[1]
        ),
        pass: s.settle_s < s.max_settle_s && s.moved_before_close_mm.iter().all(|&m| m <= SETTLE_MOVE_MM) && s.outcomes[0] == s.outcomes[1],
    });
    for f in &r.friction {
        let error = f.threshold_kg / f.coulomb_kg - 1.0;
        out.push(super::Criterion {
            name: format!("friction: a box of μ {}", f.object_mu),
            detail: format!(
                "{:.3} kg held against Coulomb's {:.3} kg with the combined μ {:.3} ({:+.1}%, bound ±10%)",
                f.threshold_kg,
                f.coulomb_kg,
                f.combined_mu,
                100.0 * error
            ),
            pass: error.abs() <= 0.10,
        });
    }
    out.extend(r.agreement.iter().map(agreement::criterion));
    out
}
