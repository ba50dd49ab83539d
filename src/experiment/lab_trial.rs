//! The laboratory experiment's trial record (a row of `trials.csv`) and the constant its
//! readers share.

use super::epoch::TrialRecord;
use serde::{Deserialize, Serialize};

/// The elevation below which the paper finds the spool's grasps succeed (section 3.3:
/// "φ < 30 degrees"), degrees.
pub const LOW_PHI_LIMIT_DEG: f64 = 30.0;

/// One trial of the laboratory experiment (a row of `trials.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabTrial {
    /// The object's name.
    pub object: String,
    /// The condition's key (`ie_id3`, `random`, and `ie_id3_shape` for the learning condition
    /// with the shape attributes).
    pub condition: String,
    /// Run index.
    pub run: u32,
    /// Trial index within the run (0-based).
    pub trial: u32,
    /// The true (h, w, l), mm.
    pub true_h_mm: f64,
    /// See `true_h_mm`.
    pub true_w_mm: f64,
    /// See `true_h_mm`.
    pub true_l_mm: f64,
    /// The perceived (fitted) (h, w, l), mm.
    pub seen_h_mm: f64,
    /// See `seen_h_mm`.
    pub seen_w_mm: f64,
    /// See `seen_h_mm`.
    pub seen_l_mm: f64,
    /// Perceived centroid's distance from the true one, mm (empty with true perception).
    pub centroid_error_mm: Option<f64>,
    /// Angle between the perceived and the true w axis, degrees.
    pub yaw_error_deg: Option<f64>,
    /// Whether the superquadric fit succeeded (empty with true perception); where it failed
    /// the percept is the bounding box of the scanned points.
    pub fitted: Option<bool>,
    /// The chosen θ, degrees.
    pub theta_deg: f64,
    /// The chosen φ, degrees.
    pub phi_deg: f64,
    /// The learner's predicted success probability before the trial.
    pub predicted: f64,
    /// Whether the grasp passed the force check.
    pub success: bool,
    /// How the trial ended (`Success`, `EmptyClose`, `ApproachCollision`, ...).
    pub outcome: String,
    /// The percept's ε1, where the learner saw the shape attributes (empty otherwise).
    #[serde(default)]
    pub eps1: Option<f64>,
    /// The percept's ε2, as `eps1`.
    #[serde(default)]
    pub eps2: Option<f64>,
    /// The percept's concavity measure (the enclosing box's volume fraction not under the
    /// scanned surface), as `eps1`.
    #[serde(default)]
    pub concavity: Option<f64>,
}

impl LabTrial {
    pub(super) fn of(record: &TrialRecord, condition: &str, run: u32) -> Self {
        let p = &record.percept.0;
        let shape = |i: usize| p.get(i).copied();
        LabTrial {
            object: record.object_name.to_string(),
            condition: condition.to_string(),
            run,
            trial: record.interaction,
            true_h_mm: record.dims.h_mm,
            true_w_mm: record.dims.w_mm,
            true_l_mm: record.dims.l_mm,
            seen_h_mm: p[0],
            seen_w_mm: p[1],
            seen_l_mm: p[2],
            centroid_error_mm: record.centroid_error_mm,
            yaw_error_deg: record.yaw_error_deg,
            fitted: record.fitted,
            theta_deg: record.action.0[0],
            phi_deg: record.action.0[1],
            predicted: record.predicted,
            success: record.success,
            outcome: record.mode.to_string(),
            eps1: shape(3),
            eps2: shape(4),
            concavity: shape(5),
        }
    }
}
