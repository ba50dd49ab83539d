//! `graspbench crosscheck`: physics against the kinematic model on random boxes.

use super::flags::{RunFlags, SceneFlag, ShardFlag};
use super::merge::finish_shard;
use super::paper::progress_bar;
use anyhow::Result;
use clap::Args;
use graspbench::run::{run_crosscheck, run_crosscheck_shard, CrossCheckRunOptions, CrossCheckRunOutput, BANDS};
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
    pub run: RunFlags,
    /// The run folder to write (replaced if it exists); a shard's folder with --shard.
    #[arg(long, default_value = "results/crosscheck")]
    pub out: PathBuf,
    /// --shard I/N.
    #[command(flatten)]
    pub shard: ShardFlag,
    /// Finish an interrupted shard from its checkpoint (the same options are required).
    #[arg(long, requires = "shard")]
    pub resume: bool,
}

pub(super) fn crosscheck(args: &CrossCheckArgs) -> Result<()> {
    let (spec, scene_source) = SceneSpec::locate(args.scene.scene.as_deref())?;
    let options = CrossCheckRunOptions {
        per_band: args.per_band,
        mount: args.mount,
        seed: args.run.seed,
        threads: args.run.threads,
        out: args.out.clone(),
        scene_label: scene_source,
        resume: args.resume,
    };
    let bar = progress_bar((args.per_band * BANDS.len()) as u64, "cross-check", "trials");
    if let Some(shard) = args.shard.shard {
        let report = run_crosscheck_shard(&spec, &options, shard, &|| bar.inc(1))?;
        bar.finish_and_clear();
        return finish_shard(&report, "the cross-check");
    }
    let out = run_crosscheck(&spec, &options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_crosscheck(&out);
    Ok(())
}

/// Prints a finished cross-check's agreement per band.
pub(super) fn print_crosscheck(out: &CrossCheckRunOutput) {
    for b in &out.bands {
        println!(
            "φ in [{:.0}°, {:.0}°]: {} trials, agreement with the kinematic rule {:.1}%, with the width-aware rule {:.1}%",
            b.band_deg[0],
            b.band_deg[1],
            b.kinematic.n,
            100.0 * b.kinematic.agreement,
            100.0 * b.band_rule.agreement
        );
    }
    println!(
        "{} trials in {:.1} s ({:.1} trials/s on {} threads); report in {}",
        out.trials,
        out.wall_s,
        out.trials as f64 / out.wall_s,
        out.threads,
        out.path.join("REPORT.md").display()
    );
}
