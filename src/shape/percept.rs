//! The canonical form of section 3.1: a fitted superquadric becomes the percept (h, w, l) and
//! the object-centred action frame.
//!
//! The paper sorts the semi-axes and binds them "to h, w and l depending on the pose of the
//! object to gravity", the object resting on a flat surface perpendicular to gravity. Here:
//!
//! - **h** is the full extent along gravity: the width of the solid's bounding slab along world
//!   z (twice the vertical semi-axis when a local axis is vertical; for a tilted fit, the
//!   z-extent of its bounding box, from the support function).
//! - **w ≤ l** are the full horizontal extents across and along the object: along the
//!   horizontal projection of the remaining local axis that is most nearly horizontal, and
//!   perpendicular to it; w is the shorter.
//! - **The action frame**: origin at the visual centroid (the centre of the fitted solid, which
//!   is centrally symmetric), z up, x along w, y along l. The learner's θ is measured from this
//!   x axis (the w axis) and φ from the horizontal, aimed at the origin.

use super::superquadric::{Axis, Superquadric};
use crate::learn::Percept;
use crate::math::Iso;
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};

/// The canonical (h, w, l) of a superquadric and its object-centred action frame.
///
/// ```
/// use graspbench::shape::{Axis, CanonicalForm, Superquadric};
/// // A 40 × 100 mm cylinder lying on its side with its axis along world y (yaw 90°).
/// let c = Superquadric::resting([0.02, 0.02, 0.05], [0.1, 1.0], Axis::X, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0).unwrap();
/// let form = CanonicalForm::of(&c);
/// let [h, w, l] = form.hwl_mm;
/// assert!((h - 40.0).abs() < 1e-9 && (w - 40.0).abs() < 1e-9 && (l - 100.0).abs() < 1e-9);
/// assert!(form.w_yaw.abs() < 1e-9); // w runs across the cylinder, along world x
/// assert_eq!(form.percept().0, vec![h, w, l]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanonicalForm {
    /// Full extents (h, w, l), m.
    pub hwl_m: [f64; 3],
    /// Full extents (h, w, l), mm (the learner's units).
    pub hwl_mm: [f64; 3],
    /// The visual centroid, world frame, m.
    pub centroid: Point3<f64>,
    /// Yaw of the w axis about world z, rad, in (−π/2, π/2] (an axis, not a direction).
    pub w_yaw: f64,
    /// The object-centred action frame in the world: origin at the centroid, z up, x along w.
    pub frame: Iso,
    /// The superquadric's local axis most nearly along gravity (the one h is measured along).
    pub vertical_axis: Axis,
}

/// `angle` wrapped into (−π/2, π/2]: the angle of an axis, which has no direction.
pub fn axis_angle(angle: f64) -> f64 {
    let a = angle.rem_euclid(PI);
    if a > FRAC_PI_2 {
        a - PI
    } else {
        a
    }
}

impl CanonicalForm {
    /// The canonical form of `sq` (see the module docs).
    pub fn of(sq: &Superquadric) -> Self {
        let r = sq.rotation_matrix();
        let columns: [Vector3<f64>; 3] = std::array::from_fn(|k| r.matrix().column(k).into_owned());
        let k = (0..3).max_by(|&i, &j| columns[i].z.abs().total_cmp(&columns[j].z.abs())).unwrap_or(2);
        let h = sq.extent_along(&Vector3::z());
        let horizontal = |v: &Vector3<f64>| Vector3::new(v.x, v.y, 0.0);
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let d1 = if horizontal(&columns[i]).norm() >= horizontal(&columns[j]).norm() {
            horizontal(&columns[i])
        } else {
            horizontal(&columns[j])
        };
        let d1 = d1.try_normalize(1e-12).unwrap_or_else(Vector3::x);
        let d2 = Vector3::z().cross(&d1);
        let (e1, e2) = (sq.extent_along(&d1), sq.extent_along(&d2));
        let (w, l, w_dir) = if e1 <= e2 { (e1, e2, d1) } else { (e2, e1, d2) };
        let w_yaw = axis_angle(w_dir.y.atan2(w_dir.x));
        let centroid = sq.centre();
        let frame = Iso::from_parts(Translation3::from(centroid.coords), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), w_yaw));
        let vertical_axis = [Axis::X, Axis::Y, Axis::Z][k];
        CanonicalForm { hwl_m: [h, w, l], hwl_mm: [h * 1e3, w * 1e3, l * 1e3], centroid, w_yaw, frame, vertical_axis }
    }

    /// The learner's percept: `[h, w, l]` in mm.
    pub fn percept(&self) -> Percept {
        Percept(self.hwl_mm.to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_box_binds_the_axes_by_gravity() {
        // a = (30, 10, 20) mm standing on local z, yaw 30°: h = 40, w = 20 (local y), l = 60
        // (local x); the w axis is local y, at 30° + 90° = 120° ≡ −60°.
        let b = Superquadric::resting([0.03, 0.01, 0.02], [0.1, 0.1], Axis::Z, 30f64.to_radians(), 0.0, 0.1, 0.2).unwrap();
        let f = CanonicalForm::of(&b);
        let [h, w, l] = f.hwl_mm;
        assert!((h - 40.0).abs() < 1e-9 && (w - 20.0).abs() < 1e-9 && (l - 60.0).abs() < 1e-9, "{:?}", f.hwl_mm);
        assert!((f.w_yaw - (-60f64).to_radians()).abs() < 1e-12, "{}", f.w_yaw.to_degrees());
        assert_eq!(f.vertical_axis, Axis::Z);
        assert!((f.centroid - Point3::new(0.1, 0.2, 0.02)).norm() < 1e-12);
        // The frame's x axis is the w direction and its z axis is up.
        let x = f.frame.rotation * Vector3::x();
        assert!((b.extent_along(&x) - 0.02).abs() < 1e-12);
        assert!((f.frame.rotation * Vector3::z() - Vector3::z()).norm() < 1e-12);
    }

    #[test]
    fn tilted_fit_uses_the_bounding_box_along_gravity() {
        // An ellipsoid with semi-axes (10, 20, 40) mm, tilted 30° about world x from standing:
        // its z-extent is 2 sqrt((40 cos 30°)² + (20 sin 30°)²) = 2 sqrt(1200 + 100) = 72.11 mm.
        let pose = Iso::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 30f64.to_radians()));
        let e = Superquadric::new([0.01, 0.02, 0.04], [1.0, 1.0], pose).unwrap();
        let f = CanonicalForm::of(&e);
        assert!((f.hwl_mm[0] - 2.0 * 1300f64.sqrt()).abs() < 1e-9, "{:?}", f.hwl_mm);
        assert_eq!(f.vertical_axis, Axis::Z);
        // Horizontally: 20 mm along x; along y, 2 sqrt((20 cos 30°)² + (40 sin 30°)²) = 52.92 mm.
        assert!((f.hwl_mm[1] - 20.0).abs() < 1e-9);
        assert!((f.hwl_mm[2] - 2.0 * 700f64.sqrt()).abs() < 1e-9);
        assert!(f.w_yaw.abs() < 1e-12);
    }

    #[test]
    fn yaw_is_an_axis_angle() {
        assert!((axis_angle(PI) - 0.0).abs() < 1e-12);
        assert!((axis_angle(-FRAC_PI_2) - FRAC_PI_2).abs() < 1e-12);
        assert!((axis_angle(2.0) - (2.0 - PI)).abs() < 1e-12);
    }
}
