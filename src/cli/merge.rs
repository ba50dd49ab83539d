//! `graspbench merge`: the shard folders of one sharded run (any study) into its run folder.

use super::output::{first_failure, print_bench_summary, print_crosscheck, print_lab_summary, print_perception_summary, print_sim_summary};
use anyhow::{bail, Result};
use clap::Args;
use graspbench::bench::BenchSummary;
use graspbench::run::{self, CrossCheckRunOutput, LabRunOutput, Merged, PerceptionRunOutput, SimRunOutput};
use std::path::{Path, PathBuf};

/// `graspbench merge`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example (a run in 4 shards, on 4 machines or a job array, then merged):\n  graspbench paper sim --shard 0/4 --out shards/0   # … 1/4, 2/4, 3/4\n  graspbench merge shards/0 shards/1 shards/2 shards/3 --out results/paper/sim\n\nAny study's shards merge: bench, paper sim (either oracle), paper lab, paper perception,\ncrosscheck; each\nshard.json says which. The merged folder is the one the unsharded run writes (its timing aside)."
)]
pub struct MergeArgs {
    /// The shard folders, every shard of one run exactly once.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// The run folder to write (replaced if it exists).
    #[arg(long)]
    pub out: PathBuf,
}

pub(super) fn merge_cmd(args: &MergeArgs) -> Result<()> {
    let machines = run::shard_machines(&args.shards)?;
    if machines.len() > 1 {
        let kinds: Vec<String> =
            machines.iter().map(|(kind, dirs)| format!("{kind} ({} shards, e.g. {})", dirs.len(), dirs[0].display())).collect();
        eprintln!(
            "warning: the shards ran on different kinds of machine: {}; a study that scans may not give one machine's numbers (README: Same numbers on every machine)",
            kinds.join("; ")
        );
    }
    print_merged(&run::merge(&args.shards, &args.out)?, &args.out)?;
    eprintln!("merged {} shards into {}", args.shards.len(), args.out.display());
    Ok(())
}

/// Prints a merged run's summary as its study's command does (a study without a printer
/// prints only where it went); an error if a benchmark's epochs failed.
fn print_merged(merged: &Merged, out: &Path) -> Result<()> {
    if let Some(summary) = merged.get::<BenchSummary>() {
        print_bench_summary(summary, out);
        if summary.failed_epochs() > 0 {
            let first = first_failure(summary);
            bail!("{} epochs failed (the first: {first}); the other results are in {}", summary.failed_epochs(), out.display());
        }
    } else if let Some(run) = merged.get::<SimRunOutput>() {
        print_sim_summary(&run.summary, &run.path);
    } else if let Some(run) = merged.get::<LabRunOutput>() {
        print_lab_summary(&run.summary, &run.path, 0);
    } else if let Some(run) = merged.get::<CrossCheckRunOutput>() {
        print_crosscheck(run);
    } else if let Some(run) = merged.get::<PerceptionRunOutput>() {
        print_perception_summary(&run.summary, &run.path);
    }
    Ok(())
}
