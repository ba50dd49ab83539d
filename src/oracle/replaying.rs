//! Replays of a study's trials: a [`ReplayingOracle`] wraps the physics oracle for one job
//! (an epoch, a laboratory run) and records the trials a [`ReplaySelection`] asks for.
//!
//! Whether a trial is kept depends only on its place in its job and its outcome: the first
//! `first` trials of the job whose outcome matches. So the selection is the same on any
//! number of threads and in any split into shards. The outcome is known only once a trial
//! has run, so while the job still lacks `first` matching trials every trial is recorded
//! and the replays that do not match are dropped; after that, trials run unrecorded, at no
//! cost. A job holds at most `first` replays, plus the one being recorded.
//!
//! Recording only reads the world: the trials, and so every result, are the ones the bare
//! oracle makes.

use super::{Attempt, GraspOracle, PhysicsOracle, Sight};
use crate::learn::{Action, ActionSpace, Percept, SuccessRule};
use crate::objects::TableObject;
use crate::seed::ExpRng;
use crate::trial::{OutcomeFilter, Replay, TrialOutcome, TrialReport};
use std::sync::{Arc, Mutex};

/// Which trials of a job to record (`--replay-first`, `--replay-outcome`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReplaySelection {
    /// How many trials of each job to keep: the first whose outcome matches.
    pub first: usize,
    /// Which outcomes to keep; `None` keeps any.
    pub outcome: Option<OutcomeFilter>,
}

impl ReplaySelection {
    /// Whether a trial that ended in `outcome` is one to keep.
    pub fn keeps(&self, outcome: &TrialOutcome) -> bool {
        self.outcome.is_none_or(|f| f.matches(outcome))
    }
}

/// One recorded trial of a job.
#[derive(Debug, Clone)]
pub struct RecordedTrial {
    /// Its position among the job's records: the row of its epoch in `trials.csv` (a
    /// laboratory run's trial index).
    pub index: u32,
    /// The object's name.
    pub object: String,
    /// What the learner perceived.
    pub percept: Percept,
    /// The action tried.
    pub action: Action,
    /// Everything the trial measured.
    pub report: TrialReport,
    /// The replay.
    pub replay: Replay,
}

/// The physics oracle of one job, recording the trials its [`ReplaySelection`] keeps.
pub struct ReplayingOracle<'a> {
    inner: &'a PhysicsOracle,
    selection: ReplaySelection,
    kept: Mutex<Vec<RecordedTrial>>,
}

impl<'a> ReplayingOracle<'a> {
    /// Wraps `inner` for one job.
    pub fn new(inner: &'a PhysicsOracle, selection: ReplaySelection) -> Self {
        ReplayingOracle { inner, selection, kept: Mutex::new(Vec::new()) }
    }

    /// The kept trials, in the job's order.
    pub fn into_recorded(self) -> Vec<RecordedTrial> {
        self.kept.into_inner().unwrap_or_else(|e| e.into_inner())
    }

    fn kept(&self) -> std::sync::MutexGuard<'_, Vec<RecordedTrial>> {
        self.kept.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl GraspOracle for ReplayingOracle<'_> {
    fn percept_names(&self) -> Vec<String> {
        self.inner.percept_names()
    }

    fn percept_fields(&self) -> Vec<crate::learn::Field> {
        self.inner.percept_fields()
    }

    fn action_space(&self) -> ActionSpace {
        self.inner.action_space()
    }

    fn perceive(&self, object: &TableObject, rng: &mut ExpRng) -> Sight {
        self.inner.perceive(object, rng)
    }

    fn attempt(&self, object: &TableObject, sight: &Sight, action: &Action, rng: &mut ExpRng) -> Attempt {
        self.inner.attempt(object, sight, action, rng)
    }

    /// Records the trial while the job lacks `first` kept trials, and keeps it if its
    /// outcome matches; otherwise the bare oracle's attempt.
    fn attempt_at(&self, index: u32, object: &TableObject, sight: &Sight, action: &Action, rng: &mut ExpRng) -> Attempt {
        if sight.failure.is_some() || self.kept().len() >= self.selection.first {
            return self.inner.attempt(object, sight, action, rng);
        }
        let mut replay = Replay::default();
        let report = self.inner.trial_replayed(object, sight, action, Some(&mut replay));
        if self.selection.keeps(&report.outcome) {
            self.kept().push(RecordedTrial {
                index,
                object: object.name.to_string(),
                percept: sight.percept.clone(),
                action: action.clone(),
                report: report.clone(),
                replay,
            });
        }
        Attempt::of_trial(report)
    }

    fn success_rule(&self) -> Option<Arc<dyn SuccessRule>> {
        self.inner.success_rule()
    }

    fn foresees(&self) -> bool {
        self.inner.foresees()
    }

    fn situation_rule(&self, object: &TableObject, sight: &Sight) -> Option<Arc<dyn SuccessRule>> {
        self.inner.situation_rule(object, sight)
    }

    fn gripper_span_mm(&self) -> Option<f64> {
        self.inner.gripper_span_mm()
    }
}
