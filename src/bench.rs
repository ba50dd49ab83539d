//! The benchmark in one place, for library users: versioned tasks
//! ([`crate::experiment::Task`]), the run ([`crate::run::run_bench`]), the scores
//! ([`crate::experiment::BenchSummary`]) and the leaderboard ([`crate::report::leaderboard`]).
//! Each lives in its layer; this module only gathers their names.

pub use crate::experiment::{BenchSummary, Checkpoint, FailedEpoch, LearnerScore, Task, TaskProtocol, TaskStudy};
pub use crate::report::{leaderboard, write_leaderboard, Leaderboard};
pub use crate::run::{run_bench, BenchOptions};
