//! The visible top of a superquadric seen straight down: a range image on a regular (x, y)
//! grid holding, for each cell, the highest surface point above it. This is the ideal,
//! noise-free view of a vertical orthographic range sensor; tests and figures add noise and
//! shadows to it (the laser-stripe scanner itself lives elsewhere).

use super::superquadric::Superquadric;
use nalgebra::{Point3, Vector3};

/// A regular grid of cells over the table, world frame: cell `(i, j)` is the vertical line
/// through `(x0 + i·step, y0 + j·step)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopViewGrid {
    /// x of the first column, m.
    pub x0: f64,
    /// y of the first row, m.
    pub y0: f64,
    /// Cell spacing, m.
    pub step: f64,
    /// Number of columns (along x).
    pub nx: usize,
    /// Number of rows (along y).
    pub ny: usize,
}

impl TopViewGrid {
    /// The grid of spacing `step` (m) aligned to multiples of `step` (as a scanner's fixed
    /// grid is, whatever the object's position) that covers the superquadric's footprint.
    pub fn covering(sq: &Superquadric, step: f64) -> Self {
        let lo_x = -sq.support(&-Vector3::x());
        let hi_x = sq.support(&Vector3::x());
        let lo_y = -sq.support(&-Vector3::y());
        let hi_y = sq.support(&Vector3::y());
        let i0 = (lo_x / step).floor();
        let j0 = (lo_y / step).floor();
        let nx = ((hi_x / step).ceil() - i0) as usize + 1;
        let ny = ((hi_y / step).ceil() - j0) as usize + 1;
        TopViewGrid { x0: i0 * step, y0: j0 * step, step, nx, ny }
    }

    /// The (x, y) of cell `(i, j)`, m.
    pub fn cell_xy(&self, i: usize, j: usize) -> (f64, f64) {
        (self.x0 + i as f64 * self.step, self.y0 + j as f64 * self.step)
    }
}

/// A range image: the highest surface point of each cell, or `None` where the vertical misses
/// the object (the table shows through).
#[derive(Debug, Clone, PartialEq)]
pub struct TopView {
    /// The cells.
    pub grid: TopViewGrid,
    /// Height z (m) of cell `(i, j)` at index `j·nx + i`.
    pub heights: Vec<Option<f64>>,
}

impl TopView {
    /// The object's points, world frame, in cell order.
    pub fn points(&self) -> Vec<Point3<f64>> {
        let nx = self.grid.nx;
        self.heights
            .iter()
            .enumerate()
            .filter_map(|(k, z)| {
                z.map(|z| {
                    let (x, y) = self.grid.cell_xy(k % nx, k / nx);
                    Point3::new(x, y, z)
                })
            })
            .collect()
    }
}

impl Superquadric {
    /// The top view on `grid`.
    ///
    /// ```
    /// use graspbench::shape::{Axis, Superquadric, TopViewGrid};
    /// // A 40 × 60 × 30 mm box-like superquadric on the table z = 0, seen on a 1 mm grid.
    /// let b = Superquadric::resting([0.02, 0.03, 0.015], [0.1, 0.1], Axis::Z, 0.0, 0.0, 0.0, 0.0).unwrap();
    /// let view = b.top_view(&TopViewGrid::covering(&b, 0.001));
    /// let top = view.heights.iter().flatten().fold(f64::NEG_INFINITY, |m, z| m.max(*z));
    /// assert!((top - 0.03).abs() < 1e-9);
    /// assert!(view.points().len() > 39 * 59);
    /// ```
    pub fn top_view(&self, grid: &TopViewGrid) -> TopView {
        let mut heights = Vec::with_capacity(grid.nx * grid.ny);
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let (x, y) = grid.cell_xy(i, j);
                heights.push(self.highest_point(x, y));
            }
        }
        TopView { grid: *grid, heights }
    }

    /// The height (m) of the highest surface point on the vertical line through `(x, y)`, or
    /// `None` if the line misses the solid. Closed form when a local axis is vertical; otherwise
    /// golden-section search for the lowest gauge on the line (the gauge is convex) and
    /// bisection for the upper crossing, both to 1e-10 m.
    pub fn highest_point(&self, x: f64, y: f64) -> Option<f64> {
        let t = self.pose.translation.vector;
        let q0 = self.pose.rotation.inverse_transform_vector(&Vector3::new(x - t.x, y - t.y, -t.z));
        let dz = self.pose.rotation.inverse_transform_vector(&Vector3::z());
        // A local axis is vertical when the other two components of the world vertical vanish
        // (to 1e-12: the closed form then errs by under 1e-12 m per metre of height).
        if let Some(k) = (0..3).find(|&k| (0..3).all(|i| i == k || dz[i].abs() < 1e-12)) {
            return self.half_chord(&q0, k).map(|s| (s * dz[k].signum() - q0[k]) / dz[k]);
        }
        let g = |z: f64| self.gauge_local(&Point3::from(q0 + dz * z));
        let radius = Vector3::from(self.a).norm();
        let (mut lo, mut hi) = (t.z - radius, t.z + radius);
        let phi = (5f64.sqrt() - 1.0) / 2.0;
        let (mut c, mut d) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        let (mut gc, mut gd) = (g(c), g(d));
        while hi - lo > 1e-10 {
            if gc < gd {
                (hi, d, gd) = (d, c, gc);
                c = hi - phi * (hi - lo);
                gc = g(c);
            } else {
                (lo, c, gc) = (c, d, gd);
                d = lo + phi * (hi - lo);
                gd = g(d);
            }
        }
        let z_min = 0.5 * (lo + hi);
        if g(z_min) > 1.0 {
            return None;
        }
        let (mut inside, mut outside) = (z_min, t.z + radius);
        while outside - inside > 1e-10 {
            let mid = 0.5 * (inside + outside);
            if g(mid) <= 1.0 {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        Some(inside)
    }

    /// Where the local axis `k` is vertical: the half-length |q_k| of the solid's chord along
    /// axis k through the local point `q` (its k-th coordinate ignored), or `None` if the chord
    /// is empty.
    fn half_chord(&self, q: &Vector3<f64>, k: usize) -> Option<f64> {
        let [e1, e2] = self.eps;
        let (p, qe) = (2.0 / e2, 2.0 / e1);
        let u = |i: usize| (q[i] / self.a[i]).abs();
        let s = if k == 2 {
            // F = rxy^(2/ε1) + |z|^(2/ε1) = 1.
            let rxy = super::superquadric::lp2(u(0), u(1), p);
            if rxy > 1.0 {
                return None;
            }
            (1.0 - rxy.powf(qe)).powf(1.0 / qe)
        } else {
            // ‖(u, v)‖_p = (1 − |z|^(2/ε1))^(ε1/2) =: r, so the vertical one is (r^p − other^p)^(1/p).
            let z = u(2);
            let other = u(1 - k);
            if z > 1.0 {
                return None;
            }
            let r = (1.0 - z.powf(qe)).powf(1.0 / qe);
            if other > r {
                return None;
            }
            let rest = r.powf(p) - other.powf(p);
            rest.max(0.0).powf(1.0 / p)
        };
        Some(s * self.a[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Iso;
    use crate::shape::Axis;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn ellipsoid_top_is_the_closed_form() {
        // A sphere of radius 2 cm resting on z = 0 at the origin: above (x, y) the top is at
        // 0.02 + sqrt(0.02² − x² − y²); at (0.012, 0.0) that is 0.02 + 0.016.
        let s = Superquadric::resting([0.02; 3], [1.0, 1.0], Axis::Z, 0.3, 0.0, 0.0, 0.0).unwrap();
        assert!((s.highest_point(0.012, 0.0).unwrap() - 0.036).abs() < 1e-12);
        assert_eq!(s.highest_point(0.0201, 0.0), None);
    }

    #[test]
    fn lying_cylinder_has_a_round_top() {
        // Radius 2 cm, half-length 5 cm, axis along world x (yaw π): the top above (x, y) with
        // |x| < 0.05 is at 0.02 + sqrt(0.02² − y²) for ε1 → 0; with ε1 = 0.1, ε2 = 1 the cross-
        // section is exactly a circle. Towards the flat ends the top drops: at |x| = 0.045 the
        // radius is 0.02 (1 − 0.9^20)^(1/20) = 0.02 · 0.993540, 0.13 mm below the crest.
        let c = Superquadric::resting([0.02, 0.02, 0.05], [0.1, 1.0], Axis::X, std::f64::consts::PI, 0.0, 0.0, 0.0).unwrap();
        let z = c.highest_point(0.0, 0.012).unwrap();
        assert!((z - 0.036).abs() < 1e-12, "{z}");
        let z = c.highest_point(0.045, 0.0).unwrap();
        assert!((z - 0.02 * (1.0 + (1.0 - 0.9f64.powi(20)).powf(0.05))).abs() < 1e-12, "{z}");
        assert_eq!(c.highest_point(0.051, 0.0), None);
    }

    #[test]
    fn general_search_agrees_with_the_closed_form() {
        // The same box-like solid, once upright (closed form) and once tilted by 1e-9 rad (the
        // numerical path): the tops agree to well under 1e-5 m.
        for eps in [[0.1, 0.1], [0.5, 1.0], [1.0, 1.0], [1.8, 0.3]] {
            let upright = Superquadric::resting([0.02, 0.03, 0.015], eps, Axis::Z, 0.5, 0.0, 0.0, 0.0).unwrap();
            let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 1e-9);
            let pose = Iso::from_parts(Translation3::from(upright.pose.translation.vector), tilt * upright.pose.rotation);
            let tilted = Superquadric::new(upright.a, eps, pose).unwrap();
            let grid = TopViewGrid::covering(&upright, 0.002);
            let (a, b) = (upright.top_view(&grid), tilted.top_view(&grid));
            for (za, zb) in a.heights.iter().zip(&b.heights) {
                match (za, zb) {
                    (Some(za), Some(zb)) => assert!((za - zb).abs() < 1e-6, "{eps:?}: {za} vs {zb}"),
                    (None, None) => {}
                    // A cell exactly on the silhouette may fall either way.
                    _ => {}
                }
            }
            assert!(a.points().len().abs_diff(b.points().len()) <= 2);
        }
    }

    #[test]
    fn tilted_view_points_lie_on_the_surface() {
        let pose = Iso::new(Vector3::new(0.01, -0.02, 0.04), Vector3::new(0.5, 0.3, 0.2));
        let s = Superquadric::new([0.02, 0.03, 0.015], [0.4, 0.8], pose).unwrap();
        let view = s.top_view(&TopViewGrid::covering(&s, 0.002));
        let points = view.points();
        assert!(points.len() > 100);
        for p in points {
            assert!(s.radial_distance(&p).abs() < 1e-8, "{p}");
            // Nothing of the solid is above a visible point.
            assert!(s.inside_outside(&(p + Vector3::new(0.0, 0.0, 1e-6))) > 1.0);
        }
    }
}
