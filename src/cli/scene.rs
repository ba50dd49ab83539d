//! `graspbench scene`: the built-in default scene, for a user to start a copy of their own.

use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use graspbench::scene::{SceneSpec, DEFAULT_SCENE, EMBEDDED_SCENE};
use std::path::PathBuf;

/// `graspbench scene`.
#[derive(Debug, Args)]
#[command(after_help = "Example:\n  graspbench scene export --out my-lab.toml   # edit it, then: graspbench trial --scene my-lab.toml")]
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
    let Some(out) = &args.out else {
        print!("{EMBEDDED_SCENE}");
        return Ok(());
    };
    if out.exists() && !args.force {
        bail!("{} exists: choose another --out, or --force to replace it", out.display());
    }
    let dir = graspbench::files::parent_of(out);
    std::fs::create_dir_all(dir).map_err(|e| graspbench::Error::io(dir, e))?;
    graspbench::files::write_atomic(out, EMBEDDED_SCENE.as_bytes())?;
    eprintln!("wrote the default scene to {}", out.display());
    Ok(())
}
