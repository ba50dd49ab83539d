//! The environment a learner's child process starts with, as far as both the plain `exec:`
//! launch and the sandboxed one ([`super::sandbox`]) need it: the maths libraries' thread
//! variables, so that N epochs in parallel do not start N pools of one thread per core.

/// The variables that size the thread pools of the usual maths libraries (OpenMP, OpenBLAS,
/// MKL, BLIS, Accelerate, numexpr, Numba, Rayon, Polars, PyTorch's interop pool, TensorFlow).
/// Each sizes its pool by the machine's cores when unset, so N epochs in parallel would start
/// N pools of one thread per core: a child gets `HostSettings::child_threads` in every one
/// the user has not set.
pub const THREAD_VARIABLES: [&str; 11] = [
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "NUMBA_NUM_THREADS",
    "RAYON_NUM_THREADS",
    "POLARS_MAX_THREADS",
    "TF_NUM_INTEROP_THREADS",
    "TF_NUM_INTRAOP_THREADS",
];

/// The variables of [`THREAD_VARIABLES`] a child is started with: `threads` in every one
/// `parent` (the environment graspbench runs in) leaves unset; nothing for `None`.
pub fn thread_environment(threads: Option<u32>, parent: impl Fn(&str) -> Option<std::ffi::OsString>) -> Vec<(&'static str, String)> {
    let Some(n) = threads else { return Vec::new() };
    THREAD_VARIABLES.iter().filter(|v| parent(v).is_none()).map(|v| (*v, n.to_string())).collect()
}
