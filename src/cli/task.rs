//! `graspbench task new`: a folder of objects made into a versioned task file, which
//! `graspbench bench --task-file` runs and `graspbench leaderboard` ranks.

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use graspbench::bench::Task;
use graspbench::experiment::FolderTask;
use graspbench::objects::SplitRule;
use graspbench::oracle::Perception;
use std::path::PathBuf;

/// `graspbench task`.
#[derive(Debug, Args)]
pub struct TaskArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: TaskCommand,
}

/// The `task` subcommands.
#[derive(Debug, Subcommand)]
pub enum TaskCommand {
    /// Make a versioned task of a folder of objects (meshes, sidecars where present): its
    /// hash covers the objects' bytes and their splits.
    #[command(
        after_help = "Examples:\n  graspbench task new --objects my_objects --split train=0.6,test_similar=0.2,test_novel=0.2 --seed 1 --out my-task.json\n  graspbench task new --objects suites/procedural --split suite --seed 1 --out procedural.json\n  graspbench bench --task-file my-task.json --learner ie_id3 --learner random\n\nAn epoch trains online on the train objects for its first interactions / 20 objects, then\nmeets the unseen test_similar and test_novel objects in turn."
    )]
    New(NewArgs),
}

/// `graspbench task new`.
#[derive(Debug, Args)]
pub struct NewArgs {
    /// The folder of objects.
    #[arg(long)]
    pub objects: PathBuf,
    /// How to split them: `suite` (the folder's suite.toml) or shares such as
    /// `train=0.6,test_similar=0.2,test_novel=0.2`.
    #[arg(long, value_parser = SplitRule::parse, default_value = "train=0.6,test_similar=0.2,test_novel=0.2")]
    pub split: SplitRule,
    /// The master seed (the split and every epoch's streams).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The task file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// The task's id (default: the file's stem).
    #[arg(long)]
    pub id: Option<String>,
    /// Epochs per learner.
    #[arg(long, default_value_t = 12, value_parser = clap::value_parser!(u64).range(1..))]
    pub epochs: u64,
    /// Interactions per epoch.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..))]
    pub interactions: u64,
    /// What the learner perceives.
    #[arg(long, value_enum, default_value = "truth")]
    pub perception: Perception,
}

pub(super) fn task(args: &TaskArgs) -> Result<()> {
    match &args.command {
        TaskCommand::New(new) => task_new(new),
    }
}

fn task_new(args: &NewArgs) -> Result<()> {
    let id = match &args.id {
        Some(id) => id.clone(),
        None => args.out.file_stem().map(|s| s.to_string_lossy().into_owned()).context("--out names no file")?,
    };
    let spec = FolderTask {
        id,
        objects: args.objects.clone(),
        out: args.out.clone(),
        split: args.split,
        seed: args.seed,
        epochs: args.epochs as usize,
        interactions: args.interactions as usize,
        perception: args.perception,
    };
    let task = Task::from_folder(&spec)?;
    task.save(&args.out)?;
    let suite = task.suite().context("invariant: a folder task has a suite")?;
    println!("wrote {} (task {}, hash {}; objects {} hash {})", args.out.display(), task.id, &task.hash()[..12], suite.folder, suite.hash);
    println!("{}", task.description);
    Ok(())
}
