//! The array percept levels ([`PerceptLevel::RangeImage`], [`PerceptLevel::Points`]) of a
//! measured point cloud, for the physics oracle: the cleaned scan points are put in the
//! object-centred frame of an [`ActionFrame`] (u along its w axis, v along its l axis, the
//! height above the surface the object rests on, mm) and then either binned onto the fixed
//! range-image grid or subsampled to the level's fixed number of points. The kinematic
//! oracle's true boxes ([`PerceptLevel::of_box`]) come out in the same layout, so a learner
//! reads both alike.

use super::levels::{cell_of_mm, GRID_CELLS, POINT_COUNT};
use super::ActionFrame;
use nalgebra::Point3;

/// `points` (world, m) in the object-centred frame of `frame`: (u, v, height), mm, with u
/// along the frame's w axis, v along its l axis (a quarter turn anticlockwise from w) and the
/// height above `surface_z_m` (the top of what the object rests on).
pub fn object_centred_mm(points: &[Point3<f64>], frame: &ActionFrame, surface_z_m: f64) -> Vec<[f64; 3]> {
    let (sin, cos) = frame.w_yaw_rad.sin_cos();
    let [cx, cy, _] = frame.centroid_m;
    points
        .iter()
        .map(|p| {
            let (dx, dy) = (p.x - cx, p.y - cy);
            [(dx * cos + dy * sin) * 1e3, (-dx * sin + dy * cos) * 1e3, (p.z - surface_z_m) * 1e3]
        })
        .collect()
}

/// The range-image level's values of object-centred points `points_mm` (u, v, height):
/// the `GRID_CELLS` × `GRID_CELLS` heights, row v and column u, then the validity mask. A
/// cell's height is the highest point that falls in it (the surface a view from above sees);
/// a cell no point falls in, or off the grid, is invalid with height 0. Points below the
/// surface count as height 0.
pub fn range_image_values(points_mm: &[[f64; 3]]) -> Vec<f64> {
    let cells = GRID_CELLS * GRID_CELLS;
    let mut values = vec![0.0; 2 * cells];
    for &[u, v, height] in points_mm {
        let (Some(col), Some(row)) = (cell_of_mm(u), cell_of_mm(v)) else { continue };
        let k = row * GRID_CELLS + col;
        let height = height.max(0.0);
        if values[cells + k] == 0.0 || height > values[k] {
            values[k] = height;
        }
        values[cells + k] = 1.0;
    }
    values
}

/// The points level's values of object-centred points `points_mm`: `POINT_COUNT` of them
/// (u, v, height), mm, taken evenly through their order (point `⌊k·n / POINT_COUNT⌋` for
/// `k` = 0, 1, …, so a scan with fewer points repeats some); `None` without any point.
pub fn point_values(points_mm: &[[f64; 3]]) -> Option<Vec<f64>> {
    let n = points_mm.len();
    (n > 0).then(|| (0..POINT_COUNT).flat_map(|k| points_mm[k * n / POINT_COUNT]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::{PerceptLevel, GRID_PITCH_MM};

    #[test]
    fn points_turn_into_the_object_centred_frame() {
        let frame = ActionFrame { centroid_m: [0.1, 0.2, 0.05], w_yaw_rad: std::f64::consts::FRAC_PI_2 };
        // One step along world y is along the w axis; one along world −x along l.
        let p = object_centred_mm(&[Point3::new(0.1, 0.21, 0.04), Point3::new(0.09, 0.2, 0.03)], &frame, 0.02);
        for (got, want) in p.iter().flatten().zip([10.0, 0.0, 20.0, 0.0, 10.0, 10.0]) {
            assert!((got - want).abs() < 1e-9, "{p:?}");
        }
    }

    #[test]
    fn a_dense_cloud_of_a_box_top_gives_the_true_box_image() {
        // A box 40 × 80 mm, 50 mm high, sampled at a third of a cell: every covered cell
        // (centre inside the box) gets points; cells it only grazes may too.
        let step = GRID_PITCH_MM / 3.0;
        let mut cloud = Vec::new();
        for i in 0..=(39.0 / step) as usize {
            for j in 0..=(79.0 / step) as usize {
                cloud.push([-19.5 + i as f64 * step, -39.5 + j as f64 * step, 50.0]);
            }
        }
        let image = range_image_values(&cloud);
        let ideal = PerceptLevel::RangeImage.of_box([50.0, 40.0, 80.0]);
        let cells = GRID_CELLS * GRID_CELLS;
        for k in 0..cells {
            if ideal[k] > 0.0 {
                assert_eq!((image[k], image[cells + k]), (50.0, 1.0), "cell {k}");
            }
        }
        let valid = image[cells..].iter().filter(|&&v| v == 1.0).count();
        assert!((14 * 26..=16 * 28).contains(&valid), "{valid}");
        assert_eq!(image.len(), 2 * cells);
    }

    #[test]
    fn the_highest_point_of_a_cell_wins_and_points_repeat_evenly() {
        let image = range_image_values(&[[0.5, 0.5, 10.0], [0.6, 0.4, 30.0], [0.7, 0.3, 20.0], [500.0, 0.0, 99.0]]);
        let k = cell_of_mm(0.4).unwrap() * GRID_CELLS + cell_of_mm(0.5).unwrap();
        assert_eq!(image[k], 30.0);
        assert_eq!(image[GRID_CELLS * GRID_CELLS..].iter().sum::<f64>(), 1.0, "the point off the grid is dropped");
        let three = [[1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]];
        let values = point_values(&three).unwrap();
        assert_eq!(values.len(), 3 * POINT_COUNT);
        let us: Vec<f64> = values.chunks(3).map(|p| p[0]).collect();
        assert_eq!((us[0], us[POINT_COUNT / 2], us[POINT_COUNT - 1]), (1.0, 2.0, 3.0));
        assert!(point_values(&[]).is_none());
    }
}
