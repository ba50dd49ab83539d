//! `graspbench dataset`: a run's logged trials as an offline dataset.

use anyhow::Result;
use clap::{Args, Subcommand};
use graspbench::report::dataset::export_parquet;
use std::path::PathBuf;

/// `graspbench dataset`.
#[derive(Debug, Args)]
pub struct DatasetArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: DatasetCommand,
}

/// The `dataset` subcommands.
#[derive(Debug, Subcommand)]
pub enum DatasetCommand {
    /// Write a run's trials.csv as one Parquet file (typed columns; the task, its hash and the
    /// run's manifest in the schema's metadata), readable by pandas and pyarrow.
    #[command(
        after_help = "Examples:\n  graspbench bench --task sim-physics-v1 --learner random --epochs 40 --out runs/random\n  graspbench dataset export runs/random --out random.parquet\n  python -c \"import pandas; print(pandas.read_parquet('random.parquet').describe())\"\n\nColumns: the counters (epoch, interaction, object, run, trial) are int64, the names (learner,\nrole, condition, object_name, mode) text, success a boolean, every other column float64 where\nall its cells are numbers (an empty cell is null: a propensity the logger did not log) and\ntext otherwise. Metadata keys: graspbench.task, graspbench.task_hash, graspbench.manifest,\ngraspbench.exporter_version."
    )]
    Export(ExportArgs),
}

/// `graspbench dataset export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// A run folder holding trials.csv (any study's: bench, paper sim, paper lab).
    pub run: PathBuf,
    /// The Parquet file to write (replaced atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Print what was written as JSON.
    #[arg(long)]
    pub json: bool,
}

pub(super) fn dataset(args: &DatasetArgs) -> Result<()> {
    match &args.command {
        DatasetCommand::Export(e) => {
            let written = export_parquet(&e.run, &e.out)?;
            if e.json {
                println!("{}", serde_json::to_string_pretty(&written)?);
            } else {
                let task = written.task.as_deref().unwrap_or("no task (not a benchmark run)");
                println!("{}: {} rows × {} columns, {task}", written.path.display(), written.rows, written.columns.len());
            }
            Ok(())
        }
    }
}
