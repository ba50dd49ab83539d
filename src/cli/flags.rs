//! Flag groups that several commands share, declared once and flattened into each command's
//! arguments (`#[command(flatten)]`), so their names, defaults and help never drift apart.

use super::objects::LoadArgs;
use clap::Args;
use graspbench::run::Shard;
use std::path::PathBuf;

/// `--shard I/N`: every study's, to split one run across machines.
#[derive(Debug, Clone, Args)]
pub struct ShardFlag {
    /// Run only shard I of N (0-based): the jobs at positions I, I+N, I+2N, … of the run's
    /// fixed job list, into a shard folder at --out; `graspbench merge` joins the shards.
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
}

/// `--seed` and `--threads`: every study's.
#[derive(Debug, Clone, Args)]
pub struct RunFlags {
    /// Master seed of every random stream.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

/// `--scene`: the scene file of every command that builds the physics world.
#[derive(Debug, Clone, Args)]
pub struct SceneFlag {
    /// The scene file: the physical world, the gripper (its span is also the kinematic
    /// oracle's) and the scanner. Default: scenes/lab.toml in the working directory, else the
    /// copy built into graspbench.
    #[arg(long)]
    pub scene: Option<PathBuf>,
}

/// `--object`, `--objects` and the mesh loading flags: one object to put on the pad.
#[derive(Debug, Args)]
pub struct ObjectFlags {
    /// The object: a primitive box:HxWxL, cylinder:DxL (lying, axis along l) or sphere:D in mm
    /// (h is vertical; the scene's mass and friction), the name of an object in --objects
    /// (`stapler`), or a mesh file (its sidecar beside it). Default: the scene's object. The
    /// scanner sees a mesh object's triangle mesh, the physics its convex hulls.
    #[arg(long)]
    pub object: Option<String>,
    /// The objects folder that object names are looked up in.
    /// Default: objects/ in the working directory, else the paper's six built into graspbench.
    #[arg(long, value_name = "DIR")]
    pub objects: Option<PathBuf>,
    /// How mesh objects are loaded.
    #[command(flatten)]
    pub load: LoadArgs,
}
