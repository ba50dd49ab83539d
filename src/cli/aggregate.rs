//! `graspbench aggregate`: learners across several tasks (strata = tasks), IQM and the
//! probability of improvement with stratified bootstrap intervals.

use anyhow::Result;
use clap::Args;
use graspbench::report::aggregates::across_tasks;
use std::path::PathBuf;

/// `graspbench aggregate`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench aggregate results/bench/sim-kinematic-v1 runs/lab-v1 --raw\n\nOne benchmark run per task; the learners that ran in all of them are aggregated on normalised\nscores ((hit − random) / (clairvoyant − random) per task), or on raw hit rates with --raw."
)]
pub struct AggregateArgs {
    /// Benchmark run folders, one per task.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Aggregate raw hit rates instead of normalised scores.
    #[arg(long)]
    pub raw: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub(super) fn aggregate(args: &AggregateArgs) -> Result<()> {
    let table = across_tasks(&args.runs, !args.raw)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&table)?);
        return Ok(());
    }
    let what = if table.normalized { "normalised scores" } else { "hit rates" };
    println!("{} across {} tasks ({}), 95% stratified bootstrap intervals", what, table.tasks.len(), table.tasks.join(", "));
    println!("{:<28} {:>8} {:>8} {:>20}", "learner", "mean", "IQM", "IQM 95% CI");
    for (key, r) in &table.learners {
        let [lo, hi] = r.aggregates.iqm_ci95;
        println!("{key:<28} {:>8.3} {:>8.3} {:>20}", r.mean, r.aggregates.iqm, format!("[{lo:.3}, {hi:.3}]"));
    }
    Ok(())
}
