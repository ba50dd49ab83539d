//! Learners of grasp success over the joint perception–action space.
//!
//! A learner sees a percept `P` (named real attributes, e.g. the object's h, w, l), chooses
//! an action `A` inside an [`ActionSpace`] (e.g. approach angles θ, φ), and is told the
//! binary [`Outcome`] and the grasp's graded quality ([`Learner::observe_graded`]). Every learner implements [`Learner`]; protocols only call its
//! methods and never ask which kind it is. Learners are chosen by a [`LearnerSpec`]: a
//! built-in name with parameters (`ie_id3:alpha=0.05`), a child process speaking the
//! JSON-lines protocol (`exec:CMD ARGS…`, see [`exec`]), or a library user's own factory
//! ([`LearnerSpec::custom`]); no enum needs editing to add one.
//!
//! A learner may fail (a child process can crash or answer nonsense), so its methods return
//! [`LearnerError`]; the protocol turns that into a failed epoch, never a corrupt result.

pub use builtins::{BuiltinInfo, KeyInfo};
pub use checks::{check_action, check_probability, excerpt, LearnerError};
pub use context::{epoch_nonce, Factory, HostSettings, LearnerContext, LearnerParams, SuccessRule};
pub use dataset::Dataset;
pub use fields::{
    action_spec, decode_f32, encode_percept, flat_names, logged_names, logged_values, percept_spec, scalar_fields, unit_of, v1_refusal,
    values_len, Field, JSON_MAX_VALUES,
};
pub use id3::{prune, Id3Params, Tree, TreeNode};
pub use interval::{wilson_interval, wilson_upper, z_two_sided};
pub use sandbox::{learner_build, Isolation, IsolationReport};
pub use spec::LearnerSpec;

pub mod bandits;
pub mod baselines;
mod builtins;
mod checks;
mod child_env;
pub mod clairvoyant;
mod context;
pub mod csv_data;
mod dataset;
pub mod exec;
mod fields;
pub mod id3;
pub mod ie_id3;
pub mod ie_regtree;
pub mod interval;
pub mod kernel_beta;
pub mod knn_ci;
pub mod sandbox;
mod spec;

use crate::seed::ExpRng;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// What the robot perceives of the object: one real value per perceptual attribute.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Percept(pub Vec<f64>);

/// The action parameters chosen by the learner, in the order of the [`ActionSpace`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Action(pub Vec<f64>);

/// The result of one grasp attempt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Outcome {
    /// The grasp failed.
    Failure,
    /// The grasp succeeded.
    Success,
}

impl Outcome {
    /// `true` for [`Outcome::Success`].
    pub fn is_success(self) -> bool {
        self == Outcome::Success
    }
    /// From a boolean success flag.
    pub fn from_success(success: bool) -> Self {
        if success {
            Outcome::Success
        } else {
            Outcome::Failure
        }
    }
}

/// One observation (P, A, O).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Exemplar {
    /// What was perceived.
    pub percept: Percept,
    /// What was done.
    pub action: Action,
    /// What happened.
    pub outcome: Outcome,
}

/// The names of the perceptual attributes, in percept order (e.g. `["h_mm", "w_mm", "l_mm"]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptSchema {
    /// Attribute names with their unit as a suffix.
    pub names: Vec<String>,
}

/// The box of allowed actions: one closed interval per action attribute.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionSpace {
    /// Attribute names with their unit as a suffix (e.g. `theta_deg`).
    pub names: Vec<String>,
    /// Lower bound of each attribute.
    pub low: Vec<f64>,
    /// Upper bound of each attribute.
    pub high: Vec<f64>,
}

impl ActionSpace {
    /// A space from `(name, low, high)` triples.
    pub fn new(dims: &[(&str, f64, f64)]) -> Self {
        ActionSpace {
            names: dims.iter().map(|d| d.0.to_string()).collect(),
            low: dims.iter().map(|d| d.1).collect(),
            high: dims.iter().map(|d| d.2).collect(),
        }
    }

    /// Number of action attributes.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// A uniform draw from the whole space.
    pub fn sample(&self, rng: &mut ExpRng) -> Action {
        self.sample_in(&self.low, &self.high, rng)
    }

    /// A uniform draw from the box `[low, high]` clipped to the space. Where the clipped
    /// interval is empty or a point, that attribute takes the clipped lower bound.
    pub fn sample_in(&self, low: &[f64], high: &[f64], rng: &mut ExpRng) -> Action {
        let values = (0..self.dim())
            .map(|i| {
                let lo = low[i].max(self.low[i]);
                let hi = high[i].min(self.high[i]);
                if hi > lo {
                    rng.random_range(lo..hi)
                } else {
                    lo.min(self.high[i])
                }
            })
            .collect();
        Action(values)
    }

    /// The probability density of a uniform draw from the box `[low, high]` clipped to the
    /// space (per unit of every action attribute), as [`sample_in`](Self::sample_in) makes it;
    /// `None` where the clipped box is flat in some attribute (a point mass has no density).
    pub fn uniform_density_in(&self, low: &[f64], high: &[f64]) -> Option<f64> {
        let mut volume = 1.0;
        for i in 0..self.dim() {
            let width = high[i].min(self.high[i]) - low[i].max(self.low[i]);
            if width.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            volume *= width;
        }
        Some(1.0 / volume)
    }

    /// `true` when `action` lies inside the space.
    pub fn contains(&self, action: &Action) -> bool {
        action.0.len() == self.dim() && action.0.iter().enumerate().all(|(i, &a)| a >= self.low[i] && a <= self.high[i])
    }
}

/// How an attempt within one interaction is used, as declared by a learner's
/// [`Learner::schedule`]. The protocol treats roles, never learner kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Chosen by [`Learner::select`], learned from, and counted for performance and for the
    /// run of successes that retires an object (IE-ID3, random).
    Learn,
    /// Chosen by [`Learner::select`] and learned from, but not counted in the run of
    /// successes (open loop's random exploration action).
    Explore,
    /// Chosen by [`Learner::exploit`] and not learned from; counted for performance and the
    /// run of successes, and it is the interaction's classification case (open loop's test).
    Test,
}

impl Role {
    /// The role's name in schedules, the protocol's messages and results (`learn`).
    pub fn key(self) -> &'static str {
        match self {
            Role::Learn => "learn",
            Role::Explore => "explore",
            Role::Test => "test",
        }
    }

    /// Inverse of [`key`](Self::key).
    pub fn from_key(key: &str) -> Option<Role> {
        [Role::Learn, Role::Explore, Role::Test].into_iter().find(|r| r.key() == key)
    }

    /// Whether the outcome of an attempt in this role is fed back to the learner.
    pub fn learns(self) -> bool {
        matches!(self, Role::Learn | Role::Explore)
    }
    /// Whether the attempt counts toward the run of successes that retires an object.
    pub fn counts_for_run(self) -> bool {
        matches!(self, Role::Learn | Role::Test)
    }
}

/// The schedule of a learner hosted elsewhere (a child process, a Python object), and which
/// slot its next [`Learner::select`] fills: the protocol calls select once per non-test slot,
/// in order, so the host can tell the learner its role.
#[derive(Debug, Clone, PartialEq)]
pub struct HostedSchedule {
    roles: Vec<Role>,
    selects: usize,
}

impl HostedSchedule {
    /// A schedule of `roles` (non-empty), before the first select.
    pub fn new(roles: Vec<Role>) -> Self {
        HostedSchedule { roles, selects: 0 }
    }

    /// The attempts of one interaction, in order.
    pub fn roles(&self) -> &[Role] {
        &self.roles
    }

    /// The role of the next select (`Learn` or `Explore`), counting it.
    pub fn next_select(&mut self) -> Role {
        let selecting: Vec<Role> = self.roles.iter().copied().filter(|r| *r != Role::Test).collect();
        let role = match selecting.get(self.selects % selecting.len().max(1)) {
            Some(Role::Explore) => Role::Explore,
            _ => Role::Learn,
        };
        self.selects += 1;
        role
    }
}

/// An active learner of grasp success.
///
/// The protocol calls, per interaction: for each role in [`schedule`](Learner::schedule),
/// [`select`](Learner::select) (or [`exploit`](Learner::exploit) for [`Role::Test`]), runs
/// the attempt, and calls [`observe`](Learner::observe) for the roles that learn; at the end
/// of the epoch, [`end`](Learner::end). All randomness comes in through `rng`, so a learner is
/// deterministic given its stream. Every method may fail (a learner in another process can
/// crash or lie); a failure ends that learner's epoch and nothing else.
pub trait Learner: Send {
    /// The learner's own name (e.g. `ie_id3`; a child process says its name in `hello`).
    fn name(&self) -> &str;

    /// The attempts of one interaction, in order. Most learners make one [`Role::Learn`]
    /// attempt; open loop makes an exploration and a test attempt.
    fn schedule(&self) -> &[Role] {
        &[Role::Learn]
    }

    /// The action to try next on an object perceived as `percept`.
    fn select(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError>;

    /// Records the outcome of an attempt (for the roles that learn).
    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) -> Result<(), LearnerError>;

    /// Records the outcome of an attempt with its graded quality in [0, 1] (the physics
    /// trial's load ramp; the outcome as 0 or 1 where the oracle grades nothing finer). The
    /// protocol calls this one; a learner that learns from the quality overrides it, every
    /// other learner keeps this default, which forwards to [`observe`](Learner::observe).
    fn observe_graded(&mut self, percept: &Percept, action: &Action, outcome: Outcome, quality: f64) -> Result<(), LearnerError> {
        let _ = quality;
        self.observe(percept, action, outcome)
    }

    /// The learner's estimate of the probability that `action` succeeds on `percept`.
    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError>;

    /// The learner's best guess without exploration: for tree learners, an action drawn
    /// in the feasible leaf with the highest raw success rate. Used for test actions and
    /// the classification probe.
    fn exploit(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError>;

    /// The propensity of the last [`select`](Learner::select) or
    /// [`exploit`](Learner::exploit): the probability density (per unit of every action
    /// attribute) with which the learner's policy drew that action, for off-policy estimators
    /// replaying a log; `None` where the learner does not know it.
    fn propensity(&self) -> Option<f64> {
        None
    }

    /// Number of exemplars learned so far.
    fn n_observed(&self) -> usize;

    /// Whether the learner is to be told, before each choice and prediction, the rule of
    /// success of the object as it lies then ([`foresee`](Learner::foresee)). Only the
    /// clairvoyant ceiling asks: no learner being benchmarked may.
    fn wants_foresight(&self) -> bool {
        false
    }

    /// The rule of success of the object the next choice is for (given only to a learner that
    /// [wants it](Learner::wants_foresight), by oracles that have one).
    fn foresee(&mut self, rule: Arc<dyn SuccessRule>) {
        let _ = rule;
    }

    /// The epoch is over: release what the learner holds (a child process exits).
    fn end(&mut self) -> Result<(), LearnerError> {
        Ok(())
    }
}

/// The decision rule for classification: a learner predicts success when its estimated
/// probability is strictly above one half (a tied leaf predicts failure, the commoner class
/// of random grasps).
pub fn predicts_success(probability: f64) -> bool {
    probability > 0.5
}
