//! The review's agreement test: the scene's outcomes against its reference, the same scene
//! stepped every tick (no glide) at its `dt_s` throughout (no held step), on the paper's six
//! objects and a lying cylinder over a grid of approaches with the arm. The issue asks for
//! agreement in at least [`AGREEMENT_BOUND`] of at least 300 trials (the full grid: 315).

use crate::objects::{resolve_object, LoadOptions, ObjectsDir};
use crate::scene::spec::SceneSpec;
use crate::scene::{Mount, Placement};
use crate::trial::run_trial;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The objects of the agreement test, as `--object` names them.
pub const AGREEMENT_OBJECTS: [&str; 7] = ["balsa_block", "eraser", "flashlight", "spool", "screwdriver", "stapler", "cylinder:30x120"];
/// The share of trials whose outcomes must agree.
pub const AGREEMENT_BOUND: f64 = 0.99;

/// One trial whose outcome differs from its reference's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Disagreement {
    /// The object.
    pub object: String,
    /// The approach's θ and φ, degrees.
    pub theta_phi_deg: [f64; 2],
    /// The outcome in the scene and in its reference.
    pub outcomes: [String; 2],
}

/// The agreement test's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgreementTest {
    /// Trials run in each of the two scenes.
    pub trials: usize,
    /// Trials whose outcomes agree.
    pub agree: usize,
    /// Trials whose success (against any failure) agrees.
    pub success_agree: usize,
    /// Successes in the scene and in its reference.
    pub successes: [usize; 2],
    /// Every disagreement, in the grid's order.
    pub disagreements: Vec<Disagreement>,
}

impl AgreementTest {
    /// The share of trials whose outcomes agree.
    pub fn share(&self) -> f64 {
        self.agree as f64 / self.trials.max(1) as f64
    }

    /// Runs every object at every (θ, φ) of the grid in `spec` and in its reference.
    pub fn run(spec: &SceneSpec, thetas_deg: &[f64], phis_deg: &[f64]) -> Self {
        let mut reference = spec.clone();
        reference.integration.glide_clearance_m = 0.0;
        reference.integration.held_dt_s = None;
        let cases: Vec<(&str, f64, f64)> = AGREEMENT_OBJECTS
            .iter()
            .flat_map(|&o| thetas_deg.iter().flat_map(move |&t| phis_deg.iter().map(move |&p| (o, t, p))))
            .collect();
        let outcomes: Vec<[String; 2]> =
            cases.par_iter().map(|&(o, t, p)| [outcome(spec, o, t, p), outcome(&reference, o, t, p)]).collect();
        let success = |s: &str| s == "Success";
        let disagreements = cases
            .iter()
            .zip(&outcomes)
            .filter(|(_, o)| o[0] != o[1])
            .map(|(&(object, t, p), o)| Disagreement { object: object.into(), theta_phi_deg: [t, p], outcomes: o.clone() })
            .collect::<Vec<_>>();
        AgreementTest {
            trials: cases.len(),
            agree: cases.len() - disagreements.len(),
            success_agree: outcomes.iter().filter(|o| success(&o[0]) == success(&o[1])).count(),
            successes: [0, 1].map(|i| outcomes.iter().filter(|o| success(&o[i])).count()),
            disagreements,
        }
    }
}

/// The outcome's name of one trial with the arm, the object centred (or why it could not load).
fn outcome(spec: &SceneSpec, name: &str, theta: f64, phi: f64) -> String {
    match object(name) {
        Ok(o) => {
            let placement = Placement { xy_m: [0.0, 0.0], yaw_rad: spec.object.yaw_deg.to_radians() };
            run_trial(spec, &o, &placement, theta, phi, Mount::Arm, None).outcome.name().into()
        }
        Err(e) => e,
    }
}

/// The agreement test's criterion.
pub fn criterion(a: &AgreementTest) -> super::Criterion {
    let listed: Vec<String> = a
        .disagreements
        .iter()
        .map(|d| format!("{} {}°/{}° {}≠{}", d.object, d.theta_phi_deg[0], d.theta_phi_deg[1], d.outcomes[0], d.outcomes[1]))
        .collect();
    super::Criterion {
        name: "agreement: outcomes against the no-glide reference at dt_s".into(),
        detail: format!(
            "{} of {} agree ({:.1}%, bound {:.0}%); success against failure {} of {}; successes {} / {}; differ: {}",
            a.agree,
            a.trials,
            100.0 * a.share(),
            100.0 * AGREEMENT_BOUND,
            a.success_agree,
            a.trials,
            a.successes[0],
            a.successes[1],
            if listed.is_empty() { "none".into() } else { listed.join(", ") }
        ),
        pass: a.share() >= AGREEMENT_BOUND,
    }
}

/// `name` resolved as `--object` does, the objects folder found as the commands find it.
pub(super) fn object(name: &str) -> Result<crate::objects::ResolvedObject, String> {
    let dir = ObjectsDir::locate(None).map_err(|e| e.to_string())?;
    resolve_object(name, dir.path(), &LoadOptions::default()).map_err(|e| e.to_string())
}
