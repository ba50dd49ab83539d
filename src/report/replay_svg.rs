//! A strip of key frames of a trial replay, seen from the side (world x right, z up), so a
//! trial can be looked at without a 3D viewer.

use crate::error::{Error, Result};
use crate::scene::{ObjectGeometry, SceneSpec};
use crate::shape::convex_hull_2d;
use crate::trial::ReplayFrame;
use nalgebra::{Point3, Quaternion, UnitQuaternion, Vector3};
use plotters::prelude::*;
use std::path::Path;

/// Key frames drawn.
const PANELS: usize = 6;

/// Writes `frames` as an SVG strip of [`PANELS`] side views to `path`.
pub fn write_strip(path: &Path, spec: &SceneSpec, object: &dyn ObjectGeometry, frames: &[ReplayFrame]) -> Result<()> {
    let fig_err = |e: String| Error::Figure { path: path.to_path_buf(), reason: e };
    super::plot::draw::ensure_font().map_err(fig_err)?;
    let root = SVGBackend::new(path, (PANELS as u32 * 260, 300)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fig_err(e.to_string()))?;
    if frames.is_empty() {
        return root.present().map_err(|e| fig_err(e.to_string()));
    }
    let g = &spec.gripper;
    let e = object.extents();
    let half = |name: &str| -> Vector3<f64> {
        match name {
            "object" => Vector3::new(e[1], e[2], e[0]) / 2.0,
            "foam" => Vector3::new(spec.foam.size_m[0], spec.foam.size_m[1], spec.foam.size_m[2]) / 2.0,
            "palm" => Vector3::new(g.palm_size_mm[0], g.palm_size_mm[1], g.palm_size_mm[2]) * 0.5e-3,
            _ => Vector3::new(g.finger_thickness_mm, g.finger_width_mm, g.finger_length_mm) * 0.5e-3,
        }
    };
    let panels = root.split_evenly((1, PANELS));
    for (k, area) in panels.iter().enumerate() {
        let frame = &frames[(k * (frames.len() - 1)) / (PANELS - 1).max(1)];
        let mut chart = ChartBuilder::on(area)
            .caption(format!("t = {:.2} s", frame.t_s), ("sans-serif", 16))
            .margin(8)
            .build_cartesian_2d(-0.15f64..0.15, -0.03f64..0.27)
            .map_err(|e| fig_err(e.to_string()))?;
        chart
            .draw_series(std::iter::once(Rectangle::new([(-0.15, -0.03), (0.15, 0.0)], RGBColor(200, 190, 170).filled())))
            .map_err(|e| fig_err(e.to_string()))?;
        for (name, pose) in &frame.bodies {
            let outline = projected_box(pose, &half(name));
            let color = match name.as_str() {
                "object" => RGBColor(70, 110, 200),
                "foam" => RGBColor(240, 200, 120),
                "palm" => RGBColor(90, 90, 90),
                _ => RGBColor(30, 30, 30),
            };
            chart.draw_series(std::iter::once(Polygon::new(outline, color.mix(0.8).filled()))).map_err(|e| fig_err(e.to_string()))?;
        }
    }
    root.present().map_err(|e| fig_err(e.to_string()))
}

/// The side-view (x, z) outline of a box with half extents `half` at `pose`
/// (`[x, y, z, qw, qx, qy, qz]`): the convex hull of its projected corners.
fn projected_box(pose: &[f64; 7], half: &Vector3<f64>) -> Vec<(f64, f64)> {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(pose[3], pose[4], pose[5], pose[6]));
    let t = Vector3::new(pose[0], pose[1], pose[2]);
    let corners: Vec<(f64, f64)> = (0..8)
        .map(|i| {
            let s = |b: usize| if i & (1 << b) == 0 { -1.0 } else { 1.0 };
            let p = q * Point3::new(s(0) * half.x, s(1) * half.y, s(2) * half.z) + t;
            (p.x, p.z)
        })
        .collect();
    convex_hull_2d(corners.iter().map(|&(x, z)| [x, z]).collect()).into_iter().map(|[x, z]| (x, z)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let h = convex_hull_2d(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]]);
        assert_eq!(h.len(), 4);
    }
}
