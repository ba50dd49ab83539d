//! A task's grasps one at a time ([`Session`], behind `graspbench.GraspEnv`) and N of them in
//! parallel on a thread pool with the GIL released ([`VecSession`], behind
//! `graspbench.GraspVecEnv`). Both wrap [`GraspSession`]; the Python layer makes the arrays.

use crate::errors::{guard, to_py};
use graspbench::bench::Task;
use graspbench::experiment::{Episode, GraspSession};
use graspbench::learn::{check_action, logged_names, logged_values, Action, Field};
use graspbench::oracle::Sight;
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;
use serde::Serialize;

/// What one grasp showed and measured: the step's `info` (wall times excluded, so that
/// equal seeds and actions give equal infos).
#[derive(Serialize)]
struct StepInfo<'a> {
    mode: &'a str,
    success: bool,
    interaction: u32,
    object_index: u32,
    object_name: &'a str,
    retired: bool,
    true_dims_mm: [f64; 3],
    perceived_dims_mm: &'a [f64],
    action: &'a [f64],
    closing_extent_mm: Option<f64>,
    quality: f64,
    finger_forces_n: Option<[f64; 2]>,
    lift_m: Option<f64>,
    slip_m: Option<f64>,
    final_gap_m: Option<f64>,
    touched: Option<[bool; 2]>,
    reason: Option<&'a str>,
    placement_xy_m: [f64; 2],
    placement_yaw_deg: f64,
    fitted: Option<bool>,
    perception_failure: Option<&'a str>,
}

/// What the robot saw of the presented object: the reset's `info` and its percept.
#[derive(Serialize)]
struct Presented<'a> {
    percept: &'a [f64],
    percept_names: Vec<String>,
    object_name: &'a str,
    perception_failure: Option<&'a str>,
}

fn step_info(py: Python<'_>, e: &Episode, fields: &[Field]) -> PyResult<Py<PyAny>> {
    let d = e.object.dims;
    let perceived = logged_values(fields, &e.sight.percept);
    let detail = e.attempt.detail.as_deref();
    let info = StepInfo {
        mode: e.attempt.mode,
        success: e.attempt.outcome.is_success(),
        interaction: e.interaction,
        object_index: e.object_index,
        object_name: &e.object.name,
        retired: e.retired,
        true_dims_mm: [d.h_mm, d.w_mm, d.l_mm],
        perceived_dims_mm: &perceived.0,
        action: &e.action.0,
        closing_extent_mm: Some(e.attempt.closing_extent_mm).filter(|v| v.is_finite()),
        quality: e.attempt.quality,
        finger_forces_n: detail.map(|t| t.finger_forces_n),
        lift_m: detail.map(|t| t.lift_m),
        slip_m: detail.map(|t| t.slip_m),
        final_gap_m: detail.map(|t| t.final_gap_m),
        touched: detail.map(|t| t.touched),
        reason: detail.and_then(|t| t.outcome.reason()),
        placement_xy_m: e.sight.placement.xy_m,
        placement_yaw_deg: e.sight.placement.yaw_rad.to_degrees(),
        fitted: e.sight.fitted,
        perception_failure: e.sight.failure.as_deref(),
    };
    to_dict(py, &info)
}

/// `value` as Python dicts and lists, through JSON values (so arrays are lists and a NaN is
/// `None`, as in the results files).
pub fn to_dict(py: Python<'_>, value: &impl Serialize) -> PyResult<Py<PyAny>> {
    let json = serde_json::to_value(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(pythonize::pythonize(py, &json)?.unbind())
}

/// The reset's dict: the percept's number fields as a list under `percept` (with their
/// `percept_names`; every value where all fields are numbers), and the whole percept as a
/// float64 NumPy array under `percept_array`, which takes over a copy of the Rust buffer (one
/// `memcpy`, no Python object per value).
fn presented(py: Python<'_>, sight: &Sight, fields: &[Field], object_name: &str) -> PyResult<Py<PyAny>> {
    let logged = logged_values(fields, &sight.percept);
    let names = if fields.is_empty() { Vec::new() } else { logged_names(fields) };
    let p = Presented { percept: &logged.0, percept_names: names, object_name, perception_failure: sight.failure.as_deref() };
    let dict = to_dict(py, &p)?;
    dict.bind(py).set_item("percept_array", sight.percept.0.clone().into_pyarray(py))?;
    Ok(dict)
}

fn find_task(task: &str) -> PyResult<Task> {
    Task::lookup(task).map_err(to_py)
}

/// `values` as an action of `session`'s space; the reason it is not one otherwise.
fn checked_action(session: &GraspSession, values: Vec<f64>) -> Result<Action, String> {
    let action = Action(values);
    check_action(session.action_space(), &action)?;
    Ok(action)
}

/// One task's grasps, one per call of `grasp`: `present()` shows the object on the table
/// (the task's object stream and retirement rule), `grasp(action)` tries the action on it.
#[pyclass(module = "graspbench._native")]
pub struct Session {
    inner: GraspSession,
    last_wall_ms: f64,
}

#[pymethods]
impl Session {
    /// A session on `task` at the start of epoch `epoch` of master seed `seed`.
    #[new]
    #[pyo3(signature = (task, seed, epoch = 0))]
    fn new(task: &str, seed: u64, epoch: u32) -> PyResult<Self> {
        guard(|| Ok(Session { inner: find_task(task)?.session(seed, epoch).map_err(to_py)?, last_wall_ms: 0.0 }))
    }

    /// Starts epoch `epoch` of master seed `seed` afresh.
    #[pyo3(signature = (seed, epoch = 0))]
    fn restart(&mut self, seed: u64, epoch: u32) {
        self.inner.restart(seed, epoch);
    }

    /// The presented object as a dict: `percept`, `percept_names`, `object_name`,
    /// `perception_failure` (None when it was seen). Asking again before `grasp` shows the
    /// same sight.
    fn present(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        guard(|| {
            let fields = self.inner.percept_fields();
            let name = self.inner.object().name.clone();
            let sight = py.detach(|| self.inner.present().clone());
            presented(py, &sight, &fields, &name)
        })
    }

    /// Tries `action` on the presented object (GIL released) and returns the step's info.
    /// An action of the wrong length or outside the space is a `ValueError`.
    fn grasp(&mut self, py: Python<'_>, action: Vec<f64>) -> PyResult<Py<PyAny>> {
        guard(|| {
            let action = checked_action(&self.inner, action).map_err(PyValueError::new_err)?;
            let episode = py.detach(|| self.inner.grasp(&action)).map_err(to_py)?;
            self.last_wall_ms = episode.attempt.wall_ms;
            step_info(py, &episode, &self.inner.percept_fields())
        })
    }

    /// The wall time of the last grasp's trial inside Rust, ms (0 on the kinematic task): the
    /// same trial through the Rust API, against which the binding's overhead is measured.
    #[getter]
    fn last_wall_ms(&self) -> f64 {
        self.last_wall_ms
    }

    /// The action attributes' names, lower and upper bounds.
    #[getter]
    fn action_space(&self) -> (Vec<String>, Vec<f64>, Vec<f64>) {
        let s = self.inner.action_space();
        (s.names.clone(), s.low.clone(), s.high.clone())
    }

    /// The percept attributes' names.
    #[getter]
    fn percept_names(&self) -> Vec<String> {
        self.inner.percept_names()
    }

    /// The percept's fields as `(name, shape, unit)`, in the order of its values (a shape of
    /// `[]` is one number): what the environment's observation space is made from.
    #[getter]
    fn percept_fields(&self) -> Vec<(String, Vec<usize>, String)> {
        self.inner.percept_fields().into_iter().map(|f| (f.name, f.shape, f.unit)).collect()
    }

    /// The gripper's full opening, mm, as the task's oracle has it (the renderer draws the
    /// jaws at it); None when the oracle has no gripper.
    #[getter]
    fn gripper_span_mm(&self) -> Option<f64> {
        self.inner.gripper_span_mm()
    }
}

/// N sessions of one task stepped together on a thread pool of its own, the GIL released.
/// Each session is exactly the [`Session`] with its seed: the batch is bit-identical to
/// stepping them one by one.
#[pyclass(module = "graspbench._native")]
pub struct VecSession {
    sessions: Vec<GraspSession>,
    pool: rayon::ThreadPool,
}

#[pymethods]
impl VecSession {
    /// One session per seed in `seeds`, at epoch `epoch`; `threads` workers (0: one per core).
    #[new]
    #[pyo3(signature = (task, seeds, epoch = 0, threads = 0))]
    fn new(task: &str, seeds: Vec<u64>, epoch: u32, threads: usize) -> PyResult<Self> {
        guard(|| {
            if seeds.is_empty() {
                return Err(PyValueError::new_err("a vector session needs at least one seed"));
            }
            let task = find_task(task)?;
            let sessions = seeds.iter().map(|&s| task.session(s, epoch)).collect::<graspbench::Result<Vec<_>>>().map_err(to_py)?;
            let pool = graspbench::run::thread_pool(threads).map_err(to_py)?;
            Ok(VecSession { sessions, pool })
        })
    }

    /// Restarts session `index` at epoch `epoch` of master seed `seed`.
    #[pyo3(signature = (index, seed, epoch = 0))]
    fn restart(&mut self, index: usize, seed: u64, epoch: u32) -> PyResult<()> {
        let n = self.sessions.len();
        let s = self.sessions.get_mut(index).ok_or_else(|| PyValueError::new_err(format!("index {index} is not below {n}")))?;
        s.restart(seed, epoch);
        Ok(())
    }

    /// Every session's presented object (see `Session.present`), perceived in parallel.
    fn present(&mut self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        guard(|| {
            let Self { sessions, pool } = self;
            let sights: Vec<Sight> = py.detach(|| pool.install(|| sessions.par_iter_mut().map(|s| s.present().clone()).collect()));
            sights.iter().zip(&self.sessions).map(|(sight, s)| presented(py, sight, &s.percept_fields(), &s.object().name)).collect()
        })
    }

    /// Tries `actions[i]` in session i, all in parallel with the GIL released, and returns
    /// their infos. Every action is checked first: a bad one is a `ValueError` and no
    /// session moves.
    fn grasp(&mut self, py: Python<'_>, actions: Vec<Vec<f64>>) -> PyResult<Vec<Py<PyAny>>> {
        guard(|| {
            if actions.len() != self.sessions.len() {
                return Err(PyValueError::new_err(format!("{} actions for {} sessions", actions.len(), self.sessions.len())));
            }
            let actions = actions
                .into_iter()
                .zip(&self.sessions)
                .enumerate()
                .map(|(i, (a, s))| checked_action(s, a).map_err(|e| PyValueError::new_err(format!("session {i}: {e}"))))
                .collect::<PyResult<Vec<Action>>>()?;
            let Self { sessions, pool } = self;
            let episodes = py.detach(|| {
                pool.install(|| {
                    sessions.par_iter_mut().zip(&actions).map(|(s, a)| s.grasp(a)).collect::<graspbench::Result<Vec<Episode>>>()
                })
            });
            let fields = self.sessions.first().map(GraspSession::percept_fields).unwrap_or_default();
            episodes.map_err(to_py)?.iter().map(|e| step_info(py, e, &fields)).collect()
        })
    }

    /// The number of sessions.
    fn __len__(&self) -> usize {
        self.sessions.len()
    }
}
