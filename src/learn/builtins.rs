//! The built-in learners, as data: each one's name, figure label, parameters (with the
//! values they accept) and builder, and the parsing of a spec's `key=value` list against a
//! built-in's parameters. `LearnerSpec::builtins` lists them; adding one is one entry here.

use super::bandits::{ThompsonTree, UcbGrid, UcbGridParams};
use super::baselines::{OpenLoop, RandomLearner};
use super::checks::LearnerError;
use super::clairvoyant::Clairvoyant;
use super::context::LearnerContext;
use super::id3::Id3Params;
use super::ie_id3::{IeId3, IeId3Params};
use super::ie_regtree::{IeRegTree, IeRegTreeParams};
use super::kernel_beta::{KernelBeta, KernelBetaParams};
use super::knn_ci::{KnnCi, KnnCiParams};
use super::Learner;

/// The values a built-in parameter accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Range {
    /// Strictly between 0 and 1.
    Open01,
    /// Strictly positive and finite.
    Positive,
    /// An integer in `[lo, hi]`.
    Count(u32, u32),
}

impl Range {
    /// `Err(what would be accepted)` when `v` is out of range.
    fn check(self, v: f64) -> Result<(), String> {
        let ok = match self {
            Range::Open01 => v > 0.0 && v < 1.0,
            Range::Positive => v.is_finite() && v > 0.0,
            Range::Count(lo, hi) => v.fract() == 0.0 && v >= f64::from(lo) && v <= f64::from(hi),
        };
        ok.then_some(()).ok_or_else(|| match self {
            Range::Open01 => "a number strictly between 0 and 1".to_string(),
            Range::Positive => "a finite number above 0".to_string(),
            Range::Count(lo, hi) => format!("a whole number from {lo} to {hi}"),
        })
    }
}

/// A parameter of a built-in learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyInfo {
    /// Its name in a spec (`alpha`).
    pub name: &'static str,
    /// What it sets, with its default.
    pub doc: &'static str,
    range: Range,
}

/// The parameter values given in a spec.
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct Values(pub(super) Vec<(&'static str, f64)>);

impl Values {
    fn get(&self, key: &str) -> Option<f64> {
        self.0.iter().find(|(k, _)| *k == key).map(|&(_, v)| v)
    }
    fn or(&self, key: &str, default: f64) -> f64 {
        self.get(key).unwrap_or(default)
    }
    /// The shared tree settings with `prune` overriding the pruning confidence.
    fn tree(&self, ctx: &LearnerContext) -> Id3Params {
        let mut tree = ctx.params.tree;
        if let Some(cf) = self.get("prune") {
            tree.prune_confidence = Some(cf);
        }
        tree
    }
}

pub(super) type BuildFn = fn(&Values, &LearnerContext) -> Result<Box<dyn Learner>, String>;

/// A built-in learner: its name, figure label, parameters and builder.
#[derive(Clone, Copy)]
pub struct BuiltinInfo {
    /// The name in specs and results (`ie_id3`).
    pub name: &'static str,
    /// The label in figures (`IE-ID3`).
    pub label: &'static str,
    /// One sentence on what it does.
    pub doc: &'static str,
    /// Its parameters.
    pub keys: &'static [KeyInfo],
    pub(super) build: BuildFn,
}

impl std::fmt::Debug for BuiltinInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BuiltinInfo").field("name", &self.name).finish_non_exhaustive()
    }
}

const PRUNE: KeyInfo =
    KeyInfo { name: "prune", doc: "C4.5 pruning confidence (default: the run's --prune-alpha, 0.025)", range: Range::Open01 };

pub(super) const BUILTINS: &[BuiltinInfo] = &[
    BuiltinInfo {
        name: "ie_id3",
        label: "IE-ID3",
        doc: "Interval Estimation over an ID3 tree of the joint perception–action space (the paper's method)",
        keys: &[
            KeyInfo { name: "alpha", doc: "interval-estimation α (default: the run's --ie-alpha, 0.125)", range: Range::Open01 },
            PRUNE,
        ],
        build: |v, ctx| {
            let params = IeId3Params { alpha: v.or("alpha", ctx.params.ie_alpha), tree: v.tree(ctx) };
            Ok(Box::new(IeId3::new(params, ctx.percept_names, ctx.space)))
        },
    },
    BuiltinInfo {
        name: "open_loop",
        label: "open loop",
        doc: "alternating random exploration and a greedy test on the same tree (the paper's baseline)",
        keys: &[PRUNE],
        build: |v, ctx| Ok(Box::new(OpenLoop::new(v.tree(ctx), ctx.percept_names, ctx.space))),
    },
    BuiltinInfo {
        name: "random",
        label: "random",
        doc: "uniformly random actions",
        keys: &[],
        build: |_, _| Ok(Box::new(RandomLearner::default())),
    },
    BuiltinInfo {
        name: "thompson_tree",
        label: "Thompson tree",
        doc: "Beta-posterior (Thompson) sampling over the same tree's feasible leaves",
        keys: &[
            PRUNE,
            KeyInfo { name: "prior_a", doc: "Beta prior successes (default 1)", range: Range::Positive },
            KeyInfo { name: "prior_b", doc: "Beta prior failures (default 1)", range: Range::Positive },
        ],
        build: |v, ctx| {
            let prior = (v.or("prior_a", 1.0), v.or("prior_b", 1.0));
            Ok(Box::new(ThompsonTree::new(v.tree(ctx), prior, ctx.percept_names, ctx.space)))
        },
    },
    BuiltinInfo {
        name: "ucb_grid",
        label: "UCB grid",
        doc: "UCB1 over a fixed grid of action cells per percept cell",
        keys: &[
            KeyInfo { name: "bins", doc: "action cells per action attribute (default 6)", range: Range::Count(1, 64) },
            KeyInfo { name: "percept_cell", doc: "width of a percept cell, in the percept's units (default 15)", range: Range::Positive },
            KeyInfo { name: "c", doc: "exploration constant of UCB1 (default √2)", range: Range::Positive },
        ],
        build: |v, ctx| {
            let params = UcbGridParams {
                bins: v.or("bins", 6.0) as usize,
                percept_cell: v.or("percept_cell", 15.0),
                c: v.or("c", std::f64::consts::SQRT_2),
            };
            Ok(Box::new(UcbGrid::new(params, ctx.space)))
        },
    },
    BuiltinInfo {
        name: "kernel_beta",
        label: "kernel Beta",
        doc: "kernel-smoothed Beta posterior with an upper confidence bound (after Montesano & Lopes 2012)",
        keys: &[
            KeyInfo {
                name: "bandwidth",
                doc: "kernel width over the actions, as a fraction of each range (default 0.1)",
                range: Range::Positive,
            },
            KeyInfo {
                name: "percept_bandwidth",
                doc: "kernel width over the percepts, in their units (default 10)",
                range: Range::Positive,
            },
            KeyInfo { name: "alpha", doc: "confidence of the upper bound (default 0.125, as IE-ID3)", range: Range::Open01 },
            KeyInfo { name: "candidates", doc: "candidate actions scored per choice (default 64)", range: Range::Count(1, 100_000) },
        ],
        build: |v, ctx| {
            let params = KernelBetaParams {
                bandwidth: v.or("bandwidth", 0.1),
                percept_bandwidth: v.or("percept_bandwidth", 10.0),
                alpha: v.or("alpha", 0.125),
                candidates: v.or("candidates", 64.0) as usize,
            };
            Ok(Box::new(KernelBeta::new(params, ctx.percept_names, ctx.space)))
        },
    },
    BuiltinInfo {
        name: "knn_ci",
        label: "kNN CI",
        doc: "nearest neighbours with a Wilson interval, the highest upper bound chosen (section 4.3); reads every percept level",
        keys: &[
            KeyInfo { name: "k", doc: "most neighbours counted (default 10)", range: Range::Count(1, 10_000) },
            KeyInfo { name: "radius", doc: "neighbourhood radius in scale units (default 3)", range: Range::Positive },
            KeyInfo { name: "percept_mm", doc: "scale of a percept field in mm, deg or N (default 10)", range: Range::Positive },
            KeyInfo {
                name: "action_scale",
                doc: "scale of an action attribute, as a fraction of its range (default 0.1)",
                range: Range::Positive,
            },
            KeyInfo { name: "alpha", doc: "confidence of the interval (default 0.125, as IE-ID3)", range: Range::Open01 },
            KeyInfo { name: "candidates", doc: "candidate actions scored per choice (default 64)", range: Range::Count(1, 100_000) },
        ],
        build: |v, ctx| {
            let params = KnnCiParams {
                k: v.or("k", 10.0) as usize,
                radius: v.or("radius", 3.0),
                percept_mm: v.or("percept_mm", 10.0),
                action_scale: v.or("action_scale", 0.1),
                alpha: v.or("alpha", 0.125),
                candidates: v.or("candidates", 64.0) as usize,
            };
            let fields = if ctx.percept_fields.is_empty() { super::scalar_fields(ctx.percept_names) } else { ctx.percept_fields.to_vec() };
            Ok(Box::new(KnnCi::new(params, &fields, ctx.space)))
        },
    },
    BuiltinInfo {
        name: "ie_regtree",
        label: "IE regression tree",
        doc: "Interval Estimation of the mean grasp quality over a CART regression tree of the joint perception–action space (section 4.3; 0/1 where a task grades only success); reads every percept level",
        keys: &[
            KeyInfo { name: "alpha", doc: "interval-estimation α of the Student-t bound (default 0.125, as IE-ID3)", range: Range::Open01 },
            KeyInfo { name: "split_alpha", doc: "significance of a split's F test (default 0.05)", range: Range::Open01 },
            KeyInfo { name: "min_leaf", doc: "fewest exemplars in a child of a split (default 3)", range: Range::Count(1, 10_000) },
            KeyInfo { name: "max_depth", doc: "deepest a leaf may lie (default 12)", range: Range::Count(1, 64) },
            KeyInfo { name: "prior_sd", doc: "prior pseudo-deviation added to each leaf's variance (default 0.5)", range: Range::Positive },
        ],
        build: |v, ctx| {
            let d = IeRegTreeParams::default();
            let params = IeRegTreeParams {
                alpha: v.or("alpha", d.alpha),
                split_alpha: v.or("split_alpha", d.split_alpha),
                min_leaf: v.or("min_leaf", d.min_leaf as f64) as usize,
                max_depth: v.or("max_depth", d.max_depth as f64) as usize,
                prior_sd: v.or("prior_sd", d.prior_sd),
            };
            let fields = if ctx.percept_fields.is_empty() { super::scalar_fields(ctx.percept_names) } else { ctx.percept_fields.to_vec() };
            Ok(Box::new(IeRegTree::new(params, &fields)))
        },
    },
    BuiltinInfo {
        name: "clairvoyant",
        label: "clairvoyant",
        doc: "knows the task's success rule (on physics tasks: a grid search with the real trial, per object and placement): the ceiling a leaderboard normalises against",
        keys: &[KeyInfo {
            name: "candidates",
            doc: "actions tried against the rule per choice (default 1000)",
            range: Range::Count(1, 1_000_000),
        }],
        build: |v, ctx| {
            let candidates = v.or("candidates", 1000.0) as usize;
            if ctx.foresight {
                return Ok(Box::new(Clairvoyant::foreseeing(ctx.success_rule.clone(), candidates)));
            }
            let rule = ctx.success_rule.clone().ok_or_else(|| {
                "this oracle has no success rule a learner may know (the kinematic model and the physics trial have one; this oracle has neither)".to_string()
            })?;
            Ok(Box::new(Clairvoyant::new(rule, candidates)))
        },
    },
];

/// Parses `key=value,…` for `builtin`.
pub(super) fn parse_values(text: &str, builtin: &BuiltinInfo, rest: &str) -> Result<Values, LearnerError> {
    let mut values = Values::default();
    for pair in rest.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (key, value) = pair
            .split_once('=')
            .map(|(k, v)| (k.trim(), v.trim()))
            .ok_or_else(|| LearnerError::spec(text, format!("'{pair}' is not key=value")))?;
        let info = builtin.keys.iter().find(|k| k.name == key).ok_or_else(|| {
            let keys: Vec<&str> = builtin.keys.iter().map(|k| k.name).collect();
            let known = if keys.is_empty() { "it takes none".to_string() } else { format!("its keys are: {}", keys.join(", ")) };
            LearnerError::spec(text, format!("unknown key '{key}' for {}; {known}", builtin.name))
        })?;
        let v: f64 = value.parse().map_err(|_| LearnerError::spec(text, format!("key {key}: '{value}' is not a number")))?;
        info.range.check(v).map_err(|expected| LearnerError::spec(text, format!("key {key} = {value}: expected {expected}")))?;
        if values.get(key).is_some() {
            return Err(LearnerError::spec(text, format!("key {key} is given twice")));
        }
        values.0.push((info.name, v));
    }
    Ok(values)
}
