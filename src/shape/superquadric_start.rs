//! The moment-based starts of a superquadric fit: centre, orientation and semi-axes from the
//! cloud's centroid, principal axes and quantile spreads, one start per choice of the local z
//! (the ε1 axis), and, resting on a table, the upright parametrisation.

use super::cloud::{horizontal_axes, CloudMoments};
use super::superquadric::Superquadric;
use super::superquadric_cost::{Frame, A_BOUNDS, N_PARAMS, P_E1, P_TX};
use crate::math::Iso;
use nalgebra::{Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A start: the base rotation the Euler corrections apply to, the initial parameters and,
/// resting on a table, `(Z, index of the vertical local axis)`.
pub(crate) struct Start {
    pub base: Matrix3<f64>,
    pub params: [f64; N_PARAMS],
    pub table: Option<(f64, usize)>,
    /// The upper bound of every semi-axis, m: [`A_BOUNDS`]' unless the fit narrows it.
    pub a_max: f64,
}

/// The `q`-quantile (0..1) of `v` (reordered in place), by linear interpolation between order
/// statistics.
pub(crate) fn quantile(v: &mut [f64], q: f64) -> f64 {
    let x = q * (v.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x.fract());
    let (_, lo, rest) = v.select_nth_unstable_by(i, f64::total_cmp);
    let lo = *lo;
    match rest.iter().copied().min_by(f64::total_cmp) {
        Some(hi) if f > 0.0 => lo + f * (hi - lo),
        _ => lo,
    }
}

/// Along unit `axis` through `origin`: the middle and half-width of the 2–98% quantile range,
/// the half-width scaled to a uniform spread's full half-width (÷ 0.96).
fn robust_range(points: &[Point3<f64>], origin: &Point3<f64>, axis: &Vector3<f64>) -> (f64, f64) {
    let mut s: Vec<f64> = points.iter().map(|p| (p - origin).dot(axis)).collect();
    let lo = quantile(&mut s, 0.02);
    let hi = quantile(&mut s, 0.98);
    (0.5 * (lo + hi), (0.5 * (hi - lo) / 0.96).clamp(A_BOUNDS[0], A_BOUNDS[1]))
}

fn initial(a: [f64; 3], t: Vector3<f64>) -> [f64; N_PARAMS] {
    let mut p = [0.0; N_PARAMS];
    p[..3].copy_from_slice(&a);
    // Solina and Bajcsy start from an ellipsoid, halfway between the bounds' extremes.
    p[P_E1] = 1.0;
    p[P_E1 + 1] = 1.0;
    p[P_TX..P_TX + 3].copy_from_slice(t.as_slice());
    p
}

/// The moment starts (see [`super::superquadric_fit`], step 3).
pub(crate) fn starts(points: &[Point3<f64>], m: &CloudMoments, table_z: Option<f64>) -> Vec<Start> {
    let c = m.centroid;
    match table_z {
        None => {
            let axes: [Vector3<f64>; 3] = std::array::from_fn(|k| m.axes.column(k).into_owned());
            let ranges: Vec<(f64, f64)> = axes.iter().map(|ax| robust_range(points, &c, ax)).collect();
            let centre = c.coords + axes.iter().zip(&ranges).map(|(ax, r)| ax * r.0).sum::<Vector3<f64>>();
            (0..3)
                .map(|k| {
                    // Local z along principal axis k; x, y the next ones cyclically (right-handed).
                    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                    let base = Matrix3::from_columns(&[axes[i], axes[j], axes[k]]);
                    Start { base, params: initial([ranges[i].1, ranges[j].1, ranges[k].1], centre), table: None, a_max: A_BOUNDS[1] }
                })
                .collect()
        }
        Some(z) => {
            let ([h0, h1], _) = horizontal_axes(points, &c);
            let (m0, s0) = robust_range(points, &c, &h0);
            let (m1, s1) = robust_range(points, &c, &h1);
            let mut zs: Vec<f64> = points.iter().map(|p| p.z).collect();
            let top = quantile(&mut zs, 0.98);
            let av = (0.5 * (top - z)).clamp(A_BOUNDS[0], A_BOUNDS[1]);
            let centre = Vector3::new(c.x, c.y, z + av) + h0 * m0 + h1 * m1;
            let up = Vector3::z();
            vec![
                Start {
                    base: Matrix3::from_columns(&[h0, up.cross(&h0), up]),
                    params: initial([s0, s1, av], centre),
                    table: Some((z, 2)),
                    a_max: A_BOUNDS[1],
                },
                Start {
                    base: Matrix3::from_columns(&[up, h0.cross(&up), h0]),
                    params: initial([av, s1, s0], centre),
                    table: Some((z, 0)),
                    a_max: A_BOUNDS[1],
                },
                Start {
                    base: Matrix3::from_columns(&[up, h1.cross(&up), h1]),
                    params: initial([av, s0, s1], centre),
                    table: Some((z, 0)),
                    a_max: A_BOUNDS[1],
                },
            ]
        }
    }
}

/// The superquadric of parameters `p` on `start`'s base rotation.
pub(crate) fn superquadric_of(p: &[f64; N_PARAMS], start: &Start) -> Superquadric {
    let frame = Frame::new(p, &start.base, start.table);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(frame.rotation()));
    Superquadric { a: [p[0], p[1], p[2]], eps: [p[P_E1], p[P_E1 + 1]], pose: Iso::from_parts(Translation3::from(frame.t), rotation) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let mut v = vec![4.0, 1.0, 3.0, 2.0, 5.0];
        assert_eq!(quantile(&mut v, 0.5), 3.0);
        assert_eq!(quantile(&mut v, 0.0), 1.0);
        assert_eq!(quantile(&mut v, 1.0), 5.0);
        // 0.3 · 4 = 1.2: 2 + 0.2 · (3 − 2).
        assert!((quantile(&mut v, 0.3) - 2.2).abs() < 1e-12);
    }

    #[test]
    fn table_starts_put_each_candidate_axis_upright_on_the_table() {
        // A 20 × 60 mm footprint along x at height 0.03 above the table z = 0: the standing
        // start has local z up; the lying ones local x up and local z along x or y.
        let pts: Vec<Point3<f64>> =
            (0..21 * 61).map(|k| Point3::new(f64::from(k / 21) * 1e-3 - 0.03, f64::from(k % 21) * 1e-3 - 0.01, 0.03)).collect();
        let m = super::super::cloud::moments(&pts);
        let s = starts(&pts, &m, Some(0.0));
        assert_eq!(s.iter().map(|s| s.table.unwrap().1).collect::<Vec<_>>(), vec![2, 0, 0]);
        for st in &s {
            let sq = superquadric_of(&st.params, st);
            assert!((sq.support(&-Vector3::z())).abs() < 1e-12, "rests on the table");
            assert!((sq.extent_along(&Vector3::z()) - 0.03).abs() < 1e-9, "{}", sq.extent_along(&Vector3::z()));
        }
        // The 2–98% quantile range of a uniform spread, ÷ 0.96, is its full width: 60 and 20 mm.
        let standing = superquadric_of(&s[0].params, &s[0]);
        assert!((standing.extent_along(&Vector3::x()) - 0.06).abs() < 1e-3, "{}", standing.extent_along(&Vector3::x()));
        assert!((standing.extent_along(&Vector3::y()) - 0.02).abs() < 1e-3, "{}", standing.extent_along(&Vector3::y()));
    }
}
