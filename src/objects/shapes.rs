//! The collision shapes built from the hulls: one compound for the dynamic body, with a thin
//! "foot" on every downward flat face of more than four corners.
//!
//! parry 0.31 builds the contact patch of a convex polyhedron's face from its first four
//! vertices only (`ConvexPolyhedron::local_support_feature`: "TODO: if there are more than 4
//! vertices, we need to select four vertices that maximize the area"). A rounded box lying on
//! its 28-cornered base then touches the pad near one corner and rocks without end. Each foot
//! is a 0.2 mm slab on the four face corners that span the largest quadrilateral, inside the
//! hull, so contacts on that face are spread over it. Feet go only on faces that face down in
//! the object frame (the pose `Scene::build` places the object in): feet on the end caps of
//! round objects lying on their side disturbed their rest. An object tipped onto another face
//! of more than four corners can still rock on it.

use super::decompose::{panic_text, Hull};
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::SharedShape;

/// Thickness of a foot, m.
const FOOT_M: f32 = 0.0002;
/// A face whose outward normal is within about 8° of straight down gets a foot.
const DOWN_COS: f32 = 0.99;
/// Faces smaller than this get no foot, m².
const MIN_FOOT_AREA_M2: f32 = 1e-6;

/// The hulls (and their feet) as one compound shape, each moved by `shift` (m). Returns the
/// shape and the number of feet.
pub fn compound(hulls: &[Hull], shift: [f64; 3]) -> Result<(SharedShape, usize), String> {
    let s = Vector::new(shift[0] as f32, shift[1] as f32, shift[2] as f32);
    let run = std::panic::catch_unwind(|| {
        let mut parts = Vec::new();
        let mut feet = 0;
        for h in hulls {
            let pts: Vec<Vector> = h.vertices.iter().map(|v| Vector::new(v[0], v[1], v[2]) + s).collect();
            if let Some(c) = SharedShape::convex_mesh(pts.clone(), &h.indices).or_else(|| SharedShape::convex_hull(&pts)) {
                parts.push((Pose::IDENTITY, c));
                for foot in feet_of(&pts, &h.indices) {
                    if let Some(c) = SharedShape::convex_hull(&foot) {
                        parts.push((Pose::IDENTITY, c));
                        feet += 1;
                    }
                }
            }
        }
        (parts, feet)
    });
    match run {
        Ok((parts, feet)) if !parts.is_empty() => Ok((SharedShape::compound(parts), feet)),
        Ok(_) => Err("no hull makes a convex shape".into()),
        Err(e) => Err(format!("building the convex shapes failed inside parry: {}", panic_text(&*e))),
    }
}

/// The feet of one hull: for each downward flat face of more than four corners, eight points (the
/// widest quadrilateral of its corners, and the same moved inwards by the foot's thickness).
fn feet_of(pts: &[Vector], indices: &[[u32; 3]]) -> Vec<Vec<Vector>> {
    let (lo, hi) = pts.iter().fold((Vector::splat(f32::INFINITY), Vector::splat(f32::NEG_INFINITY)), |(l, h), p| (l.min(*p), h.max(*p)));
    let tolerance = 1e-6 * (hi - lo).max_element().max(1e-3);
    let mut normals: Vec<Vector> = Vec::new();
    let mut feet = Vec::new();
    for t in indices {
        let [a, b, c] = t.map(|i| pts[i as usize]);
        let Some(n) = (b - a).cross(c - a).try_normalize() else { continue };
        if n.z > -DOWN_COS {
            continue;
        }
        if normals.iter().any(|m| m.dot(n) > 1.0 - 1e-4) {
            continue;
        }
        normals.push(n);
        let plane = n.dot(a);
        let face: Vec<Vector> = pts.iter().copied().filter(|p| (n.dot(*p) - plane).abs() < tolerance).collect();
        if face.len() <= 4 {
            continue;
        }
        let Some(quad) = widest_quad(&face, n) else { continue };
        let depth = pts.iter().map(|p| plane - n.dot(*p)).fold(0.0, f32::max);
        let inward = n * FOOT_M.min(0.25 * depth);
        feet.push(quad.iter().copied().chain(quad.iter().map(|p| *p - inward)).collect());
    }
    feet
}

/// Four of a convex face's corners spanning a large quadrilateral: the two farthest apart and
/// the farthest from their diagonal on either side.
fn widest_quad(face: &[Vector], normal: Vector) -> Option<[Vector; 4]> {
    let mut best = (0, 0, 0.0f32);
    for i in 0..face.len() {
        for j in i + 1..face.len() {
            let d = face[i].distance_squared(face[j]);
            if d > best.2 {
                best = (i, j, d);
            }
        }
    }
    let (a, b) = (face[best.0], face[best.1]);
    let side = |p: Vector| normal.dot((b - a).cross(p - a));
    let left = face.iter().copied().max_by(|p, q| side(*p).total_cmp(&side(*q)))?;
    let right = face.iter().copied().min_by(|p, q| side(*p).total_cmp(&side(*q)))?;
    let area = 0.5 * (side(left) - side(right));
    (side(left) > 0.0 && side(right) < 0.0 && area > MIN_FOOT_AREA_M2).then_some([a, right, b, left])
}
