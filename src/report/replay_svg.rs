//! A strip of key frames of a trial replay, seen from the side (z up, and across whichever
//! horizontal world axis the object is the longer along, so a stapler shows its profile), so a
//! trial can be looked at without a 3D viewer. Every body is drawn as its meshes projected:
//! each collision mesh's side-view outline (the 2-D hull of its projected vertices, exact
//! for a convex part), so a mesh object shows its real outline through its convex hulls.

use crate::error::{Error, Result};
use crate::shape::convex_hull_2d;
use crate::trial::{MeshRole, ReplayFrame, ReplayMesh};
use nalgebra::{Point3, Quaternion, UnitQuaternion, Vector3};
use plotters::prelude::*;
use std::path::Path;

/// Key frames drawn.
const PANELS: usize = 6;

/// The bodies drawn, back to front, with their colours; the arm's links are out of the
/// panels' view.
const DRAWN: [(&str, RGBColor); 5] = [
    ("foam", RGBColor(240, 200, 120)),
    ("object", RGBColor(70, 110, 200)),
    ("palm", RGBColor(90, 90, 90)),
    ("finger_left", RGBColor(30, 30, 30)),
    ("finger_right", RGBColor(30, 30, 30)),
];

/// Writes `frames` as an SVG strip of [`PANELS`] side views to `path`, each body drawn with
/// its collision meshes from `meshes` (a replay's).
pub fn write_strip(path: &Path, meshes: &[ReplayMesh], frames: &[ReplayFrame]) -> Result<()> {
    let fig_err = |e: String| Error::Figure { path: path.to_path_buf(), reason: e };
    super::plot::draw::ensure_font().map_err(fig_err)?;
    let root = SVGBackend::new(path, (PANELS as u32 * 260, 300)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fig_err(e.to_string()))?;
    if frames.is_empty() {
        return root.present().map_err(|e| fig_err(e.to_string()));
    }
    let across = view_axis(meshes, &frames[0]);
    let panels = root.split_evenly((1, PANELS));
    for (k, area) in panels.iter().enumerate() {
        let frame = &frames[(k * (frames.len() - 1)) / (PANELS - 1).max(1)];
        let mut chart = ChartBuilder::on(area)
            .caption(format!("t = {:.2} s, {} ({} →)", frame.t_s, frame.phase, ["x", "y"][across]), ("sans-serif", 16))
            .margin(8)
            .build_cartesian_2d(-0.15f64..0.15, -0.03f64..0.27)
            .map_err(|e| fig_err(e.to_string()))?;
        chart
            .draw_series(std::iter::once(Rectangle::new([(-0.15, -0.03), (0.15, 0.0)], RGBColor(200, 190, 170).filled())))
            .map_err(|e| fig_err(e.to_string()))?;
        for (name, color) in DRAWN {
            let Some((_, pose)) = frame.bodies.iter().find(|(n, _)| n == name) else { continue };
            let outlines = meshes.iter().filter(|m| m.body == name && m.role == MeshRole::Collision).map(|m| side_outline(pose, m, across));
            chart
                .draw_series(outlines.map(|outline| Polygon::new(outline, color.mix(0.8).filled())))
                .map_err(|e| fig_err(e.to_string()))?;
        }
    }
    root.present().map_err(|e| fig_err(e.to_string()))
}

/// The horizontal world axis (0: x, 1: y) along which the object's meshes reach farther in
/// `frame`: the side view runs along it.
fn view_axis(meshes: &[ReplayMesh], frame: &ReplayFrame) -> usize {
    let Some((_, pose)) = frame.bodies.iter().find(|(n, _)| n == "object") else { return 0 };
    let span = |axis: usize| {
        let values: Vec<f64> =
            meshes.iter().filter(|m| m.body == "object").flat_map(|m| side_outline(pose, m, axis)).map(|(h, _)| h).collect();
        values.iter().copied().fold(f64::NEG_INFINITY, f64::max) - values.iter().copied().fold(f64::INFINITY, f64::min)
    };
    usize::from(span(1) > span(0))
}

/// The side-view (horizontal, z) outline of `mesh` on a body at `pose`
/// (`[x, y, z, qw, qx, qy, qz]`), the horizontal being world axis `across` (0: x, 1: y): the
/// convex hull of its projected vertices.
fn side_outline(pose: &[f64; 7], mesh: &ReplayMesh, across: usize) -> Vec<(f64, f64)> {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(pose[3], pose[4], pose[5], pose[6]));
    let t = Vector3::new(pose[0], pose[1], pose[2]);
    let projected = mesh
        .mesh
        .vertices
        .iter()
        .map(|v| {
            let p = q * Point3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])) + t;
            [p[across], p.z]
        })
        .collect();
    convex_hull_2d(projected).into_iter().map(|[x, z]| (x, z)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_turned_a_quarter_about_z_shows_its_length_across() {
        // A 2 × 6 × 4 cm box (x, y, z half 1, 3, 2 cm) at z = 0.1 m, turned 90° about z:
        // seen from the side (x, z) its outline is 6 cm wide and 4 cm high, 4 corners.
        let mesh = crate::scene::shape_meshes(
            rapier3d::prelude::SharedShape::cuboid(0.01, 0.03, 0.02).as_ref(),
            &rapier3d::prelude::Pose::IDENTITY,
        )
        .remove(0);
        let m = ReplayMesh { body: "object".into(), role: MeshRole::Collision, fixed: false, mesh };
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let pose = [0.0, 0.0, 0.1, h, 0.0, 0.0, h];
        let outline = side_outline(&pose, &m, 0);
        assert_eq!(outline.len(), 4);
        let (xs, zs): (Vec<f64>, Vec<f64>) = outline.into_iter().unzip();
        let span = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min);
        assert!((span(&xs) - 0.06).abs() < 1e-6 && (span(&zs) - 0.04).abs() < 1e-6, "{xs:?} {zs:?}");
        // Along y it is 2 cm across; so the strip looks across x, where it is the longer.
        let (ys, _): (Vec<f64>, Vec<f64>) = side_outline(&pose, &m, 1).into_iter().unzip();
        assert!((span(&ys) - 0.02).abs() < 1e-6, "{ys:?}");
        let frame = ReplayFrame {
            t_s: 0.0,
            bodies: vec![("object".into(), pose)],
            phase: "transit",
            finger_forces_n: [0.0; 2],
            opening_m: 0.07,
            lift_m: 0.0,
            slip_m: 0.0,
            contacts: Vec::new(),
        };
        assert_eq!(view_axis(std::slice::from_ref(&m), &frame), 0);
        let unturned = ReplayFrame { bodies: vec![("object".into(), [0.0, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0])], ..frame };
        assert_eq!(view_axis(&[m], &unturned), 1);
    }
}
