//! Nearest neighbours with confidence intervals, the paper's section 4.3 alternative to a
//! tree: the exemplars within a radius of a query point of the joint perception–action space
//! (at most `k`, the nearest first) give a Wilson interval of the success rate there, and the
//! learner tries the candidate action whose interval reaches highest (a point with no
//! neighbours has the upper bound 1, so unexplored actions are tried). It reads every percept
//! level: distances are taken per percept field (the root-mean-square difference of its
//! values, over the field's scale by unit) so a 64 × 64 range image weighs as one field,
//! like one extent.

use super::interval::{wilson_upper, z_two_sided};
use super::{Action, ActionSpace, Field, Learner, LearnerError, Outcome, Percept};
use crate::seed::ExpRng;

/// Settings of [`KnnCi`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnnCiParams {
    /// Most neighbours counted.
    pub k: usize,
    /// Neighbourhood radius in scaled units (a field's scale, or `action_scale` of an
    /// action's range, is one unit). The built-in's default, 3, was chosen on 4 epochs of
    /// `sim-kinematic-v1` (mean hit rate 0.698 against 0.222 at radius 1, random 0.190,
    /// IE-ID3 0.749) and `sim-kinematic-range-v1` (0.484 against random 0.112).
    pub radius: f64,
    /// Scale of a length field, mm (degrees and newtons likewise; pure numbers scale by 1).
    pub percept_mm: f64,
    /// Scale of each action attribute, as a fraction of its range.
    pub action_scale: f64,
    /// Confidence of the interval (two-sided α).
    pub alpha: f64,
    /// Uniform candidate actions scored per choice.
    pub candidates: usize,
}

/// One stored exemplar.
#[derive(Debug, Clone)]
struct Stored {
    percept: Vec<f64>,
    action: Vec<f64>,
    success: bool,
}

/// The nearest-neighbour learner with confidence intervals.
#[derive(Debug, Clone)]
pub struct KnnCi {
    params: KnnCiParams,
    z: f64,
    /// Per percept field: its value range in the percept and the inverse of its scale.
    fields: Vec<(std::ops::Range<usize>, f64)>,
    /// Per action attribute, the inverse of its scale.
    action_inv: Vec<f64>,
    data: Vec<Stored>,
    last_propensity: Option<f64>,
}

impl KnnCi {
    /// A fresh learner for percepts of `fields` and actions in `space`.
    pub fn new(params: KnnCiParams, fields: &[Field], space: &ActionSpace) -> Self {
        let mut at = 0;
        let fields = fields
            .iter()
            .map(|f| {
                let range = at..at + f.len();
                at += f.len();
                let scale = if f.unit == "1" { 1.0 } else { params.percept_mm };
                (range, 1.0 / scale)
            })
            .collect();
        let action_inv = (0..space.dim())
            .map(|i| {
                let range = space.high[i] - space.low[i];
                if range > 0.0 {
                    1.0 / (params.action_scale * range)
                } else {
                    0.0
                }
            })
            .collect();
        KnnCi { params, z: z_two_sided(params.alpha), fields, action_inv, data: Vec::new(), last_propensity: None }
    }

    /// The squared scaled distance of every exemplar's percept from `percept`.
    fn percept_distances(&self, percept: &Percept) -> Vec<f64> {
        self.data
            .iter()
            .map(|s| {
                self.fields
                    .iter()
                    .map(|(range, inv)| {
                        let n = range.len().max(1) as f64;
                        let sum: f64 = range
                            .clone()
                            .map(|i| (s.percept.get(i).copied().unwrap_or(0.0) - percept.0.get(i).copied().unwrap_or(0.0)).powi(2))
                            .sum();
                        sum / n * inv * inv
                    })
                    .sum()
            })
            .collect()
    }

    /// (successes, neighbours) of `action` given the percept distances.
    fn neighbourhood(&self, percept_d2: &[f64], action: &Action) -> (u32, u32) {
        let r2 = self.params.radius * self.params.radius;
        let mut near: Vec<(f64, bool)> = self
            .data
            .iter()
            .zip(percept_d2)
            .filter_map(|(s, &pd)| {
                let ad: f64 = s.action.iter().zip(&action.0).zip(&self.action_inv).map(|((a, b), inv)| ((a - b) * inv).powi(2)).sum();
                let d = pd + ad;
                (d <= r2).then_some((d, s.success))
            })
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        near.truncate(self.params.k);
        (near.iter().filter(|n| n.1).count() as u32, near.len() as u32)
    }

    /// The candidate with the highest `score`, the first of ties.
    fn best(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng, score: impl Fn(u32, u32) -> f64) -> Action {
        let d2 = self.percept_distances(percept);
        let mut best: Option<(f64, Action)> = None;
        for _ in 0..self.params.candidates.max(1) {
            let a = space.sample(rng);
            let (s, n) = self.neighbourhood(&d2, &a);
            let v = score(s, n);
            if best.as_ref().is_none_or(|(b, _)| v > *b) {
                best = Some((v, a));
            }
        }
        self.last_propensity = None;
        best.map_or_else(|| space.sample(rng), |(_, a)| a)
    }
}

/// The posterior mean with one prior success and one prior failure.
fn mean(s: u32, n: u32) -> f64 {
    (f64::from(s) + 1.0) / (f64::from(n) + 2.0)
}

impl Learner for KnnCi {
    fn name(&self) -> &str {
        "knn_ci"
    }

    fn select(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let z = self.z;
        Ok(self.best(percept, space, rng, |s, n| if n == 0 { 1.0 } else { wilson_upper(s, n, z) }))
    }

    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) -> Result<(), LearnerError> {
        self.data.push(Stored { percept: percept.0.clone(), action: action.0.clone(), success: outcome.is_success() });
        Ok(())
    }

    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        let (s, n) = self.neighbourhood(&self.percept_distances(percept), action);
        Ok(mean(s, n))
    }

    fn exploit(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        Ok(self.best(percept, space, rng, mean))
    }

    fn propensity(&self) -> Option<f64> {
        self.last_propensity
    }

    fn n_observed(&self) -> usize {
        self.data.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::scalar_fields;
    use crate::seed::{Purpose, SeedStream};

    fn params() -> KnnCiParams {
        KnnCiParams { k: 10, radius: 1.0, percept_mm: 10.0, action_scale: 0.1, alpha: 0.125, candidates: 64 }
    }

    #[test]
    fn it_learns_where_success_is_and_explores_where_it_has_not_been() {
        let space = ActionSpace::new(&[("theta_deg", 0.0, 90.0), ("phi_deg", 0.0, 90.0)]);
        let fields = scalar_fields(&["w_mm".to_string()]);
        let mut knn = KnnCi::new(params(), &fields, &space);
        let mut rng = SeedStream::new(1).stream(0, Purpose::Learner);
        let p = Percept(vec![50.0]);
        // Success below θ = 30° (a third of the space), failure above.
        let mut late_successes = 0;
        for i in 0..400 {
            let a = knn.select(&p, &space, &mut rng).unwrap();
            let success = a.0[0] < 30.0;
            knn.observe(&p, &a, Outcome::from_success(success)).unwrap();
            late_successes += usize::from(i >= 300 && success);
        }
        assert_eq!(knn.n_observed(), 400);
        assert!(late_successes > 80, "{late_successes} of the last 100 choices succeeded");
        assert!(knn.predict(&p, &Action(vec![10.0, 45.0])).unwrap() > 0.8);
        assert!(knn.predict(&p, &Action(vec![70.0, 45.0])).unwrap() < 0.5);
        let greedy = knn.exploit(&p, &space, &mut rng).unwrap();
        assert!(greedy.0[0] < 30.0, "{greedy:?}");
        // An unseen percept has no neighbours: the prior's one half.
        assert_eq!(knn.predict(&Percept(vec![500.0]), &Action(vec![10.0, 45.0])).unwrap(), 0.5);
    }

    #[test]
    fn an_array_field_weighs_as_one_field() {
        let space = ActionSpace::new(&[("a", 0.0, 1.0)]);
        let fields = vec![Field::array("img", &[4, 4], "mm")];
        let mut knn = KnnCi::new(params(), &fields, &space);
        knn.observe(&Percept(vec![0.0; 16]), &Action(vec![0.5]), Outcome::Success).unwrap();
        // Every cell 5 mm off: RMS 5 mm, half a scale unit: a neighbour.
        let d = knn.percept_distances(&Percept(vec![5.0; 16]));
        assert!((d[0] - 0.25).abs() < 1e-12, "{d:?}");
        assert_eq!(knn.neighbourhood(&d, &Action(vec![0.5])), (1, 1));
    }
}
