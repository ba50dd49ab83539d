//! How a trial ended and everything it measured.

use super::phases::Run;
use crate::shape::{wrap_deg, ActionFrame};
use serde::Serialize;

/// How a trial ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "outcome")]
pub enum TrialOutcome {
    /// Both fingers press the lifted object harder than the check threshold.
    Success,
    /// The arm cannot reach a pose on the path (the phase and the reason).
    Unreachable {
        /// Why.
        reason: String,
    },
    /// The approach was stopped by a collision of the palm or a finger, and no grasp followed.
    ApproachCollision,
    /// An arm link hit the table (which link, and where).
    ArmCollision {
        /// What hit what.
        reason: String,
    },
    /// The fingers closed on nothing.
    EmptyClose,
    /// The object was gripped but moved in the grasp and was not held at the check.
    Slipped,
    /// The object was gripped but fell back during the lift or hold.
    Dropped,
    /// The simulation broke down (NaN, a quarantined body, a runaway velocity).
    PhysicsInvalid {
        /// What went wrong.
        reason: String,
    },
    /// The object was gripped by both fingers, then fell and lies on another face than it
    /// settled on (only with the scene's `physics.outcome_by_support`).
    Toppled,
    /// An arm link pressed on the object (which link, in which phase; only with the scene's
    /// `physics.link_object_collision`).
    LinkCollision {
        /// What hit what.
        reason: String,
    },
}

impl TrialOutcome {
    /// Every outcome's [`name`](Self::name), in the order of the variants.
    pub const NAMES: [&'static str; 10] = [
        "Success",
        "Unreachable",
        "ApproachCollision",
        "ArmCollision",
        "EmptyClose",
        "Slipped",
        "Dropped",
        "PhysicsInvalid",
        "Toppled",
        "LinkCollision",
    ];

    /// The outcome's name (`Success`, `EmptyClose`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            TrialOutcome::Success => "Success",
            TrialOutcome::Unreachable { .. } => "Unreachable",
            TrialOutcome::ApproachCollision => "ApproachCollision",
            TrialOutcome::ArmCollision { .. } => "ArmCollision",
            TrialOutcome::EmptyClose => "EmptyClose",
            TrialOutcome::Slipped => "Slipped",
            TrialOutcome::Dropped => "Dropped",
            TrialOutcome::PhysicsInvalid { .. } => "PhysicsInvalid",
            TrialOutcome::Toppled => "Toppled",
            TrialOutcome::LinkCollision { .. } => "LinkCollision",
        }
    }
    /// Why the trial stopped, for the outcomes that carry a reason (`Unreachable`,
    /// `ArmCollision`, `PhysicsInvalid`, `LinkCollision`).
    pub fn reason(&self) -> Option<&str> {
        match self {
            TrialOutcome::Unreachable { reason }
            | TrialOutcome::ArmCollision { reason }
            | TrialOutcome::PhysicsInvalid { reason }
            | TrialOutcome::LinkCollision { reason } => Some(reason),
            _ => None,
        }
    }

    /// `true` for a successful grasp.
    pub fn is_success(&self) -> bool {
        *self == TrialOutcome::Success
    }
}

/// Which trial outcomes a selection keeps (`--replay-outcome`): one outcome, or every
/// failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutcomeFilter {
    /// Exactly this outcome (one of [`TrialOutcome::NAMES`]).
    Is(&'static str),
    /// Every outcome but `Success`.
    Failure,
}

impl OutcomeFilter {
    /// Parses an outcome name in any case, with or without underscores or hyphens
    /// (`Dropped`, `dropped`, `empty_close`, `EmptyClose`), or `failure` for every failure.
    ///
    /// ```
    /// use graspbench::trial::{OutcomeFilter, TrialOutcome};
    /// assert_eq!(OutcomeFilter::parse("empty_close"), Ok(OutcomeFilter::Is("EmptyClose")));
    /// assert!(OutcomeFilter::parse("failure").unwrap().matches(&TrialOutcome::Dropped));
    /// assert!(OutcomeFilter::parse("teleported").unwrap_err().contains("slipped"));
    /// ```
    pub fn parse(text: &str) -> Result<Self, String> {
        let key = |s: &str| s.chars().filter(|c| c.is_alphanumeric()).collect::<String>().to_lowercase();
        let wanted = key(text);
        if wanted == "failure" {
            return Ok(OutcomeFilter::Failure);
        }
        TrialOutcome::NAMES.iter().find(|n| key(n) == wanted).map(|n| OutcomeFilter::Is(n)).ok_or_else(|| {
            let names: Vec<String> = TrialOutcome::NAMES.iter().map(|n| snake_case(n)).collect();
            format!("outcome '{text}' is none of {}, or failure (every outcome but success)", names.join(", "))
        })
    }

    /// Whether `outcome` is one this filter keeps.
    pub fn matches(&self, outcome: &TrialOutcome) -> bool {
        match self {
            OutcomeFilter::Is(name) => outcome.name() == *name,
            OutcomeFilter::Failure => !outcome.is_success(),
        }
    }
}

/// `ApproachCollision` → `approach_collision`: an outcome's name as file names and flags
/// write it.
pub fn snake_case(name: &str) -> String {
    let mut out = String::with_capacity(name.len() + 4);
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push('_');
        }
        out.extend(c.to_lowercase());
    }
    out
}

/// Everything measured in a trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialReport {
    /// How it ended.
    #[serde(flatten)]
    pub outcome: TrialOutcome,
    /// Normal force of each finger on the object at the check, N.
    pub finger_forces_n: [f64; 2],
    /// Distance between the finger pads at the check, m.
    pub final_gap_m: f64,
    /// Rise of the object's centre from its settled height, m.
    pub lift_m: f64,
    /// Motion of the object relative to the gripper from the end of the close to the check, m.
    pub slip_m: f64,
    /// Motion of the object relative to the gripper from the end of the close to the end of
    /// the lift (before the hold), m.
    pub lift_slip_m: f64,
    /// How far the object turned relative to the gripper from the end of the close to the
    /// check, degrees (a torque about the closing axis overcoming the pads' torsional friction).
    pub turned_in_grasp_deg: f64,
    /// The grasp's quality in [0, 1]: the load ramp's breaking acceleration after the check
    /// over the grip's Coulomb prediction (`trial/load_ramp.rs`); 0 for a failed grasp.
    pub quality: f64,
    /// Physics steps of the load ramp (not in `steps`, `sim_s` or `force_trace`, which end at
    /// the check; 0 for a failure).
    pub quality_steps: usize,
    /// Whether the guarded approach stopped early.
    pub approach_stopped_early: bool,
    /// How far the object's centre moved before the fingers closed (pushed by the arm or the
    /// approaching gripper), m.
    pub pushed_m: f64,
    /// How far the object turned about the vertical before the fingers closed, degrees.
    pub pushed_yaw_deg: f64,
    /// How far the object turned about the vertical while the fingers closed (a squeeze
    /// aligning it with the jaws), degrees.
    pub turned_in_close_deg: f64,
    /// Whether each finger touched the object while closing.
    pub touched: [bool; 2],
    /// How fast the jaws' midpoint moved along the closing axis during the hold, m/s (fingers
    /// and object sliding together on the palm: a drift, not a slip between pad and object).
    pub jaw_drift_m_s: f64,
    /// The true action frame of the object once it had settled, before the gripper came.
    pub settled_frame: ActionFrame,
    /// Simulated time, s.
    pub sim_s: f64,
    /// Time steps of the trial: physics steps and glided steps (`sim_s` / `dt_s` where the
    /// scene has no `held_dt_s`; with one, the steps from the grip's settling on are longer).
    pub steps: usize,
    /// Of `steps`, those of the transit and the approach moved through free space without a
    /// physics step (a glide: nothing was within the scene's `glide_clearance_m`).
    pub glided_steps: usize,
    /// Wall time of the trial, ms.
    pub wall_ms: f64,
    /// Finger forces on the object over time: `[t_s, left_n, right_n]`, every few steps.
    pub force_trace: Vec<[f64; 3]>,
}

/// How far the object moved before the close.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Push {
    pub(super) distance_m: f64,
    pub(super) yaw_deg: f64,
}

/// How the object moved in the grasp after the close.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Slips {
    /// Until the end of the lift, m.
    pub(super) lift_m: f64,
    /// Until the check, m.
    pub(super) total_m: f64,
    /// Rotation until the check, degrees.
    pub(super) turned_deg: f64,
}

/// What the phases measured (all zero when a phase stopped the trial).
#[derive(Debug, Clone, Copy)]
pub(super) struct Measured {
    pub(super) settled: ActionFrame,
    pub(super) forces: [f64; 2],
    pub(super) lift_m: f64,
    pub(super) slips: Slips,
    pub(super) stopped: bool,
    pub(super) touched: [bool; 2],
    pub(super) push: Push,
    pub(super) turned: f64,
    pub(super) jaw_drift_m_s: f64,
}

impl Measured {
    /// What a trial stopped before its check measured: only where the object settled.
    pub(super) fn nothing(settled: ActionFrame) -> Self {
        Measured {
            settled,
            forces: [0.0; 2],
            lift_m: 0.0,
            slips: Slips::default(),
            stopped: false,
            touched: [false; 2],
            push: Push::default(),
            turned: 0.0,
            jaw_drift_m_s: 0.0,
        }
    }
}

pub(super) fn report(run: &Run, outcome: TrialOutcome, m: Measured) -> TrialReport {
    TrialReport {
        outcome,
        finger_forces_n: m.forces,
        final_gap_m: run.gripper.opening(&run.scene.world),
        lift_m: m.lift_m,
        slip_m: m.slips.total_m,
        lift_slip_m: m.slips.lift_m,
        turned_in_grasp_deg: m.slips.turned_deg,
        quality: 0.0,
        quality_steps: 0,
        approach_stopped_early: m.stopped,
        pushed_m: m.push.distance_m,
        pushed_yaw_deg: wrap_deg(m.push.yaw_deg),
        turned_in_close_deg: wrap_deg(m.turned),
        touched: m.touched,
        jaw_drift_m_s: m.jaw_drift_m_s,
        settled_frame: m.settled,
        sim_s: run.sim_s,
        steps: run.steps,
        glided_steps: run.glided,
        wall_ms: 0.0,
        force_trace: run.trace.clone(),
    }
}

/// What `Run::judge` (`judge.rs`) decides from.
pub(super) struct Judged {
    pub(super) forces: [f64; 2],
    pub(super) lift_m: f64,
    pub(super) slips: Slips,
    pub(super) stopped: bool,
    pub(super) touched: [bool; 2],
    /// The object's settled height above the pad's top, m.
    pub(super) settled_height_m: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_list_every_outcome_once() {
        let reason = || "r".to_string();
        let all = [
            TrialOutcome::Success,
            TrialOutcome::Unreachable { reason: reason() },
            TrialOutcome::ApproachCollision,
            TrialOutcome::ArmCollision { reason: reason() },
            TrialOutcome::EmptyClose,
            TrialOutcome::Slipped,
            TrialOutcome::Dropped,
            TrialOutcome::PhysicsInvalid { reason: reason() },
            TrialOutcome::Toppled,
            TrialOutcome::LinkCollision { reason: reason() },
        ];
        assert_eq!(all.map(|o| o.name()), TrialOutcome::NAMES);
    }

    #[test]
    fn filters_parse_any_spelling_and_match() {
        for text in ["Dropped", "dropped", "DROPPED"] {
            assert_eq!(OutcomeFilter::parse(text), Ok(OutcomeFilter::Is("Dropped")));
        }
        assert_eq!(OutcomeFilter::parse("approach-collision"), Ok(OutcomeFilter::Is("ApproachCollision")));
        let failure = OutcomeFilter::parse("Failure").unwrap();
        assert!(failure.matches(&TrialOutcome::Slipped) && !failure.matches(&TrialOutcome::Success));
        assert!(OutcomeFilter::Is("Success").matches(&TrialOutcome::Success));
        assert!(!OutcomeFilter::Is("Success").matches(&TrialOutcome::Dropped));
        let e = OutcomeFilter::parse("perception_failed").unwrap_err();
        assert!(e.contains("empty_close") && e.contains("physics_invalid"), "{e}");
        assert_eq!(snake_case("PhysicsInvalid"), "physics_invalid");
        assert_eq!(snake_case("Success"), "success");
    }
}
