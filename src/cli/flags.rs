//! Flag groups that several commands share, declared once and flattened into each command's
//! arguments (`#[command(flatten)]`), so their names, defaults and help never drift apart.

use clap::Args;
use graspbench::objects::{LoadOptions, ReadLimits};
use graspbench::oracle::ReplaySelection;
use graspbench::report::replays::ReplayFormat;
use graspbench::run::{ReplayOptions, Shard};
use graspbench::trial::OutcomeFilter;
use std::path::PathBuf;

/// `--shard I/N`, `--resume` and `--replay-dir` with its selection: how every study's run is
/// split across machines, continued after a kill, and recorded.
#[derive(Debug, Clone, Args)]
pub struct StudyFlags {
    /// Run only shard I of N (0-based): the jobs at positions I, I+N, I+2N, … of the run's
    /// fixed job list, into a shard folder at --out; `graspbench merge` joins the shards.
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Finish an interrupted run (or shard) from its checkpoint: only the jobs that failed or
    /// never finished run again (the same options are required). Studies that run in minutes
    /// (paper sim, paper perception, crosscheck) checkpoint only shards.
    #[arg(long)]
    pub resume: bool,
    /// --replay-dir and its selection (studies graded by the physics trial).
    #[command(flatten)]
    pub replays: ReplayFlags,
}

impl StudyFlags {
    /// Refuses what `command` cannot do: `--resume` of a whole run when only its shards are
    /// checkpointed (`resumable` false), `--replay-dir` when it records no replays.
    pub fn check(&self, command: &str, resumable: bool, records: bool) -> anyhow::Result<()> {
        if self.resume && self.shard.is_none() && !resumable {
            anyhow::bail!("--resume needs --shard I/N: a whole `{command}` run is not checkpointed (rerun it)");
        }
        if self.replays.replay_dir.is_some() && !records {
            anyhow::bail!("--replay-dir: `{command}` records no replays (paper lab, paper sim --oracle physics and bench do)");
        }
        Ok(())
    }
}

/// `--seed` and `--threads`: every study's.
#[derive(Debug, Clone, Args)]
pub struct SeedThreadFlags {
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

/// `--replay-dir` and its selection: replays of some of a study's physics trials.
#[derive(Debug, Clone, Args)]
pub struct ReplayFlags {
    /// Write replays of some trials into DIR (created if missing): DIR/<job>-<index>-<outcome>.json
    /// and .svg, and .rrd with --replay-format rrd.
    ///
    /// Each JSON is the `trial --replay` document with the trial's identity under `trial`
    /// (study, job, index, learner, epoch or run, object, percept, action, outcome). <job> is
    /// the job's name as in a shard's jobs/ (paper lab: o<object>-c<condition>-r<run>, in the
    /// order of --object; paper sim and bench: l<learner>-e<epoch>), <index> the trial's row
    /// among its job's rows of trials.csv (paper lab: its `trial`). Recorded: in each of the
    /// first --replay-runs epochs (paper lab, lab tasks: runs) of each learner and object,
    /// the first --replay-first trials whose outcome matches --replay-outcome; other trials
    /// are not recorded and cost nothing. The choice depends only on each trial's job, index
    /// and outcome: the same files on any number of threads, and with --shard I/N each shard
    /// writes its own jobs' replays into the same DIR (no collisions; together, the unsharded
    /// run's). Results are identical with and without replays. A --resume writes the
    /// replays of the jobs it runs, not of the jobs loaded from the checkpoint.
    #[arg(long, value_name = "DIR")]
    pub replay_dir: Option<PathBuf>,
    /// Trials recorded per job: the first K whose outcome matches (at most 100: a job holds
    /// its replays in memory until it ends).
    #[arg(long, value_name = "K", default_value_t = 5, requires = "replay_dir")]
    pub replay_first: usize,
    /// Only trials that ended so: success, dropped, slipped, empty_close, approach_collision,
    /// arm_collision, unreachable, physics_invalid (any case), or failure (any but success).
    /// Default: any outcome.
    #[arg(long, value_name = "OUTCOME", value_parser = OutcomeFilter::parse, requires = "replay_dir")]
    pub replay_outcome: Option<OutcomeFilter>,
    /// Jobs recorded: those of the first R epochs (paper lab, lab tasks: runs) of each
    /// learner and object.
    #[arg(long, value_name = "R", default_value_t = 1, requires = "replay_dir")]
    pub replay_runs: u32,
    /// json: the JSON and the SVG strip per trial; rrd: also a Rerun recording (open it with
    /// `rerun FILE.rrd`), converted by Python with rerun-sdk (`pip install rerun-sdk==0.36.3`;
    /// the interpreter is $GRASPBENCH_PYTHON or python3, checked before the study starts).
    #[arg(long, value_enum, default_value_t = ReplayFormat::Json, requires = "replay_dir")]
    pub replay_format: ReplayFormat,
}

impl ReplayFlags {
    /// The run layer's replay options, when --replay-dir is given.
    pub fn options(&self) -> Option<ReplayOptions> {
        let dir = self.replay_dir.clone()?;
        let selection = ReplaySelection { first: self.replay_first, outcome: self.replay_outcome };
        Some(ReplayOptions::new(dir, selection, self.replay_runs, self.replay_format))
    }
}

/// A positive, finite number of seconds.
pub fn positive_seconds(text: &str) -> std::result::Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v < 1e9 => Ok(v),
        _ => Err(format!("'{text}' is not a positive number of seconds")),
    }
}

/// Options shared by the commands that load meshes.
#[derive(Debug, Args)]
pub struct LoadArgs {
    /// Cache decompositions here instead of in a `.cache` folder beside each mesh.
    #[arg(long, value_name = "DIR")]
    pub cache_dir: Option<PathBuf>,
    /// Neither read nor write the decomposition cache.
    #[arg(long)]
    pub no_cache: bool,
    /// Refuse meshes with more triangles than this.
    #[arg(long, default_value_t = ReadLimits::default().max_triangles)]
    pub max_triangles: usize,
}

impl LoadArgs {
    /// The library's load options.
    pub(super) fn options(&self) -> LoadOptions {
        LoadOptions {
            limits: ReadLimits { max_triangles: self.max_triangles, ..ReadLimits::default() },
            cache_dir: self.cache_dir.clone(),
            no_cache: self.no_cache,
            scale: None,
        }
    }
}
