//! The superquadric (superellipsoid) of Barr (1981) as Solina and Bajcsy (1990) fit it to range
//! data: three semi-axes, two shape exponents and a pose, with the inside–outside function,
//! the radial Euclidean distance, the surface parametrisation and the support function.
//!
//! In its local frame the solid is `F(x, y, z) ≤ 1` with
//!
//! ```text
//! F = ( |x/a1|^(2/ε2) + |y/a2|^(2/ε2) )^(ε2/ε1) + |z/a3|^(2/ε1)
//! ```
//!
//! (Jaklič, Leonardis and Solina 2000, eq. 2.14): ε2 shapes the cross-section in the local xy
//! plane, ε1 the profile along local z. ε = 1 is an ellipsoid, ε → 0 a box, ε1 → 0 with ε2 = 1 a
//! cylinder; for 0 < ε ≤ 2 the solid is convex.
//!
//! Numerically F is evaluated through its gauge `g = F^(ε1/2)`, a nested norm
//! `‖(‖(x/a1, y/a2)‖_(2/ε2), z/a3)‖_(2/ε1)` computed without overflow, and the support
//! function is its dual norm in closed form.

use crate::error::{Error, Result};
use crate::math::Iso;
use nalgebra::{Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};

/// A local axis of a superquadric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Local x (semi-axis a1).
    X,
    /// Local y (semi-axis a2).
    Y,
    /// Local z (semi-axis a3, the ε1 axis).
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// A superquadric in general position.
///
/// ```
/// use graspbench::shape::Superquadric;
/// use nalgebra::Point3;
/// // An ellipsoid (ε1 = ε2 = 1) with semi-axes 3, 2, 1 cm at the origin.
/// let e = Superquadric::new([0.03, 0.02, 0.01], [1.0, 1.0], Default::default()).unwrap();
/// assert!((e.inside_outside(&Point3::new(0.03, 0.0, 0.0)) - 1.0).abs() < 1e-12); // on the surface
/// assert!((e.inside_outside(&Point3::new(0.0, 0.0, 0.02)) - 4.0).abs() < 1e-12); // (2/1)^2
/// assert!((e.radial_distance(&Point3::new(0.0, 0.0, 0.02)) - 0.01).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Superquadric {
    /// Semi-axes a1, a2, a3 along the local x, y, z axes, m.
    pub a: [f64; 3],
    /// Shape exponents ε1 (the profile along local z) and ε2 (the cross-section in local xy).
    pub eps: [f64; 2],
    /// The local frame (origin at the centre, axes along a1, a2, a3) in the world frame.
    pub pose: Iso,
}

/// `‖(x, y)‖_p` for x, y ≥ 0 and p ≥ 1 (p = ∞ allowed), without overflow.
pub(crate) fn lp2(x: f64, y: f64, p: f64) -> f64 {
    let (hi, lo) = if x >= y { (x, y) } else { (y, x) };
    if hi == 0.0 || p.is_infinite() || lo == 0.0 {
        return hi;
    }
    hi * (1.0 + (lo / hi).powf(p)).powf(1.0 / p)
}

/// The signed power `sign(x) |x|^e` of the surface parametrisation.
fn spow(x: f64, e: f64) -> f64 {
    x.signum() * x.abs().powf(e)
}

/// [`Superquadric::support_local`] for semi-axes `a` and shape `eps`.
pub(crate) fn support_local(a: &[f64; 3], eps: &[f64; 2], n: &Vector3<f64>) -> f64 {
    let [a1, a2, a3] = *a;
    let [e1, e2] = *eps;
    let dual = |e: f64| if e >= 2.0 { f64::INFINITY } else { 2.0 / (2.0 - e) };
    let rxy = lp2((a1 * n.x).abs(), (a2 * n.y).abs(), dual(e2));
    lp2(rxy, (a3 * n.z).abs(), dual(e1))
}

impl Superquadric {
    /// A superquadric with semi-axes `a` (m, each positive and finite), shape `eps` (each in
    /// (0, 2], the convex superquadrics) and pose `pose`.
    pub fn new(a: [f64; 3], eps: [f64; 2], pose: Iso) -> Result<Self> {
        for (i, v) in a.iter().enumerate() {
            if !(v.is_finite() && *v > 0.0) {
                return Err(Error::InvalidParam {
                    name: format!("a{}", i + 1),
                    value: v.to_string(),
                    expected: "a positive length (m)".into(),
                });
            }
        }
        for (i, v) in eps.iter().enumerate() {
            if !(*v > 0.0 && *v <= 2.0) {
                return Err(Error::InvalidParam {
                    name: format!("eps{}", i + 1),
                    value: v.to_string(),
                    expected: "a shape exponent in (0, 2] (a convex superquadric)".into(),
                });
            }
        }
        Ok(Superquadric { a, eps, pose })
    }

    /// A superquadric resting on the table plane z = `table_z` under gravity along −z: its local
    /// axis `vertical` is along world z, the solid is turned by `yaw` (rad) about the vertical,
    /// its centre is above `(x, y)` and its lowest point touches the table.
    ///
    /// With `vertical` = [`Axis::X`] the local z axis is horizontal, along `(−cos yaw, −sin yaw)`;
    /// with [`Axis::Y`], local x is along `(cos yaw, sin yaw)` and local z along the other horizontal.
    ///
    /// ```
    /// use graspbench::shape::{Axis, Superquadric};
    /// use nalgebra::Vector3;
    /// // A cylinder (ε1 = 0.1, ε2 = 1) of radius 2 cm and half-length 5 cm lying on its side.
    /// let c = Superquadric::resting([0.02, 0.02, 0.05], [0.1, 1.0], Axis::X, 0.0, 0.75, 0.1, 0.2).unwrap();
    /// assert!((c.pose.translation.vector.z - 0.77).abs() < 1e-12); // the radius above the table
    /// assert!((c.extent_along(&Vector3::z()) - 0.04).abs() < 1e-12);
    /// assert!((c.extent_along(&Vector3::x()) - 0.10).abs() < 1e-12);
    /// ```
    pub fn resting(a: [f64; 3], eps: [f64; 2], vertical: Axis, yaw: f64, table_z: f64, x: f64, y: f64) -> Result<Self> {
        let base = Self::upright_base(vertical);
        let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * base;
        let pose = Iso::from_parts(Translation3::new(x, y, table_z + a[vertical.index()]), rotation);
        Self::new(a, eps, pose)
    }

    /// The rotation that brings local axis `vertical` onto world z (identity for [`Axis::Z`];
    /// −90° about y for [`Axis::X`]; +90° about x for [`Axis::Y`]).
    pub fn upright_base(vertical: Axis) -> UnitQuaternion<f64> {
        match vertical {
            Axis::Z => UnitQuaternion::identity(),
            Axis::X => UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -FRAC_PI_2),
            Axis::Y => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
        }
    }

    /// The centre, world frame.
    pub fn centre(&self) -> Point3<f64> {
        Point3::from(self.pose.translation.vector)
    }

    /// The rotation local → world as a matrix.
    pub fn rotation_matrix(&self) -> Rotation3<f64> {
        self.pose.rotation.to_rotation_matrix()
    }

    /// The gauge `g = F^(ε1/2)` at a local point: homogeneous of degree one (g(λq) = λ g(q)),
    /// 1 on the surface. Convex, since the solid is.
    pub fn gauge_local(&self, q: &Point3<f64>) -> f64 {
        let [a1, a2, a3] = self.a;
        let [e1, e2] = self.eps;
        let rxy = lp2((q.x / a1).abs(), (q.y / a2).abs(), 2.0 / e2);
        lp2(rxy, (q.z / a3).abs(), 2.0 / e1)
    }

    /// The inside–outside function F at a local point: < 1 inside, 1 on the surface, > 1 outside.
    pub fn inside_outside_local(&self, q: &Point3<f64>) -> f64 {
        self.gauge_local(q).powf(2.0 / self.eps[0])
    }

    /// The inside–outside function F at a world point.
    pub fn inside_outside(&self, p: &Point3<f64>) -> f64 {
        self.inside_outside_local(&self.pose.inverse_transform_point(p))
    }

    /// The radial Euclidean distance of a world point (m): along the ray from the centre through
    /// the point, how far the point lies outside (> 0) or inside (< 0) the surface,
    /// `|q| (1 − 1/g)` (Jaklič et al. 2000, section 2.3.3).
    pub fn radial_distance(&self, p: &Point3<f64>) -> f64 {
        let q = self.pose.inverse_transform_point(p);
        let g = self.gauge_local(&q);
        let r = q.coords.norm();
        if g > 0.0 {
            r - r / g
        } else {
            -self.a.iter().copied().fold(f64::INFINITY, f64::min)
        }
    }

    /// The local surface point at latitude `eta` ∈ [−π/2, π/2] and longitude `omega` ∈ [−π, π):
    /// `(a1 cos^ε1 η cos^ε2 ω, a2 cos^ε1 η sin^ε2 ω, a3 sin^ε1 η)` with signed powers.
    pub fn surface_point_local(&self, eta: f64, omega: f64) -> Point3<f64> {
        let [a1, a2, a3] = self.a;
        let [e1, e2] = self.eps;
        let ce = spow(eta.cos(), e1);
        Point3::new(a1 * ce * spow(omega.cos(), e2), a2 * ce * spow(omega.sin(), e2), a3 * spow(eta.sin(), e1))
    }

    /// Surface points in the world frame on a regular (η, ω) grid: `n_eta` latitudes from pole
    /// to pole (each pole once) times `n_omega` longitudes. The points crowd where the surface
    /// bends (edges of a box), as the parametrisation does.
    pub fn sample_surface(&self, n_eta: usize, n_omega: usize) -> Vec<Point3<f64>> {
        let n_eta = n_eta.max(3);
        let n_omega = n_omega.max(3);
        let mut out = Vec::with_capacity((n_eta - 2) * n_omega + 2);
        for i in 0..n_eta {
            let eta = -FRAC_PI_2 + PI * i as f64 / (n_eta - 1) as f64;
            let count = if i == 0 || i == n_eta - 1 { 1 } else { n_omega };
            for j in 0..count {
                let omega = -PI + 2.0 * PI * j as f64 / n_omega as f64;
                out.push(self.pose.transform_point(&self.surface_point_local(eta, omega)));
            }
        }
        out
    }

    /// A closed triangle mesh of the surface in the world frame, on the grid of
    /// [`Superquadric::sample_surface`] (same vertices, same order): a fan at each pole and
    /// two triangles per grid cell between neighbouring latitudes, counter-clockwise seen from
    /// outside. For drawing the fitted solid (the scan's recording).
    pub fn surface_mesh(&self, n_eta: usize, n_omega: usize) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
        let vertices = self.sample_surface(n_eta, n_omega);
        let (rings, n) = (n_eta.max(3) - 2, n_omega.max(3));
        let at = |ring: usize, j: usize| (1 + ring * n + j % n) as u32;
        let north = (1 + rings * n) as u32;
        let mut triangles = Vec::with_capacity(2 * rings * n);
        for j in 0..n {
            triangles.push([0, at(0, j + 1), at(0, j)]);
            for r in 0..rings - 1 {
                triangles.push([at(r, j), at(r, j + 1), at(r + 1, j + 1)]);
                triangles.push([at(r, j), at(r + 1, j + 1), at(r + 1, j)]);
            }
            triangles.push([at(rings - 1, j), at(rings - 1, j + 1), north]);
        }
        (vertices, triangles)
    }

    /// The support function in the local frame: `max n·q` over the solid, for a local direction
    /// `n`. It is the dual norm of the gauge, `‖(‖(a1 n1, a2 n2)‖_(2/(2−ε2)), a3 n3)‖_(2/(2−ε1))`.
    pub fn support_local(&self, n: &Vector3<f64>) -> f64 {
        support_local(&self.a, &self.eps, n)
    }

    /// The support function in the world frame: `max d·p` over the solid, for a world
    /// direction `d`.
    pub fn support(&self, d: &Vector3<f64>) -> f64 {
        d.dot(&self.pose.translation.vector) + self.support_local(&self.pose.rotation.inverse_transform_vector(d))
    }

    /// The solid's width along a unit world direction `d` (the extent of its bounding slab), m.
    pub fn extent_along(&self, d: &Vector3<f64>) -> f64 {
        2.0 * self.support_local(&self.pose.rotation.inverse_transform_vector(d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_origin(a: [f64; 3], eps: [f64; 2]) -> Superquadric {
        Superquadric::new(a, eps, Iso::identity()).unwrap()
    }

    #[test]
    fn the_surface_mesh_is_closed_and_faces_out() {
        // ε = (1, 1) and a = 1 m is the unit sphere: 2 + 10 × 24 = 242 vertices, and
        // 24 × (2 caps + 2 × 9 bands) = 480 triangles, every edge shared by two of them in opposite directions, and the signed
        // volume Σ p0·(p1 × p2)/6 positive and within 5 % of 4π/3 ≈ 4.19 (4.06: a polyhedron
        // inscribed in the sphere).
        let (v, t) = at_origin([1.0; 3], [1.0, 1.0]).surface_mesh(12, 24);
        assert_eq!((v.len(), t.len()), (242, 480));
        let mut edges = std::collections::BTreeMap::new();
        for tri in &t {
            for k in 0..3 {
                *edges.entry((tri[k], tri[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        assert!(edges.iter().all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1)));
        let volume: f64 =
            t.iter().map(|[a, b, c]| v[*a as usize].coords.dot(&v[*b as usize].coords.cross(&v[*c as usize].coords)) / 6.0).sum();
        assert!(volume > 0.95 * 4.0 * PI / 3.0 && volume < 4.0 * PI / 3.0, "{volume}");
    }

    #[test]
    fn inside_outside_worked_examples() {
        // Ellipsoid 3 × 2 × 1: F(1.5, 0, 0) = (1.5/3)^2 = 0.25; F(0, 0, 2) = 4; F(0, 2, 0) = 1.
        let e = at_origin([3.0, 2.0, 1.0], [1.0, 1.0]);
        assert!((e.inside_outside(&Point3::new(1.5, 0.0, 0.0)) - 0.25).abs() < 1e-12);
        assert!((e.inside_outside(&Point3::new(0.0, 0.0, 2.0)) - 4.0).abs() < 1e-12);
        assert!((e.inside_outside(&Point3::new(0.0, 2.0, 0.0)) - 1.0).abs() < 1e-12);
        // Near-box (ε = 0.1), unit semi-axes, at (0.5, 0.5, 0.5): inner sum 2·0.5^20, raised to
        // ε2/ε1 = 1, plus 0.5^20: F = 3 · 2^-20 ≈ 2.861e-6 (well inside).
        let b = at_origin([1.0, 1.0, 1.0], [0.1, 0.1]);
        let f = b.inside_outside(&Point3::new(0.5, 0.5, 0.5));
        assert!((f - 3.0 * 2f64.powi(-20)).abs() < 1e-15, "{f}");
        // Cylinder-like (ε1 = 0.5, ε2 = 1) at (0.6, 0.8, 0): the circle x² + y² = 1, so F = 1.
        let c = at_origin([1.0, 1.0, 2.0], [0.5, 1.0]);
        assert!((c.inside_outside(&Point3::new(0.6, 0.8, 0.0)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn surface_samples_lie_on_the_surface() {
        for eps in [[0.1, 0.1], [0.1, 1.0], [1.0, 1.0], [1.9, 0.4], [2.0, 2.0]] {
            let pose = Iso::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.3, -0.5, 0.7));
            let s = Superquadric::new([0.03, 0.05, 0.02], eps, pose).unwrap();
            for p in s.sample_surface(15, 24) {
                assert!((s.inside_outside(&p) - 1.0).abs() < 1e-9, "{eps:?} {p}");
                assert!(s.radial_distance(&p).abs() < 1e-12, "{eps:?}");
            }
        }
    }

    #[test]
    fn radial_distance_is_metric_along_rays() {
        // Box-like (ε = 0.1) with a = (1, 2, 3): the point (0, 0, 4) is 1 outside along z, and
        // (0, 1, 0) is 1 inside along y.
        let b = at_origin([1.0, 2.0, 3.0], [0.1, 0.1]);
        assert!((b.radial_distance(&Point3::new(0.0, 0.0, 4.0)) - 1.0).abs() < 1e-12);
        assert!((b.radial_distance(&Point3::new(0.0, 1.0, 0.0)) + 1.0).abs() < 1e-12);
    }

    #[test]
    fn support_matches_the_densest_surface_sample() {
        for eps in [[0.1, 0.1], [0.1, 1.0], [1.0, 1.0], [1.5, 0.3]] {
            let pose = Iso::new(Vector3::new(0.0, 0.0, 0.1), Vector3::new(0.4, 0.2, -0.9));
            let s = Superquadric::new([0.03, 0.05, 0.02], eps, pose).unwrap();
            let points = s.sample_surface(301, 600);
            for d in [Vector3::x(), Vector3::z(), Vector3::new(1.0, -2.0, 0.5).normalize()] {
                let sampled = points.iter().map(|p| d.dot(&p.coords)).fold(f64::NEG_INFINITY, f64::max);
                let exact = s.support(&d);
                // The samples lie on the surface, so they never exceed the support; with 300 × 600
                // samples they come within 0.1 mm of it.
                assert!(sampled <= exact + 1e-12 && exact - sampled < 1e-4, "{eps:?} {d}: {sampled} vs {exact}");
            }
        }
        // A box's support along the diagonal (1, 1, 1)/√3 is the sum of the projected semi-axes,
        // 6/√3 for a = (1, 2, 3) (the ε → 0 limit). At ε = 0.1 the dual exponent is 2/1.9:
        // ‖(1, 2)‖ = (1 + 2.0743)^0.95 = 2.9066, ‖(2.9066, 3)‖ = (3.0744 + 3.1785)^0.95 = 5.7053,
        // so h = 5.7053/√3, 5% inside the box's corner.
        let b = at_origin([1.0, 2.0, 3.0], [0.1, 0.1]);
        let d = Vector3::new(1.0, 1.0, 1.0).normalize();
        let h = b.support(&d);
        assert!((h * 3f64.sqrt() - 5.7053).abs() < 1e-4, "{h}");
    }

    #[test]
    fn resting_places_the_lowest_point_on_the_table() {
        for vertical in [Axis::X, Axis::Y, Axis::Z] {
            let s = Superquadric::resting([0.02, 0.03, 0.04], [0.3, 0.7], vertical, 0.4, -0.1, 0.5, 0.6).unwrap();
            let lowest = -s.support(&-Vector3::z());
            assert!((lowest + 0.1).abs() < 1e-12, "{vertical:?}: {lowest}");
            assert!((s.extent_along(&Vector3::z()) - 2.0 * s.a[vertical.index()]).abs() < 1e-12);
        }
    }

    #[test]
    fn refuses_bad_parameters() {
        assert!(Superquadric::new([0.0, 1.0, 1.0], [1.0, 1.0], Iso::identity()).is_err());
        assert!(Superquadric::new([1.0, f64::NAN, 1.0], [1.0, 1.0], Iso::identity()).is_err());
        assert!(Superquadric::new([1.0, 1.0, 1.0], [2.5, 1.0], Iso::identity()).is_err());
        assert!(Superquadric::new([1.0, 1.0, 1.0], [1.0, 0.0], Iso::identity()).is_err());
    }
}
