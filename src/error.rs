//! The crate's one error type. Library code returns [`Result`]; only the binary turns
//! errors into messages and exit codes.

use std::path::PathBuf;

/// Everything that can go wrong in graspbench, with the data needed to say exactly what.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A data file (CSV of exemplars, results) is malformed.
    #[error("{}{}: {reason}", path.display(), location(*row, column.as_deref()))]
    Data {
        /// The file.
        path: PathBuf,
        /// 1-based line number in the file (the header is line 1), if known.
        row: Option<usize>,
        /// The column name, if known.
        column: Option<String>,
        /// What is wrong.
        reason: String,
    },
    /// A parameter is out of its valid range.
    #[error("invalid {name} = {value}: expected {expected}")]
    InvalidParam {
        /// Parameter name, as the user spells it.
        name: String,
        /// The offending value.
        value: String,
        /// What would be accepted.
        expected: String,
    },
    /// A configuration file (a scene) is malformed or holds an unusable value.
    #[error("{}{}{}: {reason}", path.display(), line.map(|l| format!(": line {l}")).unwrap_or_default(), field.as_ref().map(|f| format!(": field `{f}`")).unwrap_or_default())]
    Config {
        /// The file.
        path: PathBuf,
        /// 1-based line, if known.
        line: Option<usize>,
        /// The dotted field name (`integration.dt_s`), if known.
        field: Option<String>,
        /// What is wrong.
        reason: String,
    },
    /// Reading or writing a file failed. The operating-system error is part of the message
    /// and deliberately not a `source()`, so that a printed error chain carries it once.
    #[error("{}: {os}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating-system error.
        os: std::io::Error,
    },
    /// Another process holds the lock on an output (see [`crate::files::OutputLock`]).
    #[error("another graspbench run (pid {pid}) is writing {}; its lock is {}", path.display(), lock.display())]
    Locked {
        /// The output being written.
        path: PathBuf,
        /// The process that holds the lock.
        pid: u32,
        /// The lock file.
        lock: PathBuf,
    },
    /// A figure could not be drawn.
    #[error("figure {}: {reason}", path.display())]
    Figure {
        /// The figure file.
        path: PathBuf,
        /// The drawing backend's message.
        reason: String,
    },
    /// A mesh file (an object's OBJ, STL or PLY) is unreadable or unusable.
    #[error("{}: {reason}", path.display())]
    Mesh {
        /// The mesh file (or its sidecar).
        path: PathBuf,
        /// What is wrong, in one line.
        reason: String,
    },
    /// An object named on the command line (or in a scene file) could not be resolved: not a
    /// primitive, a known object or a mesh file.
    #[error("object '{given}': {reason}")]
    Object {
        /// What was given.
        given: String,
        /// What was tried, and why each failed.
        reason: String,
    },
    /// A learner failed during an epoch: it could not be built, answered nonsense, crashed
    /// or did not answer in time. Only that learner's epoch is lost.
    #[error("learner {learner}, epoch {epoch}: {cause}")]
    Learner {
        /// The learner's key (its spec).
        learner: String,
        /// The epoch.
        epoch: u32,
        /// What went wrong, naming the op and quoting the offending text (a
        /// `learn::LearnerError`, boxed so that this bottom layer names no layer above it).
        cause: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A Rerun recording could not be written (no Python, no rerun-sdk, or the converter
    /// failed).
    #[error("recording {}: {reason}", path.display())]
    Recording {
        /// The recording (`.rrd`) being written.
        path: PathBuf,
        /// What went wrong, and what to install if something is missing.
        reason: String,
    },
    /// A results folder is unusable (e.g. `--resume` on a folder from another configuration).
    #[error("{}: {reason}", path.display())]
    Results {
        /// The run folder.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// One job of a run failed (its checkpoint keeps the others for `--resume`).
    #[error("job {job}: {reason}")]
    JobFailed {
        /// The job's name (`o0-c1-r3`, `e12`, …).
        job: String,
        /// Why it failed.
        reason: String,
    },
}

impl Error {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, os: std::io::Error) -> Self {
        Error::Io { path: path.into(), os }
    }
}

/// `": line 3, column 'a'"`, `": line 3"`, `": column 'a'"` or nothing.
fn location(row: Option<usize>, column: Option<&str>) -> String {
    match (row, column) {
        (Some(r), Some(c)) => format!(": line {r}, column '{c}'"),
        (Some(r), None) => format!(": line {r}"),
        (None, Some(c)) => format!(": column '{c}'"),
        (None, None) => String::new(),
    }
}

/// The crate's result alias.
pub type Result<T> = std::result::Result<T, Error>;
