//! Choosing learners by data: a [`LearnerSpec`] is a built-in name with optional parameters
//! (`ie_id3:alpha=0.05`), a child process speaking the JSON-lines protocol
//! (`exec:CMD ARGS…`), or a library user's own factory ([`LearnerSpec::custom`]). A spec
//! builds a fresh learner per epoch from a [`LearnerContext`] (context.rs); the built-ins are
//! data (builtins.rs), and every learner's answers are checked (checks.rs); no enum lists
//! the learners.

use super::builtins::{parse_values, BuiltinInfo, Values, BUILTINS};
use super::checks::{Checked, LearnerError};
use super::context::{Factory, HostSettings, LearnerContext};
use super::exec::ExecLearner;
use super::Learner;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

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
    settings: Arc<HostSettings>,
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
        LearnerSpec { text: Arc::from(text), label: None, kind: Arc::new(kind), settings: Arc::new(HostSettings::default()) }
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

    /// The command of an `exec:` learner (program and arguments), `None` for the others.
    pub fn exec_argv(&self) -> Option<&[String]> {
        match self.kind.as_ref() {
            Kind::Exec(argv) => Some(argv),
            _ => None,
        }
    }

    /// The same spec hosted with `settings` (task id, timeout, stderr folder).
    pub fn with_settings(mut self, settings: HostSettings) -> LearnerSpec {
        self.settings = Arc::new(settings);
        self
    }

    /// How the run hosts this learner.
    pub fn settings(&self) -> &HostSettings {
        &self.settings
    }

    /// A fresh learner for one epoch. Every learner's actions and probabilities are checked
    /// (inside the space, in [0, 1]) before the protocol uses them.
    pub fn build(&self, ctx: &LearnerContext) -> Result<Box<dyn Learner>, LearnerError> {
        let inner = match self.kind.as_ref() {
            Kind::Builtin(b, values) => (b.build)(values, ctx).map_err(|reason| LearnerError::spec(&self.text, reason))?,
            Kind::Exec(argv) => Box::new(ExecLearner::spawn(argv, ctx, &self.settings, &self.text)?),
            // A custom learner never sees the task's success rule (only the built-in
            // clairvoyant ceiling does): knowing it would make clairvoyance one line.
            Kind::Custom(factory) => factory(&LearnerContext { success_rule: None, foresight: false, ..ctx.clone() })?,
        };
        let may_foresee = matches!(self.kind.as_ref(), Kind::Builtin(..));
        Ok(Box::new(Checked { inner, space: ctx.space.clone(), may_foresee }))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::baselines::RandomLearner;
    use crate::learn::{ActionSpace, LearnerParams};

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
            "learner spec 'tree': unknown learner 'tree'; the built-ins are ie_id3, open_loop, random, thompson_tree, ucb_grid, kernel_beta, knn_ci, ie_regtree, clairvoyant, or exec:CMD ARGS…"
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
        let params = LearnerParams::default();
        let ctx = LearnerContext::of_epoch(&[], &[], &space, &params, 1, 0);
        let learner = spec.build(&ctx).unwrap();
        assert_eq!((spec.key(), learner.name()), ("mine", "random"));
        let clairvoyant = LearnerSpec::parse("clairvoyant").unwrap().build(&ctx).err().unwrap().to_string();
        assert!(clairvoyant.starts_with("learner spec 'clairvoyant': this oracle has no success rule"), "{clairvoyant}");
    }

    /// A learner from outside the crate that asks for each object's rule of success is never
    /// told it (only the built-in ceiling is), and its context does not offer it.
    #[test]
    fn a_custom_learner_is_never_told_the_rule_of_success() {
        // A custom learner that asks, as the clairvoyant does: wrapped as custom, it is refused.
        use crate::learn::clairvoyant::Clairvoyant;
        let spec = LearnerSpec::custom(
            "peeking",
            Arc::new(|ctx: &LearnerContext| {
                assert!(!ctx.foresight && ctx.success_rule.is_none(), "the context offers no rule");
                let peeking = Clairvoyant::foreseeing(None, 10);
                assert!(peeking.wants_foresight());
                Ok(Box::new(peeking) as Box<dyn Learner>)
            }),
        );
        let space = ActionSpace::new(&[("a", 0.0, 1.0)]);
        let params = LearnerParams::default();
        let ctx = LearnerContext { foresight: true, ..LearnerContext::of_epoch(&[], &[], &space, &params, 1, 0) };
        assert!(!spec.build(&ctx).unwrap().wants_foresight());
        assert!(LearnerSpec::parse("clairvoyant").unwrap().build(&ctx).unwrap().wants_foresight());
    }
}
