//! What can go wrong with a learner, and the checks every learner's answers pass before the
//! protocol uses them: an action must have one finite value per attribute inside the action
//! space, a probability must lie in [0, 1]. [`Checked`] wraps any learner in them.

use super::{Action, ActionSpace, Learner, Outcome, Percept, Role};
use crate::seed::ExpRng;

/// Longest excerpt of a learner's text quoted in an error message, in characters.
const EXCERPT_CHARS: usize = 120;

/// A learner could not be built or one of its calls failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnerError {
    /// A learner specification is unusable (unknown name or key, bad value).
    #[error("learner spec '{spec}': {reason}")]
    Spec {
        /// The specification as given.
        spec: String,
        /// What is wrong and what would be accepted.
        reason: String,
    },
    /// A call to the learner (`hello`, `select`, `exploit`, `predict`, `observe`, `end`)
    /// failed or returned something unusable.
    #[error("op {op}: {reason}{}", text.as_deref().map(|t| format!(": {}", excerpt(t))).unwrap_or_default())]
    Call {
        /// The operation.
        op: String,
        /// What went wrong, in one sentence.
        reason: String,
        /// The learner's offending text (a line of its output), if any.
        text: Option<String>,
    },
}

impl LearnerError {
    /// A failed call of `op`.
    pub fn call(op: &str, reason: impl Into<String>) -> Self {
        LearnerError::Call { op: op.to_string(), reason: reason.into(), text: None }
    }

    /// A failed call of `op` because of the learner's `text`.
    pub fn call_with_text(op: &str, reason: impl Into<String>, text: &str) -> Self {
        LearnerError::Call { op: op.to_string(), reason: reason.into(), text: Some(text.to_string()) }
    }

    /// An unusable specification.
    pub fn spec(spec: &str, reason: impl Into<String>) -> Self {
        LearnerError::Spec { spec: spec.to_string(), reason: reason.into() }
    }
}

/// `text` on one line, cut to a readable length with an ellipsis where it was cut.
///
/// ```
/// assert_eq!(graspbench::learn::excerpt("ab\ncd"), "ab\\ncd");
/// assert!(graspbench::learn::excerpt(&"x".repeat(500)).ends_with('…'));
/// ```
pub fn excerpt(text: &str) -> String {
    let one_line = text.trim_end_matches(['\n', '\r']).replace('\n', "\\n").replace('\r', "\\r");
    if one_line.chars().count() <= EXCERPT_CHARS {
        one_line
    } else {
        one_line.chars().take(EXCERPT_CHARS).chain(std::iter::once('…')).collect()
    }
}

/// Checks that `action` has one finite value per attribute of `space`, each inside its
/// interval; the reason names the attribute and its bounds.
pub fn check_action(space: &ActionSpace, action: &Action) -> Result<(), String> {
    if action.0.len() != space.dim() {
        return Err(format!("the action has {} values, the action space has {} ({})", action.0.len(), space.dim(), space.names.join(", ")));
    }
    for (i, &v) in action.0.iter().enumerate() {
        let name = &space.names[i];
        if !v.is_finite() {
            return Err(format!("action {name} is {v}, not a finite number"));
        }
        if v < space.low[i] || v > space.high[i] {
            return Err(format!("action {name} = {v} is outside [{}, {}]", space.low[i], space.high[i]));
        }
    }
    Ok(())
}

/// Checks that `p` is a probability.
pub fn check_probability(p: f64) -> Result<(), String> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(format!("p = {p} is outside [0, 1]"))
    }
}

/// Any learner with its answers checked: actions inside the space, probabilities in [0, 1].
pub(super) struct Checked {
    /// The learner.
    pub(super) inner: Box<dyn Learner>,
    /// The space its actions must lie in.
    pub(super) space: ActionSpace,
    /// Whether it may be told each object's rule of success: only a built-in (the
    /// clairvoyant ceiling), never a learner being benchmarked from outside the crate.
    pub(super) may_foresee: bool,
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
    fn observe_graded(&mut self, percept: &Percept, action: &Action, outcome: Outcome, quality: f64) -> Result<(), LearnerError> {
        self.inner.observe_graded(percept, action, outcome, quality)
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
    fn wants_foresight(&self) -> bool {
        self.may_foresee && self.inner.wants_foresight()
    }

    fn foresee(&mut self, rule: std::sync::Arc<dyn super::SuccessRule>) {
        if self.may_foresee {
            self.inner.foresee(rule);
        }
    }

    fn end(&mut self) -> Result<(), LearnerError> {
        self.inner.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_are_checked_attribute_by_attribute() {
        let space = ActionSpace::new(&[("theta_deg", 0.0, 90.0), ("phi_deg", 0.0, 60.0)]);
        assert_eq!(check_action(&space, &Action(vec![10.0, 60.0])), Ok(()));
        assert_eq!(
            check_action(&space, &Action(vec![10.0])).unwrap_err(),
            "the action has 1 values, the action space has 2 (theta_deg, phi_deg)"
        );
        assert_eq!(check_action(&space, &Action(vec![10.0, 61.0])).unwrap_err(), "action phi_deg = 61 is outside [0, 60]");
        assert_eq!(check_action(&space, &Action(vec![f64::NAN, 1.0])).unwrap_err(), "action theta_deg is NaN, not a finite number");
        assert_eq!(check_probability(1.5).unwrap_err(), "p = 1.5 is outside [0, 1]");
        assert!(check_probability(f64::NAN).is_err());
    }

    #[test]
    fn call_errors_quote_the_text_on_one_line() {
        let e = LearnerError::call_with_text("select", "invalid JSON", "{oops\n");
        assert_eq!(e.to_string(), "op select: invalid JSON: {oops");
    }
}
