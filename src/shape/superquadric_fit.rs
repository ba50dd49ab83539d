//! Recovering a superquadric from a point cloud (Solina and Bajcsy 1990): minimise
//! `Σ (w_i sqrt(a1 a2 a3) (F(x_i)^ε1 − 1))²` by Levenberg–Marquardt with parameter bounds
//! (MPFIT; bounds in [`A_BOUNDS`] and [`EPS_BOUNDS`]), where the volume factor makes the
//! smallest superquadric through the points win and `w_i` are per-point weights.
//!
//! The steps, all deterministic:
//!
//! 1. **Checks** ([`check_cloud`]): enough points, finite, not on a line or plane.
//! 2. **Isolated points** ([`non_isolated`], like the paper's erosion of the range image) are
//!    set aside for steps 3–4; the refinement sees them again.
//! 3. **Moment starts.** The centroid and principal axes give the centre and orientation, the
//!    2–98% quantile spread the semi-axes, ε1 = ε2 = 1 (an ellipsoid) the shape. Which principal
//!    axis is the local z (the ε1 axis) is ambiguous (a cylinder standing or lying), so three
//!    starts try each. With a table plane z = Z the object rests on it under gravity: a local
//!    axis k is vertical, the tilts are held at zero and the centre height is `Z + a_k`, so a
//!    top view, which sees only the top, still has its height (from the top of the points
//!    down to the table). The starts are then: local z vertical (standing), or local x
//!    vertical with local z along either horizontal principal axis (lying).
//! 4. **Start selection** on a regular subsample: each start is fitted; the lowest Cauchy loss
//!    of the Euclidean distances (one common scale) wins. With a table, a top view also shows
//!    where the object is *not* (the table shows through around it): the start runs carry
//!    free-space residuals that keep the solid off the cells just outside the cloud's outline
//!    (see the `outline` module), and a fit whose outline still reaches past the cloud's is
//!    ruled out (a box and a standing cylinder fit the flat top of a disk about equally well,
//!    the rim being a cell wide). Losses within [`START_TIE`] (2%) of the lowest are a tie,
//!    which goes to the earlier start in their fixed order (standing, then lying along the
//!    footprint's long and its short principal axis): the order follows the cloud's own axes,
//!    so the choice does not depend on where the object points, and a noise draw cannot flip
//!    it between near-equal minima. Resting on a table, ε is bounded by
//!    [`RESTING_EPS_BOUNDS`] (0.1 to 1) here and in step 5, so the solid cannot pinch and trade
//!    extent for it; step 6 opens the rest of the family.
//! 5. **Refinement** (`refine.rs`): iteratively reweighted runs, the last on every point. The weights are
//!    renewed before each run from the current fit: a Cauchy weight `1/(1 + (d/c)²)` of each
//!    point's distance d to the surface, scale `c = 2.5 · 1.4826 · median |d|`, so that spurious
//!    returns stop pulling the fit; and (with [`FitOptions::geometric`]) the factor that turns
//!    the algebraic residual `F^ε1 − 1` into the first-order Euclidean distance
//!    `(g − 1)/|∇g|` (g the gauge), because the algebraic residual magnifies the range noise
//!    on a face by 2/a across it. If the result overshoots the outline on all four sides by
//!    more than ¾ of a point spacing (the flat top of a real, sharp-edged box, which an
//!    ε ≥ 0.1 superquadric covers only by growing: about 5% noise-free, more with noise, and
//!    without bound on an exact plane), the refinement is redone from the chosen start with
//!    stiff free-space residuals.
//! 6. **The whole family** (`refine.rs`): a resting fit that ends at ε = 1 is refined again
//!    with ε up to 1.9 and that fit kept if it stays inside the outline and lowers the robust
//!    loss by more than [`FAMILY_PENALTY`] (10%): pinched and generic superquadrics get their
//!    own shape, boxes, cylinders and ellipsoids keep theirs.
//!
//! **The volume factor's bias.** With noisy points the factor also pulls every fit inwards:
//! the cost is the factor times the residual sum of squares, so shrinking by δa saves
//! `(δa/2a) Σ r²` against a misfit that only the few rim points feel. On top views with
//! σ = 0.5 mm range noise this costs about 0.2–0.3 mm (median) of w and l, up to 1.1 mm on
//! wide, flat objects (the `shape` integration test prints the study).
//! [`FitOptions::refine_volume_factor`] = false drops the factor after the start: errors then
//! about 0.04 mm, but nothing holds in a side the scanner did not see (up to 14 mm off with
//! camera shadows, against 3 mm with the factor).

use super::cloud::{check_cloud, non_isolated, MIN_POINTS};
use super::outline::Outline;
use super::percept::CanonicalForm;
use super::superquadric::Superquadric;
use super::superquadric_cost::{distances, SolinaCost, A_BOUNDS, EPS_BOUNDS, N_PARAMS, P_E1};
use super::superquadric_start::{quantile, starts, superquadric_of, Start};
use crate::error::{Error, Result};
use crate::math::Iso;
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use rmpfit::MPFitter;

mod refine;
pub use refine::{AT_BOUND, FAMILY_PENALTY};

/// How to fit. A plain settings struct; [`FitOptions::default`] lists the defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// The table plane z = `table_z` (m) the object rests on, gravity along −z; `None` fits a
    /// superquadric in free position (then a top view alone leaves the height to the volume
    /// factor). The cloud should hold the object's points only. Default `None`.
    pub table_z: Option<f64>,
    /// Weight each residual so that it approximates the point's Euclidean distance to the
    /// surface (module docs, step 5). Default `true`.
    pub geometric: bool,
    /// Set isolated points aside for the moments, starts and start selection (module docs,
    /// step 2). Default `true`.
    pub isolate_outliers: bool,
    /// Keep the volume factor sqrt(a1 a2 a3) in the refinement runs (the starts always use
    /// it). Default `true`: the Solina–Bajcsy cost; see the module docs for its bias.
    pub refine_volume_factor: bool,
    /// Points in the regular subsample on which the starts compete. Default 100.
    pub start_points: usize,
    /// Levenberg–Marquardt iterations per start. Default 15.
    pub start_iterations: usize,
    /// Reweighted refinement runs: all but the last on a regular subsample of
    /// `refine_points`, the last on the whole cloud (or `max_points` of it). Default 3.
    pub refine_rounds: usize,
    /// Points in the subsample of the early refinement runs. Default 400.
    pub refine_points: usize,
    /// At most this many points (a regular subsample) in the last run; `None`: all. Default
    /// 1,000: on the scanner's 2,000-point clouds the extents move by under 0.3 mm (the
    /// stapler's l, poorly fitted by any superquadric, by 2.4 mm) and the fit takes half the time.
    pub max_points: Option<usize>,
    /// Levenberg–Marquardt iterations per refinement run. Default 50.
    pub max_iterations: usize,
    /// Bounds on ε1 and ε2. Default [`EPS_BOUNDS`]; resting on a table ([`FitOptions::on_table`])
    /// [`RESTING_EPS_BOUNDS`].
    pub eps_bounds: [f64; 2],
    /// Resting on a table with `eps_bounds` = [`RESTING_EPS_BOUNDS`]: the bounds of the whole
    /// family, tried when the resting fit ends at ε = 1 (module docs, step 6). Default `None`;
    /// [`FitOptions::on_table`]: [`EPS_BOUNDS`].
    pub family_eps_bounds: Option<[f64; 2]>,
}

/// The bounds on ε of an object resting on a table: 0.1 to 1. Above 1 the superquadric
/// pinches towards a diamond whose tips reach far beyond its body, so a fit to a box-like
/// top view could trade extent for pinching (the stapler's l grew from 152 to 260 mm with its
/// yaw); the section 3.1 objects (blocks, cylinders, their composites) need no ε above 1.
pub const RESTING_EPS_BOUNDS: [f64; 2] = [0.1, 1.0];

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            table_z: None,
            geometric: true,
            isolate_outliers: true,
            refine_volume_factor: true,
            start_points: 100,
            start_iterations: 15,
            refine_rounds: 3,
            refine_points: 400,
            max_points: Some(1000),
            max_iterations: 50,
            eps_bounds: EPS_BOUNDS,
            family_eps_bounds: None,
        }
    }
}

impl FitOptions {
    /// The defaults, resting on the table z = `table_z` (m).
    pub fn on_table(table_z: f64) -> Self {
        FitOptions { table_z: Some(table_z), eps_bounds: RESTING_EPS_BOUNDS, family_eps_bounds: Some(EPS_BOUNDS), ..FitOptions::default() }
    }
}

/// A fitted superquadric and its canonical extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuperquadricFit {
    /// Semi-axes a1, a2, a3 along the local x, y, z axes, m.
    pub a: [f64; 3],
    /// Shape exponents ε1, ε2.
    pub eps: [f64; 2],
    /// The centre, world frame, m.
    pub translation: [f64; 3],
    /// The rotation local → world as a unit quaternion (w, x, y, z), w ≥ 0.
    pub rotation_wxyz: [f64; 4],
    /// The canonical full extents (h, w, l), m: h along gravity, w ≤ l horizontal (see
    /// [`CanonicalForm`]).
    pub hwl: [f64; 3],
    /// The last run's cost: the sum of squares of the weighted Solina–Bajcsy residuals.
    pub cost: f64,
    /// Levenberg–Marquardt iterations over all runs (starts and refinement).
    pub iterations: usize,
    /// Points in the cloud.
    pub n_points: usize,
    /// Isolated points (likely spurious returns) kept out of the starts; see
    /// [`FitOptions::isolate_outliers`].
    pub n_isolated: usize,
}

impl SuperquadricFit {
    /// The fitted superquadric.
    pub fn superquadric(&self) -> Superquadric {
        let [w, x, y, z] = self.rotation_wxyz;
        let rotation = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        Superquadric { a: self.a, eps: self.eps, pose: Iso::from_parts(Translation3::from(Vector3::from(self.translation)), rotation) }
    }

    /// The canonical form of section 3.1: (h, w, l) and the object-centred action frame.
    pub fn canonical(&self) -> CanonicalForm {
        CanonicalForm::of(&self.superquadric())
    }
}

/// The floor of the robust scale, m: a tenth of a millimetre, below a laser scanner's range
/// noise. On noise-free points the median distance collapses towards zero, and with it the
/// Cauchy scale: every point the current fit misses by more than a few micrometres would be
/// weighted out, and the refinement could never correct the start it began from (an exactly
/// flat box top then kept a start 5 mm too narrow).
const SIGMA_FLOOR_M: f64 = 1e-4;

/// The robust scale of residuals `d`: 1.4826 · median |d| (the standard deviation for
/// Gaussian residuals), at least [`SIGMA_FLOOR_M`].
fn robust_sigma(d: &[(f64, f64)]) -> f64 {
    let mut abs: Vec<f64> = d.iter().map(|x| x.0.abs()).collect();
    (1.4826 * quantile(&mut abs, 0.5)).max(SIGMA_FLOOR_M)
}

/// Residual multipliers for the next run: the square root of the Cauchy weight
/// `1/(1 + (d/c)²)`, `c = 2.5 σ`, times (with `geometric`) the factor that turns the algebraic
/// residual into the Euclidean distance.
fn weights(d: &[(f64, f64)], geometric: bool) -> Vec<f64> {
    let c = 2.5 * robust_sigma(d);
    let mean_k = d.iter().map(|x| x.1).sum::<f64>() / d.len() as f64;
    d.iter()
        .map(|&(dist, k)| {
            let robust = (1.0 / (1.0 + (dist / c).powi(2))).sqrt();
            // Normalised by the mean factor so the weights stay near 1 (MPFIT's tolerances are relative).
            if geometric && mean_k > 0.0 {
                robust * k / mean_k
            } else {
                robust
            }
        })
        .collect()
}

/// The margin of the semi-axis bound of a resting fit over half the footprint's diameter
/// (range noise and the grid's quantisation of the outline).
const A_MARGIN: f64 = 0.03;

/// Start losses within this fraction of the best are a tie (module docs, step 4).
pub const START_TIE: f64 = 0.02;

/// The tie rule of start selection: the lowest loss among the starts consistent with the
/// outline (all of them if none is), except that a start whose loss is within [`START_TIE`]
/// of it and that comes earlier in the fixed order of the starts (standing, lying along the
/// footprint's long axis, lying along its short axis: an order of the cloud's own principal
/// axes, never of the world's) wins. Noise can reorder near-equal minima from one scan to the
/// next; the order cannot.
fn pick_start(scores: &[(bool, f64)]) -> Option<usize> {
    let consistent = scores.iter().any(|s| !s.0);
    let eligible = |s: &(bool, f64)| !consistent || !s.0;
    let lowest = scores.iter().filter(|s| eligible(s)).map(|s| s.1).fold(f64::INFINITY, f64::min);
    if !lowest.is_finite() {
        return scores.iter().position(eligible);
    }
    scores.iter().position(|s| eligible(s) && s.1 <= lowest + START_TIE * lowest.abs())
}

/// Free-space samples with the stiffness that makes them weigh like `factor` times a cloud
/// of `n` points (none if there are no samples).
fn held(free: &[Point3<f64>], n: usize, factor: f64) -> Option<(&[Point3<f64>], f64)> {
    (!free.is_empty()).then(|| (free, (factor * n as f64 / free.len() as f64).sqrt()))
}

/// About `n` points of `points` (at least [`MIN_POINTS`]), every k-th: for a range image in
/// raster order a regular subsampling, as the paper's.
fn subsample(points: &[Point3<f64>], n: usize) -> Vec<Point3<f64>> {
    points.iter().step_by(points.len().div_ceil(n.max(MIN_POINTS)).max(1)).copied().collect()
}

/// One reweighted Levenberg–Marquardt run from `p` (updated in place): the weights come from
/// the distances at `p`. Returns (cost, iterations); a run that fails (non-finite residuals)
/// leaves `p` unchanged and reports an infinite cost.
fn run(
    points: &[Point3<f64>],
    start: &Start,
    p: &mut [f64; N_PARAMS],
    max_iter: usize,
    options: &FitOptions,
    volume: bool,
    free: Option<(&[Point3<f64>], f64)>,
) -> (f64, usize) {
    let w = weights(&distances(points, p, &start.base, start.table), options.geometric);
    let mut problem = SolinaCost::new(points, &w, start.base, start.table, max_iter);
    problem.volume = volume;
    problem.free = free;
    let [lo, hi] = options.eps_bounds;
    for par in &mut problem.pars[P_E1..P_E1 + 2] {
        (par.limit_low, par.limit_up) = (lo, hi);
    }
    for par in &mut problem.pars[..3] {
        par.limit_up = start.a_max;
    }
    let mut x = *p;
    for a in &mut x[..3] {
        *a = a.min(start.a_max);
    }
    for e in &mut x[P_E1..P_E1 + 2] {
        *e = e.clamp(lo, hi);
    }
    match problem.mpfit(&mut x) {
        Ok(status) if x.iter().all(|v| v.is_finite()) => {
            *p = x;
            (status.best_norm, status.n_iter)
        }
        _ => (f64::INFINITY, 0),
    }
}

/// Fits a superquadric to `points` (world frame, m); see the module docs for the method.
///
/// ```
/// use graspbench::shape::{fit_superquadric, Axis, FitOptions, Superquadric, TopViewGrid};
/// // The top view (1 mm grid) of a 40 × 60 × 30 mm box resting on the table z = 0.
/// let b = Superquadric::resting([0.02, 0.03, 0.015], [0.1, 0.1], Axis::Z, 0.3, 0.0, 0.1, 0.0).unwrap();
/// let cloud = b.top_view(&TopViewGrid::covering(&b, 0.001)).points();
/// let fit = fit_superquadric(&cloud, &FitOptions::on_table(0.0)).unwrap();
/// let [h, w, l] = fit.hwl;
/// assert!((h - 0.03).abs() < 2e-4 && (w - 0.04).abs() < 5e-4 && (l - 0.06).abs() < 5e-4, "{:?}", fit.hwl);
/// ```
pub fn fit_superquadric(points: &[Point3<f64>], options: &FitOptions) -> Result<SuperquadricFit> {
    let scene = Scene::new(points, options)?;
    let (start, p0, start_iterations) = scene.select_start()?;
    let (p, cost, refine_iterations) = scene.widen(start, scene.refine(start, p0, options));
    let sq = superquadric_of(&p, start);
    let q = sq.pose.rotation.into_inner();
    let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
    let t = sq.pose.translation.vector;
    Ok(SuperquadricFit {
        a: sq.a,
        eps: sq.eps,
        translation: [t.x, t.y, t.z],
        rotation_wxyz: [sign * q.w, sign * q.i, sign * q.j, sign * q.k],
        hwl: CanonicalForm::of(&sq).hwl_m,
        cost,
        iterations: start_iterations + refine_iterations,
        n_points: points.len(),
        n_isolated: points.len() - scene.core.len(),
    })
}

/// Everything a fit works from: the cloud, its non-isolated core, the starts and, resting on
/// a table, the outline and its free-space samples.
struct Scene<'a> {
    points: &'a [Point3<f64>],
    options: &'a FitOptions,
    core: Vec<Point3<f64>>,
    starts: Vec<Start>,
    outline: Option<Outline>,
    /// About 32 free-space samples for the starts, and one a spacing for the refinement.
    coarse: Vec<Point3<f64>>,
    fine: Vec<Point3<f64>>,
}

impl<'a> Scene<'a> {
    fn new(points: &'a [Point3<f64>], options: &'a FitOptions) -> Result<Self> {
        let mut moments = check_cloud(points, options.table_z)?;
        let core: Vec<Point3<f64>> = if options.isolate_outliers {
            non_isolated(points, &moments).into_iter().map(|i| points[i]).collect()
        } else {
            points.to_vec()
        };
        if core.len() < points.len() {
            moments = super::cloud::moments(&core);
        }
        let mut starts = starts(&core, &moments, options.table_z);
        let outline = options.table_z.map(|_| Outline::of(&core));
        // Resting on a table, a top view sees the whole footprint: no semi-axis of a fit can
        // be longer than half the footprint's diameter (or the object taller than that) and
        // still stay inside the outline. Bounded so, a composite object (the screwdriver's
        // handle and thin shaft) cannot drive the fit to an ellipsoid far longer than itself.
        if let Some(o) = &outline {
            let top = core.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max) - options.table_z.unwrap_or(0.0);
            let a_max = (0.5 * o.diameter().max(top) * (1.0 + A_MARGIN)).clamp(A_BOUNDS[0], A_BOUNDS[1]);
            for s in &mut starts {
                s.a_max = a_max;
            }
        }
        // Where the table showed through: a quarter spacing outside the outline. The true edge
        // lies between the last cell on the object and the first on the table: half a cell out
        // on average for an edge along the grid, less for a slanted one, whose outermost cells
        // come close to it.
        let free = |coarse: bool| {
            outline.as_ref().map_or_else(Vec::new, |o| o.free_space(0.25 * o.spacing, if coarse { o.perimeter / 32.0 } else { o.spacing }))
        };
        let (coarse, fine) = (free(true), free(false));
        Ok(Scene { points, options, core, starts, outline, coarse, fine })
    }

    /// Module docs, step 4: the chosen start, its parameters after the start run and the
    /// iterations spent.
    fn select_start(&self) -> Result<(&Start, [f64; N_PARAMS], usize)> {
        let o = self.options;
        let sub = subsample(&self.core, o.start_points);
        let mut iterations = 0;
        let mut fitted = Vec::with_capacity(self.starts.len());
        for start in &self.starts {
            let mut p = start.params;
            let (cost, it) = run(&sub, start, &mut p, o.start_iterations, o, true, held(&self.coarse, sub.len(), 1.0));
            iterations += it;
            if cost.is_finite() {
                fitted.push((start, p, distances(&sub, &p, &start.base, start.table)));
            }
        }
        let c = 2.5 * fitted.iter().map(|(_, _, d)| robust_sigma(d)).fold(f64::INFINITY, f64::min);
        let loss = |d: &[(f64, f64)]| d.iter().map(|x| (1.0 + (x.0 / c).powi(2)).ln()).sum::<f64>();
        // A fit reaching past the outline by more than 3 Cauchy scales and a point spacing is
        // inconsistent with the top view (the free-space residuals only hold it in softly).
        let score = |(start, p, d): &(&Start, [f64; N_PARAMS], Vec<(f64, f64)>)| {
            let excess = self.outline.as_ref().map_or(0.0, |ol| ol.excess(&superquadric_of(p, start), 3.0 * c + ol.spacing));
            (excess > 0.0, loss(d))
        };
        let scores: Vec<(bool, f64)> = fitted.iter().map(score).collect();
        let best = pick_start(&scores);
        let (start, p, _) = best.map(|i| fitted.swap_remove(i)).ok_or_else(|| Error::InvalidParam {
            name: "point cloud".into(),
            value: format!("{} points", self.points.len()),
            expected: "points a superquadric can be fitted to (every start gave non-finite residuals)".into(),
        })?;
        Ok((start, p, iterations))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::{Axis, TopViewGrid};

    /// The faces of a true box (full extents `e`, centre `c`, yaw) sampled on a `step` grid.
    fn box_faces(e: [f64; 3], c: Vector3<f64>, yaw: f64, step: f64, faces: &[usize]) -> Vec<Point3<f64>> {
        let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        let mut out = Vec::new();
        for &face in faces {
            let (axis, sign) = (face / 2, if face % 2 == 0 { 1.0 } else { -1.0 });
            let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
            let (ni, nj) = ((e[i] / step).round() as usize, (e[j] / step).round() as usize);
            for s in 0..=ni {
                for t in 0..=nj {
                    let mut p = Vector3::zeros();
                    p[axis] = sign * e[axis] / 2.0;
                    p[i] = -e[i] / 2.0 + s as f64 * e[i] / ni as f64;
                    p[j] = -e[j] / 2.0 + t as f64 * e[j] / nj as f64;
                    out.push(Point3::from(c + rot * p));
                }
            }
        }
        out
    }

    #[test]
    fn recovers_tilted_superquadrics_from_their_whole_surface() {
        // No table: the full parametric surface pins every parameter.
        for (k, eps) in [[0.3, 0.6], [1.0, 1.0], [0.6, 1.4]].iter().enumerate() {
            let pose = Iso::new(Vector3::new(0.1, -0.05, 0.2), Vector3::new(0.3 * k as f64 + 0.2, -0.4, 0.9));
            let truth = Superquadric::new([0.035, 0.02, 0.05], *eps, pose).unwrap();
            let fit = fit_superquadric(&truth.sample_surface(25, 40), &FitOptions::default()).unwrap();
            let want = CanonicalForm::of(&truth).hwl_m;
            for (g, w) in fit.hwl.iter().zip(want) {
                assert!((g - w).abs() < 2e-4, "{eps:?}: {:?} vs {want:?}", fit.hwl);
            }
            assert!((fit.eps[0] - eps[0]).abs() < 0.02 && (fit.eps[1] - eps[1]).abs() < 0.02, "{eps:?}: {:?}", fit.eps);
        }
    }

    #[test]
    fn a_true_box_from_all_six_faces_or_its_top_on_a_table() {
        // 30 × 40 × 60 mm, faces sampled every 2 mm: the ε = 0.1 superquadric rounds the box's
        // edges and corners a little, so the extents come out within 1 mm.
        let e = [0.04, 0.06, 0.03];
        let c = Vector3::new(0.2, 0.1, 0.015);
        let all = box_faces(e, c, 0.5, 0.002, &[0, 1, 2, 3, 4, 5]);
        let fit = fit_superquadric(&all, &FitOptions::default()).unwrap();
        let want = [0.03, 0.04, 0.06];
        for (g, w) in fit.hwl.iter().zip(want) {
            assert!((g - w).abs() < 1e-3, "all faces: {:?}", fit.hwl);
        }
        // Only the top face, as a top view on a 1 mm grid sees it: the cells whose centres
        // fall on the box (an exactly flat patch), the box resting on z = 0. Its outline is half
        // a cell inside the edges, where the fit's free-space samples put them back.
        let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5);
        let top: Vec<Point3<f64>> = (0..40 * 60)
            .map(|k| Vector3::new(-0.0195 + f64::from(k % 40) * 1e-3, -0.0295 + f64::from(k / 40) * 1e-3, 0.015))
            .map(|v| Point3::from(c + rot * v))
            .collect();
        let fit = fit_superquadric(&top, &FitOptions::on_table(0.0)).unwrap();
        for (g, w) in fit.hwl.iter().zip(want) {
            assert!((g - w).abs() < 1e-3, "top face: {:?}", fit.hwl);
        }
    }

    #[test]
    fn the_fit_is_deterministic_and_reports_its_work() {
        let s = Superquadric::resting([0.03, 0.02, 0.02], [0.1, 1.0], Axis::X, 0.7, 0.0, 0.0, 0.0).unwrap();
        let cloud = s.top_view(&TopViewGrid::covering(&s, 0.001)).points();
        let a = fit_superquadric(&cloud, &FitOptions::on_table(0.0)).unwrap();
        let b = fit_superquadric(&cloud, &FitOptions::on_table(0.0)).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.n_points, cloud.len());
        assert!(a.iterations > 0 && a.cost.is_finite());
        let q: f64 = a.rotation_wxyz.iter().map(|x| x * x).sum();
        assert!((q - 1.0).abs() < 1e-12 && a.rotation_wxyz[0] >= 0.0);
        // The lowest point touches the table.
        assert!((a.superquadric().support(&-Vector3::z())).abs() < 1e-12);
    }
}
