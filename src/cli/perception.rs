//! `graspbench paper perception`: the perception study (per object, the scan percept over
//! yaws and noise seeds against the true extents).

use super::flags::LoadArgs;
use super::flags::{SceneFlag, StudyFlags};
use super::output::{finish_shard, print_perception_summary, progress_bar};
use anyhow::{Context, Result};
use clap::Args;
use graspbench::experiment::PerceptionStudy;
use graspbench::objects::{resolve_object, ObjectsDir, TableObject, PAPER_OBJECTS};
use graspbench::report::InputSources;
use graspbench::run::{self, PerceptionRunOptions};
use graspbench::scene::{ObjectGeometry, SceneSpec};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// `graspbench paper perception`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench paper perception                       # the paper's six objects, yaws 0-90° every 7.5°, seeds 1-3\n  graspbench paper perception --object stapler,box:40x60x100 --seeds 5 --out results/perception-stapler\n\nWrites scans.csv (one row per scan), summary.json, perception.svg/.png, REPORT.md and\nmanifest.json. Exits with an error when an object misses the criteria (every extent within\nmax(5%, 3 mm) of the true one, spread at most 3%), after writing the run folder."
)]
pub struct PerceptionArgs {
    /// Objects: names in --objects or shapes (box:HxWxL, cylinder:DxL, sphere:D in mm);
    /// repeat or separate by commas. Default: the paper's six.
    #[arg(long = "object", value_delimiter = ',')]
    pub object_names: Vec<String>,
    /// The folder with the objects' meshes and sidecars. Default: objects/ in the working
    /// directory, else the paper's six built into graspbench.
    #[arg(long)]
    pub objects: Option<PathBuf>,
    /// Mesh loading.
    #[command(flatten)]
    pub load: LoadArgs,
    /// The scene (its [scanner] table sets the sweep, noise and processing).
    #[command(flatten)]
    pub scene: SceneFlag,
    /// Noise seeds 1..=N per yaw.
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Yaw step, degrees (yaws from 0 to --yaw-max).
    #[arg(long, default_value_t = 7.5)]
    pub yaw_step: f64,
    /// The last yaw, degrees.
    #[arg(long, default_value_t = 90.0)]
    pub yaw_max: f64,
    /// Worker threads; 0 uses one per core.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// The run folder to write (replaced if it exists); a shard's folder with --shard.
    #[arg(long, default_value = "results/paper/perception")]
    pub out: PathBuf,
    /// --shard I/N and --resume (of a shard).
    #[command(flatten)]
    pub flags: StudyFlags,
}

impl PerceptionArgs {
    /// The defaults, writing to `out` with `threads` workers.
    pub(super) fn defaults_with(threads: usize, out: PathBuf) -> Self {
        use clap::Parser;
        #[derive(Parser)]
        struct Wrapper {
            #[command(flatten)]
            perception: PerceptionArgs,
        }
        let mut args = Wrapper::parse_from(["perception"]).perception;
        args.threads = threads;
        args.out = out;
        args
    }

    fn study(&self) -> PerceptionStudy {
        PerceptionStudy {
            yaw_step_deg: self.yaw_step,
            yaw_max_deg: self.yaw_max,
            seeds: (1..=self.seeds).collect(),
            ..PerceptionStudy::default()
        }
    }

    fn load_objects(&self, dir: &Path) -> Result<Vec<TableObject>> {
        let names: Vec<String> =
            if self.object_names.is_empty() { PAPER_OBJECTS.iter().map(|s| s.to_string()).collect() } else { self.object_names.clone() };
        names
            .iter()
            .map(|name| {
                let object = resolve_object(name, dir, &self.load.options()).with_context(|| format!("--object {name}"))?;
                let geometry: Arc<dyn ObjectGeometry> = Arc::new(object);
                Ok(TableObject::shaped(name, geometry))
            })
            .collect()
    }
}

pub(super) fn perception(args: &PerceptionArgs) -> Result<()> {
    args.flags.check("paper perception", false, false)?;
    let study = args.study();
    let (spec, scene_source) = SceneSpec::locate(args.scene.scene.as_deref())?;
    let dir = ObjectsDir::locate(args.objects.as_deref())?;
    let objects = args.load_objects(dir.path())?;
    let inputs = InputSources::from([("scene".to_string(), scene_source), ("objects".to_string(), dir.source().to_string())]);
    let bar = progress_bar(study.jobs(objects.len()).len() as u64, "perception study", "scans");
    let options = PerceptionRunOptions { out: args.out.clone(), threads: args.threads, inputs, resume: args.flags.resume };
    if let Some(shard) = args.flags.shard {
        let report = run::run_perception_shard(&study, &spec, &objects, &options, shard, &|| bar.inc(1))?;
        bar.finish_and_clear();
        return finish_shard(&report, "the perception study");
    }
    let output = run::run_perception(&study, &spec, &objects, &options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_perception_summary(&output.summary, &output.path);
    anyhow::ensure!(output.summary.passed, "not every object met the perception criteria (see {}/REPORT.md)", output.path.display());
    Ok(())
}
