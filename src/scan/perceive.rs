//! The one perception chain of section 3.1, written once for every caller (the physics
//! oracle, `graspbench scan`, the benches and the tests): sweep the scanner over a settled
//! scene, process the range image, fit a superquadric on the pad's plane.

use super::range::{process, ProcessedScan};
use super::scanner::{scan, ScanResult};
use crate::error::Result;
use crate::scene::{Scene, SceneSpec};
use crate::seed::ExpRng;
use crate::shape::{fit_superquadric, FitOptions, SuperquadricFit};
use std::time::Instant;

/// What one pass of the chain made of the scene.
#[derive(Debug)]
pub struct Perceived {
    /// The sweep: the raw range image, rays cast, samples in shadow.
    pub scan: ScanResult,
    /// The range image after section 3.1's processing (raw, eroded and subsampled points).
    pub points: ProcessedScan,
    /// The superquadric fitted to the subsampled points, or why no fit was possible.
    pub fit: Result<SuperquadricFit>,
    /// Wall time of the sweep and the processing, s.
    pub sweep_s: f64,
    /// Wall time of the fit, s.
    pub fit_s: f64,
}

/// Sweeps the scene file's scanner (`spec.scanner`, carried by `spec.scan_arm`) over
/// `scene`, processes the range image with the scanner's own settings and fits a
/// superquadric resting on the pad. Noise, dropouts and spurious returns come from `rng`.
/// An error only when the sweep itself cannot run (the arm cannot reach a stripe); a failed
/// fit is kept in [`Perceived::fit`] so the caller decides what a failed percept means.
pub fn perceive(scene: &Scene, spec: &SceneSpec, rng: &mut ExpRng) -> Result<Perceived> {
    let started = Instant::now();
    let sc = &spec.scanner;
    let scan = scan(&scene.world, &spec.scan_arm, sc, &[], rng)?;
    let points = process(&scan.image, scene.foam_top_z, sc.background_tolerance_m, sc.erosion_radius, sc.target_points);
    let sweep_s = started.elapsed().as_secs_f64();
    let fit = fit_superquadric(&points.subsampled, &FitOptions::on_table(scene.foam_top_z));
    let fit_s = started.elapsed().as_secs_f64() - sweep_s;
    Ok(Perceived { scan, points, fit, sweep_s, fit_s })
}
