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
        LearnerSpec { text: Arc::from(text), kind: Arc::new(kind), settings: Arc::new(HostSettings::default()) }
    }

    /// The paper's three learners, in the order reports list them.
    pub fn paper() -> Vec<LearnerSpec> {
        [Self::IE_ID3, Self::OPEN_LOOP, Self::RANDOM].iter().map(|n| Self::parse(n).expect("invariant: a built-in name")).collect()
    }

    /// Every built-in learner.
    pub fn builtins() -> &'static [BuiltinInfo] {
        BUILTINS
    }

    /// The key in results files: the spec's text.
    pub fn key(&self) -> &str {
        &self.text
    }

    /// The label in figures: a built-in's label without parameters, the key otherwise.
    pub fn label(&self) -> &str {
        match self.kind.as_ref() {
            Kind::Builtin(b, values) if values.0.is_empty() => b.label,
            _ => &self.text,
        }
    }

    /// Whether the learner runs in a child process (`exec:`).
    pub fn is_exec(&self) -> bool {
        matches!(self.kind.as_ref(), Kind::Exec(_))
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
            Kind::Custom(factory) => factory(ctx)?,
        };
        Ok(Box::new(Checked { inner, space: ctx.space.clone() }))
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
