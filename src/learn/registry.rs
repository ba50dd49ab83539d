//! The one place that maps learner names to types. A new learner is a new type plus one
//! variant and one line in [`LearnerKind::build`].

use super::baselines::{OpenLoop, RandomLearner};
use super::id3::Id3Params;
use super::ie_id3::{IeId3, IeId3Params};
use super::{ActionSpace, Learner};
use serde::{Deserialize, Serialize};

/// The learners graspbench knows, by their results-file key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
#[value(rename_all = "snake_case")]
pub enum LearnerKind {
    /// Interval Estimation over an ID3 tree (the paper's method).
    IeId3,
    /// Open-loop alternating exploration and greedy test (the paper's baseline).
    OpenLoop,
    /// Uniformly random actions.
    Random,
}

impl LearnerKind {
    /// Every learner, in the order reports list them.
    pub const ALL: [LearnerKind; 3] = [LearnerKind::IeId3, LearnerKind::OpenLoop, LearnerKind::Random];

    /// The key used in results files and on the command line.
    pub fn key(self) -> &'static str {
        match self {
            LearnerKind::IeId3 => "ie_id3",
            LearnerKind::OpenLoop => "open_loop",
            LearnerKind::Random => "random",
        }
    }

    /// The label used in figures.
    pub fn label(self) -> &'static str {
        match self {
            LearnerKind::IeId3 => "IE-ID3",
            LearnerKind::OpenLoop => "open loop",
            LearnerKind::Random => "random",
        }
    }

    /// A fresh learner of this kind.
    pub fn build(self, params: &LearnerParams, percept_names: &[String], space: &ActionSpace) -> Box<dyn Learner> {
        match self {
            LearnerKind::IeId3 => Box::new(IeId3::new(IeId3Params { alpha: params.ie_alpha, tree: params.tree }, percept_names, space)),
            LearnerKind::OpenLoop => Box::new(OpenLoop::new(params.tree, percept_names, space)),
            LearnerKind::Random => Box::new(RandomLearner::default()),
        }
    }
}

/// Settings shared by the learners.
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
