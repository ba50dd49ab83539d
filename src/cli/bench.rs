//! `graspbench bench` and `graspbench leaderboard`: any learners on a versioned task, and the
//! ranking of finished runs.

use super::flags::{positive_seconds, StudyFlags};
use super::output::{finish_shard, first_failure, print_bench_summary, print_replays, progress_bar};
use anyhow::{bail, Result};
use clap::Args;
use graspbench::bench::{leaderboard, run_bench, write_leaderboard, BenchOptions, Task};
use graspbench::learn::{Isolation, LearnerContext, LearnerParams, LearnerSpec};
use graspbench::oracle::GraspOracle;
use graspbench::run::run_bench_shard;
use std::path::PathBuf;
use std::time::Duration;

/// `graspbench bench`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench bench --list\n  graspbench bench --task sim-kinematic-v1 --learner ie_id3 --learner open_loop --learner random\n  graspbench bench --task sim-kinematic-v1 --learner \"exec:python3 examples/learners/python_tree.py\" --epochs 20\n  graspbench bench --task lab-v1 --learner ie_id3 --replay-dir replays --replay-outcome failure   # physics tasks\n\nSPEC is a built-in name with optional :key=value,... (ie_id3:alpha=0.05) or exec:CMD ARGS...\n(see docs/PROTOCOL.md). --epochs and --seed change the task's definition and so its hash."
)]
pub struct BenchArgs {
    /// The task's id (see --list).
    #[arg(long, required_unless_present_any = ["list", "task_file"], conflicts_with = "task_file")]
    pub task: Option<String>,
    /// A task file (`graspbench task new`'s, or a run's task.json) instead of a shipped id.
    #[arg(long)]
    pub task_file: Option<PathBuf>,
    /// A learner spec; repeat for several.
    #[arg(long = "learner", value_parser = LearnerSpec::parse, required_unless_present = "list")]
    pub learners: Vec<LearnerSpec>,
    /// Epochs per learner (default: the task's).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Master seed (default: the task's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Interactions per epoch (laboratory tasks: trials per run; default: the task's), for
    /// quick checks. Like --epochs it changes the task's definition and so its hash.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub interactions: Option<u64>,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// The run folder (default: results/bench/<task>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Longest wait for one answer of an exec: learner, seconds.
    #[arg(long, default_value_t = 30.0, value_parser = positive_seconds)]
    pub learner_timeout: f64,
    /// Threads an exec: learner's maths libraries start with: OMP_NUM_THREADS,
    /// OPENBLAS_NUM_THREADS, MKL_NUM_THREADS and the like are set to N where you have not set
    /// them (epochs already run in parallel, a child each); 0 leaves its environment as it is.
    #[arg(long, default_value_t = 1)]
    pub learner_threads: u32,
    /// How exec: learners are isolated: `sandboxed` (a fresh empty working folder, a minimal
    /// environment, Landlock rules where the kernel has them; hello carries a nonce, not the
    /// seed; name the interpreter itself, not a pyenv shim) or `none` (for now the default:
    /// the child inherits everything and hello also carries the seed and the epoch; the run's
    /// summary records which). See docs/PROTOCOL.md.
    #[arg(long, value_enum, default_value = "none")]
    pub learner_isolation: IsolationArg,
    /// --shard I/N, --resume, --replay-dir and its selection (physics tasks).
    #[command(flatten)]
    pub flags: StudyFlags,
    /// Print the tasks and the built-in learners, and exit.
    #[arg(long)]
    pub list: bool,
}

/// `--learner-isolation`.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum IsolationArg {
    /// Fresh folder, minimal environment, Landlock where available, a nonce in hello.
    Sandboxed,
    /// Nothing isolated; hello carries the seed and the epoch (development only).
    None,
}

/// `graspbench leaderboard`.
#[derive(Debug, Args)]
pub struct LeaderboardArgs {
    /// Benchmark run folders of one task.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Write the Markdown table here instead of printing it, with the same table as JSON and
    /// the ranking as a figure (SVG and PNG) beside it under the same name.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub(super) fn bench(args: &BenchArgs) -> Result<()> {
    if args.list {
        list();
        return Ok(());
    }
    let mut task = match (&args.task, &args.task_file) {
        (_, Some(file)) => Task::load(file)?,
        (Some(id), None) => Task::find(id).map_err(anyhow::Error::msg)?,
        (None, None) => bail!("--task or --task-file is required"),
    };
    if let Some(n) = args.epochs {
        task = task.with_epochs(n);
    }
    if let Some(s) = args.seed {
        task = task.with_seed(s);
    }
    if let Some(n) = args.interactions {
        task = task.with_interactions(n as usize);
    }
    if let Some(notice) = task.changed_notice() {
        eprintln!("{notice}");
    }
    let learners = named_learners(&args.learners, &|| task.grader(), task.seed(), Some(&task.id))?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("results/bench").join(&task.id));
    let options = BenchOptions {
        out: out.clone(),
        threads: args.threads,
        learner_timeout: Duration::from_secs_f64(args.learner_timeout),
        learner_threads: (args.learner_threads > 0).then_some(args.learner_threads),
        resume: args.flags.resume,
        replays: args.flags.replays.options(),
        learner_isolation: match args.learner_isolation {
            IsolationArg::Sandboxed => Isolation::Sandboxed,
            IsolationArg::None => Isolation::None,
        },
    };
    let bar = progress_bar((task.epochs() * task.interactions() * learners.len()) as u64, "benchmark", "interactions");
    if let Some(shard) = args.flags.shard {
        let report = run_bench_shard(&task, &learners, &options, shard, &|| bar.inc(1))?;
        bar.finish_and_clear();
        print_replays(options.replays.as_ref());
        return finish_shard(&report, &task.id);
    }
    let summary = run_bench(&task, &learners, &options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_bench_summary(&summary, &out);
    print_replays(options.replays.as_ref());
    if summary.failed_epochs() > 0 {
        bail!(
            "{} epochs failed (the first: {}); the other results are in {}; rerun the same command with --resume to run only those",
            summary.failed_epochs(),
            first_failure(&summary),
            out.display()
        );
    }
    Ok(())
}

/// The learners with every unlabelled `exec:` learner named by its `hello` answer
/// ([`LearnerSpec::named_by_learners`], asked for epoch 0 of `seed` on `oracle`'s percepts and
/// actions); specs without one are returned as they are, and no child is started.
pub(super) fn named_learners(
    specs: &[LearnerSpec],
    oracle: &dyn Fn() -> std::sync::Arc<dyn GraspOracle>,
    seed: u64,
    task: Option<&str>,
) -> Result<Vec<LearnerSpec>> {
    if !specs.iter().any(|s| s.is_exec() && s.key() == s.text()) {
        return Ok(specs.to_vec());
    }
    let oracle = oracle();
    let (names, space, params) = (oracle.percept_names(), oracle.action_space(), LearnerParams::default());
    let fields = oracle.percept_fields();
    let ctx = LearnerContext { task, ..LearnerContext::of_epoch(&names, &fields, &space, &params, seed, 0) };
    Ok(LearnerSpec::named_by_learners(specs, &ctx)?)
}

fn list() {
    println!("tasks:");
    for t in Task::all() {
        println!("  {:<18} {} (hash {})", t.id, t.description, &t.hash()[..12]);
    }
    println!("built-in learners (SPEC = name or name:key=value,...; or exec:CMD ARGS...):");
    for b in LearnerSpec::builtins() {
        println!("  {:<14} {}", b.name, b.doc);
        for k in b.keys {
            println!("  {:<14}   {}: {}", "", k.name, k.doc);
        }
    }
}

pub(super) fn leaderboard_cmd(args: &LeaderboardArgs) -> Result<()> {
    let board = leaderboard(&args.runs)?;
    match &args.out {
        Some(path) => {
            for written in write_leaderboard(&board, path)? {
                println!("wrote {}", written.display());
            }
        }
        None => print!("{}", board.markdown()),
    }
    Ok(())
}
