//! The one perception chain of section 3.1, written once for every caller (the physics
//! oracle, `graspbench scan`, the perception study, the benches and the tests): sweep the
//! scanner over a settled scene, process the range image, fit a superquadric on the pad's
//! plane, and measure the enclosing extents of the cleaned points in the fitted frame.

use super::range::{beyond_outline, process, ProcessedScan};
use super::scanner::{scan, ScanResult};
use crate::error::{Error, Result};
use crate::scene::{PerceptAttributes, Scene, SceneSpec};
use crate::seed::ExpRng;
use crate::shape::{enclose, fit_superquadric, moments, ActionFrame, Enclosure, FitOptions, SuperquadricFit, SweepGrid, MIN_POINTS};
use nalgebra::Point3;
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
    /// The box enclosing the cleaned (eroded) points in the fitted frame (`None` where the
    /// fit failed): the percept's extents (see [`crate::shape::enclose`] for why).
    pub enclosure: Option<Enclosure>,
    /// Where there is no percept (the fit failed, or left nothing to enclose) but enough
    /// object points remain: the box enclosing the cleaned points in their principal frame,
    /// still what the robot saw, with no shape recovered. `None` otherwise.
    pub fallback: Option<Enclosure>,
    /// Wall time of the sweep and the processing, s.
    pub sweep_s: f64,
    /// Wall time of the fit and the enclosure, s.
    pub fit_s: f64,
}

/// What a scan tells the learner, and the superquadric's own view beside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapePercept {
    /// The overall extents (h, w, l), mm: the enclosing extents of the cleaned points in the
    /// fitted frame, which cover a concave or composite object's parts (the spool's caps).
    pub hwl_mm: [f64; 3],
    /// The fitted superquadric's canonical extents (h, w, l), mm.
    pub superquadric_hwl_mm: [f64; 3],
    /// The superquadric's shape exponents ε1, ε2 (section 4.1).
    pub eps: [f64; 2],
    /// The concavity measure (section 4.1): the enclosing box's volume fraction not under the
    /// scanned surface.
    pub concavity: f64,
    /// The object-centred action frame: the visual centroid (the centroid of the volume under
    /// the scanned surface) and the enclosure's w axis.
    pub frame: ActionFrame,
}

impl ShapePercept {
    /// The percept's values for `attributes`, in the order of [`PerceptAttributes::names`].
    pub fn values(&self, attributes: PerceptAttributes) -> Vec<f64> {
        let mut v = self.hwl_mm.to_vec();
        if attributes == PerceptAttributes::ExtentsAndShape {
            v.extend([self.eps[0], self.eps[1], self.concavity]);
        }
        v
    }
}

impl Perceived {
    /// The percept; `None` where the fit failed (its error is in [`Perceived::fit`]).
    pub fn percept(&self) -> Option<ShapePercept> {
        let (fit, e) = (self.fit.as_ref().ok()?, self.enclosure?);
        let c = e.centre;
        Some(ShapePercept {
            hwl_mm: e.hwl_m.map(|v| v * 1e3),
            superquadric_hwl_mm: fit.hwl.map(|v| v * 1e3),
            eps: fit.eps,
            concavity: e.concavity,
            frame: ActionFrame { centroid_m: [c.x, c.y, c.z], w_yaw_rad: e.w_yaw },
        })
    }

    /// Where there is no percept: the [`fallback`](Perceived::fallback) enclosure's values
    /// for `attributes` (its extents, mm, and with the shape attributes ε1 = ε2 = 1, the fit's
    /// ellipsoid start, and its concavity) and its action frame; `None` without one.
    pub fn fallback_percept(&self, attributes: PerceptAttributes) -> Option<(Vec<f64>, ActionFrame)> {
        let e = self.fallback?;
        let mut values = e.hwl_m.map(|v| v * 1e3).to_vec();
        if attributes == PerceptAttributes::ExtentsAndShape {
            values.extend([1.0, 1.0, e.concavity]);
        }
        Some((values, ActionFrame { centroid_m: [e.centre.x, e.centre.y, e.centre.z], w_yaw_rad: e.w_yaw }))
    }
}

/// Sweeps the scene file's scanner (`spec.scanner`, carried by `spec.scan_arm`) over
/// `scene`, processes the range image with the scanner's own settings, fits a superquadric
/// resting on the pad and encloses the cleaned points in its frame. Noise, dropouts and
/// spurious returns come from `rng`. An error only when the sweep itself cannot run (the arm
/// cannot reach a stripe); a failed fit is kept in [`Perceived::fit`] so the caller decides
/// what a failed percept means.
pub fn perceive(scene: &Scene, spec: &SceneSpec, rng: &mut ExpRng) -> Result<Perceived> {
    let started = Instant::now();
    let sc = &spec.scanner;
    let scan = scan(&scene.world, &spec.scan_arm, sc, &[], rng)?;
    let points = process(&scan.image, scene.foam_top_z, sc.background_tolerance_m, sc.erosion_radius, sc.target_points);
    let sweep_s = started.elapsed().as_secs_f64();
    let fit = fit_superquadric(&points.subsampled, &FitOptions::on_table(scene.foam_top_z));
    let enclosure = fit.as_ref().ok().and_then(|f| {
        let beyond = beyond_outline(&scan.image, &points, sc.height_m);
        let grid = SweepGrid { resolution_m: sc.resolution_m, height_m: sc.height_m };
        enclose(&points.eroded, &beyond, scene.foam_top_z, f.canonical().w_yaw, &grid)
    });
    let fallback = if fit.is_ok() && enclosure.is_some() { None } else { principal_enclosure(&scan, &points, scene.foam_top_z, spec) };
    let fit_s = started.elapsed().as_secs_f64() - sweep_s;
    Ok(Perceived { scan, points, fit, enclosure, fallback, sweep_s, fit_s })
}

/// The box enclosing the cleaned points in their principal frame (the widest horizontal
/// principal axis as w), when there are enough of them.
fn principal_enclosure(scan: &ScanResult, points: &ProcessedScan, foam_top_z: f64, spec: &SceneSpec) -> Option<Enclosure> {
    if points.eroded.len() < MIN_POINTS {
        return None;
    }
    let sc = &spec.scanner;
    let grid = SweepGrid { resolution_m: sc.resolution_m, height_m: sc.height_m };
    let beyond = beyond_outline(&scan.image, points, sc.height_m);
    enclose(&points.eroded, &beyond, foam_top_z, principal_yaw(&points.eroded), &grid)
}

/// The yaw (rad) of the widest horizontal principal axis of `points`.
fn principal_yaw(points: &[Point3<f64>]) -> f64 {
    let m = moments(points);
    let axis = m.axes.column(0);
    axis.y.atan2(axis.x)
}

/// Why a scan of `name` (true extents `extents_m`, (h, w, l) in m) gave no percept when the
/// scanner saw `points` object points at `resolution_m`: an object too small for the
/// scanner's resolution is named with its size, anything else with the fit's own `error`.
pub fn no_percept_reason(name: &str, extents_m: [f64; 3], resolution_m: f64, points: usize, error: &Error) -> String {
    let [h, w, l] = extents_m.map(|v| v * 1e3);
    if points < MIN_POINTS {
        format!(
            "{name} ({h:.1} × {w:.1} × {l:.1} mm) is too small for the scanner: {points} object points at {:.1} mm resolution, a fit needs at least {MIN_POINTS} (scan it finer: [scanner] resolution_m)",
            resolution_m * 1e3
        )
    } else {
        format!("{name} ({h:.1} × {w:.1} × {l:.1} mm): {error}")
    }
}
