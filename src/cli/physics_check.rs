//! `graspbench physics-check`: the grasp's contact physics against closed-form answers.

use super::flags::SceneFlag;
use anyhow::Result;
use clap::Args;
use graspbench::experiment::PhysicsCheckConfig;
use graspbench::report::InputSources;
use graspbench::run::{run_physics_check, PhysicsCheckRunOptions};
use graspbench::scene::SceneSpec;
use std::path::PathBuf;

/// `graspbench physics-check`.
#[derive(Debug, Args)]
pub struct PhysicsCheckArgs {
    /// The scene.
    #[command(flatten)]
    pub scene: SceneFlag,
    /// The run folder to write (replaced if it exists).
    #[arg(long, default_value = "results/physics-check")]
    pub out: PathBuf,
    /// Another engine's results on the same tests (benches/mujoco/physics_check.py writes
    /// MuJoCo's), shown beside rapier's in the report.
    #[arg(long, value_name = "FILE")]
    pub mujoco: Option<PathBuf>,
    /// The reduced size the tests run (fewer bisection steps and rows, the same criteria).
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

pub(super) fn physics_check(args: &PhysicsCheckArgs) -> Result<()> {
    let (spec, scene_source) = SceneSpec::locate(args.scene.scene.as_deref())?;
    let config = if args.quick { PhysicsCheckConfig::reduced() } else { PhysicsCheckConfig::full() };
    let options = PhysicsCheckRunOptions {
        config,
        threads: args.threads,
        out: args.out.clone(),
        other: args.mujoco.clone(),
        inputs: InputSources::from([("scene".to_string(), scene_source)]),
    };
    let out = run_physics_check(&spec, &options)?;
    for c in out.check.check() {
        println!("{} {}: {}", if c.pass { "ok  " } else { "FAIL" }, c.name, c.detail);
    }
    println!("{:.1} s; report in {}", out.wall_s, out.path.join("REPORT.md").display());
    Ok(())
}
