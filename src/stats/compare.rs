//! The aggregates of a table of learners, each with its scores per task: what the benchmark
//! summary and the leaderboard print beside the mean. One function, so a run's
//! `summary.json` and a leaderboard of that run give the same numbers.

use super::aggregate::{
    iqm, mean, probability_of_improvement, stratified_bootstrap_ci, stratified_bootstrap_pair_ci, Estimate, BOOTSTRAP_REPS,
};
use super::stream_for;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One learner's aggregates with their 95% stratified bootstrap intervals
/// ([`BOOTSTRAP_REPS`] resamples over epochs, strata = tasks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerAggregates {
    /// The interquartile mean of its per-epoch scores.
    pub iqm: f64,
    /// Its 95% stratified bootstrap interval.
    pub iqm_ci95: [f64; 2],
    /// The 95% stratified bootstrap interval of the mean of task means.
    pub mean_ci95_bootstrap: [f64; 2],
    /// Per other learner, the probability that this one scores higher on a random epoch of a
    /// random task (ties half), with its 95% interval (each learner resampled apart).
    pub probability_of_improvement: BTreeMap<String, Estimate>,
}

/// The aggregates of every learner in `scores` (per learner, per task, its completed epochs'
/// scores), every resample drawn from a stream of master seed `seed` named by the statistic
/// and the learners (`iqm:A`, `mean:A`, `poi:A>B`): the same table gives the same intervals
/// byte for byte, whatever else it holds.
pub fn learner_aggregates(scores: &BTreeMap<String, Vec<Vec<f64>>>, seed: u64) -> BTreeMap<String, LearnerAggregates> {
    scores
        .iter()
        .map(|(name, tasks)| {
            let poi = scores
                .iter()
                .filter(|(other, _)| *other != name)
                .map(|(other, theirs)| {
                    let mut rng = stream_for(seed, &format!("poi:{name}>{other}"));
                    let ci95 = stratified_bootstrap_pair_ci(tasks, theirs, &probability_of_improvement, BOOTSTRAP_REPS, 0.95, &mut rng);
                    (other.clone(), Estimate { value: probability_of_improvement(tasks, theirs), ci95 })
                })
                .collect();
            let interval = |what: &str, statistic: &dyn Fn(&[Vec<f64>]) -> f64| {
                stratified_bootstrap_ci(tasks, statistic, BOOTSTRAP_REPS, 0.95, &mut stream_for(seed, &format!("{what}:{name}")))
            };
            let aggregates = LearnerAggregates {
                iqm: iqm(tasks),
                iqm_ci95: interval("iqm", &iqm),
                mean_ci95_bootstrap: interval("mean", &mean),
                probability_of_improvement: poi,
            };
            (name.clone(), aggregates)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_of_two_learners() {
        let scores = BTreeMap::from([
            ("a".to_string(), vec![vec![0.9, 0.8, 0.85, 0.7, 0.95]]),
            ("b".to_string(), vec![vec![0.1, 0.2, 0.3, 0.25, 0.15]]),
        ]);
        let table = learner_aggregates(&scores, 1);
        let a = &table["a"];
        // 5 scores, one cut at each end: mean of 0.8, 0.85, 0.9.
        assert!((a.iqm - 0.85).abs() < 1e-12);
        assert!(a.iqm_ci95[0] <= a.iqm && a.iqm <= a.iqm_ci95[1]);
        // a beats b on every pair, in every resample.
        assert_eq!(a.probability_of_improvement["b"], Estimate { value: 1.0, ci95: [1.0, 1.0] });
        assert_eq!(table["b"].probability_of_improvement["a"].value, 0.0);
        assert!(!a.probability_of_improvement.contains_key("a"));
        // Seeded: the same table twice, and a learner's intervals do not depend on the others.
        assert_eq!(learner_aggregates(&scores, 1), table);
        let alone = learner_aggregates(&BTreeMap::from([("a".to_string(), scores["a"].clone())]), 1);
        assert_eq!(alone["a"].iqm_ci95, a.iqm_ci95);
        assert_ne!(learner_aggregates(&scores, 2)["a"].iqm_ci95, a.iqm_ci95);
    }
}
