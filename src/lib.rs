//! # graspbench
//!
//! A benchmark for learning to grasp, reproducing and extending Salganicoff, Ungar and
//! Bajcsy, *Active Learning for Vision-Based Robot Grasping* (IE-ID3).
//!
//! ## What a user's crate needs
//!
//! The names re-exported at the top of the crate: the learner interface ([`Learner`], its
//! [`Percept`], [`Action`], [`ActionSpace`], [`Outcome`]) and how learners are chosen
//! ([`LearnerSpec`], including [`LearnerSpec::custom`] for your own); the versioned benchmark
//! [`Task`]s and [`run_bench`]; the scene file ([`SceneSpec`]) and one grasp trial
//! ([`PreparedTrial`], [`TrialReport`]); the studies ([`SimStudy`], [`LabStudy`],
//! [`PerceptionStudy`]) and the run layer's one shape for them ([`Study`], [`run_study`],
//! [`run_study_shard`], [`merge_study`], [`Registry`]). The modules below hold the rest.
//!
//! ```
//! use graspbench::{LearnerSpec, SimStudy};
//!
//! // Section 3.4's study, small: IE-ID3 against random on the kinematic oracle.
//! let study = SimStudy {
//!     epochs: 2,
//!     interactions: 20,
//!     classification_window: 10,
//!     learners: vec![LearnerSpec::parse("ie_id3").unwrap(), LearnerSpec::parse("random").unwrap()],
//!     ..SimStudy::default()
//! };
//! study.check().unwrap();
//! let epochs = study.run(&|| {}).unwrap();
//! let summary = graspbench::experiment::summarize(&study, &epochs);
//! assert_eq!(summary.learners.len(), 2);
//! assert!(summary.learners["ie_id3"].mean_hit_rate > 0.0);
//! ```
//!
//! ## The pipeline
//!
//! ```text
//! ObjectSource ──► object ──► GraspOracle::perceive ──► Sight (percept P, where it lies)
//!     (physics: PreparedTrial settles the object, scan::perceive sweeps, processes, fits)
//!                                   │
//!        Learner::select(P, space, rng) ──► action A ──► GraspOracle::attempt ──► outcome O
//!     (physics: PreparedTrial::grasp: transit, guarded approach, guarded close, lift, hold, check)
//!                                   │
//!        Learner::observe(P, A, O); TrialRecord ──► run:: ──► report:: ──► results/<run>/
//! ```
//!
//! ## Module map, by layer
//!
//! Each module imports only from the layers below it (the full picture, and where a new
//! learner, oracle, object source or study goes, is in `docs/ARCHITECTURE.md`; the test
//! `architecture::layers_import_downwards_only` holds the code to it).
//!
//! | layer | module | role |
//! |---|---|---|
//! | 0 | [`error`] | the crate's error type, every variant naming the file, field, learner or epoch |
//! | 1 | [`math`], [`seed`], [`files`] | frames and conversions; the (seed, job, purpose) random streams; atomic writes and the output lock |
//! | 2 | [`learn`] | the learner interface and its open registry (`LearnerSpec`), ID3 with real-valued splits, C4.5 pruning, Wilson bounds, IE-ID3, the baselines, learners in other languages over JSON lines (`exec:`) |
//! | 2 | [`stats`] | pure statistics of scores and logs: IQM, stratified bootstrap intervals, probability of improvement, performance profiles, power, off-policy estimators |
//! | 3 | [`robot`] | the PUMA 560 (Corke's `mdl_puma560`): forward and closed-form inverse kinematics, joint and Cartesian moves |
//! | 3 | [`shape`] | superquadrics, the Solina–Bajcsy fit, the canonical (h, w, l) percept and the object-centred action frame |
//! | 4 | [`scene`] | the scene file (every physical constant, the gripper's span included), the rapier world: table, foam pad, object, gripper, the carriers (arm or free gripper) |
//! | 5 | [`objects`] | object meshes with sidecars: validation, VHACD decomposition cached on disk, the paper's six (built in), catalogs, object sources, the settle test |
//! | 5 | [`scan`] | the laser-stripe scanner and the one perception chain ([`scan::perceive`]: sweep, range processing, fit) |
//! | 6 | [`trial`] | the grasp trial, staged: settle, perceive, then grasp by phases, ending in an outcome |
//! | 7 | [`oracle`] | [`oracle::GraspOracle`]: the section 3.4 kinematic model or the rapier trial, perceiving by truth or scan |
//! | 8 | [`experiment`] | the one protocol loop, the simulation and laboratory studies as data, the versioned benchmark tasks and their scores, the cross-check, statistics |
//! | 9 | [`report`] | pure functions of results: run folders, CSV, JSON, manifests, figures, `REPORT.md`, the leaderboard |
//! | 10 | [`run`] | a whole configuration checked, the one thread pool, jobs run and checkpointed, run folders written; any learners on a versioned task; any study split into shards and merged |
//! | 11 | [`bench`] | the benchmark's names gathered for library users: tasks, scores, the run, the leaderboard |
//!
//! The command line (`src/cli`, in the binary) parses arguments into the run layer's options
//! and prints what comes back; `main.rs` turns errors into messages and exit codes.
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
pub mod stats;
pub mod trial;

pub use error::{Error, Result};
pub use experiment::{LabStudy, PerceptionStudy, SimStudy, Task};
pub use learn::{Action, ActionSpace, Learner, LearnerContext, LearnerParams, LearnerSpec, Outcome, Percept};
pub use run::{merge_study, run_bench, run_study, run_study_shard, Registry, RunPlace, Study};
pub use scene::SceneSpec;
pub use trial::{PreparedTrial, TrialOutcome, TrialReport};
