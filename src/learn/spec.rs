//! Choosing learners by data: a [`LearnerSpec`] is a built-in name with optional parameters
//! (`ie_id3:alpha=0.05`), a child process speaking the JSON-lines protocol
//! (`exec:CMD ARGS…`), or a library user's own factory ([`LearnerSpec::custom`]). A spec
//! builds a fresh learner per epoch from a [`LearnerContext`]; no enum lists the learners.

use super::bandits::{ThompsonTree, UcbGrid, UcbGridParams};
use super::baselines::{OpenLoop, RandomLearner};
use super::checks::{check_action, check_probability, LearnerError};
use super::clairvoyant::Clairvoyant;
use super::exec::ExecLearner;
use super::id3::Id3Params;
use super::ie_id3::{IeId3, IeId3Params};
use super::kernel_beta::{KernelBeta, KernelBetaParams};
use super::{Action, ActionSpace, Learner, Outcome, Percept, Role};
use crate::seed::ExpRng;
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
}

/// Everything a learner is built from at the start of an epoch.
#[derive(Clone)]
pub struct LearnerContext<'a> {
    /// The perceptual attributes, in percept order.
    pub percept_names: &'a [String],
    /// The allowed actions.
    pub space: &'a ActionSpace,
    /// The run's master seed (the learner's draws still come through the `rng` arguments).
    pub seed: u64,
    /// The epoch (a fresh learner per epoch).
    pub epoch: u32,
    /// The task's id, when the run is a versioned task.
    pub task: Option<&'a str>,
    /// The shared tree and interval-estimation settings.
    pub params: &'a LearnerParams,
    /// The task's success rule, where one exists.
    pub success_rule: Option<Arc<dyn SuccessRule>>,
}

/// How a run hosts its learners: the task id sent in `hello`, how long a child process may
/// take to answer, and where its stderr goes. Not part of a spec's identity.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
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
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings { task: None, timeout: Duration::from_secs(30), stderr_dir: None, child_threads: Some(1) }
    }
}

/// A builder of learners from a context.
pub type Factory = Arc<dyn Fn(&LearnerContext) -> Result<Box<dyn Learner>, LearnerError> + Send + Sync>;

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
struct Values(Vec<(&'static str, f64)>);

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

type Build = fn(&Values, &LearnerContext) -> Result<Box<dyn Learner>, String>;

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
    build: Build,
}

impl std::fmt::Debug for BuiltinInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BuiltinInfo").field("name", &self.name).finish_non_exhaustive()
    }
}

const PRUNE: KeyInfo =
    KeyInfo { name: "prune", doc: "C4.5 pruning confidence (default: the run's --prune-alpha, 0.025)", range: Range::Open01 };

const BUILTINS: &[BuiltinInfo] = &[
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
        name: "clairvoyant",
        label: "clairvoyant",
        doc: "knows the task's success rule: the ceiling a leaderboard normalises against",
        keys: &[KeyInfo {
            name: "candidates",
            doc: "actions tried against the rule per choice (default 1000)",
            range: Range::Count(1, 1_000_000),
        }],
        build: |v, ctx| {
            let rule = ctx.success_rule.clone().ok_or_else(|| {
                "this oracle has no success rule a learner may know (the kinematic oracle has one; physics does not)".to_string()
            })?;
            Ok(Box::new(Clairvoyant::new(rule, v.or("candidates", 1000.0) as usize)))
        },
    },
];

/// What a spec names.
#[derive(Clone)]
enum Kind {
    Builtin(&'static BuiltinInfo, Values),
    Exec(Vec<String>),
    Custom(Factory),
}

/// A learner chosen by data; cheap to clone. Its text (`ie_id3`, `ie_id3:alpha=0.05`,
/// `exec:python3 my.py`, or a custom name) is its key in results files.
#[derive(Clone)]
pub struct LearnerSpec {
    text: Arc<str>,
    /// The name of a `label=SPEC` spec, or the one a learner gave itself.
    label: Option<Arc<str>>,
    kind: Arc<Kind>,
    settings: Arc<RunSettings>,
}

impl LearnerSpec {
    /// The key of IE-ID3 in results.
    pub const IE_ID3: &'static str = "ie_id3";
    /// The key of open loop in results.
    pub const OPEN_LOOP: &'static str = "open_loop";
    /// The key of the random baseline in results.
    pub const RANDOM: &'static str = "random";

    /// Parses `name`, `name:key=value,key=value` (a built-in) or `exec:CMD ARGS…` (a child
    /// process, split on whitespace, no shell).
    ///
    /// ```
    /// use graspbench::learn::LearnerSpec;
    /// assert_eq!(LearnerSpec::parse("ie_id3:alpha=0.05").unwrap().key(), "ie_id3:alpha=0.05");
    /// let e = LearnerSpec::parse("ie_id3:alhpa=0.05").unwrap_err().to_string();
    /// assert_eq!(e, "learner spec 'ie_id3:alhpa=0.05': unknown key 'alhpa' for ie_id3; its keys are: alpha, prune");
    /// ```
    pub fn parse(text: &str) -> Result<LearnerSpec, LearnerError> {
        let text = text.trim();
        let Some((label, spec)) = split_label(text) else { return Self::parse_unlabelled(text) };
        check_label(label).map_err(|reason| LearnerError::spec(text, reason))?;
        let inner = Self::parse_unlabelled(spec.trim())?;
        Ok(LearnerSpec { text: Arc::from(text), label: Some(Arc::from(label)), ..inner })
    }

    /// The spec without a `label=` in front.
    fn parse_unlabelled(text: &str) -> Result<LearnerSpec, LearnerError> {
        if let Some(command) = text.strip_prefix("exec:") {
            let argv: Vec<String> = command.split_whitespace().map(String::from).collect();
            if argv.is_empty() {
                return Err(LearnerError::spec(text, "exec: needs a command, e.g. exec:python3 my_learner.py"));
            }
            return Ok(Self::of(text, Kind::Exec(argv)));
        }
        let (name, rest) = text.split_once(':').unwrap_or((text, ""));
        let builtin = BUILTINS.iter().find(|b| b.name == name).ok_or_else(|| {
            let names: Vec<&str> = BUILTINS.iter().map(|b| b.name).collect();
            LearnerError::spec(text, format!("unknown learner '{name}'; the built-ins are {}, or exec:CMD ARGS…", names.join(", ")))
        })?;
        let values = parse_values(text, builtin, rest)?;
        Ok(Self::of(text, Kind::Builtin(builtin, values)))
    }

    /// A learner of the library user's own, built by `factory`, keyed `name` in results.
    pub fn custom(name: &str, factory: Factory) -> LearnerSpec {
        Self::of(name, Kind::Custom(factory))
    }

    fn of(text: &str, kind: Kind) -> LearnerSpec {
        LearnerSpec { text: Arc::from(text), label: None, kind: Arc::new(kind), settings: Arc::new(RunSettings::default()) }
    }

    /// The paper's three learners, in the order reports list them.
    pub fn paper() -> Vec<LearnerSpec> {
        [Self::IE_ID3, Self::OPEN_LOOP, Self::RANDOM].iter().map(|n| Self::parse(n).expect("invariant: a built-in name")).collect()
    }

    /// Every built-in learner.
    pub fn builtins() -> &'static [BuiltinInfo] {
        BUILTINS
    }

    /// The key in results files: the label of a `label=SPEC` spec (or the name an `exec:`
    /// learner gave itself, [`LearnerSpec::named_by_learners`]), else the spec's text.
    pub fn key(&self) -> &str {
        self.label.as_deref().unwrap_or(&self.text)
    }

    /// The spec as written, `label=` included: what a manifest records and what
    /// [`LearnerSpec::parse`] reads back into the same spec.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The label in figures: a built-in's label without parameters, the key otherwise.
    pub fn label(&self) -> &str {
        match self.kind.as_ref() {
            Kind::Builtin(b, values) if values.0.is_empty() && self.label.is_none() => b.label,
            _ => self.key(),
        }
    }

    /// The specs with every unlabelled `exec:` learner named by itself: each is started once
    /// for `ctx`'s epoch, its `hello` answer's `name` read (characters other than letters,
    /// digits, `_`, `-` and `.` made `_`) and the child ended, so results are keyed by what
    /// the learner calls itself rather than by its command line (which stays in the spec's
    /// [`text`](LearnerSpec::text)). Names are made unique within the run (`-2`, `-3`, …)
    /// and never taken from a built-in's; labelled specs and the built-ins keep their keys.
    pub fn named_by_learners(specs: &[LearnerSpec], ctx: &LearnerContext) -> Result<Vec<LearnerSpec>, LearnerError> {
        let mut named: Vec<LearnerSpec> = Vec::with_capacity(specs.len());
        for (i, spec) in specs.iter().enumerate() {
            let Kind::Exec(_) = spec.kind.as_ref() else {
                named.push(spec.clone());
                continue;
            };
            if spec.label.is_some() {
                named.push(spec.clone());
                continue;
            }
            let mut learner = spec.build(ctx).map_err(|cause| LearnerError::spec(&spec.text, format!("asking its name: {cause}")))?;
            let wanted = sanitized_label(learner.name());
            let _ = learner.end();
            let taken = |l: &str| named.iter().chain(&specs[i + 1..]).any(|o| o.key() == l) || BUILTINS.iter().any(|b| b.name == l);
            let mut label = wanted.clone();
            for n in 2.. {
                if !taken(&label) {
                    break;
                }
                label = format!("{wanted}-{n}");
            }
            named.push(LearnerSpec { text: Arc::from(format!("{label}={}", spec.text)), label: Some(Arc::from(label)), ..spec.clone() });
        }
        Ok(named)
    }

    /// Whether the learner runs in a child process (`exec:`).
    pub fn is_exec(&self) -> bool {
        matches!(self.kind.as_ref(), Kind::Exec(_))
    }

    /// The same spec hosted with `settings` (task id, timeout, stderr folder).
    pub fn with_settings(mut self, settings: RunSettings) -> LearnerSpec {
        self.settings = Arc::new(settings);
        self
    }

    /// How the run hosts this learner.
    pub fn settings(&self) -> &RunSettings {
        &self.settings
    }

    /// A fresh learner for one epoch. Every learner's actions and probabilities are checked
    /// (inside the space, in [0, 1]) before the protocol uses them.
    pub fn build(&self, ctx: &LearnerContext) -> Result<Box<dyn Learner>, LearnerError> {
        let inner = match self.kind.as_ref() {
            Kind::Builtin(b, values) => (b.build)(values, ctx).map_err(|reason| LearnerError::spec(&self.text, reason))?,
            Kind::Exec(argv) => Box::new(ExecLearner::spawn(argv, ctx, &self.settings, &self.text)?),
            Kind::Custom(factory) => factory(ctx)?,
        };
        Ok(Box::new(Checked { inner, space: ctx.space.clone() }))
    }
}

/// `(label, spec)` of a `label=SPEC` spec: the text before the first `=` holds no `:` and
/// no whitespace (a built-in's `name:key=value` and an `exec:` command are never split).
fn split_label(text: &str) -> Option<(&str, &str)> {
    let (label, spec) = text.split_once('=')?;
    (!label.contains(':') && !label.contains(char::is_whitespace) && !text.starts_with("exec:")).then_some((label, spec))
}

/// A label is a name in results and on the command line: letters, digits, `_`, `-`, `.`,
/// and not a built-in's name (which reports treat as that built-in).
fn check_label(label: &str) -> Result<(), String> {
    if label.is_empty() || !label.chars().all(|c| c.is_alphanumeric() || "_-.".contains(c)) {
        return Err(format!("label '{label}' must be letters, digits, '_', '-' or '.' (label=SPEC names a learner in results)"));
    }
    if BUILTINS.iter().any(|b| b.name == label) {
        return Err(format!("label '{label}' is a built-in learner's name; choose another"));
    }
    Ok(())
}

/// `name` as a label: other characters made `_`, and `exec` for an empty name.
fn sanitized_label(name: &str) -> String {
    let label: String = name.trim().chars().map(|c| if c.is_alphanumeric() || "_-.".contains(c) { c } else { '_' }).collect();
    if label.is_empty() {
        "exec".into()
    } else {
        label
    }
}

/// Parses `key=value,…` for `builtin`.
fn parse_values(text: &str, builtin: &BuiltinInfo, rest: &str) -> Result<Values, LearnerError> {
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

impl PartialEq for LearnerSpec {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

impl std::fmt::Debug for LearnerSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LearnerSpec({:?})", self.text)
    }
}

impl std::fmt::Display for LearnerSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl std::str::FromStr for LearnerSpec {
    type Err = LearnerError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        LearnerSpec::parse(s)
    }
}

impl Serialize for LearnerSpec {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.text)
    }
}

impl<'de> Deserialize<'de> for LearnerSpec {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        LearnerSpec::parse(&text).map_err(serde::de::Error::custom)
    }
}

/// Any learner with its answers checked: actions inside the space, probabilities in [0, 1].
struct Checked {
    inner: Box<dyn Learner>,
    space: ActionSpace,
}

impl Checked {
    fn action(&self, op: &str, action: Action) -> Result<Action, LearnerError> {
        check_action(&self.space, &action).map_err(|reason| LearnerError::call(op, reason))?;
        Ok(action)
    }
}

impl Learner for Checked {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn schedule(&self) -> &[Role] {
        self.inner.schedule()
    }
    fn select(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let action = self.inner.select(percept, space, rng)?;
        self.action("select", action)
    }
    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) -> Result<(), LearnerError> {
        self.inner.observe(percept, action, outcome)
    }
    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        let p = self.inner.predict(percept, action)?;
        check_probability(p).map_err(|reason| LearnerError::call("predict", reason))?;
        Ok(p)
    }
    fn exploit(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let action = self.inner.exploit(percept, space, rng)?;
        self.action("exploit", action)
    }
    fn propensity(&self) -> Option<f64> {
        self.inner.propensity()
    }
    fn n_observed(&self) -> usize {
        self.inner.n_observed()
    }
    fn end(&mut self) -> Result<(), LearnerError> {
        self.inner.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        LearnerSpec::parse(text).unwrap_err().to_string()
    }

    #[test]
    fn built_ins_parse_with_and_without_keys() {
        for b in LearnerSpec::builtins() {
            let spec = LearnerSpec::parse(b.name).unwrap();
            assert_eq!((spec.key(), spec.label()), (b.name, b.label));
        }
        let spec = LearnerSpec::parse("ucb_grid:bins=4, c=0.5").unwrap();
        assert_eq!(spec.label(), "ucb_grid:bins=4, c=0.5");
        assert_eq!(LearnerSpec::paper().iter().map(LearnerSpec::key).collect::<Vec<_>>(), ["ie_id3", "open_loop", "random"]);
    }

    #[test]
    fn bad_specs_name_the_spec_and_the_key() {
        assert_eq!(
            err("tree"),
            "learner spec 'tree': unknown learner 'tree'; the built-ins are ie_id3, open_loop, random, thompson_tree, ucb_grid, kernel_beta, clairvoyant, or exec:CMD ARGS…"
        );
        assert_eq!(err("random:alpha=0.1"), "learner spec 'random:alpha=0.1': unknown key 'alpha' for random; it takes none");
        assert_eq!(err("ie_id3:alpha=x"), "learner spec 'ie_id3:alpha=x': key alpha: 'x' is not a number");
        assert_eq!(err("ie_id3:alpha=1.5"), "learner spec 'ie_id3:alpha=1.5': key alpha = 1.5: expected a number strictly between 0 and 1");
        assert_eq!(err("ie_id3:alpha=NaN"), "learner spec 'ie_id3:alpha=NaN': key alpha = NaN: expected a number strictly between 0 and 1");
        assert_eq!(err("ucb_grid:bins=2.5"), "learner spec 'ucb_grid:bins=2.5': key bins = 2.5: expected a whole number from 1 to 64");
        assert_eq!(err("ie_id3:alpha"), "learner spec 'ie_id3:alpha': 'alpha' is not key=value");
        assert_eq!(err("ie_id3:alpha=0.1,alpha=0.2"), "learner spec 'ie_id3:alpha=0.1,alpha=0.2': key alpha is given twice");
        assert_eq!(err("exec:  "), "learner spec 'exec:': exec: needs a command, e.g. exec:python3 my_learner.py");
    }

    #[test]
    fn a_label_renames_a_learner_and_keeps_its_spec() {
        let spec = LearnerSpec::parse("strict=ie_id3:alpha=0.05").unwrap();
        assert_eq!((spec.key(), spec.label(), spec.text()), ("strict", "strict", "strict=ie_id3:alpha=0.05"));
        assert_eq!(LearnerSpec::parse(spec.text()).unwrap(), spec);
        let exec = LearnerSpec::parse("knn=exec:python3 /home/me/knn.py --k=3").unwrap();
        assert_eq!(exec.key(), "knn");
        assert!(exec.is_exec());
        // `=` after a `:` or a space is a built-in's key or an argument, never a label.
        assert_eq!(LearnerSpec::parse("ie_id3:alpha=0.05").unwrap().key(), "ie_id3:alpha=0.05");
        assert_eq!(LearnerSpec::parse("exec:python3 a.py --k=3").unwrap().key(), "exec:python3 a.py --k=3");
        assert_eq!(err("random=ie_id3"), "learner spec 'random=ie_id3': label 'random' is a built-in learner's name; choose another");
        assert_eq!(
            err("a/b=ie_id3"),
            "learner spec 'a/b=ie_id3': label 'a/b' must be letters, digits, '_', '-' or '.' (label=SPEC names a learner in results)"
        );
        assert_eq!(sanitized_label("k-NN UCB (k=7)"), "k-NN_UCB__k_7_");
    }

    #[test]
    fn specs_round_trip_through_json_as_their_text() {
        let specs = vec![LearnerSpec::parse("ie_id3").unwrap(), LearnerSpec::parse("exec:python3 a.py --x 1").unwrap()];
        let json = serde_json::to_string(&specs).unwrap();
        assert_eq!(json, r#"["ie_id3","exec:python3 a.py --x 1"]"#);
        assert_eq!(serde_json::from_str::<Vec<LearnerSpec>>(&json).unwrap(), specs);
    }

    #[test]
    fn a_custom_factory_needs_no_enum() {
        let spec =
            LearnerSpec::custom("mine", Arc::new(|_ctx: &LearnerContext| Ok(Box::new(RandomLearner::default()) as Box<dyn Learner>)));
        let space = ActionSpace::new(&[("a", 0.0, 1.0)]);
        let ctx = LearnerContext {
            percept_names: &[],
            space: &space,
            seed: 1,
            epoch: 0,
            task: None,
            params: &LearnerParams::default(),
            success_rule: None,
        };
        let learner = spec.build(&ctx).unwrap();
        assert_eq!((spec.key(), learner.name()), ("mine", "random"));
        let clairvoyant = LearnerSpec::parse("clairvoyant").unwrap().build(&ctx).err().unwrap().to_string();
        assert!(clairvoyant.starts_with("learner spec 'clairvoyant': this oracle has no success rule"), "{clairvoyant}");
    }
}
