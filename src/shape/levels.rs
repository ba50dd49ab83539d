//! A task's percept and action levels (the paper's section 4.1 made a choice): what the
//! learner is shown of an object ([`PerceptLevel`]: three extents, the superquadric's
//! parameters, a range image on a fixed object-centred grid, or a fixed number of scan
//! points) and what it may choose ([`ActionLevel`]: the approach angles, plus a grasp point
//! along the object's long axis, plus the preshape's opening and grip force). The levels are
//! data; the oracles compute and act them. The object-centred frame has u along the object's
//! w axis, v along its l axis and heights above the surface the object rests on.

use super::superquadric_fit::RESTING_EPS_BOUNDS;
use crate::learn::{Action, ActionSpace, Field};
use serde::{Deserialize, Serialize};

/// Cells per side of the range-image grid.
pub const GRID_CELLS: usize = 64;
/// Side of one range-image cell, mm (the grid covers 192 mm × 192 mm about the object).
pub const GRID_PITCH_MM: f64 = 3.0;
/// Scan points in a `points` percept.
pub const POINT_COUNT: usize = 256;

/// What a task shows the learner of an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PerceptLevel {
    /// The overall extents h, w, l, mm (the paper's percept).
    #[default]
    Extents,
    /// The superquadric's semi-axes a1 (along w), a2 (along l), a3 (vertical), mm, its shape
    /// exponents ε1, ε2 and the concavity measure (section 4.1).
    Shape,
    /// A `GRID_CELLS` × `GRID_CELLS` height map, mm above the surface the object rests on,
    /// resampled from the range image in the object-centred frame, and its validity mask (1
    /// where the scanner measured the cell, 0 elsewhere, where the height is 0).
    RangeImage,
    /// `POINT_COUNT` cleaned scan points of the object (u, v, height), mm, object-centred,
    /// chosen evenly through the scan's order (repeated when the scan saw fewer).
    Points,
}

impl PerceptLevel {
    /// Every level, the default first.
    pub const ALL: [PerceptLevel; 4] = [PerceptLevel::Extents, PerceptLevel::Shape, PerceptLevel::RangeImage, PerceptLevel::Points];

    /// Whether it is the default (left out of a definition's JSON, so old hashes stay).
    pub fn is_extents(&self) -> bool {
        *self == PerceptLevel::Extents
    }

    /// Its name in task files (`range_image`).
    pub fn key(self) -> &'static str {
        match self {
            PerceptLevel::Extents => "extents",
            PerceptLevel::Shape => "shape",
            PerceptLevel::RangeImage => "range_image",
            PerceptLevel::Points => "points",
        }
    }

    /// The percept's fields, in the order of its values.
    pub fn fields(self) -> Vec<Field> {
        match self {
            PerceptLevel::Extents => ["h_mm", "w_mm", "l_mm"].iter().map(|n| Field::scalar(n, "mm")).collect(),
            PerceptLevel::Shape => {
                let mut f: Vec<Field> = ["a1_mm", "a2_mm", "a3_mm"].iter().map(|n| Field::scalar(n, "mm")).collect();
                f.extend(["eps1", "eps2", "concavity"].iter().map(|n| Field::scalar(n, "1")));
                f
            }
            PerceptLevel::RangeImage => {
                vec![Field::array("height_mm", &[GRID_CELLS, GRID_CELLS], "mm"), Field::array("valid", &[GRID_CELLS, GRID_CELLS], "1")]
            }
            PerceptLevel::Points => vec![Field::array("points_mm", &[POINT_COUNT, 3], "mm")],
        }
    }

    /// What a box of true extents `hwl_mm` (h, w, l) shows at this level, seen without error
    /// in its own frame (the kinematic oracle's true perception): its extents; its
    /// semi-axes with the flattest exponents a resting fit allows and no concavity; its ideal
    /// height map (every cell measured); its top face as a 16 × 16 lattice of points.
    pub fn of_box(self, hwl_mm: [f64; 3]) -> Vec<f64> {
        let [h, w, l] = hwl_mm;
        match self {
            PerceptLevel::Extents => vec![h, w, l],
            PerceptLevel::Shape => vec![w / 2.0, l / 2.0, h / 2.0, RESTING_EPS_BOUNDS[0], RESTING_EPS_BOUNDS[0], 0.0],
            PerceptLevel::RangeImage => {
                let mut values = vec![0.0; 2 * GRID_CELLS * GRID_CELLS];
                for row in 0..GRID_CELLS {
                    for col in 0..GRID_CELLS {
                        let (u, v) = (cell_centre_mm(col), cell_centre_mm(row));
                        if u.abs() < w / 2.0 && v.abs() < l / 2.0 {
                            values[row * GRID_CELLS + col] = h;
                        }
                    }
                }
                values[GRID_CELLS * GRID_CELLS..].fill(1.0);
                values
            }
            PerceptLevel::Points => {
                let side = (POINT_COUNT as f64).sqrt() as usize;
                let at = |i: usize, extent: f64| ((i as f64 + 0.5) / side as f64 - 0.5) * extent;
                (0..POINT_COUNT).flat_map(|k| [at(k % side, w), at(k / side, l), h]).collect()
            }
        }
    }
}

/// The centre of grid cell `index` along u or v, mm from the object's centre.
pub fn cell_centre_mm(index: usize) -> f64 {
    (index as f64 + 0.5 - GRID_CELLS as f64 / 2.0) * GRID_PITCH_MM
}

/// The grid cell holding the coordinate `mm` (u or v, from the object's centre), if any.
pub fn cell_of_mm(mm: f64) -> Option<usize> {
    let i = (mm / GRID_PITCH_MM + GRID_CELLS as f64 / 2.0).floor();
    (i >= 0.0 && i < GRID_CELLS as f64).then_some(i as usize)
}

/// What a task lets the learner choose.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "level")]
pub enum ActionLevel {
    /// The approach angles θ, φ (the paper's action).
    #[default]
    Approach,
    /// θ, φ and the grasp point's offset from the object's centre along its long axis, mm.
    ApproachPoint {
        /// The offset's range is ±this: half the longest object's length. A point beyond the
        /// grasped object's own end closes on nothing.
        offset_max_mm: f64,
    },
    /// θ, φ, the offset, the fingers' opening before the close, mm, and the grip force, N.
    Preshape {
        /// As for [`ActionLevel::ApproachPoint`].
        offset_max_mm: f64,
        /// The opening's range, mm: the gripper's smallest to largest opening.
        opening_mm: [f64; 2],
        /// The grip force's range, N: up to the finger motor's limit.
        grip_force_n: [f64; 2],
    },
}

/// One action read by its level: the approach, and the other parameters where the level has them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspAction {
    /// Azimuth of the approach, degrees.
    pub theta_deg: f64,
    /// Tilt of the approach, degrees.
    pub phi_deg: f64,
    /// The grasp point along the long axis, mm from the centre (0 without one).
    pub offset_mm: f64,
    /// The opening before the close, mm (`None`: the gripper's full opening).
    pub opening_mm: Option<f64>,
    /// The grip force, N (`None`: the scene's).
    pub grip_force_n: Option<f64>,
}

impl GraspAction {
    /// The paper's action: approach (θ, φ) in degrees at the centre, the gripper as the scene
    /// has it.
    pub fn approach(theta_deg: f64, phi_deg: f64) -> Self {
        GraspAction { theta_deg, phi_deg, offset_mm: 0.0, opening_mm: None, grip_force_n: None }
    }
}

impl ActionLevel {
    /// Whether it is the default (left out of a definition's JSON, so old hashes stay).
    pub fn is_approach(&self) -> bool {
        *self == ActionLevel::Approach
    }

    /// Its name in task files (`approach_point`).
    pub fn key(&self) -> &'static str {
        match self {
            ActionLevel::Approach => "approach",
            ActionLevel::ApproachPoint { .. } => "approach_point",
            ActionLevel::Preshape { .. } => "preshape",
        }
    }

    /// The action space with θ in `theta_deg` and φ in `phi_deg`.
    pub fn space(&self, theta_deg: [f64; 2], phi_deg: [f64; 2]) -> ActionSpace {
        let mut dims = vec![("theta_deg", theta_deg[0], theta_deg[1]), ("phi_deg", phi_deg[0], phi_deg[1])];
        match *self {
            ActionLevel::Approach => {}
            ActionLevel::ApproachPoint { offset_max_mm } => dims.push(("offset_mm", -offset_max_mm, offset_max_mm)),
            ActionLevel::Preshape { offset_max_mm, opening_mm, grip_force_n } => dims.extend([
                ("offset_mm", -offset_max_mm, offset_max_mm),
                ("opening_mm", opening_mm[0], opening_mm[1]),
                ("grip_force_n", grip_force_n[0], grip_force_n[1]),
            ]),
        }
        ActionSpace::new(&dims)
    }

    /// `action` (checked against [`space`](Self::space) by the host) by its parameters.
    pub fn read(&self, action: &Action) -> GraspAction {
        let at = |i: usize| action.0.get(i).copied();
        let preshape = matches!(self, ActionLevel::Preshape { .. });
        GraspAction {
            theta_deg: at(0).unwrap_or(0.0),
            phi_deg: at(1).unwrap_or(0.0),
            offset_mm: if self.is_approach() { 0.0 } else { at(2).unwrap_or(0.0) },
            opening_mm: if preshape { at(3) } else { None },
            grip_force_n: if preshape { at(4) } else { None },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::values_len;

    #[test]
    fn every_level_of_a_box_fills_its_fields() {
        for level in PerceptLevel::ALL {
            assert_eq!(level.of_box([50.0, 40.0, 80.0]).len(), values_len(&level.fields()), "{}", level.key());
        }
        let image = PerceptLevel::RangeImage.of_box([50.0, 40.0, 80.0]);
        let covered = image[..GRID_CELLS * GRID_CELLS].iter().filter(|&&v| v == 50.0).count();
        // 40 mm × 80 mm at 3 mm cells: 14 × 26 cells whose centre is inside (±19.5, ±37.5 mm).
        assert_eq!(covered, 14 * 26);
        assert_eq!(cell_of_mm(cell_centre_mm(5)), Some(5));
        assert_eq!(cell_of_mm(-97.0), None);
    }

    #[test]
    fn action_levels_extend_the_approach() {
        let pre = ActionLevel::Preshape { offset_max_mm: 45.0, opening_mm: [5.0, 70.0], grip_force_n: [1.0, 40.0] };
        let space = pre.space([0.0, 90.0], [0.0, 90.0]);
        assert_eq!(space.names, ["theta_deg", "phi_deg", "offset_mm", "opening_mm", "grip_force_n"]);
        assert_eq!(space.low[2], -45.0);
        let read = pre.read(&Action(vec![10.0, 20.0, -3.0, 60.0, 12.0]));
        assert_eq!((read.offset_mm, read.opening_mm, read.grip_force_n), (-3.0, Some(60.0), Some(12.0)));
        let approach = ActionLevel::Approach.read(&Action(vec![10.0, 20.0]));
        assert_eq!((approach.offset_mm, approach.opening_mm), (0.0, None));
        assert_eq!(
            serde_json::to_string(&pre).unwrap(),
            r#"{"level":"preshape","offset_max_mm":45.0,"opening_mm":[5.0,70.0],"grip_force_n":[1.0,40.0]}"#
        );
    }
}
