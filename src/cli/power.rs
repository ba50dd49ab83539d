//! `graspbench power`: epochs needed to detect a difference, from a run's variance.

use anyhow::Result;
use clap::Args;
use graspbench::report::power::power_analysis;
use std::path::PathBuf;

/// `graspbench power`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench power --task sim-kinematic-v1 --delta 0.02\n  graspbench power --task sim-physics-v1 --delta 0.05 --power 0.9 --run results/bench/sim-physics-v1 --json\n\nThe variance is that of the per-epoch differences (learner − --versus) in the run's summary.json;\nthe test is the two-sided paired t-test (learners of one run meet the same objects per epoch)."
)]
pub struct PowerArgs {
    /// The task's id.
    #[arg(long)]
    pub task: String,
    /// The difference of hit rates to detect.
    #[arg(long)]
    pub delta: f64,
    /// A benchmark run folder of the task, whose variance is used (default: results/bench/<task>).
    #[arg(long)]
    pub run: Option<PathBuf>,
    /// The reference learner every other learner is compared with.
    #[arg(long, default_value = "ie_id3")]
    pub versus: String,
    /// Two-sided significance level.
    #[arg(long, default_value_t = 0.05)]
    pub level: f64,
    /// The probability of detecting a true difference of --delta.
    #[arg(long, default_value_t = 0.8)]
    pub power: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub(super) fn power(args: &PowerArgs) -> Result<()> {
    let run = args.run.clone().unwrap_or_else(|| PathBuf::from("results/bench").join(&args.task));
    let report = power_analysis(&run, &args.task, &args.versus, args.delta, args.level, args.power)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "task {}, run {}: paired epochs to detect a difference of {} from {} (level {}, power {})",
        report.task,
        report.run.display(),
        report.delta,
        report.versus,
        report.level,
        report.power
    );
    println!("{:<28} {:>7} {:>10} {:>9} {:>11} {:>14}", "learner", "epochs", "observed", "sd", "detectable", "epochs needed");
    for r in &report.rows {
        let need = r.epochs_needed.map_or("—".to_string(), |n| n.to_string());
        println!(
            "{:<28} {:>7} {:>+10.4} {:>9.4} {:>11.4} {need:>14}",
            r.learner, r.paired_epochs, r.observed_difference, r.sd_difference, r.minimum_detectable_difference
        );
    }
    Ok(())
}
