//! Errors across the boundary: bad input is a `ValueError`, anything else graspbench reports
//! is a `GraspbenchError`, and a panic in Rust is caught and becomes a `GraspbenchError`
//! too, so Python never aborts.

use graspbench::Error;
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

create_exception!(_native, GraspbenchError, PyException, "An error reported by graspbench (a file it cannot read or write, a failed run).");
create_exception!(
    _native,
    InvalidTrial,
    GraspbenchError,
    "A grasp trial whose simulation broke down (the PhysicsInvalid outcome); `args[1]` is the step's info."
);

/// The Python exception for a graspbench error: `ValueError` for a bad parameter.
pub fn to_py(e: Error) -> PyErr {
    match e {
        Error::InvalidParam { .. } => PyValueError::new_err(e.to_string()),
        _ => GraspbenchError::new_err(e.to_string()),
    }
}

/// Runs `f`, turning a panic into a `GraspbenchError` that names it.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("(no message)");
        Err(GraspbenchError::new_err(format!("graspbench panicked (a bug; please report it): {message}")))
    })
}

/// Panics inside [`guard`] on purpose, so a test can check that a Rust panic reaches Python
/// as a `GraspbenchError` and the interpreter lives on. Not part of the public API.
#[pyfunction]
#[pyo3(name = "_panic_for_test")]
pub fn panic_for_test(message: &str) -> PyResult<()> {
    guard(|| panic!("{message}"))
}
