//! THE protocol loop, written once: a fresh learner meets a stream of objects, makes the
//! attempts its schedule asks for, and every attempt is recorded.

use super::SimStudy;
use crate::learn::{predicts_success, Action, LearnerKind, Percept, Role};
use crate::oracle::{Attempt, GraspOracle, ObjectDims, ObjectSource};
use crate::seed::{ExpRng, Purpose, SeedStream};
use serde::{Deserialize, Serialize};

/// What a recorded attempt was for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordKind {
    /// An attempt from the learner's schedule (learned from unless a test).
    Attempt(Role),
    /// The greedy classification probe: tried, scored, never learned from.
    Probe,
    /// A case of the independent uniform test stream: scored, never learned from.
    Independent,
}

impl RecordKind {
    /// The name written in the `role` column of `trials.csv`.
    pub fn key(self) -> &'static str {
        match self {
            RecordKind::Attempt(Role::Learn) => "learn",
            RecordKind::Attempt(Role::Explore) => "explore",
            RecordKind::Attempt(Role::Test) => "test",
            RecordKind::Probe => "probe",
            RecordKind::Independent => "independent",
        }
    }

    /// Inverse of [`key`](Self::key).
    pub fn from_key(key: &str) -> Option<Self> {
        Some(match key {
            "learn" => RecordKind::Attempt(Role::Learn),
            "explore" => RecordKind::Attempt(Role::Explore),
            "test" => RecordKind::Attempt(Role::Test),
            "probe" => RecordKind::Probe,
            "independent" => RecordKind::Independent,
            _ => return None,
        })
    }
}

/// One row of `trials.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialRecord {
    /// Which learner.
    pub learner: LearnerKind,
    /// Epoch index.
    pub epoch: u32,
    /// Interaction index within the epoch (0-based).
    pub interaction: u32,
    /// Index of the object within the epoch's stream (independent cases: the interaction).
    pub object: u32,
    /// What the attempt was for.
    pub kind: RecordKind,
    /// The true object.
    pub dims: ObjectDims,
    /// What the learner perceived.
    pub percept: Percept,
    /// The action tried.
    pub action: Action,
    /// The learner's predicted success probability for this action, before the attempt.
    pub predicted: f64,
    /// Whether the grasp succeeded.
    pub success: bool,
    /// The oracle's extent along the closing axis, mm.
    pub closing_extent_mm: f64,
}

/// Everything one epoch of one learner produced.
#[derive(Debug, Clone, PartialEq)]
pub struct EpochResult {
    /// Which learner.
    pub learner: LearnerKind,
    /// Epoch index.
    pub epoch: u32,
    /// Per interaction, the mean success of its scheduled attempts (open loop: the mean of
    /// exploration and test).
    pub hit: Vec<f64>,
    /// Per interaction and role in the schedule, the success of that attempt.
    pub role_hits: Vec<(Role, Vec<bool>)>,
    /// Per interaction, whether the classification case was classified correctly.
    pub classified: Vec<bool>,
    /// Per interaction, whether the independent uniform case was classified correctly.
    pub classified_independent: Vec<bool>,
    /// Every attempt, in order.
    pub records: Vec<TrialRecord>,
}

/// The random streams of one epoch, one per purpose.
struct Streams {
    objects: ExpRng,
    learner: ExpRng,
    probe: ExpRng,
    independent: ExpRng,
    oracle: ExpRng,
}

impl Streams {
    fn new(seed: u64, epoch: u32) -> Self {
        let s = SeedStream::new(seed);
        let e = u64::from(epoch);
        Streams {
            objects: s.stream(e, Purpose::Objects),
            learner: s.stream(e, Purpose::Learner),
            probe: s.stream(e, Purpose::Probe),
            independent: s.stream(e, Purpose::IndependentTest),
            oracle: s.stream(e, Purpose::Oracle),
        }
    }
}

/// The object currently on the table and how it has gone so far.
struct Presentation {
    index: u32,
    dims: ObjectDims,
    attempts: usize,
    run: usize,
}

/// Runs one epoch of `kind` under `study`. Deterministic in (seed, epoch, kind): every
/// learner meets the same object sequence in a given epoch.
pub fn run_epoch(study: &SimStudy, kind: LearnerKind, epoch: u32, oracle: &dyn GraspOracle, objects: &dyn ObjectSource) -> EpochResult {
    let space = oracle.action_space();
    let mut learner = kind.build(&study.learner_params, &oracle.percept_names(), &space);
    let mut rng = Streams::new(study.seed, epoch);
    let schedule = learner.schedule();
    let mut out = EpochResult {
        learner: kind,
        epoch,
        hit: Vec::with_capacity(study.interactions),
        role_hits: schedule.iter().map(|&r| (r, Vec::with_capacity(study.interactions))).collect(),
        classified: Vec::with_capacity(study.interactions),
        classified_independent: Vec::with_capacity(study.interactions),
        records: Vec::new(),
    };
    let mut current = Presentation { index: 0, dims: objects.next_object(&mut rng.objects), attempts: 0, run: 0 };
    for interaction in 0..study.interactions as u32 {
        let percept = oracle.perceive(&current.dims, &mut rng.oracle);
        let record = |object, what, dims, percept: &Percept, action, predicted, attempt: Attempt| TrialRecord {
            learner: kind,
            epoch,
            interaction,
            object,
            kind: what,
            dims,
            percept: percept.clone(),
            action,
            predicted,
            success: attempt.outcome.is_success(),
            closing_extent_mm: attempt.closing_extent_mm,
        };
        let mut successes = 0usize;
        let mut test_case = None;
        for (slot, &role) in schedule.iter().enumerate() {
            let action = match role {
                Role::Test => learner.exploit(&percept, &space, &mut rng.learner),
                Role::Learn | Role::Explore => learner.select(&percept, &space, &mut rng.learner),
            };
            let predicted = learner.predict(&percept, &action);
            let attempt = oracle.attempt(&current.dims, &action, &mut rng.oracle);
            let success = attempt.outcome.is_success();
            if role.learns() {
                learner.observe(&percept, &action, attempt.outcome);
            }
            if role.counts_for_run() {
                current.run = if success { current.run + 1 } else { 0 };
            }
            if role == Role::Test {
                test_case = Some(predicts_success(predicted) == success);
            }
            successes += usize::from(success);
            out.role_hits[slot].1.push(success);
            out.records.push(record(current.index, RecordKind::Attempt(role), current.dims, &percept, action, predicted, attempt));
        }
        out.hit.push(successes as f64 / schedule.len() as f64);

        let correct = match test_case {
            Some(correct) => correct,
            None => {
                let action = learner.exploit(&percept, &space, &mut rng.probe);
                let predicted = learner.predict(&percept, &action);
                let attempt = oracle.attempt(&current.dims, &action, &mut rng.oracle);
                let correct = predicts_success(predicted) == attempt.outcome.is_success();
                out.records.push(record(current.index, RecordKind::Probe, current.dims, &percept, action, predicted, attempt));
                correct
            }
        };
        out.classified.push(correct);

        let dims = objects.next_object(&mut rng.independent);
        let seen = oracle.perceive(&dims, &mut rng.independent);
        let action = space.sample(&mut rng.independent);
        let predicted = learner.predict(&seen, &action);
        let attempt = oracle.attempt(&dims, &action, &mut rng.independent);
        out.classified_independent.push(predicts_success(predicted) == attempt.outcome.is_success());
        out.records.push(record(interaction, RecordKind::Independent, dims, &seen, action, predicted, attempt));

        current.attempts += 1;
        if current.attempts >= study.max_attempts_per_object || current.run >= study.successes_to_retire {
            current = Presentation { index: current.index + 1, dims: objects.next_object(&mut rng.objects), attempts: 0, run: 0 };
        }
    }
    out
}
