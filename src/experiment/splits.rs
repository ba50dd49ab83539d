//! Scores of a suite task per split and per object, and the generalisation gap: how much
//! worse a learner grasps the objects it never trained on (`train` − `test_novel`, paired
//! over epochs: one epoch's learner meets both).
//!
//! Per interaction, the object on the table is the one its scheduled attempts grasped; the
//! *hit rate* is the interaction's scheduled attempts' mean success (the learner still learning),
//! the *greedy hit rate* its exploit attempt's (the classification probe, or the schedule's own
//! test attempt): the learner's best guess, never learned from.

use super::{mean_ci95, EpochResult};
use crate::objects::suite::Split;
use crate::objects::TaskSuite;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A learner's scores on one split.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SplitScore {
    /// Mean over epochs of the hit rate on the split's objects.
    pub mean_hit_rate: f64,
    /// Its 95% Student-t interval over epochs.
    pub hit_rate_ci95: [f64; 2],
    /// Mean over epochs of the greedy (exploit-only) hit rate on the split's objects.
    pub greedy_hit_rate: f64,
    /// Epochs that met an object of the split.
    pub epochs: usize,
    /// Interactions with the split's objects, over all epochs.
    pub interactions: usize,
}

/// A learner's score on one object, pooled over epochs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectScore {
    /// The object's split.
    pub split: Split,
    /// Hit rate of the interactions with it.
    pub hit_rate: f64,
    /// Greedy hit rate of those interactions.
    pub greedy_hit_rate: f64,
    /// Interactions with it, over all epochs.
    pub interactions: usize,
}

/// `train` − `test_novel` hit rate, paired over the epochs that met both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeneralisationGap {
    /// Mean of the per-epoch differences.
    pub mean: f64,
    /// Its 95% Student-t interval.
    pub ci95: [f64; 2],
    /// Epochs that met both splits.
    pub epochs: usize,
}

/// A learner's per-split and per-object scores on a suite task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuiteScores {
    /// Per split that the epochs met.
    pub splits: BTreeMap<String, SplitScore>,
    /// Per object that the epochs met.
    pub objects: BTreeMap<String, ObjectScore>,
    /// `train` − `test_novel`, where both were met.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generalisation_gap: Option<GeneralisationGap>,
}

/// Sums of one epoch's interactions with one split or object.
#[derive(Debug, Clone, Copy, Default)]
struct Tally {
    hits: f64,
    greedy: f64,
    n: usize,
}

impl Tally {
    fn add(&mut self, hit: f64, greedy: f64) {
        (self.hits, self.greedy, self.n) = (self.hits + hit, self.greedy + greedy, self.n + 1);
    }

    fn rate(&self) -> f64 {
        self.hits / self.n as f64
    }

    fn greedy_rate(&self) -> f64 {
        self.greedy / self.n as f64
    }
}

/// The name of the object each interaction of `epoch` presented (its scheduled attempts').
fn interaction_objects(epoch: &EpochResult) -> Vec<Option<&str>> {
    (0..epoch.hit.len()).map(|i| epoch.objects.get(i).map(|name| &**name)).collect()
}

/// One epoch's tallies per split and per object.
fn tally_epoch<'a>(epoch: &'a EpochResult, suite: &TaskSuite) -> (BTreeMap<Split, Tally>, BTreeMap<&'a str, Tally>) {
    let (mut splits, mut objects) = (BTreeMap::new(), BTreeMap::<&str, Tally>::new());
    for (i, name) in interaction_objects(epoch).into_iter().enumerate() {
        let Some(name) = name else { continue };
        let Some(split) = suite.split_of(name) else { continue };
        // Every benchmark epoch probes; without an exploit attempt the hit stands in.
        let greedy = epoch.greedy.get(i).map_or(epoch.hit[i], |&g| f64::from(u8::from(g)));
        splits.entry(split).or_insert_with(Tally::default).add(epoch.hit[i], greedy);
        objects.entry(name).or_default().add(epoch.hit[i], greedy);
    }
    (splits, objects)
}

/// The suite scores of one learner's completed epochs.
pub fn suite_scores(epochs: &[&EpochResult], suite: &TaskSuite) -> SuiteScores {
    let mut per_split: BTreeMap<Split, Vec<Tally>> = BTreeMap::new();
    let mut per_object: BTreeMap<String, Tally> = BTreeMap::new();
    let mut gaps = Vec::new();
    for epoch in epochs {
        let (splits, objects) = tally_epoch(epoch, suite);
        if let (Some(train), Some(novel)) = (splits.get(&Split::Train), splits.get(&Split::TestNovel)) {
            gaps.push(train.rate() - novel.rate());
        }
        for (split, t) in splits {
            per_split.entry(split).or_default().push(t);
        }
        for (name, t) in objects {
            let total = per_object.entry(name.to_string()).or_default();
            (total.hits, total.greedy, total.n) = (total.hits + t.hits, total.greedy + t.greedy, total.n + t.n);
        }
    }
    let splits = per_split
        .into_iter()
        .map(|(split, tallies)| {
            let rates: Vec<f64> = tallies.iter().map(Tally::rate).collect();
            let greedy: Vec<f64> = tallies.iter().map(Tally::greedy_rate).collect();
            let score = SplitScore {
                mean_hit_rate: rates.iter().sum::<f64>() / rates.len() as f64,
                hit_rate_ci95: mean_ci95(&rates),
                greedy_hit_rate: greedy.iter().sum::<f64>() / greedy.len() as f64,
                epochs: tallies.len(),
                interactions: tallies.iter().map(|t| t.n).sum(),
            };
            (split.as_str().to_string(), score)
        })
        .collect();
    let objects = per_object
        .into_iter()
        .map(|(name, t)| {
            let split = suite.split_of(&name).expect("invariant: tallied objects are the suite's");
            (name, ObjectScore { split, hit_rate: t.rate(), greedy_hit_rate: t.greedy_rate(), interactions: t.n })
        })
        .collect();
    let generalisation_gap = (!gaps.is_empty()).then(|| GeneralisationGap {
        mean: gaps.iter().sum::<f64>() / gaps.len() as f64,
        ci95: mean_ci95(&gaps),
        epochs: gaps.len(),
    });
    SuiteScores { splits, objects, generalisation_gap }
}
