//! The task list and the benchmark run from Python: built-in specs and Python learners on a
//! versioned task, the run folder and score files exactly as `graspbench bench` writes them.

use crate::errors::{guard, to_py};
use crate::learner::python_spec;
use crate::session::to_dict;
use graspbench::bench::{run_bench, BenchOptions, Task};
use graspbench::learn::{Learner, LearnerContext, LearnerSpec};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// The ids of the versioned tasks.
#[pyfunction]
pub fn tasks() -> Vec<String> {
    Task::all().into_iter().map(|t| t.id).collect()
}

/// A task's definition as a dict (as in a run's `task.json`), with its `hash` and, at the
/// top for every kind of task, its `seed`, `epochs` and `interactions`.
#[pyfunction]
pub fn task_definition(py: Python<'_>, task: &str) -> PyResult<Py<PyAny>> {
    let task = Task::lookup(task).map_err(to_py)?;
    let mut value = serde_json::to_value(&task).map_err(|e| PyValueError::new_err(e.to_string()))?;
    value["hash"] = task.hash().into();
    value["seed"] = task.seed().into();
    value["epochs"] = task.epochs().into();
    value["interactions"] = task.interactions().into();
    to_dict(py, &value)
}

/// The task `task` with `epochs` and `seed` applied, as `bench` runs it.
fn resized(task: &str, epochs: Option<usize>, seed: Option<u64>) -> PyResult<Task> {
    let mut task = Task::lookup(task).map_err(to_py)?;
    if let Some(n) = epochs {
        task = task.with_epochs(n);
    }
    if let Some(s) = seed {
        task = task.with_seed(s);
    }
    Ok(task)
}

/// What `graspbench bench` prints when `epochs` or `seed` make `task` another definition than
/// the shipped one (its scores then rank only beside runs of the same settings); `None` for
/// the shipped definition.
#[pyfunction]
#[pyo3(signature = (task, epochs = None, seed = None))]
pub fn task_notice(task: &str, epochs: Option<usize>, seed: Option<u64>) -> PyResult<Option<String>> {
    Ok(resized(task, epochs, seed)?.changed_notice())
}

/// The spec of one `(name, learner)` pair: a spec string keyed by its own text when `name`
/// is that text, else keyed `name`; a callable is a Python learner's factory.
fn spec_of(py: Python<'_>, name: &str, learner: Py<PyAny>) -> PyResult<LearnerSpec> {
    let Ok(text) = learner.extract::<String>(py) else {
        if !learner.bind(py).is_callable() {
            return Err(PyValueError::new_err(format!("learner '{name}': expected a spec string or a factory callable")));
        }
        return Ok(python_spec(name, learner));
    };
    let spec = LearnerSpec::parse(&text).map_err(|e| PyValueError::new_err(format!("learner '{name}': {e}")))?;
    if spec.key() == name {
        return Ok(spec);
    }
    Ok(LearnerSpec::custom(name, Arc::new(move |ctx: &LearnerContext| spec.build(ctx).map(|l| l as Box<dyn Learner>))))
}

/// Runs `learners` (`(name, spec or factory)` pairs) on `task` with the GIL released and
/// returns the summary as a dict. `epochs` and `seed` override the task's (and so change its
/// hash, as on the command line).
#[pyfunction]
#[pyo3(signature = (task, learners, epochs = None, seed = None, out = None, threads = 0, learner_timeout = 30.0, learner_threads = 1))]
#[allow(clippy::too_many_arguments)]
pub fn bench(
    py: Python<'_>,
    task: &str,
    learners: Vec<(String, Py<PyAny>)>,
    epochs: Option<usize>,
    seed: Option<u64>,
    out: Option<PathBuf>,
    threads: usize,
    learner_timeout: f64,
    learner_threads: u32,
) -> PyResult<Py<PyAny>> {
    let task = resized(task, epochs, seed)?;
    let timeout = Duration::try_from_secs_f64(learner_timeout)
        .ok()
        .filter(|t| !t.is_zero())
        .ok_or_else(|| PyValueError::new_err(format!("learner_timeout = {learner_timeout}: expected a positive number of seconds")))?;
    let specs = learners.into_iter().map(|(name, l)| spec_of(py, &name, l)).collect::<PyResult<Vec<_>>>()?;
    let out = out.unwrap_or_else(|| PathBuf::from("results/bench").join(&task.id));
    let options = BenchOptions {
        out,
        threads,
        learner_timeout: timeout,
        learner_threads: (learner_threads > 0).then_some(learner_threads),
        resume: false,
        replays: None,
        // As on the command line (`--learner-isolation none`): sandboxed needs an interpreter
        // Landlock can reach (docs/PROTOCOL.md, Isolation).
        learner_isolation: graspbench::learn::Isolation::None,
    };
    let summary = py.detach(|| guard(|| run_bench(&task, &specs, &options, &|| {}).map_err(to_py)))?;
    to_dict(py, &summary)
}
