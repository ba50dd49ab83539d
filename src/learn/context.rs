//! What a learner is built from: the run's shared learner settings, the success rule a
//! clairvoyant learner may consult, the learner's context (percept names, action space,
//! epoch), and how a child learner's process is hosted.

use super::id3::Id3Params;
use super::sandbox::Isolation;
use super::{Action, ActionSpace, Learner, LearnerError, Percept};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// Settings shared by the learners (the paper's command-line flags `--ie-alpha`,
/// `--prune-alpha`); a spec's own keys override them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LearnerParams {
    /// Interval-estimation α (0.125 in the paper).
    pub ie_alpha: f64,
    /// The tree builder (pruning confidence 0.025 in the paper).
    pub tree: Id3Params,
}

impl LearnerParams {
    /// Rejects interval-estimation and pruning levels outside (0, 1), naming the field.
    pub fn check(&self) -> crate::Result<()> {
        let bad = |name: &str, value: f64, expected: &str| {
            Err(crate::Error::InvalidParam { name: name.into(), value: value.to_string(), expected: expected.into() })
        };
        if !(self.ie_alpha > 0.0 && self.ie_alpha < 1.0) {
            return bad("ie_alpha", self.ie_alpha, "a confidence level strictly between 0 and 1");
        }
        match self.tree.prune_confidence {
            Some(cf) if !(cf > 0.0 && cf < 1.0) => bad("tree.prune_confidence", cf, "a confidence factor strictly between 0 and 1"),
            _ => Ok(()),
        }
    }
}

impl Default for LearnerParams {
    fn default() -> Self {
        LearnerParams { ie_alpha: 0.125, tree: Id3Params::default() }
    }
}

/// A task's rule of success, for learners allowed to know it (the clairvoyant ceiling). An
/// oracle whose outcome is a function of what the learner perceives implements it.
pub trait SuccessRule: Send + Sync {
    /// The probability that `action` succeeds on an object perceived as `percept` (0 or 1
    /// for a deterministic rule).
    fn success_probability(&self, percept: &Percept, action: &Action) -> f64;

    /// How many evaluations a search should spend per choice where each one is costly (a
    /// physics trial per candidate action): a searcher then walks a coarse grid of the action
    /// space and a finer one within this budget. `None` (the default): evaluations are cheap.
    fn evaluation_budget(&self) -> Option<usize> {
        None
    }
}

/// Everything a learner is built from at the start of an epoch.
#[derive(Clone)]
pub struct LearnerContext<'a> {
    /// The perceptual attributes, in percept order: one name per value (an array field's
    /// values as `name[i,j]`, [`super::flat_names`]).
    pub percept_names: &'a [String],
    /// The percept's fields with their shapes and units ([`super::Field`]); a percept's values
    /// are theirs concatenated. Scalar fields of `percept_names` where the oracle has no arrays.
    pub percept_fields: &'a [super::Field],
    /// The allowed actions.
    pub space: &'a ActionSpace,
    /// The run's master seed (the learner's draws still come through the `rng` arguments).
    /// In-process learners see it; an `exec:` learner gets [`LearnerContext::nonce`] instead.
    pub seed: u64,
    /// An opaque number of this epoch ([`epoch_nonce`]): what an `exec:` learner's `hello`
    /// carries in place of the master seed and the epoch, to seed its own draws with.
    pub nonce: u64,
    /// The epoch (a fresh learner per epoch).
    pub epoch: u32,
    /// The task's id, when the run is a versioned task.
    pub task: Option<&'a str>,
    /// The shared tree and interval-estimation settings.
    pub params: &'a LearnerParams,
    /// The task's success rule, where one exists.
    pub success_rule: Option<Arc<dyn SuccessRule>>,
    /// Whether the protocol tells a learner that asks ([`Learner::wants_foresight`]), before
    /// each choice, the rule of success of the object as it lies then ([`Learner::foresee`]):
    /// the physics oracle's ceiling, where the percept alone does not fix the outcome.
    pub foresight: bool,
}

impl<'a> LearnerContext<'a> {
    /// The context of epoch `epoch` of a run with master seed `seed`, outside any task and
    /// without a success rule: percepts named `percept_names` (their fields `percept_fields`)
    /// and actions in `space`. The protocol, the Python API and tests start from it.
    pub fn of_epoch(
        percept_names: &'a [String],
        percept_fields: &'a [super::Field],
        space: &'a ActionSpace,
        params: &'a LearnerParams,
        seed: u64,
        epoch: u32,
    ) -> Self {
        LearnerContext {
            percept_names,
            percept_fields,
            space,
            seed,
            nonce: epoch_nonce(seed, epoch),
            epoch,
            task: None,
            params,
            success_rule: None,
            foresight: false,
        }
    }
}

/// How a run hosts its learners: the task id sent in `hello`, how long a child process may
/// take to answer, and where its stderr goes. Not part of a spec's identity.
#[derive(Debug, Clone, PartialEq)]
pub struct HostSettings {
    /// The task's id, when the run is a versioned task.
    pub task: Option<String>,
    /// Longest wait for one answer of a child process (`--learner-timeout`).
    pub timeout: Duration,
    /// Folder receiving each child process's stderr, one file per epoch; `None` discards it.
    pub stderr_dir: Option<PathBuf>,
    /// The thread count a child process's maths libraries start with (`--learner-threads`,
    /// default 1: graspbench already runs epochs in parallel, one child each), set in the
    /// variables of [`crate::learn::exec::THREAD_VARIABLES`] the user has not set; `None`
    /// leaves the child's environment as it is.
    pub child_threads: Option<u32>,
    /// Whether a child is isolated ([`crate::learn::sandbox`]).
    pub isolation: Isolation,
    /// What an isolated child must not reach: the run's folder, the graspbench binary.
    pub protected: Vec<PathBuf>,
    /// The schedule the task fixes for every learner, if it does: a child's `select`
    /// messages then carry the task's roles, whatever its `hello` answer declared.
    pub schedule: Option<Vec<super::Role>>,
}

/// The nonce of epoch `epoch` of master seed `seed`: 53 bits of blake3's key derivation
/// over both (53, so that every JSON reader holds it exactly). The same run gives the same
/// nonces, so an `exec:` learner that seeds its draws with it is reproducible; it does not
/// tell the learner the seed or the epoch (short of searching seeds and epochs through this
/// public function, which is why the evaluation seeds are the ones verdicts rest on).
pub fn epoch_nonce(seed: u64, epoch: u32) -> u64 {
    let mut bytes = [0u8; 12];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8..].copy_from_slice(&epoch.to_le_bytes());
    let key = blake3::derive_key("graspbench learner epoch nonce v1", &bytes);
    let mut head = [0u8; 8];
    head.copy_from_slice(&key[..8]);
    u64::from_le_bytes(head) & ((1 << 53) - 1)
}

impl Default for HostSettings {
    fn default() -> Self {
        HostSettings {
            task: None,
            timeout: Duration::from_secs(30),
            stderr_dir: None,
            child_threads: Some(1),
            isolation: Isolation::None,
            protected: super::sandbox::protected_paths(None),
            schedule: None,
        }
    }
}

/// A builder of learners from a context.
pub type Factory = Arc<dyn Fn(&LearnerContext) -> Result<Box<dyn Learner>, LearnerError> + Send + Sync>;
