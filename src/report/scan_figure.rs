//! A figure like the paper's figure 5: (a) the raw range points, (b) the eroded and
//! subsampled points, (c) the fitted superquadric, each seen from the side (x, z) and from
//! an oblique angle.

use crate::error::{Error, Result};
use nalgebra::Point3;
use plotters::prelude::*;
use std::path::Path;

/// Projects a world point for an oblique view (35° about z, 25° down).
fn oblique(p: &Point3<f64>) -> (f64, f64) {
    let (s, c) = 35f64.to_radians().sin_cos();
    let (se, ce) = 25f64.to_radians().sin_cos();
    let x = c * p.x - s * p.y;
    let depth = s * p.x + c * p.y;
    (x, ce * p.z + se * depth)
}

/// Writes the three panels to `path` (SVG).
pub fn write_figure5(path: &Path, raw: &[Point3<f64>], used: &[Point3<f64>], surface: &[Point3<f64>], title: &str) -> Result<()> {
    let err = |e: String| Error::Figure { path: path.to_path_buf(), reason: e };
    super::plot::draw::ensure_font().map_err(err)?;
    let root = SVGBackend::new(path, (1200, 460)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let (head, body) = root.split_vertically(40);
    head.titled(title, ("sans-serif", 20)).map_err(|e| err(e.to_string()))?;
    let all: Vec<(f64, f64)> = raw.iter().chain(used).chain(surface).map(oblique).collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in &all {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if !(x1 > x0 && y1 > y0) {
        (x0, x1, y0, y1) = (-0.1, 0.1, -0.1, 0.1);
    }
    let panels = body.split_evenly((1, 3));
    let sets: [(&str, &[Point3<f64>], RGBColor); 3] = [
        ("(a) range points", raw, RGBColor(90, 90, 90)),
        ("(b) eroded and subsampled", used, RGBColor(20, 60, 160)),
        ("(c) fitted superquadric", surface, RGBColor(180, 60, 30)),
    ];
    for (area, (caption, pts, color)) in panels.iter().zip(sets) {
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 16))
            .margin(10)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(e.to_string()))?;
        let step = (pts.len() / 6000).max(1);
        chart
            .draw_series(pts.iter().step_by(step).map(|p| Circle::new(oblique(p), 1, color.mix(0.6).filled())))
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))
}
