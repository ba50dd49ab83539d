//! `graspbench crosscheck`: physics against the kinematic model on random boxes.

use super::flags::{SceneFlag, SeedThreadFlags, StudyFlags};
use super::output::{finish_shard, print_crosscheck, progress_bar};
use anyhow::Result;
use clap::Args;
use graspbench::run::{run_crosscheck, run_crosscheck_shard, CrossCheckRunOptions, BANDS};
use graspbench::scene::{Mount, SceneSpec};
use std::path::PathBuf;

/// `graspbench crosscheck`.
#[derive(Debug, Args)]
pub struct CrossCheckArgs {
    /// The scene.
    #[command(flatten)]
    pub scene: SceneFlag,
    /// Random boxes (section 3.4's distribution) per band of φ.
    #[arg(long, default_value_t = 500)]
    pub per_band: usize,
    /// What carries the gripper: the arm (reach and link collisions count) or a free gripper.
    #[arg(long, value_enum, default_value_t = Mount::Arm)]
    pub mount: Mount,
    /// Seed and threads.
    #[command(flatten)]
    pub run: SeedThreadFlags,
    /// The run folder to write (replaced if it exists); a shard's folder with --shard.
    #[arg(long, default_value = "results/crosscheck")]
    pub out: PathBuf,
    /// --shard I/N and --resume (of a shard).
    #[command(flatten)]
    pub flags: StudyFlags,
}

pub(super) fn crosscheck(args: &CrossCheckArgs) -> Result<()> {
    args.flags.check("crosscheck", false, false)?;
    let (spec, scene_source) = SceneSpec::locate(args.scene.scene.as_deref())?;
    let options = CrossCheckRunOptions {
        per_band: args.per_band,
        mount: args.mount,
        seed: args.run.seed,
        threads: args.run.threads,
        out: args.out.clone(),
        scene_label: scene_source,
        resume: args.flags.resume,
    };
    let bar = progress_bar((args.per_band * BANDS.len()) as u64, "cross-check", "trials");
    if let Some(shard) = args.flags.shard {
        let report = run_crosscheck_shard(&spec, &options, shard, &|| bar.inc(1))?;
        bar.finish_and_clear();
        return finish_shard(&report, "the cross-check");
    }
    let out = run_crosscheck(&spec, &options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_crosscheck(&out);
    Ok(())
}
