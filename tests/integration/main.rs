//! graspbench's integration tests: one test binary, one module per concern.

mod cli;
mod determinism;
mod paper_sim;
mod properties;
mod results;
mod robot;
mod trial;
mod util;
