//! An object's mesh drawn as a small SVG (the site's thumbnails and the object pages' view):
//! an orthographic view from the front left and above (z up, as the object rests on the
//! table), every face turned towards the viewer flat-shaded by one fixed light and painted back
//! to front (depth-sorted), drawn with plotters' SVG backend like the reports' figures. A pure
//! function of the mesh's bytes: the same mesh gives the same file.

use crate::error::{Error, Result};
use crate::objects::{Mesh, ReadLimits, Sidecar, Units};
use nalgebra::Vector3;
use plotters::prelude::*;
use std::path::Path;

/// The view's side, pixels (a thumbnail shows it scaled down).
pub(crate) const VIEW_PX: u32 = 240;

/// The viewer's azimuth about z from +x and elevation above the table, degrees.
const VIEW_AZIMUTH_DEG: f64 = -55.0;
/// See [`VIEW_AZIMUTH_DEG`].
const VIEW_ELEVATION_DEG: f64 = 30.0;

/// The object's colour under full light (the replay strips' object blue).
const BASE: (f64, f64, f64) = (70.0, 110.0, 200.0);

/// Share of [`BASE`] a face gets in the dark (the rest comes with the light).
const AMBIENT: f64 = 0.35;

/// The mesh at `path` read as the benchmark reads it (units and scale from the sidecar beside
/// it, millimetres where there is none). A broken mesh or sidecar is an error naming the file.
pub(crate) fn load_mesh(path: &Path) -> Result<Mesh> {
    let sidecar_path = Sidecar::path_for(path);
    let (units, scale) = if sidecar_path.is_file() {
        let s = Sidecar::load(&sidecar_path)?;
        (s.units, s.scale)
    } else {
        (Units::Mm, crate::objects::Scale::ONE)
    };
    Mesh::load_scaled(path, units, scale, &ReadLimits::default())
}

/// One face as drawn: its corners on the screen (pixels), its depth and its shade.
struct Face {
    corners: [(i32, i32); 3],
    depth: f64,
    shade: f64,
}

/// The view's axes: screen right, screen up, and towards the viewer.
fn view_axes() -> [Vector3<f64>; 3] {
    let (az, el) = (VIEW_AZIMUTH_DEG.to_radians(), VIEW_ELEVATION_DEG.to_radians());
    let towards = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let right = Vector3::new(-az.sin(), az.cos(), 0.0);
    let up = towards.cross(&right);
    [right, up, towards]
}

/// The faces of `mesh` that face the viewer, far first, placed in a `px`-pixel square with a
/// margin (the largest projected extent fills it).
fn faces(mesh: &Mesh, px: u32) -> Vec<Face> {
    let [right, up, towards] = view_axes();
    let light = (towards + up * 0.6 - right * 0.4).normalize();
    let points: Vec<Vector3<f64>> = mesh.vertices.iter().map(|v| Vector3::new(v[0], v[1], v[2])).collect();
    let screen: Vec<(f64, f64)> = points.iter().map(|p| (p.dot(&right), p.dot(&up))).collect();
    let (lo, hi) = screen.iter().fold(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |(lo, hi), &(x, y)| {
        ([lo[0].min(x), lo[1].min(y)], [hi[0].max(x), hi[1].max(y)])
    });
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
    let margin = f64::from(px) * 0.06;
    let k = (f64::from(px) - 2.0 * margin) / span;
    let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let half = f64::from(px) / 2.0;
    let pixel = |(x, y): (f64, f64)| (((x - centre[0]) * k + half).round() as i32, ((centre[1] - y) * k + half).round() as i32);
    let mut out: Vec<Face> = mesh
        .triangles
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|i| points[i as usize]);
            let normal = (b - a).cross(&(c - a));
            let len = normal.norm();
            if len == 0.0 || normal.dot(&towards) <= 0.0 {
                return None;
            }
            let shade = AMBIENT + (1.0 - AMBIENT) * (normal / len).dot(&light).max(0.0);
            let depth = (a + b + c).dot(&towards) / 3.0;
            let corners = t.map(|i| pixel(screen[i as usize]));
            // A face that covers no pixel area once placed on the pixel grid draws nothing.
            (twice_area(corners) != 0).then_some(Face { corners, depth, shade })
        })
        .collect();
    out.sort_by(|x, y| x.depth.total_cmp(&y.depth));
    out
}

/// Twice the signed area of a triangle on the pixel grid.
fn twice_area([a, b, c]: [(i32, i32); 3]) -> i64 {
    let (ab, ac) = ((i64::from(b.0 - a.0), i64::from(b.1 - a.1)), (i64::from(c.0 - a.0), i64::from(c.1 - a.1)));
    ab.0 * ac.1 - ab.1 * ac.0
}

/// The SVG of `mesh` seen from [`VIEW_AZIMUTH_DEG`], [`VIEW_ELEVATION_DEG`], `px` pixels square
/// on a transparent ground; `path` names the mesh in errors.
pub(crate) fn mesh_svg(mesh: &Mesh, px: u32, path: &Path) -> Result<String> {
    let fail = |e: String| Error::Figure { path: path.to_path_buf(), reason: format!("drawing its view: {e}") };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (px, px)).into_drawing_area();
        for face in faces(mesh, px) {
            let [r, g, b] = [BASE.0, BASE.1, BASE.2].map(|c| (c * face.shade).round().clamp(0.0, 255.0) as u8);
            let color = RGBColor(r, g, b);
            let corners = face.corners.to_vec();
            root.draw(&Polygon::new(corners.clone(), color.filled())).map_err(|e| fail(e.to_string()))?;
            // The same colour along the edges hides the hairline seams anti-aliasing leaves
            // between neighbouring faces.
            let mut outline = corners;
            outline.push(outline[0]);
            root.draw(&PathElement::new(outline, color.stroke_width(1))).map_err(|e| fail(e.to_string()))?;
        }
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> Mesh {
        let p = |x: f64, y: f64, z: f64| [x * 40.0, y * 40.0, z * 40.0];
        let v =
            vec![p(0., 0., 0.), p(1., 0., 0.), p(1., 1., 0.), p(0., 1., 0.), p(0., 0., 1.), p(1., 0., 1.), p(1., 1., 1.), p(0., 1., 1.)];
        let t = vec![
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        Mesh::from_triangles(v, t, Units::Mm, "cube").unwrap()
    }

    #[test]
    fn a_cube_shows_its_three_visible_sides_shaded_apart_inside_the_frame() {
        let faces = faces(&cube(), VIEW_PX);
        assert_eq!(faces.len(), 6, "two triangles on each of the three sides facing the viewer");
        let shades: std::collections::BTreeSet<u64> = faces.iter().map(|f| (f.shade * 1e6).round() as u64).collect();
        assert_eq!(shades.len(), 3, "one shade per side: {shades:?}");
        assert!(faces.windows(2).all(|w| w[0].depth <= w[1].depth), "painted far to near");
        let inside = |&(x, y): &(i32, i32)| (0..=VIEW_PX as i32).contains(&x) && (0..=VIEW_PX as i32).contains(&y);
        assert!(faces.iter().all(|f| f.corners.iter().all(inside)));
    }

    #[test]
    fn the_view_is_a_pure_function_of_the_mesh() {
        let a = mesh_svg(&cube(), VIEW_PX, Path::new("cube")).unwrap();
        assert_eq!(a, mesh_svg(&cube(), VIEW_PX, Path::new("cube")).unwrap());
        assert!(a.starts_with("<svg") && a.matches("<polygon").count() == 6, "{a}");
    }

    #[test]
    fn a_broken_mesh_is_an_error_naming_its_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("broken.obj");
        std::fs::write(&path, "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
        let err = load_mesh(&path).unwrap_err().to_string();
        assert!(err.contains("broken.obj"), "{err}");
    }
}
