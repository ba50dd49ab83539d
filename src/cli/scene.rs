//! `graspbench scene`: the built-in default scene, for a user to start a copy of their own.

use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use graspbench::scene::{SceneSpec, DEFAULT_SCENE, EMBEDDED_SCENE};
use std::path::PathBuf;

/// `graspbench scene`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench scene export --out my-lab.toml   # edit it, then: graspbench trial --scene my-lab.toml\n  graspbench scene export --task sim-physics-v1 --out v1.toml   # the scene a task's trials run in"
)]
pub struct SceneArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: SceneCommand,
}

/// The `scene` subcommands.
#[derive(Debug, Subcommand)]
pub enum SceneCommand {
    /// Write the default scene built into graspbench (scenes/lab.toml as it was built), to a
    /// file or to standard output.
    Export(ExportArgs),
    /// Validate a scene file: every field, with the file and field named in any error.
    Check(SceneCheckArgs),
}

/// `graspbench scene export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The file to write (its folder is created); without it, standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Replace the file if it exists.
    #[arg(long)]
    pub force: bool,
    /// Write the scene a benchmark task's physics trials run in instead (`bench --list` shows
    /// the tasks): with it, `graspbench trial --scene FILE` repeats one of the task's grasps.
    #[arg(long, value_name = "ID")]
    pub task: Option<String>,
}

/// `graspbench scene check`.
#[derive(Debug, Args)]
pub struct SceneCheckArgs {
    /// The scene file.
    #[arg(default_value = DEFAULT_SCENE)]
    pub path: PathBuf,
}

pub(super) fn scene(args: &SceneArgs) -> Result<()> {
    match &args.command {
        SceneCommand::Export(a) => export(a),
        SceneCommand::Check(a) => {
            SceneSpec::load(&a.path)?;
            println!("{}: ok", a.path.display());
            Ok(())
        }
    }
}

fn export(args: &ExportArgs) -> Result<()> {
    let text = match &args.task {
        None => EMBEDDED_SCENE.to_string(),
        Some(id) => task_scene(id)?,
    };
    let Some(out) = &args.out else {
        print!("{text}");
        return Ok(());
    };
    if out.exists() && !args.force {
        bail!("{} exists: choose another --out, or --force to replace it", out.display());
    }
    let dir = graspbench::files::parent_of(out);
    std::fs::create_dir_all(dir).map_err(|e| graspbench::Error::io(dir, e))?;
    graspbench::files::write_atomic(out, text.as_bytes())?;
    match &args.task {
        None => eprintln!("wrote the default scene to {}", out.display()),
        Some(id) => eprintln!("wrote the scene of task {id} to {}", out.display()),
    }
    Ok(())
}

/// The scene of task `id` as a scene file.
fn task_scene(id: &str) -> Result<String> {
    let task = graspbench::experiment::Task::find(id).map_err(anyhow::Error::msg)?;
    let Some(scene) = task.scene() else { bail!("task {id} is graded by the kinematic model: it has no physics scene") };
    let body = toml::to_string_pretty(scene).map_err(|e| anyhow::anyhow!("task {id}: cannot write its scene as TOML: {e}"))?;
    Ok(format!("# The scene of benchmark task {id} (graspbench scene export --task {id}).\n{body}"))
}
