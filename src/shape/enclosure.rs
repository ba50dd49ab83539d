//! The overall extents a scan percept reports: the box that encloses the cleaned points of a
//! top view, in the fitted frame, and the section 4.1 concavity measure.
//!
//! **Why not the superquadric's semi-axes.** A superquadric is convex and symmetric: on a
//! composite or concave object it follows whichever part holds most points (the spool's core,
//! not its end caps; the stapler's base, not its arm), and on a long object it can trade
//! extent for rounding. What decides whether the fingers fit is the object's *overall*
//! extent, which the points themselves show. So the percept's (h, w, l) are the enclosing
//! extents of the points in the fitted frame; the superquadric gives the frame's starting
//! yaw, its shape exponents and its own extents, which are reported beside them.
//!
//! The steps, each deterministic and independent of where the object points:
//!
//! 1. **Frame.** The footprint's convex hull; among the directions of its edges within
//!    [`YAW_SEARCH_DEG`] of the fitted w axis (modulo a quarter turn), and the fitted axis
//!    itself, the one whose enclosing rectangle has the least area (ties: the one nearest the
//!    fitted axis). For a box, a cylinder or the paper's composite objects this is the
//!    footprint's own axis, whatever the yaw; the superquadric only keeps a near-square
//!    footprint from swapping its axes.
//! 2. **w and l.** Along each frame axis, the range of the points' projections, each end moved
//!    halfway to the nearest ray beyond it that saw the table (see
//!    [`crate::scan::beyond_outline`]): the edge lies between the two, and the midpoint has no
//!    bias whether the edge runs along the scan grid or across it. w is the shorter.
//! 3. **h.** The 99.5% quantile of the points' heights above the table: a spurious return
//!    that survived range processing cannot raise it, and range noise raises it by about
//!    2.6 σ on a flat top (1.3 mm at σ = 0.5 mm), less on a rounded one.
//! 4. **Centre**: the centroid of the volume under the scanned surface, the aim point of the
//!    action frame (a composite object's box centre can lie far from its mass).
//! 5. **Concavity** (section 4.1): the fraction of the enclosing box's volume that is not
//!    under the scanned surface, `1 − Σ A_i (z_i − z_table) / (h w l)` with `A_i` the area
//!    each point stands for on the sweep grid. 0 for a box seen from above, 1 − π/4 ≈ 0.21
//!    for a standing cylinder, 1 − (1 + π/4)/2 ≈ 0.11 for a lying one, more for the spool
//!    whose core sits between its caps.

use super::outline::convex_hull_2d;
use super::percept::axis_angle;
use super::superquadric_start::quantile;
use nalgebra::{Point3, Vector2};
use std::f64::consts::FRAC_PI_2;

/// How far (degrees) the enclosing frame may turn from the fitted w axis.
pub const YAW_SEARCH_DEG: f64 = 15.0;

/// Rectangle areas within this relative difference are a tie (then the nearest yaw wins).
const AREA_TIE: f64 = 1e-9;

/// The box enclosing a top view's points, in the frame it was measured in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Enclosure {
    /// Full extents (h, w, l), m: h above the table, w ≤ l across and along the footprint.
    pub hwl_m: [f64; 3],
    /// Yaw of the w axis about world z, rad, in (−π/2, π/2].
    pub w_yaw: f64,
    /// The visual centroid: in x and y the centroid of the volume under the scanned surface
    /// (for a uniform object its centre of mass: the screwdriver's is in its handle, not
    /// halfway along its shaft), at the box's middle height; world frame, m.
    pub centre: Point3<f64>,
    /// The section 4.1 concavity measure: the box's volume fraction not under the scanned
    /// surface (module docs, step 5), in [0, 1].
    pub concavity: f64,
}

/// The sweep that made a top view: what [`enclose`] needs to know of the scanner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepGrid {
    /// Sample spacing on the table, along a stripe and between stripes, m.
    pub resolution_m: f64,
    /// Height of the laser above the table plane z = 0, m (the rays converge on it, so a
    /// point at height z stands for `resolution² (1 − z/H)` of the surface).
    pub height_m: f64,
}

/// The enclosure of `points` (a cleaned top view resting on the table z = `table_z`) near the
/// fitted w axis `fitted_w_yaw` (rad), with `beyond` the rays that passed just outside the
/// object (see the module docs). `None` for fewer than three points.
///
/// ```
/// use graspbench::shape::{enclose, SweepGrid};
/// use nalgebra::Point3;
/// // The top of a 20 × 40 × 10 mm box on a 1 mm grid, turned 30°, seen from very high up;
/// // no table rays given, so the ends are the outermost points (a cell short).
/// let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
/// let pts: Vec<Point3<f64>> = (0..21 * 41)
///     .map(|k| (f64::from(k % 21) * 1e-3 - 0.01, f64::from(k / 21) * 1e-3 - 0.02))
///     .map(|(x, y)| Point3::new(c * x - s * y, s * x + c * y, 0.01))
///     .collect();
/// let grid = SweepGrid { resolution_m: 1e-3, height_m: 1e9 };
/// let e = enclose(&pts, &[], 0.0, 0.5, &grid).unwrap();
/// let [h, w, l] = e.hwl_m;
/// assert!((h - 0.01).abs() < 1e-12 && (w - 0.02).abs() < 1e-9 && (l - 0.04).abs() < 1e-9, "{:?}", e.hwl_m);
/// assert!((e.w_yaw - 30f64.to_radians()).abs() < 1e-9);
/// ```
pub fn enclose(points: &[Point3<f64>], beyond: &[Point3<f64>], table_z: f64, fitted_w_yaw: f64, grid: &SweepGrid) -> Option<Enclosure> {
    if points.len() < 3 {
        return None;
    }
    let hull = convex_hull_2d(points.iter().map(|p| [p.x, p.y]).collect());
    let yaw = frame_yaw(&hull, fitted_w_yaw);
    let u = Vector2::new(yaw.cos(), yaw.sin());
    let v = Vector2::new(-u.y, u.x);
    let (u_lo, u_hi) = edges(points, beyond, &u, &v);
    let (v_lo, v_hi) = edges(points, beyond, &v, &u);
    let (eu, ev) = (u_hi - u_lo, v_hi - v_lo);
    let mut z: Vec<f64> = points.iter().map(|p| p.z - table_z).collect();
    let h = quantile(&mut z, 0.995).max(0.0);
    let (w, l, w_dir) = if eu <= ev { (eu, ev, u) } else { (ev, eu, v) };
    // Each point stands for a column of the volume under the scanned surface.
    let columns: Vec<f64> = points.iter().map(|p| (p.z - table_z).max(0.0) * (1.0 - p.z / grid.height_m).max(0.0)).collect();
    let weight: f64 = columns.iter().sum();
    let under = weight * grid.resolution_m * grid.resolution_m;
    let centroid = if weight > 0.0 {
        points.iter().zip(&columns).map(|(p, c)| Vector2::new(p.x, p.y) * *c).sum::<Vector2<f64>>() / weight
    } else {
        u * 0.5 * (u_lo + u_hi) + v * 0.5 * (v_lo + v_hi)
    };
    let volume = h * w * l;
    let concavity = if volume > 0.0 { (1.0 - under / volume).clamp(0.0, 1.0) } else { 0.0 };
    Some(Enclosure {
        hwl_m: [h, w, l],
        w_yaw: axis_angle(w_dir.y.atan2(w_dir.x)),
        centre: Point3::new(centroid.x, centroid.y, table_z + 0.5 * h),
        concavity,
    })
}

/// Module docs, step 1: the yaw (rad) of one side of the least-area enclosing rectangle among
/// the hull's edge directions near `fitted` (modulo a quarter turn), or `fitted` itself.
fn frame_yaw(hull: &[[f64; 2]], fitted: f64) -> f64 {
    let n = hull.len();
    let area = |yaw: f64| {
        let (u, v) = (Vector2::new(yaw.cos(), yaw.sin()), Vector2::new(-yaw.sin(), yaw.cos()));
        let span = |d: &Vector2<f64>| {
            let (lo, hi) =
                hull.iter().map(|h| d.x * h[0] + d.y * h[1]).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| (a.min(s), b.max(s)));
            hi - lo
        };
        span(&u) * span(&v)
    };
    // The offset of `yaw` from the fitted axis, modulo a quarter turn, in [−π/4, π/4).
    let offset = |yaw: f64| (yaw - fitted + FRAC_PI_2 / 2.0).rem_euclid(FRAC_PI_2) - FRAC_PI_2 / 2.0;
    let limit = YAW_SEARCH_DEG.to_radians();
    let mut best = (area(fitted), 0.0, fitted);
    for i in 0..n {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        let yaw = (b[1] - a[1]).atan2(b[0] - a[0]);
        let d = offset(yaw);
        if d.abs() > limit {
            continue;
        }
        let candidate = fitted + d;
        let s = area(candidate);
        let better = s < best.0 * (1.0 - AREA_TIE) || (s <= best.0 * (1.0 + AREA_TIE) && d.abs() < best.1);
        if better {
            best = (s, d.abs(), candidate);
        }
    }
    best.2
}

/// Module docs, step 2: the low and high edge of `points` along unit `d`, each moved halfway
/// to the nearest ray of `beyond` past it that lies across from the points (its projection on
/// `across` within the points' range).
fn edges(points: &[Point3<f64>], beyond: &[Point3<f64>], d: &Vector2<f64>, across: &Vector2<f64>) -> (f64, f64) {
    let proj = |p: &Point3<f64>, e: &Vector2<f64>| e.x * p.x + e.y * p.y;
    let range =
        |f: &dyn Fn(&Point3<f64>) -> f64| points.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| (a.min(s), b.max(s)));
    let (lo, hi) = range(&|p| proj(p, d));
    let (a_lo, a_hi) = range(&|p| proj(p, across));
    let facing = beyond.iter().filter(|b| (a_lo..=a_hi).contains(&proj(b, across))).map(|b| proj(b, d));
    let (mut out_lo, mut out_hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for s in facing {
        if s < lo {
            out_lo = out_lo.max(s);
        } else if s > hi {
            out_hi = out_hi.min(s);
        }
    }
    let lo = if out_lo.is_finite() { 0.5 * (lo + out_lo) } else { lo };
    let hi = if out_hi.is_finite() { 0.5 * (hi + out_hi) } else { hi };
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cell centres on a `step` grid (origin at a grid node) inside the rectangle of half
    /// extents (hw, hl) turned by `yaw` and shifted by `off`, at height `z`; and the cells
    /// 4-adjacent to them outside it, at the same height (a scanner seen from very high up).
    fn top_and_beyond(hw: f64, hl: f64, yaw: f64, off: [f64; 2], z: f64, step: f64) -> (Vec<Point3<f64>>, Vec<Point3<f64>>) {
        let inside = |x: f64, y: f64| {
            let (dx, dy) = (x - off[0], y - off[1]);
            let (u, v) = (dx * yaw.cos() + dy * yaw.sin(), -dx * yaw.sin() + dy * yaw.cos());
            u.abs() <= hw && v.abs() <= hl
        };
        let n = ((hw.max(hl) * 1.5 + 0.01) / step).ceil() as i64;
        let (mut pts, mut out) = (Vec::new(), Vec::new());
        for i in -n..=n {
            for j in -n..=n {
                let (x, y) = (i as f64 * step, j as f64 * step);
                if inside(x, y) {
                    pts.push(Point3::new(x, y, z));
                } else if [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(a, b)| inside((i + a) as f64 * step, (j + b) as f64 * step)) {
                    out.push(Point3::new(x, y, z));
                }
            }
        }
        (pts, out)
    }

    #[test]
    fn the_enclosure_of_a_box_top_is_yaw_invariant_to_a_fraction_of_a_cell() {
        // A 30 × 200 mm top on a 1.5 mm grid, at yaws 0–90° and sub-cell offsets: the midpoint
        // extents stay within ¾ of a cell (1.1 mm) of the truth (the outermost points alone
        // fall up to a whole cell short along the grid), the frame within 0.3° of the box's axis.
        // (An edge exactly through a row of cell centres, a case of measure zero, reads half
        // a cell long: those cells count as inside.)
        let grid = SweepGrid { resolution_m: 1.5e-3, height_m: 1e9 };
        for k in 0..13 {
            let yaw = (7.5 * f64::from(k)).to_radians();
            for off in [[0.2e-3, 0.5e-3], [0.4e-3, 0.9e-3], [1.1e-3, 0.2e-3]] {
                let (pts, out) = top_and_beyond(0.015, 0.1, yaw, off, 0.03, 1.5e-3);
                let e = enclose(&pts, &out, 0.0, yaw + 0.05, &grid).unwrap();
                let [h, w, l] = e.hwl_m;
                assert!((h - 0.03).abs() < 1e-12);
                assert!((w - 0.03).abs() < 1.1e-3 && (l - 0.2).abs() < 1.1e-3, "yaw {k}: {:?}", e.hwl_m);
                let turn = axis_angle(e.w_yaw - yaw).abs();
                assert!(turn < 0.3f64.to_radians(), "yaw {k}: w axis off by {:.3}°", turn.to_degrees());
                assert!(e.concavity < 0.05, "{}", e.concavity);
            }
        }
    }

    #[test]
    fn concavity_of_a_step_is_the_empty_fraction() {
        // Two heights over halves of a 20 × 20 cell footprint (1 mm cells), 10 and 20 mm: the
        // box is 20 mm tall and, with no table rays, as wide as the outermost points (19 mm);
        // under the surface are 200 cells of 10 mm and 200 of 20 mm.
        let pts: Vec<Point3<f64>> = (0..400)
            .map(|k| (f64::from(k % 20) * 1e-3, f64::from(k / 20) * 1e-3))
            .map(|(x, y)| Point3::new(x, y, if x < 0.01 { 0.01 } else { 0.02 }))
            .collect();
        let e = enclose(&pts, &[], 0.0, 0.0, &SweepGrid { resolution_m: 1e-3, height_m: 1e9 }).unwrap();
        let under = 200.0 * 1e-6 * (0.01 + 0.02);
        let want: f64 = 1.0 - under / (0.02 * 0.019 * 0.019);
        assert!((e.concavity - want.clamp(0.0, 1.0)).abs() < 1e-9, "{} vs {want}", e.concavity);
    }
}
