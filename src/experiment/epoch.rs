//! THE protocol loop, written once: a fresh learner meets a stream of objects, makes the
//! attempts its schedule asks for, and every attempt is recorded.

use super::stream::{ObjectStream, Retirement};
use crate::error::{Error, Result};
use crate::learn::{predicts_success, Action, ActionSpace, LearnerContext, LearnerError, LearnerParams, LearnerSpec, Percept, Role};
use crate::objects::{ObjectDims, ObjectSource, TableObject};
use crate::oracle::{Attempt, GraspOracle, Sight};
use crate::seed::{ExpRng, Purpose, SeedStream};
use serde::{Deserialize, Serialize};

/// The rules of one epoch, shared by every study: its length, when an object is replaced,
/// and which scoring attempts run beside the learner's own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Protocol {
    /// Master seed of every random stream.
    pub seed: u64,
    /// Interactions per epoch.
    pub interactions: usize,
    /// An object is replaced after this many interactions...
    pub max_attempts_per_object: usize,
    /// ...or after this many consecutive successes of the counted attempts.
    pub successes_to_retire: usize,
    /// Whether learners without a test attempt make the greedy classification probe each
    /// interaction (section 3.4's classification test; one more grasp per interaction).
    pub classification_probe: bool,
    /// Whether each interaction also scores a case of the independent uniform stream (one
    /// more grasp per interaction).
    pub independent_test: bool,
    /// The learners' settings.
    pub learner_params: LearnerParams,
    /// The schedule every learner plays, where the task fixes it ([`super::TaskRules`]);
    /// `None`: each learner's own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<Vec<Role>>,
}

impl Protocol {
    /// When an object is replaced.
    pub fn retirement(&self) -> Retirement {
        Retirement { max_attempts: self.max_attempts_per_object, successes_to_retire: self.successes_to_retire }
    }
}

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
            RecordKind::Attempt(role) => role.key(),
            RecordKind::Probe => "probe",
            RecordKind::Independent => "independent",
        }
    }

    /// Inverse of [`key`](Self::key).
    pub fn from_key(key: &str) -> Option<Self> {
        Some(match key {
            "probe" => RecordKind::Probe,
            "independent" => RecordKind::Independent,
            _ => RecordKind::Attempt(Role::from_key(key)?),
        })
    }
}

/// One row of `trials.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Which learner.
    pub learner: LearnerSpec,
    /// Epoch index.
    pub epoch: u32,
    /// Interaction index within the epoch (0-based).
    pub interaction: u32,
    /// Index of the object within the epoch's stream (independent cases: the interaction).
    pub object: u32,
    /// What the attempt was for.
    pub kind: RecordKind,
    /// The object's name.
    pub object_name: std::sync::Arc<str>,
    /// The true object.
    pub dims: ObjectDims,
    /// What the learner perceived: its scalar fields ([`crate::learn::logged_values`]; a
    /// range image or points are not logged, the true object is).
    pub percept: Percept,
    /// The action tried.
    pub action: Action,
    /// The learner's predicted success probability for this action, before the attempt.
    pub predicted: f64,
    /// The density with which the policy that chose the action drew it (the learner's, or the
    /// uniform stream's for independent cases), where known: for off-policy evaluation.
    pub propensity: Option<f64>,
    /// Whether the grasp succeeded.
    pub success: bool,
    /// How the attempt ended (`Success` or the oracle's failure mode).
    pub mode: std::sync::Arc<str>,
    /// The oracle's extent along the closing axis, mm.
    pub closing_extent_mm: f64,
    /// Distance of the perceived centroid from the true one, mm (oracles with a scene).
    pub centroid_error_mm: Option<f64>,
    /// Angle between the perceived and the true w axis, degrees (oracles with a scene).
    pub yaw_error_deg: Option<f64>,
    /// Whether the superquadric fit succeeded (perception by scan only).
    pub fitted: Option<bool>,
    /// The grasp's quality in [0, 1] ([`crate::oracle::Attempt::quality`]; absent from
    /// records written before it existed: 0).
    #[serde(default)]
    pub quality: f64,
}

/// Everything one epoch of one learner produced (serialisable, so a run can checkpoint it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochResult {
    /// Which learner.
    pub learner: LearnerSpec,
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
    /// Per interaction, whether the greedy grasp succeeded: the learner's test action where
    /// its schedule has one (open loop), else the classification probe (empty when neither
    /// ran). The paper's 250-interaction counts are counts of these successes.
    pub greedy: Vec<bool>,
    /// Per interaction, the name of the object its scheduled attempts met.
    #[serde(default)]
    pub objects: Vec<std::sync::Arc<str>>,
    /// How many attempts the epoch made: its records, counted still once they are taken out.
    #[serde(default)]
    pub attempts: usize,
    /// Every attempt, in order; empty once [taken out](Self::take_records), as a run does to
    /// stream them to its `trials.csv` when the epoch ends, keeping only the rest (whose size
    /// grows with the interactions, not with the attempts' records).
    pub records: Vec<TrialRecord>,
}

impl EpochResult {
    /// Takes the records out, leaving every summary of the epoch ([`attempts`](Self::attempts)
    /// still counts them).
    pub fn take_records(&mut self) -> Vec<TrialRecord> {
        std::mem::take(&mut self.records)
    }
}

/// The random streams of one epoch, one per purpose (the objects' stream is the
/// [`ObjectStream`]'s own).
struct Streams {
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
            learner: s.stream(e, Purpose::Learner),
            probe: s.stream(e, Purpose::Probe),
            independent: s.stream(e, Purpose::IndependentTest),
            oracle: s.stream(e, Purpose::Oracle),
        }
    }
}

/// Runs one epoch of `kind` under `protocol`. Deterministic in (seed, epoch, kind): every
/// learner meets the same object sequence in a given epoch. A learner that fails (cannot be
/// built, answers nonsense, crashes) fails the epoch with an error naming the learner, the
/// epoch and the op.
pub fn run_epoch(
    protocol: &Protocol,
    kind: &LearnerSpec,
    epoch: u32,
    oracle: &dyn GraspOracle,
    objects: &dyn ObjectSource,
) -> Result<EpochResult> {
    run_epoch_with(protocol, kind, epoch, oracle, objects, &|| {})
}

/// [`run_epoch`], calling `tick` after every interaction (for progress bars).
pub fn run_epoch_with(
    protocol: &Protocol,
    kind: &LearnerSpec,
    epoch: u32,
    oracle: &dyn GraspOracle,
    objects: &dyn ObjectSource,
    tick: &(dyn Fn() + Sync),
) -> Result<EpochResult> {
    let space = oracle.action_space();
    let fail = |cause: LearnerError| Error::Learner { learner: kind.key().to_string(), epoch, cause: Box::new(cause) };
    let percept_names = oracle.percept_names();
    let percept_fields = oracle.percept_fields();
    let context = LearnerContext {
        task: kind.settings().task.as_deref(),
        success_rule: oracle.success_rule(),
        foresight: oracle.foresees(),
        ..LearnerContext::of_epoch(&percept_names, &percept_fields, &space, &protocol.learner_params, protocol.seed, epoch)
    };
    let mut learner = kind.build(&context).map_err(fail)?;
    let mut rng = Streams::new(protocol.seed, epoch);
    let schedule = protocol.schedule.clone().unwrap_or_else(|| learner.schedule().to_vec());
    let n = protocol.interactions;
    let mut out = EpochResult {
        learner: kind.clone(),
        epoch,
        hit: Vec::with_capacity(n),
        role_hits: schedule.iter().map(|&r| (r, Vec::with_capacity(n))).collect(),
        classified: Vec::with_capacity(n),
        classified_independent: Vec::with_capacity(n),
        greedy: Vec::with_capacity(n),
        objects: Vec::with_capacity(n),
        attempts: 0,
        records: Vec::new(),
    };
    let mut current =
        ObjectStream::new(objects, SeedStream::new(protocol.seed).stream(u64::from(epoch), Purpose::Objects), protocol.retirement());
    for interaction in 0..n as u32 {
        let record = |object: u32, what, table: &TableObject, sight: &Sight, (action, propensity), predicted, attempt: Attempt| {
            let (centroid_error_mm, yaw_error_deg) = match (sight.frame, sight.true_frame) {
                (Some(seen), Some(truth)) => {
                    // A fitted frame is canonical (w the shorter horizontal extent).
                    let truth = if table.dims.w_mm > table.dims.l_mm { truth.turned_quarter() } else { truth };
                    let (d, yaw) = seen.error_to(&truth);
                    (Some(d * 1e3), Some(yaw))
                }
                _ => (None, None),
            };
            TrialRecord {
                learner: kind.clone(),
                epoch,
                interaction,
                object,
                kind: what,
                object_name: table.name.clone(),
                dims: table.dims,
                percept: crate::learn::logged_values(&percept_fields, &sight.percept),
                action,
                predicted,
                propensity,
                success: attempt.outcome.is_success(),
                mode: attempt.mode.into(),
                closing_extent_mm: attempt.closing_extent_mm,
                centroid_error_mm,
                yaw_error_deg,
                fitted: sight.fitted,
                quality: attempt.quality,
            }
        };
        out.objects.push(current.object().name.clone());
        let mut successes = 0usize;
        let mut test_case = None;
        for (slot, &role) in schedule.iter().enumerate() {
            // Each attempt finds the object put back on the table and scans it again (the
            // paper's protocol, step 1).
            let sight = oracle.perceive(current.object(), &mut rng.oracle);
            if sight.failure.is_some() {
                // Nothing perceived, nothing tried and nothing learned: a failed attempt.
                if role.counts_for_run() {
                    current.counted(false);
                }
                if role == Role::Test {
                    test_case = Some(false);
                    out.greedy.push(false);
                }
                out.role_hits[slot].1.push(false);
                out.records.push(record(
                    current.index(),
                    RecordKind::Attempt(role),
                    current.object(),
                    &sight,
                    (unseen(&space), None),
                    f64::NAN,
                    Attempt::perception_failed(),
                ));
                continue;
            }
            let percept = &sight.percept;
            foresee(learner.as_mut(), oracle, current.object(), &sight);
            let action = match role {
                Role::Test => learner.exploit(percept, &space, &mut rng.learner),
                Role::Learn | Role::Explore => learner.select(percept, &space, &mut rng.learner),
            }
            .map_err(fail)?;
            let propensity = learner.propensity();
            let predicted = learner.predict(percept, &action).map_err(fail)?;
            let attempt = oracle.attempt_at(next_index(&out), current.object(), &sight, &action, &mut rng.oracle);
            let success = attempt.outcome.is_success();
            if role.learns() {
                learner.observe_graded(percept, &action, attempt.outcome, attempt.quality).map_err(fail)?;
            }
            if role.counts_for_run() {
                current.counted(success);
            }
            if role == Role::Test {
                test_case = Some(predicts_success(predicted) == success);
                out.greedy.push(success);
            }
            successes += usize::from(success);
            out.role_hits[slot].1.push(success);
            out.records.push(record(
                current.index(),
                RecordKind::Attempt(role),
                current.object(),
                &sight,
                (action, propensity),
                predicted,
                attempt,
            ));
        }
        out.hit.push(successes as f64 / schedule.len() as f64);

        match test_case {
            Some(correct) => out.classified.push(correct),
            None if protocol.classification_probe => {
                // Every draw of the probe, its placement and scan included, comes from the
                // probe stream, so probing never shifts the learner's own attempts.
                let sight = oracle.perceive(current.object(), &mut rng.probe);
                if sight.failure.is_some() {
                    out.classified.push(false);
                    out.greedy.push(false);
                    out.records.push(record(
                        current.index(),
                        RecordKind::Probe,
                        current.object(),
                        &sight,
                        (unseen(&space), None),
                        f64::NAN,
                        Attempt::perception_failed(),
                    ));
                } else {
                    foresee(learner.as_mut(), oracle, current.object(), &sight);
                    let action = learner.exploit(&sight.percept, &space, &mut rng.probe).map_err(fail)?;
                    let propensity = learner.propensity();
                    let predicted = learner.predict(&sight.percept, &action).map_err(fail)?;
                    let attempt = oracle.attempt_at(next_index(&out), current.object(), &sight, &action, &mut rng.probe);
                    out.classified.push(predicts_success(predicted) == attempt.outcome.is_success());
                    out.greedy.push(attempt.outcome.is_success());
                    out.records.push(record(
                        current.index(),
                        RecordKind::Probe,
                        current.object(),
                        &sight,
                        (action, propensity),
                        predicted,
                        attempt,
                    ));
                }
            }
            None => {}
        }

        if protocol.independent_test {
            let table = objects.next_object(&mut rng.independent);
            let sight = oracle.perceive(&table, &mut rng.independent);
            if sight.failure.is_some() {
                out.classified_independent.push(false);
                out.records.push(record(
                    interaction,
                    RecordKind::Independent,
                    &table,
                    &sight,
                    (unseen(&space), None),
                    f64::NAN,
                    Attempt::perception_failed(),
                ));
            } else {
                let action = space.sample(&mut rng.independent);
                foresee(learner.as_mut(), oracle, &table, &sight);
                let predicted = learner.predict(&sight.percept, &action).map_err(fail)?;
                let attempt = oracle.attempt_at(next_index(&out), &table, &sight, &action, &mut rng.independent);
                out.classified_independent.push(predicts_success(predicted) == attempt.outcome.is_success());
                let uniform = space.uniform_density_in(&space.low, &space.high);
                out.records.push(record(interaction, RecordKind::Independent, &table, &sight, (action, uniform), predicted, attempt));
            }
        }

        current.end_interaction(objects);
        tick();
    }
    learner.end().map_err(fail)?;
    out.attempts = out.records.len();
    Ok(out)
}

/// Tells a learner that [wants it](crate::learn::Learner::wants_foresight) the rule of success
/// of `object` as it lies and was seen, before it chooses or predicts for it (the ceiling).
fn foresee(learner: &mut dyn crate::learn::Learner, oracle: &dyn GraspOracle, object: &TableObject, sight: &Sight) {
    if learner.wants_foresight() {
        if let Some(rule) = oracle.situation_rule(object, sight) {
            learner.foresee(rule);
        }
    }
}

/// The index of the record the next attempt becomes: its identity within the epoch, which
/// the oracle is told ([`GraspOracle::attempt_at`]).
fn next_index(out: &EpochResult) -> u32 {
    u32::try_from(out.records.len()).expect("invariant: an epoch has fewer than 2^32 records")
}

/// The action recorded for an attempt that was never made (its object was not perceived).
fn unseen(space: &ActionSpace) -> Action {
    Action(vec![f64::NAN; space.names.len()])
}
