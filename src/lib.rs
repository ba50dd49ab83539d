//! # graspbench
//!
//! A benchmark for learning to grasp, reproducing and extending Salganicoff, Ungar and
//! Bajcsy, *Active Learning for Vision-Based Robot Grasping* (IE-ID3).
//!
//! ## The pipeline
//!
//! ```text
//! ObjectSource ──► object ──► GraspOracle::perceive ──► percept P
//!                                   │
//!        Learner::select(P, space, rng) ──► action A ──► GraspOracle::attempt ──► outcome O
//!                                   │
//!        Learner::observe(P, A, O); TrialRecord ──► results/<run>/ ──► figures, REPORT.md
//! ```
//!
//! ## Module map
//!
//! | module | role |
//! |---|---|
//! | [`bench`] | versioned tasks, the benchmark run of any learners with its canonical scores, the leaderboard |
//! | [`learn`] | the learner interface, ID3 with real-valued splits, C4.5 pruning, Wilson bounds, IE-ID3 and the baselines |
//! | [`objects`] | object meshes (OBJ, STL, PLY) with TOML sidecars: validation, VHACD decomposition cached on disk, the paper's six objects, catalogs and the settle test |
//! | [`oracle`] | grasp outcome models: the section 3.4 kinematic clearance oracle and its object distribution |
//! | [`experiment`] | the one protocol loop, parallel epochs, and the paper's statistics |
//! | [`report`] | results files (atomic run folders, CSV, JSON, manifest), figures and `REPORT.md` |
//! | [`robot`] | the PUMA 560 arm (Corke's `mdl_puma560`): forward and closed-form inverse kinematics, joint and Cartesian moves |
//! | [`scan`] | the laser-stripe scanner on the perceptual arm: ray-cast range images, shadows, noise, erosion and subsampling |
//! | [`seed`] | the (seed, epoch, purpose) random streams |
//! | [`shape`] | superquadrics: the inside–outside function, top views, the Solina–Bajcsy fit to a point cloud and the canonical (h, w, l) percept |
//! | [`error`] | the crate's error type |
//! | [`files`] | atomic writes and the output lock, for every layer |
//!
//! ## Determinism
//!
//! Every random draw comes from [`seed::SeedStream::stream`] for a named purpose; epochs are
//! collected in index order. The same seed gives bit-identical results on any number of
//! threads.

#![warn(missing_docs)]

pub mod bench;
pub mod error;
pub mod experiment;
pub mod files;
pub mod learn;
pub mod math;
pub mod objects;
pub mod oracle;
pub mod report;
pub mod robot;
pub mod run;
pub mod scan;
pub mod scene;
pub mod seed;
pub mod shape;
pub mod trial;

pub use error::{Error, Result};
