//! Python learners on the benchmark: a [`Learner`] holding a Python object and calling its
//! methods with the GIL held, built per epoch by a Python factory called with the protocol's
//! `hello` fields as keyword arguments. A Python exception fails that epoch (a
//! [`LearnerError`] naming the op), exactly as a misbehaving `exec:` learner does.

use graspbench::learn::{Action, ActionSpace, HostedSchedule, Learner, LearnerContext, LearnerError, LearnerSpec, Outcome, Percept, Role};
use graspbench::seed::ExpRng;
use pyo3::call::PyCallArgs;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// A learner implemented by a Python object with `select(percept, role)`,
/// `exploit(percept)`, `predict(percept, action)`, `observe(percept, action, success)` and
/// optionally `observe_graded(percept, action, success, quality)`, `schedule` (a list of roles, or a method returning one), `name` and `end()`.
struct PyLearner {
    object: Py<PyAny>,
    name: String,
    schedule: HostedSchedule,
    observed: usize,
}

/// The spec of a Python learner keyed `name`, built by `factory` once per epoch.
pub fn python_spec(name: &str, factory: Py<PyAny>) -> LearnerSpec {
    let factory = Arc::new(factory);
    LearnerSpec::custom(
        name,
        Arc::new(move |ctx: &LearnerContext| PyLearner::build(&factory, ctx).map(|l| Box::new(l) as Box<dyn Learner>)),
    )
}

/// A Python exception raised in `op` as a learner error.
fn raised(op: &str, e: PyErr) -> LearnerError {
    LearnerError::call(op, format!("the learner raised {e}"))
}

impl PyLearner {
    /// Calls `factory(seed=…, nonce=…, epoch=…, task=…, percept_names=…, percept_fields=…,
    /// action_names=…, action_low=…, action_high=…)` and reads the learner's name and
    /// schedule. `percept_fields` lists each field of the percept as (name, shape, unit), in
    /// the order of its values (a range image's `height_mm` 64 × 64, then `valid`), so a
    /// learner can reshape the flat percept it is handed.
    fn build(factory: &Py<PyAny>, ctx: &LearnerContext) -> Result<PyLearner, LearnerError> {
        Python::attach(|py| {
            let hello = || -> PyResult<Bound<'_, PyDict>> {
                let kw = PyDict::new(py);
                kw.set_item("seed", ctx.seed)?;
                kw.set_item("nonce", ctx.nonce)?;
                kw.set_item("epoch", ctx.epoch)?;
                kw.set_item("task", ctx.task)?;
                kw.set_item("percept_names", ctx.percept_names.to_vec())?;
                let fields: Vec<(&str, &[usize], &str)> =
                    ctx.percept_fields.iter().map(|f| (f.name.as_str(), f.shape.as_slice(), f.unit.as_str())).collect();
                kw.set_item("percept_fields", fields)?;
                kw.set_item("action_names", ctx.space.names.clone())?;
                kw.set_item("action_low", ctx.space.low.clone())?;
                kw.set_item("action_high", ctx.space.high.clone())?;
                Ok(kw)
            };
            let kwargs = hello().map_err(|e| raised("hello", e))?;
            let object = factory.bind(py).call((), Some(&kwargs)).map_err(|e| raised("hello", e))?;
            check_methods(&object)?;
            let name = match object.getattr_opt("name").map_err(|e| raised("hello", e))? {
                Some(n) => n.extract::<String>().map_err(|_| LearnerError::call("hello", "`name` is not a string"))?,
                None => object.get_type().name().map_err(|e| raised("hello", e))?.to_string(),
            };
            let schedule = read_schedule(&object)?;
            Ok(PyLearner { object: object.unbind(), name, schedule: HostedSchedule::new(schedule), observed: 0 })
        })
    }

    /// Calls `method(*args)` and extracts its answer as `T`, naming the op on failure.
    fn call<T, A>(&self, op: &str, args: A, what: &str) -> Result<T, LearnerError>
    where
        T: for<'a, 'py> FromPyObject<'a, 'py>,
        A: for<'py> PyCallArgs<'py>,
    {
        Python::attach(|py| {
            let answer = self.object.bind(py).call_method1(op, args).map_err(|e| raised(op, e))?;
            answer.extract::<T>().map_err(|_| {
                let text = answer.repr().map(|r| r.to_string()).unwrap_or_default();
                LearnerError::call_with_text(op, format!("the answer is not {what}"), &text)
            })
        })
    }
}

/// The methods every learner has; the others (`schedule`, `name`, `end`) are optional.
pub const METHODS: [&str; 4] = ["select", "observe", "predict", "exploit"];

/// Refuses a learner that lacks one of [`METHODS`] when it is built, rather than when it is
/// first asked.
fn check_methods(object: &Bound<'_, PyAny>) -> Result<(), LearnerError> {
    let mut missing = Vec::new();
    for m in METHODS {
        let callable = object.getattr_opt(m).map_err(|e| raised("hello", e))?.is_some_and(|a| a.is_callable());
        if !callable {
            missing.push(m);
        }
    }
    if missing.is_empty() {
        return Ok(());
    }
    Err(LearnerError::call("hello", format!("the learner has no method {} (a learner needs {})", missing.join(", "), METHODS.join(", "))))
}

/// The learner's `schedule` attribute (or method), default `["learn"]`.
fn read_schedule(object: &Bound<'_, PyAny>) -> Result<Vec<Role>, LearnerError> {
    let Some(value) = object.getattr_opt("schedule").map_err(|e| raised("hello", e))? else { return Ok(vec![Role::Learn]) };
    let value = if value.is_callable() { value.call0().map_err(|e| raised("hello", e))? } else { value };
    let names: Vec<String> = value.extract().map_err(|_| LearnerError::call("hello", "`schedule` is not a list of role names"))?;
    let roles = names
        .iter()
        .map(|n| {
            Role::from_key(n).ok_or_else(|| LearnerError::call("hello", format!("`schedule` holds '{n}', not one of learn, explore, test")))
        })
        .collect::<Result<Vec<Role>, LearnerError>>()?;
    if roles.is_empty() {
        return Err(LearnerError::call("hello", "`schedule` is empty"));
    }
    Ok(roles)
}

const ACTION: &str = "a sequence of numbers";

impl Learner for PyLearner {
    fn name(&self) -> &str {
        &self.name
    }
    fn schedule(&self) -> &[Role] {
        self.schedule.roles()
    }
    fn select(&mut self, percept: &Percept, _space: &ActionSpace, _rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let role = self.schedule.next_select().key();
        self.call("select", (percept.0.clone(), role), ACTION).map(Action)
    }
    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) -> Result<(), LearnerError> {
        Python::attach(|py| {
            let args = (percept.0.clone(), action.0.clone(), outcome.is_success());
            self.object.bind(py).call_method1("observe", args).map(drop).map_err(|e| raised("observe", e))
        })?;
        self.observed += 1;
        Ok(())
    }
    /// An object with an `observe_graded(percept, action, success, quality)` method gets the
    /// grasp's quality there; any other its `observe`.
    fn observe_graded(&mut self, percept: &Percept, action: &Action, outcome: Outcome, quality: f64) -> Result<(), LearnerError> {
        Python::attach(|py| {
            let object = self.object.bind(py);
            let (p, a, success) = (percept.0.clone(), action.0.clone(), outcome.is_success());
            let called = if object.hasattr("observe_graded").unwrap_or(false) {
                object.call_method1("observe_graded", (p, a, success, quality)).map_err(|e| raised("observe_graded", e))
            } else {
                object.call_method1("observe", (p, a, success)).map_err(|e| raised("observe", e))
            };
            called.map(drop)
        })?;
        self.observed += 1;
        Ok(())
    }
    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        self.call("predict", (percept.0.clone(), action.0.clone()), "a number")
    }
    fn exploit(&mut self, percept: &Percept, _space: &ActionSpace, _rng: &mut ExpRng) -> Result<Action, LearnerError> {
        self.call("exploit", (percept.0.clone(),), ACTION).map(Action)
    }
    fn n_observed(&self) -> usize {
        self.observed
    }
    fn end(&mut self) -> Result<(), LearnerError> {
        Python::attach(|py| {
            let object = self.object.bind(py);
            match object.getattr_opt("end").map_err(|e| raised("end", e))? {
                Some(end) => end.call0().map(drop).map_err(|e| raised("end", e)),
                None => Ok(()),
            }
        })
    }
}
