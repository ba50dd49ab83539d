//! The scene file's `[scanner]` table: the laser-stripe scanner's geometry and
//! imperfections, and which attributes its percept holds.

use serde::{Deserialize, Serialize};

/// The scanner's geometry and its imperfections (the scene file's `[scanner]` table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScannerSpec {
    /// Height of the scanner head above the table top during the sweep, m.
    pub height_m: f64,
    /// Distance from the laser to the camera along the sweep direction, m.
    pub baseline_m: f64,
    /// Half-width of the scanned window in x and half-length in y, centred on the pad, m.
    pub half_window_m: [f64; 2],
    /// Spacing of the samples along a stripe and of the stripes along the sweep, m.
    pub resolution_m: f64,
    /// Standard deviation of the range (height) noise, m.
    pub range_noise_m: f64,
    /// Probability that a visible point is not measured.
    pub dropout: f64,
    /// Probability that a sample is a spurious return at a random height.
    pub outliers: f64,
    /// Highest spurious return above the table, m.
    pub outlier_max_height_m: f64,
    /// Points closer than this to the pad's top are background, m.
    pub background_tolerance_m: f64,
    /// Radius of the square structuring element of the erosion, cells.
    pub erosion_radius: usize,
    /// Subsample the object's points to about this many.
    pub target_points: usize,
    /// What the percept holds: the paper's three extents, or those and section 4.1's shape
    /// attributes. Left out of the serialised scene when it is the default, so a scene (and a
    /// task embedding it) written before the field existed keeps its exact form.
    #[serde(default, skip_serializing_if = "PerceptAttributes::is_extents")]
    pub attributes: PerceptAttributes,
}

impl ScannerSpec {
    /// The scanner of graspbench's first scene file, frozen: what the truth-perception tasks
    /// (`sim-physics-v1`) embed, since they never scan and must keep their definition when the
    /// default scanner changes.
    pub fn v1() -> Self {
        ScannerSpec {
            height_m: 0.35,
            baseline_m: 0.08,
            half_window_m: [0.10, 0.10],
            resolution_m: 0.0015,
            range_noise_m: 0.0005,
            dropout: 0.01,
            outliers: 0.002,
            outlier_max_height_m: 0.15,
            background_tolerance_m: 0.003,
            erosion_radius: 1,
            target_points: 2000,
            attributes: PerceptAttributes::Extents,
        }
    }
}

/// The attributes of a scan percept (the scene file's `[scanner] attributes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PerceptAttributes {
    /// The paper's section 3.1 percept: h, w, l (mm).
    #[default]
    Extents,
    /// h, w, l and section 4.1's shape attributes: the superquadric's ε1 and ε2 and the
    /// concavity measure (the enclosing box's volume fraction not under the scanned surface).
    ExtentsAndShape,
}

impl PerceptAttributes {
    /// Whether these are the paper's three extents alone.
    pub fn is_extents(&self) -> bool {
        *self == PerceptAttributes::Extents
    }

    /// The names of the percept's attributes, in order (the learner's feature names).
    pub fn names(self) -> Vec<String> {
        let extents = ["h_mm", "w_mm", "l_mm"];
        let shape = ["eps1", "eps2", "concavity"];
        match self {
            PerceptAttributes::Extents => extents.iter().map(|s| s.to_string()).collect(),
            PerceptAttributes::ExtentsAndShape => extents.iter().chain(&shape).map(|s| s.to_string()).collect(),
        }
    }
}
