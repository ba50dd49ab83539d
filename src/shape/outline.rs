//! What a top view says about where the object is *not*: outside the cloud's outline the
//! scanner saw the table, so the fitted solid must not reach past it. Without this the top
//! of a real box, an exactly flat patch with sharp edges, lets the superquadric grow without
//! bound (a larger ε = 0.1 superquadric is flatter over the patch), and a box fits the flat
//! top of a standing cylinder about as well as the cylinder does, its rim being a cell wide.

use super::superquadric::Superquadric;
use nalgebra::{Point3, Vector3};
use std::f64::consts::PI;

/// Horizontal directions in which the outlines are compared at start selection.
const N_DIRECTIONS: usize = 32;

/// The cloud's outline seen from above: the convex hull of its footprint.
pub(crate) struct Outline {
    /// Hull vertices (x, y, 0), m, counter-clockwise.
    hull: Vec<Vector3<f64>>,
    /// The typical point spacing, m: `sqrt(area / n)` with the hull's area.
    pub spacing: f64,
    /// The hull's perimeter, m.
    pub perimeter: f64,
}

/// The convex hull of 2-D points (Andrew's monotone chain), counter-clockwise, duplicates
/// removed: the crate's one 2-D hull, used by the top view's outline and the replay figure.
pub fn convex_hull_2d(mut p: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: &[f64; 2], a: &[f64; 2], b: &[f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for q in iter {
            while hull.len() >= start + 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(*q);
        }
        hull.pop();
    }
    hull
}

impl Outline {
    /// The outline of `points` (at least one).
    pub fn of(points: &[Point3<f64>]) -> Self {
        let hull = convex_hull_2d(points.iter().map(|p| [p.x, p.y]).collect());
        let n = hull.len();
        let area = 0.5 * (0..n).map(|i| hull[i][0] * hull[(i + 1) % n][1] - hull[(i + 1) % n][0] * hull[i][1]).sum::<f64>();
        let spacing = (area.abs() / points.len().max(1) as f64).sqrt();
        let perimeter =
            (0..n).map(|i| ((hull[(i + 1) % n][0] - hull[i][0]).powi(2) + (hull[(i + 1) % n][1] - hull[i][1]).powi(2)).sqrt()).sum();
        Outline { hull: hull.iter().map(|h| Vector3::new(h[0], h[1], 0.0)).collect(), spacing, perimeter }
    }

    /// The largest distance between two points of the footprint, m.
    pub fn diameter(&self) -> f64 {
        self.hull.iter().flat_map(|a| self.hull.iter().map(move |b| (a - b).norm())).fold(0.0, f64::max)
    }

    /// `max d·p` over the cloud for a horizontal direction `d`, m.
    pub fn support(&self, d: &Vector3<f64>) -> f64 {
        self.hull.iter().map(|h| d.dot(h)).fold(f64::NEG_INFINITY, f64::max)
    }

    fn direction(k: usize) -> Vector3<f64> {
        let t = k as f64 * 2.0 * PI / N_DIRECTIONS as f64;
        Vector3::new(t.cos(), t.sin(), 0.0)
    }

    /// How far (m) the solid reaches past the outline plus `tolerance`, at worst over 32
    /// horizontal directions (0 within).
    pub fn excess(&self, sq: &Superquadric, tolerance: f64) -> f64 {
        (0..N_DIRECTIONS).map(Self::direction).map(|d| sq.support(&d) - self.support(&d) - tolerance).fold(0.0, f64::max)
    }

    /// How far (m) the solid reaches past the outline along both directions of each of its
    /// two most horizontal local axes (negative: short of it).
    pub fn axis_overshoot(&self, sq: &Superquadric) -> [f64; 4] {
        let r = sq.rotation_matrix();
        let mut cols = [0, 1, 2];
        cols.sort_by(|&i, &j| r[(2, i)].abs().total_cmp(&r[(2, j)].abs()));
        let axis = |c: usize| Vector3::new(r[(0, c)], r[(1, c)], 0.0).try_normalize(1e-9).unwrap_or_else(Vector3::x);
        let (u, v) = (axis(cols[0]), axis(cols[1]));
        [u, -u, v, -v].map(|d| sq.support(&d) - self.support(&d))
    }

    /// Free-space samples (z = 0) around the outline, pushed out by `offset` (m) and at most
    /// `step` (m) apart: at every hull vertex along the bisector, and along every edge,
    /// shifted along its outward normal.
    pub fn free_space(&self, offset: f64, step: f64) -> Vec<Point3<f64>> {
        let n = self.hull.len();
        let mut out = Vec::new();
        if n < 3 {
            return out;
        }
        let normal = |i: usize| {
            let e = self.hull[(i + 1) % n] - self.hull[i];
            Vector3::new(e.y, -e.x, 0.0).normalize()
        };
        for i in 0..n {
            let (v, next) = (self.hull[i], self.hull[(i + 1) % n]);
            let bisector = (normal((i + n - 1) % n) + normal(i)).try_normalize(1e-12).unwrap_or_else(|| normal(i));
            out.push(Point3::from(v + bisector * offset));
            let len = (next - v).norm();
            let segments = (len / step.max(1e-9) - 1e-9).ceil().max(1.0) as usize;
            for s in 1..segments {
                let t = s as f64 / segments as f64;
                out.push(Point3::from(v + (next - v) * t + normal(i) * offset));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::{Axis, TopViewGrid};

    #[test]
    fn outline_of_a_square_patch() {
        // A 10 × 10 grid of 1 mm cells from (0, 0): the hull is the 4 corners, the support
        // along +x is 9 mm and along the diagonal 9√2 mm; area 81 mm² over 100 points gives a
        // spacing of 0.9 mm.
        let pts: Vec<Point3<f64>> = (0..100).map(|k| Point3::new(f64::from(k % 10) * 1e-3, f64::from(k / 10) * 1e-3, 0.0)).collect();
        let o = Outline::of(&pts);
        assert_eq!(o.hull.len(), 4);
        assert!((o.support(&Vector3::x()) - 9e-3).abs() < 1e-15);
        assert!((o.support(&Vector3::new(1.0, 1.0, 0.0).normalize()) - 9e-3 * 2f64.sqrt()).abs() < 1e-15);
        assert!((o.spacing - 0.9e-3).abs() < 1e-12, "{}", o.spacing);
    }

    #[test]
    fn free_space_samples_surround_the_outline() {
        // The 9 × 9 mm square patch: samples 0.5 mm out, at most 1 mm apart, all outside it
        // and none farther out than the corners' 0.5 mm.
        let pts: Vec<Point3<f64>> = (0..100).map(|k| Point3::new(f64::from(k % 10) * 1e-3, f64::from(k / 10) * 1e-3, 0.0)).collect();
        let o = Outline::of(&pts);
        assert!((o.perimeter - 0.036).abs() < 1e-12);
        let free = o.free_space(5e-4, 1e-3);
        assert_eq!(free.len(), 4 * 9);
        for f in &free {
            let outside = (-f.x).max(f.x - 9e-3).max(-f.y).max(f.y - 9e-3);
            assert!((outside - 5e-4).abs() < 1e-12 || (outside - 5e-4 / 2f64.sqrt()).abs() < 1e-12, "{f}");
        }
    }

    #[test]
    fn hull_of_a_ring_with_interior_points() {
        let mut pts: Vec<[f64; 2]> = (0..12).map(|k| f64::from(k) * PI / 6.0).map(|t| [t.cos(), t.sin()]).collect();
        pts.extend([[0.0, 0.0], [0.5, 0.1], [-0.3, 0.4]]);
        let hull = convex_hull_2d(pts);
        assert_eq!(hull.len(), 12);
    }

    #[test]
    fn a_solid_inside_its_own_top_view_has_no_excess() {
        let s = Superquadric::resting([0.02, 0.03, 0.01], [0.1, 1.0], Axis::Z, 0.3, 0.0, 0.0, 0.0).unwrap();
        let o = Outline::of(&s.top_view(&TopViewGrid::covering(&s, 0.001)).points());
        assert_eq!(o.excess(&s, o.spacing), 0.0);
        let bigger = Superquadric { a: [0.025, 0.03, 0.01], ..s };
        assert!(o.excess(&bigger, o.spacing) > 0.003);
    }
}
