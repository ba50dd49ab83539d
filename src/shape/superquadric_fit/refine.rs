//! Steps 5 and 6 of the fit (the parent module's docs): the reweighted refinement from the
//! chosen start, and, resting on a table, the choice between the resting range of ε and the
//! whole superquadric family.
//!
//! **The whole family.** Start selection and the first refinement bound ε to
//! [`RESTING_EPS_BOUNDS`] (0.1 to 1): above 1 a superquadric pinches towards a diamond whose
//! tips reach far beyond its body, and a fit to a box-like top view could trade extent for
//! pinching (the stapler's l grew from 152 to 260 mm with its yaw). But pinched and generic
//! shapes (ε up to 1.9) then come out as the enclosing box, 5–20 mm off. So a resting fit whose
//! ε1 or ε2 ends at the bound (within [`AT_BOUND`]) is refined again from where it ended with ε
//! free over [`FitOptions::family_eps_bounds`] (0.1 to 1.9), and the wider fit is kept only if
//! (a) its outline stays inside the cloud's, as start selection requires, and (b) its robust
//! loss (the Cauchy loss of the Euclidean distances, one scale for both fits, on the last run's
//! points) is below the resting fit's by more than [`FAMILY_PENALTY`] (10%). A box, a cylinder
//! or an ellipsoid, which the resting range already fits, keeps its fit unless the wider one is
//! clearly better; a pinched shape, whose resting fit misses its faces everywhere, is not
//! close. The choice depends only on the cloud's fits, not on where the object points.

use super::super::superquadric_cost::{distances, N_PARAMS, P_E1};
use super::super::superquadric_start::{superquadric_of, Start};
use super::{held, robust_sigma, run, subsample, FitOptions, Scene, RESTING_EPS_BOUNDS};
use nalgebra::Point3;

/// How near its upper bound an ε counts as at it (the resting fit wanted more).
pub const AT_BOUND: f64 = 0.02;
/// The fraction of the resting fit's robust loss that the whole family's fit must save to be
/// chosen (the penalty on its two extra degrees of freedom in ε).
pub const FAMILY_PENALTY: f64 = 0.10;

/// A refinement's result: the parameters, the last run's cost and the iterations spent.
pub(super) type Refined = ([f64; N_PARAMS], f64, usize);

impl Scene<'_> {
    /// Step 5, from `p0` with `options`' bounds on ε. The refinement only feels the outline
    /// when the fit overshoots it on every side, as on the flat top of a real, sharp-edged box,
    /// which no ε ≥ 0.1 superquadric covers without growing (by about 5%, more with noise).
    /// Held in always, the outline would pull rounded rims in by the grid's quantisation, and
    /// read a side the camera did not see (no data) as free space; such a side overshoots alone.
    pub(super) fn refine(&self, start: &Start, p0: [f64; N_PARAMS], options: &FitOptions) -> Refined {
        let (p, cost, iterations) = self.refine_runs(start, p0, false, options);
        match &self.outline {
            Some(o) if o.axis_overshoot(&superquadric_of(&p, start)).iter().all(|x| *x > 0.75 * o.spacing) => {
                let (p, cost, more) = self.refine_runs(start, p0, true, options);
                (p, cost, iterations + more)
            }
            _ => (p, cost, iterations),
        }
    }

    fn refine_runs(&self, start: &Start, mut p: [f64; N_PARAMS], hold: bool, o: &FitOptions) -> Refined {
        let rounds = o.refine_rounds.max(1);
        let middle = subsample(self.points, o.refine_points);
        let last = self.last_points();
        let (mut cost, mut iterations) = (f64::INFINITY, 0);
        for round in 0..rounds {
            let cloud = if round + 1 < rounds { &middle[..] } else { &last[..] };
            let free = if hold { held(&self.fine, cloud.len(), 10.0) } else { None };
            let (c, it) = run(cloud, start, &mut p, o.max_iterations, o, o.refine_volume_factor, free);
            iterations += it;
            if c.is_finite() {
                cost = c;
            }
        }
        (p, cost, iterations)
    }

    /// The points of the last refinement run (all, or `max_points` of them).
    fn last_points(&self) -> Vec<Point3<f64>> {
        self.options.max_points.map_or_else(|| self.points.to_vec(), |n| subsample(self.points, n))
    }

    /// Step 6 (module docs): the resting fit `narrow`, or the whole family's refinement of it
    /// when that is consistent with the outline and better by the penalty.
    pub(super) fn widen(&self, start: &Start, narrow: Refined) -> Refined {
        let o = self.options;
        let Some(family) = o.family_eps_bounds.filter(|_| o.table_z.is_some() && o.eps_bounds == RESTING_EPS_BOUNDS) else {
            return narrow;
        };
        if narrow.0[P_E1..P_E1 + 2].iter().all(|e| *e < o.eps_bounds[1] - AT_BOUND) {
            return narrow;
        }
        let wide_options = FitOptions { eps_bounds: family, ..*o };
        let wide = self.refine(start, narrow.0, &wide_options);
        let iterations = narrow.2 + wide.2;
        let last = self.last_points();
        let (dn, dw) = (distances(&last, &narrow.0, &start.base, start.table), distances(&last, &wide.0, &start.base, start.table));
        let c = 2.5 * robust_sigma(&dn).min(robust_sigma(&dw));
        let loss = |d: &[(f64, f64)]| d.iter().map(|x| (1.0 + (x.0 / c).powi(2)).ln()).sum::<f64>();
        let inside = self.outline.as_ref().is_none_or(|ol| ol.excess(&superquadric_of(&wide.0, start), 3.0 * c + ol.spacing) <= 0.0);
        if wide.1.is_finite() && inside && loss(&dw) < (1.0 - FAMILY_PENALTY) * loss(&dn) {
            (wide.0, wide.1, iterations)
        } else {
            (narrow.0, narrow.1, iterations)
        }
    }
}
