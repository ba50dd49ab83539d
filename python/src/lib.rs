//! `graspbench._native`: the Python bindings of graspbench. The pure-Python package
//! (`python/graspbench/`) wraps them in a Gymnasium environment, the benchmark call and the
//! results loader; this module stays thin: a task's grasps one at a time ([`session`]), the
//! benchmark with Python learners ([`bench`]), the action frame's axes for pictures of a grasp
//! ([`frame`]), and errors that reach Python as exceptions,
//! never as an abort ([`errors`]).

mod bench;
mod errors;
mod frame;
mod learner;
mod session;

use pyo3::prelude::*;

/// The module's contents.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("GraspbenchError", m.py().get_type::<errors::GraspbenchError>())?;
    m.add("InvalidTrial", m.py().get_type::<errors::InvalidTrial>())?;
    m.add_class::<session::Session>()?;
    m.add_class::<session::VecSession>()?;
    m.add_function(wrap_pyfunction!(bench::tasks, m)?)?;
    m.add_function(wrap_pyfunction!(bench::task_definition, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench, m)?)?;
    m.add_function(wrap_pyfunction!(bench::task_notice, m)?)?;
    m.add_function(wrap_pyfunction!(errors::panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(frame::action_axes, m)?)?;
    m.add_function(wrap_pyfunction!(frame::finger_axis, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
