//! graspbench's integration tests: one test binary, one module per concern.

mod anywhere;
mod architecture;
mod bench;
mod cli;
mod determinism;
mod evaluation;
mod fuzz;
mod lab;
mod learners;
mod objects;
mod own_study;
mod paper_sim;
mod perception;
mod physics_check;
mod physics_v2;
mod properties;
mod references;
mod replays;
mod results;
mod robot;
mod scan;
mod shape;
mod shards;
mod suites;
mod trial;
mod util;
