//! Triangle meshes of the scene's collision shapes, for anything that draws the world (the
//! replay's recording, the replay strip): parry's own `to_trimesh` for each primitive, the
//! triangle mesh as it is, and a compound (a convex decomposition) as one mesh per part.

use rapier3d::parry::shape::{Shape, TypedShape};
use rapier3d::prelude::{Pose, Vector};
use serde::Serialize;

/// Segments around a rounded shape (ball, capsule, cylinder): smooth enough to see, small
/// enough to record every link of the arm.
const ROUND_SUBDIVISIONS: u32 = 16;

/// A triangle mesh in some frame (the frame of the pose it was made with), m.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TriangleMesh {
    /// Vertex positions, m.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// The triangle meshes of `shape` placed at `pose`: one for a simple shape, one per part for
/// a compound (a mesh object's convex hulls), none for a shape that has no closed surface to
/// draw (a half-space, a height field, a polyline).
pub fn shape_meshes(shape: &dyn Shape, pose: &Pose) -> Vec<TriangleMesh> {
    let n = ROUND_SUBDIVISIONS;
    let (vertices, triangles) = match shape.as_typed_shape() {
        TypedShape::Compound(c) => return c.shapes().iter().flat_map(|(p, s)| shape_meshes(s.as_ref(), &(*pose * *p))).collect(),
        TypedShape::Cuboid(s) => s.to_trimesh(),
        TypedShape::Ball(s) => s.to_trimesh(n, n / 2),
        TypedShape::Capsule(s) => s.to_trimesh(n, n / 2),
        TypedShape::Cylinder(s) => s.to_trimesh(n),
        TypedShape::Cone(s) => s.to_trimesh(n),
        TypedShape::ConvexPolyhedron(s) => s.to_trimesh(),
        TypedShape::RoundCuboid(s) => s.inner_shape.to_trimesh(),
        TypedShape::RoundConvexPolyhedron(s) => s.inner_shape.to_trimesh(),
        TypedShape::TriMesh(s) => (s.vertices().to_vec(), s.indices().to_vec()),
        _ => return Vec::new(),
    };
    let vertices = vertices
        .into_iter()
        .map(|v| {
            let w = pose.transform_point(Vector::new(v.x, v.y, v.z));
            [w.x, w.y, w.z]
        })
        .collect();
    vec![TriangleMesh { vertices, triangles }]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::prelude::SharedShape;

    #[test]
    fn a_cuboid_is_twelve_triangles_at_its_pose() {
        // A 2 × 4 × 6 cm box moved 1 m up: 8 corners, 12 triangles, every corner at
        // (±0.01, ±0.02, 1 ± 0.03).
        let m = shape_meshes(SharedShape::cuboid(0.01, 0.02, 0.03).as_ref(), &Pose::from_translation(Vector::new(0.0, 0.0, 1.0)));
        assert_eq!(m.len(), 1);
        assert_eq!((m[0].vertices.len(), m[0].triangles.len()), (8, 12));
        for v in &m[0].vertices {
            assert!((v[0].abs() - 0.01).abs() < 1e-6 && (v[1].abs() - 0.02).abs() < 1e-6 && (v[2] - 1.0).abs() - 0.03 < 1e-6, "{v:?}");
        }
    }

    #[test]
    fn a_compound_gives_one_mesh_per_part() {
        let parts = vec![
            (Pose::from_translation(Vector::new(-0.1, 0.0, 0.0)), SharedShape::cuboid(0.05, 0.05, 0.05)),
            (Pose::from_translation(Vector::new(0.1, 0.0, 0.0)), SharedShape::ball(0.05)),
        ];
        let m = shape_meshes(SharedShape::compound(parts).as_ref(), &Pose::IDENTITY);
        assert_eq!(m.len(), 2);
        // The ball's vertices lie 5 cm from its centre at x = 0.1.
        for v in &m[1].vertices {
            let r = ((v[0] - 0.1).powi(2) + v[1].powi(2) + v[2].powi(2)).sqrt();
            assert!((r - 0.05).abs() < 1e-5, "{r}");
        }
    }
}
