//! Command-line interface: the argument definitions of every command and what they run.
//! One file per command; this one holds the top level.

mod aggregate;
mod arm;
mod bench;
mod crosscheck;
mod dataset;
mod fit;
mod flags;
mod merge;
mod objects;
mod ope;
mod output;
mod paper;
mod perception;
mod physics_check;
mod power;
mod scan;
mod scene;
mod site;
mod submit;
mod suite;
mod task;
mod tree;
mod trial;
mod urdf;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// graspbench: learning to grasp with IE-ID3 (interval estimation over an ID3 tree of the
/// joint perception–action space), its baselines, and the paper's studies.
#[derive(Debug, Parser)]
#[command(name = "graspbench", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The top-level commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Reproduce the paper's studies (every study with defaults, or one of them).
    Paper(paper::PaperArgs),
    /// Benchmark any learners (built-in or exec:CMD) on a versioned task; --list shows the tasks.
    Bench(bench::BenchArgs),
    /// Rank benchmark runs of one task, with paired intervals against IE-ID3.
    Leaderboard(bench::LeaderboardArgs),
    /// Merge the shard folders of one sharded run (any study's --shard I/N) into its run folder.
    Merge(merge::MergeArgs),
    /// Fit an ID3 tree to a CSV of exemplars, optionally score a test CSV, and print it.
    Tree(tree::TreeArgs),
    /// Run one rapier grasp trial (PUMA arm, parallel-jaw gripper, guarded close, lift and
    /// force check) and print its outcome, forces and failure mode.
    Trial(trial::TrialArgs),
    /// Sweep the laser-stripe scanner over an object, process the range image and fit a
    /// superquadric (range image PNG/CSV, points, fit JSON, a figure like the paper's fig. 5).
    Scan(scan::ScanArgs),
    /// Compare physics with the kinematic model on random boxes (confusion tables and the
    /// disagreements by cause, per band of φ).
    Crosscheck(crosscheck::CrossCheckArgs),
    /// Validate the grasp's contact physics against closed-form answers: the drop threshold
    /// against Coulomb's limit, the slip, an incline's sliding angle, the finger-force readout,
    /// the resting force and the torsional limit (REPORT.md, figures, summary.json).
    PhysicsCheck(physics_check::PhysicsCheckArgs),
    /// Redraw the figures and REPORT.md of a finished simulation run from its files.
    Figures(paper::FiguresArgs),
    /// Kinematics of the simulated PUMA 560 arm: joint angles to flange pose (fk) and back (ik).
    ///
    /// The arm is Peter Corke's Robotics Toolbox model mdl_puma560: standard Denavit-Hartenberg
    /// parameters a = [0, 0.4318, 0.0203, 0, 0, 0] m, d = [0, 0, 0.15005, 0.4318, 0, 0] m,
    /// alpha = [90, 0, -90, 90, -90, 0] deg, with its joint limits. Poses are those of the bare
    /// flange (its origin is the wrist centre) in the arm's base frame: origin where the
    /// vertical joint-1 axis meets the shoulder (joint-2) axis, z up, x forward at q1 = 0. No base
    /// or tool transform is applied. Lengths are metres; angles are degrees on the command line
    /// and in the tables, radians in JSON.
    Arm(arm::ArmArgs),
    /// Fit a superquadric (Solina and Bajcsy 1990) to a point cloud and print its semi-axes,
    /// shape, pose and the canonical (h, w, l) of section 3.1 (h along gravity, w <= l).
    Fit(fit::FitArgs),
    /// Object meshes: list them, check them (one line per mesh), add one (validated, its
    /// sidecar written and its convex decomposition cached), or generate the paper's six.
    Objects(objects::ObjectsArgs),
    /// The scene file: export the default scene built into graspbench, or check one.
    Scene(scene::SceneArgs),
    /// Paired epochs needed to detect a difference of hit rates, from a run's variance.
    Power(power::PowerArgs),
    /// Estimate a policy's hit rate from a run's logged trials (IPS, SNIPS, doubly robust).
    Ope(ope::OpeArgs),
    /// Aggregate learners across tasks (one run each): IQM, probability of improvement.
    Aggregate(aggregate::AggregateArgs),
    /// Offline datasets: export a run's logged trials as Parquet.
    Dataset(dataset::DatasetArgs),
    /// Task files: make a versioned task of your own folder of objects (`task new`).
    Task(task::TaskArgs),
    /// Render the static leaderboard website of run folders (works from file://).
    Site(site::SiteArgs),
    /// Pack a benchmark run (summary, scores, manifest, trials, learners' identities) into one file.
    Submit(submit::SubmitArgs),
    /// Accept a submitted bundle only if a sample of its epochs re-runs here byte for byte.
    Verify(submit::VerifyArgs),
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Paper(args) => match args.study {
            Some(paper::PaperStudy::Sim(sim)) => paper::paper_sim(&sim),
            Some(paper::PaperStudy::Lab(lab)) => paper::paper_lab(&lab),
            Some(paper::PaperStudy::Perception(p)) => perception::perception(&p),
            None => paper::paper_all(&args),
        },
        Command::Bench(args) => bench::bench(&args),
        Command::Leaderboard(args) => bench::leaderboard_cmd(&args),
        Command::Merge(args) => merge::merge_cmd(&args),
        Command::Tree(args) => tree::tree(&args),
        Command::Figures(args) => paper::figures(&args),
        Command::Arm(args) => arm::arm(&args),
        Command::Trial(args) => trial::trial(&args),
        Command::Fit(args) => fit::fit(&args),
        Command::Objects(args) => objects::objects(&args),
        Command::Crosscheck(args) => crosscheck::crosscheck(&args),
        Command::PhysicsCheck(args) => physics_check::physics_check(&args),
        Command::Scan(args) => scan::scan_cmd(&args),
        Command::Scene(args) => scene::scene(&args),
        Command::Power(args) => power::power(&args),
        Command::Ope(args) => ope::ope(&args),
        Command::Aggregate(args) => aggregate::aggregate(&args),
        Command::Dataset(args) => dataset::dataset(&args),
        Command::Task(args) => task::task(&args),
        Command::Site(args) => site::site(&args),
        Command::Submit(args) => submit::submit(&args),
        Command::Verify(args) => submit::verify_cmd(&args),
    }
}
