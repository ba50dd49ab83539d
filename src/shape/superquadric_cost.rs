//! The Solina–Bajcsy cost as an MPFIT problem: one residual per point,
//! `w_i · sqrt(a1 a2 a3) · (F(x_i)^ε1 − 1)`, with its analytic Jacobian.
//!
//! The parameter vector has 11 entries ([`P_A1`] … [`P_GAMMA`]): semi-axes, shape exponents,
//! the centre, and the rotation `R = Rz(α) Ry(β) Rx(γ) B` about world axes, where `B` is the
//! fixed base rotation of the start the fit began from (so α, β, γ stay small and Euler
//! angles never reach gimbal lock). With a table plane z = Z the object rests on it: the base
//! puts a local axis k vertical, β = γ = 0 are held fixed and the centre height is not a free
//! parameter but `Z + a_k`.

use nalgebra::{Matrix3, Point3, Vector3};
use rmpfit::{MPConfig, MPError, MPFitter, MPPar, MPResult, MPSide};

/// Index of a1 in the parameter vector.
pub(crate) const P_A1: usize = 0;
/// Index of ε1.
pub(crate) const P_E1: usize = 3;
/// Index of the x translation.
pub(crate) const P_TX: usize = 5;
/// Index of the z translation.
pub(crate) const P_TZ: usize = 7;
/// Index of α (about world z).
pub(crate) const P_ALPHA: usize = 8;
/// Index of γ (about world x), the last.
pub(crate) const P_GAMMA: usize = 10;
/// Number of parameters.
pub(crate) const N_PARAMS: usize = 11;

/// Bounds on the semi-axes, m: 1 mm (below the range noise of a laser scanner, and it keeps
/// the normalised coordinates `x/a` finite) to 1 m (larger than anything a gripper grasps).
pub const A_BOUNDS: [f64; 2] = [1e-3, 1.0];
/// Bounds on ε1, ε2: 0.1 (below it `|x/a|^(2/ε)` is so steep that the cost becomes stiff and
/// the Jacobian ill-conditioned; 0.1 is already a box to within 5% at the corners) to 1.9
/// (above 2 the solid is no longer convex, while the section 3.1 objects are convex; the
/// margin below 2 keeps the support-function exponent 2/(2 − ε) finite).
pub const EPS_BOUNDS: [f64; 2] = [0.1, 1.9];

/// The rotation of the current parameters and its derivatives.
pub(crate) struct Frame {
    /// World → local rotation, `Rᵀ`.
    pub m: Matrix3<f64>,
    /// `∂Rᵀ/∂α`, `∂Rᵀ/∂β`, `∂Rᵀ/∂γ`.
    pub dm: [Matrix3<f64>; 3],
    /// The centre, world frame.
    pub t: Vector3<f64>,
}

fn rz(a: f64) -> (Matrix3<f64>, Matrix3<f64>) {
    let (s, c) = a.sin_cos();
    (Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0), Matrix3::new(-s, -c, 0.0, c, -s, 0.0, 0.0, 0.0, 0.0))
}

fn ry(a: f64) -> (Matrix3<f64>, Matrix3<f64>) {
    let (s, c) = a.sin_cos();
    (Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c), Matrix3::new(-s, 0.0, c, 0.0, 0.0, 0.0, -c, 0.0, -s))
}

fn rx(a: f64) -> (Matrix3<f64>, Matrix3<f64>) {
    let (s, c) = a.sin_cos();
    (Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c), Matrix3::new(0.0, 0.0, 0.0, 0.0, -s, -c, 0.0, c, -s))
}

impl Frame {
    /// The frame of parameters `p` on base rotation `base`, with the centre height replaced by
    /// `Z + a_k` when resting on the table `(Z, k)`.
    pub fn new(p: &[f64], base: &Matrix3<f64>, table: Option<(f64, usize)>) -> Self {
        let (z, dz) = rz(p[P_ALPHA]);
        let (y, dy) = ry(p[P_ALPHA + 1]);
        let (x, dx) = rx(p[P_GAMMA]);
        let bt = base.transpose();
        let m = bt * (z * y * x).transpose();
        let dm = [bt * (dz * y * x).transpose(), bt * (z * dy * x).transpose(), bt * (z * y * dx).transpose()];
        let tz = table.map_or(p[P_TZ], |(table_z, k)| table_z + p[P_A1 + k]);
        Frame { m, dm, t: Vector3::new(p[P_TX], p[P_TX + 1], tz) }
    }

    /// The full local → world rotation `R`.
    pub fn rotation(&self) -> Matrix3<f64> {
        self.m.transpose()
    }
}

/// `ln(eˣ + eʸ)` as `(value, eˣ/(eˣ + eʸ), eʸ/(eˣ + eʸ))`, without overflow; `(−∞, 0, 0)`
/// when both are −∞.
#[inline]
fn log_sum_exp(x: f64, y: f64) -> (f64, f64, f64) {
    let (hi, lo) = if x >= y { (x, y) } else { (y, x) };
    if hi == f64::NEG_INFINITY {
        return (hi, 0.0, 0.0);
    }
    let r = (lo - hi).exp();
    let (w_hi, w_lo) = (1.0 / (1.0 + r), r / (1.0 + r));
    // ln(1 + r) for r in [0, 1]: absolutely accurate to 1e-16, which is all the sum needs, and
    // a third of the cost of ln_1p.
    let value = hi + (1.0 + r).ln();
    if x >= y {
        (value, w_hi, w_lo)
    } else {
        (value, w_lo, w_hi)
    }
}

/// The intermediate values of `G = F^ε1` at one local point, shared by the value and its
/// derivatives, all through logarithms: with `u_i = |q_i|/a_i`, `p = 2/ε2`,
///
/// ```text
/// ln A = ln(u^p + v^p),  ln B = (ε2/ε1) ln A,  ln F = ln(B + z^(2/ε1)),  G = exp(ε1 ln F)
/// ```
///
/// each sum by log-sum-exp, so no power can overflow whatever ε (G itself is the squared
/// gauge). Eight transcendental calls per point: `ln u_i` (3), two `exp` and two `ln` for
/// the sums, and the final `exp`.
struct Terms {
    /// `ln u_i` (−∞ for 0).
    lu: [f64; 3],
    /// `u^p/A`, `v^p/A`.
    wu: f64,
    wv: f64,
    /// `ln A`, `ln B`, `ln z^(2/ε1)`.
    ln_a: f64,
    ln_b: f64,
    ln_zq: f64,
    /// `B/F`, `z^q/F`.
    wb: f64,
    wz: f64,
    /// `ln F`, `G`.
    ln_f: f64,
    g: f64,
}

#[inline]
fn terms(q: &Vector3<f64>, inv_a: &[f64; 3], e: &[f64; 2]) -> Terms {
    let [e1, e2] = *e;
    let lu = [(q.x * inv_a[0]).abs().ln(), (q.y * inv_a[1]).abs().ln(), (q.z * inv_a[2]).abs().ln()];
    let p = 2.0 / e2;
    let (ln_a, wu, wv) = log_sum_exp(p * lu[0], p * lu[1]);
    let ln_b = e2 / e1 * ln_a;
    let ln_zq = 2.0 / e1 * lu[2];
    let (ln_f, wb, wz) = log_sum_exp(ln_b, ln_zq);
    let g = (e1 * ln_f).exp();
    Terms { lu, wu, wv, ln_a, ln_b, ln_zq, wb, wz, ln_f, g }
}

/// `G = F^ε1` at local point `q`, for semi-axis reciprocals `inv_a` and shape `e`.
#[inline]
pub(crate) fn g_value(q: &Vector3<f64>, inv_a: &[f64; 3], e: &[f64; 2]) -> f64 {
    terms(q, inv_a, e).g
}

/// `G = F^ε1` at local point `q` and its derivatives: `(G, ∂G/∂q, ∂G/∂a, ∂G/∂ε)`.
///
/// With the shares `c = (B/F · u^p/A, B/F · v^p/A, z^q/F)` (they sum to 1), `∂G/∂ln u_i = 2G c_i`,
/// so `∂G/∂q_i = 2G c_i / q_i` and `∂G/∂a_i = −2G c_i / a_i`; and
/// `∂G/∂ε1 = G (ln F − (B/F) ln B − (z^q/F) ln z^q)`,
/// `∂G/∂ε2 = G (B/F) (ln A − p (u^p/A ln u + v^p/A ln v))`.
pub(crate) fn g_and_derivatives(q: &Vector3<f64>, a: &[f64; 3], e: &[f64; 2]) -> (f64, [f64; 3], [f64; 3], [f64; 2]) {
    let inv_a = a.map(|x| 1.0 / x);
    let Terms { lu, wu, wv, ln_a, ln_b, ln_zq, wb, wz, ln_f, g } = terms(q, &inv_a, e);
    if g <= 0.0 {
        return (0.0, [0.0; 3], [0.0; 3], [0.0; 2]);
    }
    let c = [wb * wu, wb * wv, wz];
    let mut dq = [0.0; 3];
    let mut da = [0.0; 3];
    for i in 0..3 {
        if q[i] != 0.0 {
            dq[i] = 2.0 * g * c[i] / q[i];
        }
        da[i] = -2.0 * g * c[i] * inv_a[i];
    }
    // A share times its logarithm vanishes with the share (0 · −∞ would be NaN).
    let xlnx = |w: f64, l: f64| if w > 0.0 { w * l } else { 0.0 };
    let dg_de1 = g * (ln_f - xlnx(wb, ln_b) - xlnx(wz, ln_zq));
    let dg_de2 = g * xlnx(wb, ln_a - 2.0 / e[1] * (xlnx(wu, lu[0]) + xlnx(wv, lu[1])));
    (g, dq, da, [dg_de1, dg_de2])
}

/// Per point at parameters `p`: the first-order Euclidean distance to the surface,
/// `(g − 1)/‖∇g‖` with g = √G the gauge (m, > 0 outside), and the multiplier that turns the
/// algebraic residual `G − 1` into it, `2g / ((g + 1) ‖∇G‖)` (0 where the gradient vanishes,
/// at the centre).
pub(crate) fn distances(points: &[Point3<f64>], p: &[f64], base: &Matrix3<f64>, table: Option<(f64, usize)>) -> Vec<(f64, f64)> {
    let frame = Frame::new(p, base, table);
    let a = [p[0], p[1], p[2]];
    let e = [p[P_E1], p[P_E1 + 1]];
    points
        .iter()
        .map(|pt| {
            let (big_g, dq, _, _) = g_and_derivatives(&(frame.m * (pt.coords - frame.t)), &a, &e);
            let grad = Vector3::from(dq).norm();
            let g = big_g.sqrt();
            if grad > 0.0 && grad.is_finite() {
                let k = 2.0 * g / ((g + 1.0) * grad);
                ((big_g - 1.0) * k, k)
            } else {
                (-a.iter().copied().fold(f64::INFINITY, f64::min), 0.0)
            }
        })
        .collect()
}

/// One Levenberg–Marquardt problem: the points, their weights (multipliers of the
/// residuals), the base rotation, the table and, resting on it, optional free-space samples.
///
/// A free-space sample is a place beside the object where a top view saw the table: the
/// vertical line through it must miss the solid. With a vertical local axis the solid's widest
/// horizontal section is the one through its centre, so the line misses iff `G ≥ 1` at the
/// sample raised to the centre's height; the residual is `stiffness · sqrt(a1 a2 a3) · (1 − G)`
/// where `G < 1` and 0 elsewhere, in the units of the point residuals.
pub(crate) struct SolinaCost<'a> {
    pub points: &'a [Point3<f64>],
    pub weights: &'a [f64],
    pub base: Matrix3<f64>,
    pub table: Option<(f64, usize)>,
    /// Free-space samples (x, y; z unused) and their stiffness.
    pub free: Option<(&'a [Point3<f64>], f64)>,
    /// Multiply the residuals by the volume factor sqrt(a1 a2 a3).
    pub volume: bool,
    pub pars: [MPPar; N_PARAMS],
    pub config: MPConfig,
}

/// A residual's kind, with its weight.
#[derive(Clone, Copy)]
enum Row {
    /// A point of the cloud.
    Point(f64),
    /// A free-space sample.
    Free(f64),
}

/// What is common to every residual of one evaluation.
struct Eval {
    frame: Frame,
    a: [f64; 3],
    inv_a: [f64; 3],
    e: [f64; 2],
    /// The volume factor (or its stand-in).
    s: f64,
}

impl<'a> SolinaCost<'a> {
    /// A problem with the bounds above, analytic derivatives for every free parameter, and
    /// (with a table) the centre height and the two tilts held fixed.
    pub fn new(points: &'a [Point3<f64>], weights: &'a [f64], base: Matrix3<f64>, table: Option<(f64, usize)>, max_iter: usize) -> Self {
        let pars = std::array::from_fn(|i| {
            let mut par = MPPar { side: MPSide::User, ..MPPar::new() };
            let bounds = match i {
                0..=2 => Some(A_BOUNDS),
                3 | 4 => Some(EPS_BOUNDS),
                _ => None,
            };
            if let Some([lo, hi]) = bounds {
                (par.limited_low, par.limited_up, par.limit_low, par.limit_up) = (true, true, lo, hi);
            }
            par.fixed = table.is_some() && (i == P_TZ || i > P_ALPHA);
            par
        });
        // Stop when a step changes the cost (or the parameters) by less than 3e-5 of it: far
        // below the 1/n relative change that moves a parameter by one standard error.
        let config = MPConfig { ftol: 3e-5, xtol: 3e-5, gtol: 1e-10, max_iter, ..MPConfig::new() };
        SolinaCost { points, weights, base, table, free: None, volume: true, pars, config }
    }

    fn setup(&self, p: &[f64]) -> Eval {
        let a = [p[0], p[1], p[2]];
        // Without the volume factor, a constant of its typical size keeps the residuals' scale.
        let s = if self.volume { (a[0] * a[1] * a[2]).sqrt() } else { 1e-3 };
        Eval { frame: Frame::new(p, &self.base, self.table), a, inv_a: a.map(|x| 1.0 / x), e: [p[P_E1], p[P_E1 + 1]], s }
    }

    /// Residual `n`: `w s (G − 1)` at world offset `d` from the centre (a point), or, for a
    /// free-space sample, `−w s (G − 1)` where `G < 1` (d has no vertical part, so the centre
    /// height and the table drop out), with its derivatives.
    fn row(&self, ev: &Eval, d: &Vector3<f64>, kind: Row, n: usize, deviates: &mut [f64], derivs: Option<&mut [Option<Vec<f64>>]>) {
        let (w, free) = match kind {
            Row::Point(w) => (w, false),
            Row::Free(w) => (w, true),
        };
        let q = ev.frame.m * d;
        let Some(derivs) = derivs else {
            let g = g_value(&q, &ev.inv_a, &ev.e);
            deviates[n] = if free { -w * ev.s * (g - 1.0).min(0.0) } else { w * ev.s * (g - 1.0) };
            return;
        };
        let (g, dq, da, de) = g_and_derivatives(&q, &ev.a, &ev.e);
        let w = if free { -w } else { w };
        let active = !free || g < 1.0;
        deviates[n] = if active { w * ev.s * (g - 1.0) } else { 0.0 };
        let ws = if active { w * ev.s } else { 0.0 };
        let dq = Vector3::from(dq);
        // ∂G/∂t = −(Rᵀ)ᵀ ∂G/∂q: the world gradient, negated.
        let mut dt = -(ev.frame.m.transpose() * dq);
        if free {
            dt.z = 0.0;
        }
        let mut col = |i: usize, v: f64| {
            if let Some(c) = derivs[i].as_mut() {
                c[n] = v;
            }
        };
        for (i, (dg, a)) in da.iter().zip(ev.a).enumerate() {
            // Resting on the table, the centre rises with the vertical semi-axis.
            let lift = if self.table.is_some_and(|(_, k)| k == i) { dt.z } else { 0.0 };
            let dvol = if self.volume { ws * (g - 1.0) / (2.0 * a) } else { 0.0 };
            col(i, dvol + ws * (dg + lift));
        }
        col(P_E1, ws * de[0]);
        col(P_E1 + 1, ws * de[1]);
        for j in 0..3 {
            col(P_TX + j, ws * dt[j]);
            col(P_ALPHA + j, ws * dq.dot(&(ev.frame.dm[j] * d)));
        }
    }

    fn residuals(&self, p: &[f64], deviates: &mut [f64], mut derivs: Option<&mut [Option<Vec<f64>>]>) {
        let ev = self.setup(p);
        for (n, (pt, w)) in self.points.iter().zip(self.weights).enumerate() {
            self.row(&ev, &(pt.coords - ev.frame.t), Row::Point(*w), n, deviates, derivs.as_deref_mut());
        }
        if let Some((free, stiffness)) = self.free {
            let base = self.points.len();
            for (k, f) in free.iter().enumerate() {
                let d = Vector3::new(f.x - ev.frame.t.x, f.y - ev.frame.t.y, 0.0);
                self.row(&ev, &d, Row::Free(stiffness), base + k, deviates, derivs.as_deref_mut());
            }
        }
    }
}

impl MPFitter for SolinaCost<'_> {
    fn eval(&mut self, params: &[f64], deviates: &mut [f64]) -> MPResult<()> {
        self.residuals(params, deviates, None);
        if deviates.iter().all(|d| d.is_finite()) {
            Ok(())
        } else {
            Err(MPError::Nan)
        }
    }

    fn number_of_points(&self) -> usize {
        self.points.len() + self.free.map_or(0, |(f, _)| f.len())
    }

    fn config(&self) -> &MPConfig {
        &self.config
    }

    fn parameters(&self) -> &[MPPar] {
        &self.pars
    }

    fn jacobian(&mut self, params: &[f64], deviates: &mut [f64], derivs: &mut [Option<Vec<f64>>]) -> MPResult<()> {
        self.residuals(params, deviates, Some(derivs));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central differences of the residuals against the analytic Jacobian, at a generic point
    /// for the free and the table parametrisations, with and without the volume factor, and
    /// with free-space samples (some inside the solid, so that their residuals are active).
    #[test]
    fn jacobian_matches_finite_differences() {
        let free: Vec<Point3<f64>> = (0..12).map(f64::from).map(|t| Point3::new(0.004 * t - 0.02, 0.025 * (0.9 * t).cos(), 0.0)).collect();
        let points: Vec<Point3<f64>> = (0..40)
            .map(f64::from)
            .map(|t| Point3::new(0.03 * (0.7 * t).sin(), 0.02 * (1.3 * t).cos(), 0.05 + 0.015 * (0.4 * t).sin()))
            .collect();
        let weights: Vec<f64> = (0..40).map(|i| 0.5 + 0.01 * f64::from(i)).collect();
        let base = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.9).into_inner();
        let params = [0.031, 0.022, 0.017, 0.45, 1.3, 0.002, -0.001, 0.049, 0.1, -0.05, 0.07];
        let cases = [(None, true, false), (Some((0.03, 2)), true, true), (Some((0.03, 0)), false, true), (Some((0.03, 0)), true, false)];
        for (table, volume, with_free) in cases {
            let mut cost = SolinaCost::new(&points, &weights, base, table, 10);
            cost.volume = volume;
            cost.free = with_free.then_some((&free[..], 1.7));
            let m = cost.number_of_points();
            let mut dev = vec![0.0; m];
            let mut derivs: Vec<Option<Vec<f64>>> = (0..N_PARAMS).map(|i| (!cost.pars[i].fixed).then(|| vec![0.0; m])).collect();
            cost.jacobian(&params, &mut dev, &mut derivs).unwrap();
            if with_free {
                assert!(dev[points.len()..].iter().any(|r| *r != 0.0) && dev[points.len()..].contains(&0.0));
            }
            for (i, col) in derivs.iter().enumerate() {
                let Some(col) = col else { continue };
                let h = 1e-7 * params[i].abs().max(1e-3);
                let (mut plus, mut minus) = (params, params);
                plus[i] += h;
                minus[i] -= h;
                let (mut dp, mut dmi) = (vec![0.0; m], vec![0.0; m]);
                cost.eval(&plus, &mut dp).unwrap();
                cost.eval(&minus, &mut dmi).unwrap();
                for n in 0..m {
                    let fd = (dp[n] - dmi[n]) / (2.0 * h);
                    assert!(
                        (fd - col[n]).abs() <= 1e-5 * fd.abs().max(1e-3),
                        "table {table:?} volume {volume} param {i} row {n}: {fd} vs {}",
                        col[n]
                    );
                }
            }
        }
    }

    #[test]
    fn residual_is_zero_on_the_surface_and_scales_with_volume() {
        // On the surface F = 1, so the residual vanishes; at the centre F = 0 and the residual is
        // −sqrt(a1 a2 a3) = −sqrt(0.02 · 0.03 · 0.04) = −0.004899.
        let points = [Point3::new(0.02, 0.0, 0.0), Point3::new(0.0, 0.0, 0.0)];
        let cost = SolinaCost::new(&points, &[1.0, 1.0], Matrix3::identity(), None, 10);
        let mut dev = [0.0; 2];
        cost.residuals(&[0.02, 0.03, 0.04, 0.7, 0.7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], &mut dev, None);
        assert!(dev[0].abs() < 1e-15);
        assert!((dev[1] + (0.02f64 * 0.03 * 0.04).sqrt()).abs() < 1e-15);
    }
}
