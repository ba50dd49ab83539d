//! `graspbench merge`: the shard folders of one sharded run (any study) into its run folder,
//! and what every study's `--shard` prints when its shard is done.

use super::bench::{first_failure, print_summary};
use super::crosscheck::print_crosscheck;
use super::paper::{print_lab_summary, print_sim_summary};
use anyhow::{bail, Result};
use clap::Args;
use graspbench::run::{self, Merged, ShardReport};
use std::path::PathBuf;

/// `graspbench merge`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example (a run in 4 shards, on 4 machines or a job array, then merged):\n  graspbench paper sim --shard 0/4 --out shards/0   # … 1/4, 2/4, 3/4\n  graspbench merge shards/0 shards/1 shards/2 shards/3 --out results/paper/sim\n\nAny study's shards merge: bench, paper sim (either oracle), paper lab, crosscheck; each\nshard.json says which. The merged folder is the one the unsharded run writes (its timing aside)."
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
    match run::merge(&args.shards, &args.out)? {
        Merged::Bench(summary) => {
            print_summary(&summary, &args.out);
            if summary.failed_epochs() > 0 {
                bail!(
                    "{} epochs failed (the first: {}); the other results are in {}",
                    summary.failed_epochs(),
                    first_failure(&summary),
                    args.out.display()
                );
            }
        }
        Merged::Sim(out) => print_sim_summary(&out.summary, &out.path),
        Merged::Lab(out) => print_lab_summary(&out.summary, &out.path, 0),
        Merged::CrossCheck(out) => print_crosscheck(&out),
    }
    eprintln!("merged {} shards into {}", args.shards.len(), args.out.display());
    Ok(())
}

/// Prints what shard `report` of `what` holds; an error if a job failed (with the command
/// that reruns just those).
pub(super) fn finish_shard(report: &ShardReport, what: &str) -> Result<()> {
    println!("shard {} of {what}: {} jobs done, {} failed; in {}", report.shard, report.done, report.failed.len(), report.path.display());
    if let Some(first) = report.failed.first() {
        bail!(
            "{} jobs of shard {} failed (the first: {first}); rerun the same command with --resume to run only those",
            report.failed.len(),
            report.shard
        );
    }
    Ok(())
}
