//! Torsional friction of a uniformly pressed contact patch, for rapier's twist friction.
//!
//! rapier's `Simplified` friction model bounds a manifold's twist impulse by μ·Σ Nₖ·dₖ over
//! its solver contacts, dₖ their distance from the friction centre (their centroid). A flat
//! patch solved at its four corners thus resists twisting with μ·N times the half-diagonal,
//! where a uniformly pressed patch resists with μ·N times its mean distance from the centre:
//! about 1.8 times less for a square. [`PatchTwist`], a contact modification hook, pulls each
//! solver contact toward the centroid in the tangent plane by the ratio of the two, so that
//! rapier's twist limit is the patch's; the normal and tangential rows keep their centroid.

use rapier3d::prelude::*;

/// The mean distance from the centre of a uniformly pressed `a`×`b` rectangle, m: the
/// patch's torsional lever arm (μ·N times it is its pivoting friction). In closed form, with
/// half-sides p, q and d = √(p² + q²):
/// (2pq·d + p³·ln((q + d)/p) + q³·ln((p + d)/q)) / (6pq).
pub fn rectangle_mean_distance(a: f64, b: f64) -> f64 {
    let (p, q) = (0.5 * a.abs().max(b.abs()), 0.5 * a.abs().min(b.abs()));
    if p <= 0.0 {
        return 0.0;
    }
    if q <= 1e-9 * p {
        return 0.5 * p; // a segment: the mean of |x| over [-p, p]
    }
    let d = p.hypot(q);
    (2.0 * p * q * d + p.powi(3) * ((q + d) / p).ln() + q.powi(3) * ((p + d) / q).ln()) / (6.0 * p * q)
}

/// The contact modification hook of [`rectangle_mean_distance`]'s patch: on the manifolds of
/// colliders with [`ActiveHooks::MODIFY_SOLVER_CONTACTS`] (the finger pads), the solver
/// contacts' points move toward their centroid in the tangent plane so that their mean
/// distance from it is the mean distance of a uniformly pressed rectangle over their extent
/// (their smallest bounding rectangle).
#[derive(Debug, Clone, Copy, Default)]
pub struct PatchTwist;

impl PhysicsHooks for PatchTwist {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let Some(m) = context.rigid_mut() else { return };
        let n = m.solver_contacts.len();
        if n < 2 {
            return;
        }
        let normal = m.normal.normalize_or_zero();
        let mid = |c: &SolverContact| (c.anchor1 + c.anchor2) * 0.5;
        let centre = m.solver_contacts.iter().map(mid).sum::<Vector>() / n as f32;
        let offsets: Vec<Vector> = m
            .solver_contacts
            .iter()
            .map(|c| {
                let r = mid(c) - centre;
                r - normal * r.dot(normal)
            })
            .collect();
        let Some(scale) = pull_factor(&offsets, normal) else { return };
        for (c, r) in m.solver_contacts.iter_mut().zip(&offsets) {
            let shift = *r * (scale - 1.0);
            c.anchor1 += shift;
            c.anchor2 += shift;
        }
    }
}

/// The pads' twist capacity on `object`: Σ Nₖ·dₖ over the pair's solved contacts, N·m (the
/// friction coefficient times it is the torque the pad's twist friction resists), dₖ the
/// contacts' distances from their centroid in the tangent plane, pulled to the uniformly
/// pressed patch's as [`PatchTwist`] pulls them when `patch` is set (rapier's four corners
/// otherwise). The normal forces are those of the last step.
pub fn twist_capacity(world: &PhysicsWorld, pad: ColliderHandle, object: ColliderHandle, patch: bool) -> f64 {
    let Some(pair) = world.narrow_phase.contact_pair(pad, object) else { return 0.0 };
    let Some(pad_pose) = world.colliders.get(pad).map(|c| *c.position()) else { return 0.0 };
    let dt = f64::from(world.integration_parameters.dt);
    let mut total = 0.0;
    for m in pair.solver_manifolds() {
        let points: Vec<(Vector, f32)> = super::solved_points(m)
            .map(|p| (pad_pose.transform_point(if pair.collider1 == pad { p.local_p1 } else { p.local_p2 }), p.data.impulse))
            .collect();
        if points.len() < 2 {
            continue;
        }
        let normal = m.data.normal.normalize_or_zero();
        let centre = points.iter().map(|(p, _)| *p).sum::<Vector>() / points.len() as f32;
        let offsets: Vec<Vector> = points.iter().map(|(p, _)| *p - centre - normal * (*p - centre).dot(normal)).collect();
        let factor = if patch { pull_factor(&offsets, normal).unwrap_or(1.0) } else { 1.0 };
        total += points.iter().zip(&offsets).map(|((_, n), r)| f64::from(*n * r.length() * factor)).sum::<f64>() / dt;
    }
    total
}

/// The factor that brings the points at `offsets` (from their centroid, in the plane normal
/// to `normal`) to the mean distance of the uniformly pressed rectangle spanning them (their
/// smallest-area bounding rectangle, one side along the line through two of them: a patch's
/// corners are its own); `None` for points all at the centroid.
fn pull_factor(offsets: &[Vector], normal: Vector) -> Option<f32> {
    let mean = offsets.iter().map(|r| r.length()).sum::<f32>() / offsets.len() as f32;
    if mean <= f32::EPSILON {
        return None;
    }
    let [a, b] = bounding_rectangle(offsets, normal);
    let patch = rectangle_mean_distance(a, b) as f32;
    Some((patch / mean).min(1.0))
}

/// The sides of the smallest-area rectangle in the plane normal to `normal` that bounds the
/// `points` with a side along the line through two of them, m. (Along principal axes, as
/// before, a square patch's axes are arbitrary: its corners' bounding box along its diagonals
/// is 2 times its area, and the lever arm 41% too long.)
fn bounding_rectangle(points: &[Vector], normal: Vector) -> [f64; 2] {
    let extent = |axis: Vector| {
        let (lo, hi) = points.iter().fold((f32::MAX, f32::MIN), |(lo, hi), r| (lo.min(r.dot(axis)), hi.max(r.dot(axis))));
        f64::from(hi - lo)
    };
    let sides = |u: Vector| [extent(u), extent(normal.cross(u))];
    let mut best = sides(normal.any_orthonormal_pair().0);
    for (i, p) in points.iter().enumerate() {
        for q in &points[i + 1..] {
            let d = *q - *p;
            let along = d - normal * d.dot(normal);
            if along.length() > f32::EPSILON {
                let candidate = sides(along.normalize());
                if candidate[0] * candidate[1] < best[0] * best[1] {
                    best = candidate;
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closed_form_is_the_patchs_mean_distance() {
        // A square's mean distance from its centre is (√2 + ln(1 + √2))/6 of its side; a
        // segment's is a quarter of its length (the physics check's grid agrees: rotation.rs).
        let square = (2f64.sqrt() + (1.0 + 2f64.sqrt()).ln()) / 6.0;
        assert!((rectangle_mean_distance(1.0, 1.0) - square).abs() < 1e-12);
        assert!((square - 0.382_598).abs() < 1e-6);
        assert!((rectangle_mean_distance(0.01, 0.0) - 0.0025).abs() < 1e-15);
        assert_eq!(rectangle_mean_distance(0.02, 0.045), rectangle_mean_distance(0.045, 0.02));
    }

    #[test]
    fn four_corners_are_pulled_to_the_patchs_lever_arm() {
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(y, z)| Vector::new(0.0, 0.01 * y, 0.02 * z));
        let f = pull_factor(&corners, Vector::X).unwrap();
        let corner = 0.01f64.hypot(0.02);
        assert!((f64::from(f) * corner / rectangle_mean_distance(0.02, 0.04) - 1.0).abs() < 1e-4, "{f}");
        assert_eq!(pull_factor(&[Vector::ZERO, Vector::ZERO], Vector::X), None);
    }

    #[test]
    fn a_square_patch_turned_in_its_plane_keeps_its_lever_arm() {
        // A 20 mm square's corners, turned by 0°, 30° and 45° about the normal: the pull brings
        // them to the square's mean distance whatever the turn (principal axes were arbitrary).
        for turn in [0.0f32, 30.0, 45.0] {
            let (s, c) = turn.to_radians().sin_cos();
            let corners = [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(y, z)| Vector::new(0.0, 0.01 * (c * y - s * z), 0.01 * (s * y + c * z)));
            let f = pull_factor(&corners, Vector::X).unwrap();
            let corner = 0.01f64.hypot(0.01);
            assert!((f64::from(f) * corner / rectangle_mean_distance(0.02, 0.02) - 1.0).abs() < 1e-4, "{turn}° {f}");
        }
    }
}
