//! `graspbench paper` and `graspbench figures`: the paper's studies and redrawing their figures.

use super::flags::{positive_seconds, SceneFlag, SeedThreadFlags, StudyFlags};
use super::output::{finish_shard, print_lab_summary, print_replays, print_sim_summary, progress_bar};
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use graspbench::experiment::{LabStudy, SimStudy};
use graspbench::learn::{HostSettings, Id3Params, LearnerParams, LearnerSpec};
use graspbench::objects::{LoadOptions, ObjectCatalog, ObjectsDir, TableObject, PAPER_OBJECTS};
use graspbench::oracle::{KinematicOracle, OracleReading, OracleSpec, Perception};
use graspbench::report::{self, InputSources};
use graspbench::run::{self, LabRunOptions, SimObjects, SimRunOptions};
use graspbench::scene::Mount;
use graspbench::scene::{PerceptAttributes, SceneSpec};
use std::path::PathBuf;
use std::sync::Arc;

/// `graspbench paper`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct PaperArgs {
    /// Run one study only; without one, every study runs with its defaults.
    #[command(subcommand)]
    pub study: Option<PaperStudy>,
    /// Folder that receives one run folder per study.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
    /// Seed and threads.
    #[command(flatten)]
    pub run: SeedThreadFlags,
}

/// The paper's studies.
#[derive(Debug, Subcommand)]
pub enum PaperStudy {
    /// Section 3.4: IE-ID3 vs open loop vs random on random boxes, graded by the kinematic
    /// oracle or (--oracle physics) the rapier trial (figures 12–16 and the classification test).
    Sim(SimArgs),
    /// Sections 3.2–3.3: the laboratory experiment in physics on the paper's six objects
    /// (scan, superquadric fit, IE-ID3 vs random approach; figures 8–11 and the table of
    /// cumulative success probabilities).
    Lab(LabArgs),
    /// The perception study: per object, the scan percept at yaws 0–90° (every 7.5°) and 3
    /// noise seeds against the true overall extents (error, spread; table and figure).
    Perception(super::perception::PerceptionArgs),
}

/// `graspbench paper lab`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  graspbench paper lab --runs 20 --seed 1 --out results/paper/lab\n  graspbench paper lab --object spool --runs 5 --out results/spool\n\nA killed run leaves only a hidden checkpoint beside --out; the same command with --resume\nfinishes it with the results an uninterrupted run writes.\n\nSeeing the failures (the first 5 failed trials of run 0 of each object and condition, as\nRerun recordings; `pip install rerun-sdk==0.36.3` first; json+svg without --replay-format):\n  graspbench paper lab --runs 1 --replay-dir replays --replay-outcome failure --replay-format rrd\n  ls replays/                           # o<object>-c<condition>-r<run>-<trial>-<outcome>.{json,svg,rrd}\n  rerun replays/o0-*.rrd                # the first object's (both conditions)"
)]
pub struct LabArgs {
    /// Independent runs per object and condition.
    #[arg(long, default_value_t = 20)]
    pub runs: usize,
    /// Trials per run (the paper: 30).
    #[arg(long, default_value_t = 30)]
    pub trials: usize,
    /// Seed and threads.
    #[command(flatten)]
    pub run: SeedThreadFlags,
    /// The run folder to write (replaced if it exists).
    #[arg(long, default_value = "results/paper/lab")]
    pub out: PathBuf,
    /// --shard I/N, --resume, --replay-dir and its selection.
    #[command(flatten)]
    pub flags: StudyFlags,
    /// The scene.
    #[command(flatten)]
    pub scene: SceneFlag,
    /// The folder with the objects' meshes and sidecars. Default: objects/ in the working
    /// directory, else the paper's six built into graspbench.
    #[arg(long)]
    pub objects: Option<PathBuf>,
    /// Objects to run (names in --objects; repeat or separate by commas). Default: the paper's six.
    #[arg(long = "object", value_delimiter = ',')]
    pub object_names: Vec<String>,
    /// Standard deviation of the re-placement offset between trials, mm.
    #[arg(long, default_value_t = 5.0)]
    pub place_jitter_mm: f64,
    /// Standard deviation of the re-placement yaw between trials, degrees.
    #[arg(long, default_value_t = 5.0)]
    pub place_jitter_yaw_deg: f64,
    /// Upper bound of φ, degrees: it caps the scene file's [action_space] range (the paper's
    /// figure 8 shows 0–60°).
    #[arg(long, default_value_t = 60.0)]
    pub phi_max: f64,
    /// What the learner perceives: the scanned superquadric (the paper) or the true extents.
    #[arg(long, value_enum, default_value_t = Perception::Scan)]
    pub perception: Perception,
    /// What carries the gripper.
    #[arg(long, value_enum, default_value_t = Mount::Arm)]
    pub mount: Mount,
    /// Run only the paper's two conditions: leave out the third, IE-ID3 with section 4.1's
    /// shape attributes (ε1, ε2, concavity) in its percept (a third fewer trials). The third
    /// runs only with scan perception in a scene whose percept is the three extents.
    #[arg(long)]
    pub no_shape_comparison: bool,
    /// Interval-estimation α (the paper: 0.125).
    #[arg(long, default_value_t = 0.125)]
    pub ie_alpha: f64,
    /// C4.5 pruning confidence factor (the paper: 0.025).
    #[arg(long, default_value_t = 0.025)]
    pub prune_alpha: f64,
}

impl LabArgs {
    fn defaults_with(seed: u64, threads: usize, out: PathBuf) -> Self {
        #[derive(Parser)]
        struct Wrapper {
            #[command(flatten)]
            lab: LabArgs,
        }
        let mut args = Wrapper::parse_from(["lab"]).lab;
        args.run = SeedThreadFlags { seed, threads };
        args.out = out;
        args
    }

    /// The study in scene `spec`: the shape comparison is on unless turned off, or unless
    /// the perception or the scene leaves nothing to compare (said on stderr).
    fn study(&self, spec: &SceneSpec) -> LabStudy {
        let comparable = self.perception == Perception::Scan && spec.scanner.attributes == PerceptAttributes::Extents;
        if !self.no_shape_comparison && !comparable {
            eprintln!("note: no shape comparison: it needs --perception scan and a scene whose [scanner] attributes are \"extents\"");
        }
        LabStudy {
            shape_comparison: comparable && !self.no_shape_comparison,
            seed: self.run.seed,
            runs: self.runs,
            trials: self.trials,
            learner_params: LearnerParams {
                ie_alpha: self.ie_alpha,
                tree: Id3Params { prune_confidence: Some(self.prune_alpha), ..Id3Params::default() },
            },
            place_jitter_m: self.place_jitter_mm / 1000.0,
            place_jitter_yaw_deg: self.place_jitter_yaw_deg,
            phi_max_deg: self.phi_max,
            mount: self.mount,
            perception: self.perception,
            ..LabStudy::default()
        }
    }

    /// The objects to grasp, loaded (and decomposed, or read from the cache) from --objects,
    /// and where they came from.
    fn load_objects(&self) -> Result<(Vec<TableObject>, String)> {
        let options = LoadOptions::default();
        let dir = ObjectsDir::locate(self.objects.as_deref())?;
        let catalog = if self.object_names.is_empty() {
            ObjectCatalog::paper(dir.path(), &options)?
        } else {
            ObjectCatalog::from_dir(dir.path(), &options)?
        };
        let names: Vec<String> =
            if self.object_names.is_empty() { PAPER_OBJECTS.iter().map(|s| s.to_string()).collect() } else { self.object_names.clone() };
        let objects = names
            .iter()
            .map(|name| {
                let object = catalog.get(name).with_context(|| {
                    let known: Vec<&str> = catalog.objects().iter().map(|o| o.sidecar.name.as_str()).collect();
                    format!("--object {name}: no such object in {} (it has: {})", dir.source(), known.join(", "))
                })?;
                Ok(TableObject::shaped(name, object.clone()))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok((objects, dir.source().to_string()))
    }
}

/// Which oracle decides the grasps of the simulation study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OracleChoice {
    /// The paper's geometric model (extent along the closing axis below the span).
    Kinematic,
    /// The rapier grasp trial of the scene file.
    Physics,
}

/// `graspbench paper sim`.
#[derive(Debug, Args)]
#[command(
    after_help = "Sizes: on the kinematic oracle the defaults are the paper's (200 epochs × 300\ninteractions, classification over the first 250). On --oracle physics they are reduced to\n12 × 200 (window 150) so the study runs in minutes; --full restores the paper's size.\n\nExamples:\n  graspbench paper sim\n  graspbench paper sim --oracle physics --out results/sim-physics\n  graspbench paper sim --oracle physics --objects objects --full\n  graspbench paper sim --oracle physics --replay-dir replays --replay-outcome dropped   # l<learner>-e0-<row>-dropped.json/.svg"
)]
pub struct SimArgs {
    /// Independent epochs per learner (the paper: 200; physics default: 12).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Interactions per epoch (the paper: 300; physics default: 200).
    #[arg(long)]
    pub interactions: Option<usize>,
    /// The paper's full size (200 × 300, window 250) whatever the oracle.
    #[arg(long, conflicts_with_all = ["epochs", "interactions", "classification_window"])]
    pub full: bool,
    /// Seed and threads.
    #[command(flatten)]
    pub run: SeedThreadFlags,
    /// The run folder to write (replaced if it exists). Default: results/paper/sim, or
    /// results/paper/sim-physics with --oracle physics.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Which oracle decides the grasps.
    #[arg(long, value_enum, default_value_t = OracleChoice::Kinematic)]
    pub oracle: OracleChoice,
    /// How to read the paper's "rotation(θ, z) followed by rotation(φ, x)" (kinematic oracle).
    #[arg(long, value_enum, default_value_t = OracleReading::RzRxW)]
    pub reading: OracleReading,
    /// The scene.
    #[command(flatten)]
    pub scene: SceneFlag,
    /// Grasp random draws from the meshes in this folder instead of random boxes (physics oracle).
    #[arg(long)]
    pub objects: Option<PathBuf>,
    /// What the learner perceives (physics oracle): the true extents, or the scanned superquadric.
    #[arg(long, value_enum, default_value_t = Perception::Truth)]
    pub perception: Perception,
    /// What carries the gripper (physics oracle).
    #[arg(long, value_enum, default_value_t = Mount::Arm)]
    pub mount: Mount,
    /// Learners to compare, by built-in name (ie_id3, open_loop, random, thompson_tree,
    /// ucb_grid, kernel_beta, clairvoyant), separated by commas.
    #[arg(long, value_delimiter = ',', default_values_t = LearnerSpec::paper(), value_parser = LearnerSpec::parse)]
    pub learners: Vec<LearnerSpec>,
    /// A learner spec, repeatable, replacing --learners: a built-in with parameters
    /// (`ie_id3:alpha=0.05,prune=0.1`) or a child process (`exec:python3 my_learner.py`).
    #[arg(long = "learner", value_parser = LearnerSpec::parse)]
    pub learner: Vec<LearnerSpec>,
    /// Longest wait for one answer of an exec: learner, seconds.
    #[arg(long, default_value_t = 30.0, value_parser = positive_seconds)]
    pub learner_timeout: f64,
    /// Threads an exec: learner's maths libraries start with: OMP_NUM_THREADS,
    /// OPENBLAS_NUM_THREADS, MKL_NUM_THREADS and the like are set to N where you have not set
    /// them (epochs already run in parallel, a child each); 0 leaves its environment as it is.
    #[arg(long, default_value_t = 1)]
    pub learner_threads: u32,
    /// Interval-estimation α (the paper: 0.125).
    #[arg(long, default_value_t = 0.125)]
    pub ie_alpha: f64,
    /// C4.5 pruning confidence factor (the paper: 0.025).
    #[arg(long, default_value_t = 0.025, conflicts_with = "no_prune")]
    pub prune_alpha: f64,
    /// Keep the full, unpruned trees.
    #[arg(long)]
    pub no_prune: bool,
    /// Interactions counted in the classification test (the paper: 250; physics default: 150).
    #[arg(long)]
    pub classification_window: Option<usize>,
    /// Epochs whose learned actions are drawn in figure 15.
    #[arg(long, default_value_t = 5)]
    pub scatter_epochs: u32,
    /// --shard I/N, --resume (of a shard), --replay-dir and its selection (physics oracle).
    #[command(flatten)]
    pub flags: StudyFlags,
}

impl SimArgs {
    fn defaults_with(seed: u64, threads: usize, out: PathBuf) -> Self {
        let mut args = SimArgs::parse_from_defaults();
        args.run = SeedThreadFlags { seed, threads };
        args.out = Some(out);
        args
    }

    fn parse_from_defaults() -> Self {
        #[derive(Parser)]
        struct Wrapper {
            #[command(flatten)]
            sim: SimArgs,
        }
        Wrapper::parse_from(["sim"]).sim
    }

    /// (epochs, interactions, classification window) after the oracle's defaults.
    fn size(&self) -> (usize, usize, usize) {
        let (e, i, w) = if self.full || self.oracle == OracleChoice::Kinematic { (200, 300, 250) } else { (12, 200, 150) };
        let interactions = self.interactions.unwrap_or(i);
        (self.epochs.unwrap_or(e), interactions, self.classification_window.unwrap_or(w).min(interactions))
    }

    fn out(&self) -> PathBuf {
        self.out.clone().unwrap_or_else(|| {
            PathBuf::from(match self.oracle {
                OracleChoice::Kinematic => "results/paper/sim",
                OracleChoice::Physics => "results/paper/sim-physics",
            })
        })
    }

    /// The study in `scene`, whose gripper span the kinematic oracle uses.
    fn study(&self, scene: &SceneSpec) -> SimStudy {
        let (epochs, interactions, classification_window) = self.size();
        SimStudy {
            seed: self.run.seed,
            epochs,
            interactions,
            classification_window,
            learners: self.learner_specs(),
            learner_params: LearnerParams {
                ie_alpha: self.ie_alpha,
                tree: Id3Params { prune_confidence: (!self.no_prune).then_some(self.prune_alpha), ..Id3Params::default() },
            },
            oracle: self.oracle_spec(scene),
            ..SimStudy::default()
        }
    }

    /// The learners, hosted with --learner-timeout and --learner-threads.
    fn learner_specs(&self) -> Vec<LearnerSpec> {
        let specs = if self.learner.is_empty() { &self.learners } else { &self.learner };
        let settings = HostSettings {
            timeout: std::time::Duration::from_secs_f64(self.learner_timeout),
            child_threads: (self.learner_threads > 0).then_some(self.learner_threads),
            ..HostSettings::default()
        };
        specs.iter().map(|s| s.clone().with_settings(settings.clone())).collect()
    }

    /// The oracle of --oracle in `scene`: the kinematic model with the scene's gripper span,
    /// or the rapier trial with --mount and --perception.
    fn oracle_spec(&self, scene: &SceneSpec) -> OracleSpec {
        match self.oracle {
            OracleChoice::Kinematic => OracleSpec::Kinematic(KinematicOracle::from_scene(scene, self.reading)),
            OracleChoice::Physics => OracleSpec::physics_at(scene.clone(), self.mount, self.perception),
        }
    }

    /// The meshes of --objects that replace the random boxes (physics oracle), noting the
    /// folder among the inputs.
    fn objects(&self, inputs: &mut InputSources) -> Result<Option<SimObjects>> {
        let (Some(dir), OracleChoice::Physics) = (&self.objects, self.oracle) else { return Ok(None) };
        let catalog = ObjectCatalog::from_dir(dir, &LoadOptions::default())?;
        for (path, why) in catalog.skipped() {
            eprintln!("warning: {}: skipped: {why}", path.display());
        }
        inputs.insert("objects".into(), dir.display().to_string());
        let label = format!("{} meshes from {}", catalog.len(), dir.display());
        Ok(Some(SimObjects { source: Arc::new(catalog), label }))
    }
}

/// `graspbench figures`.
#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// A simulation run folder (with summary.json and trials.csv).
    pub run: PathBuf,
    /// Epochs whose learned actions are drawn in figure 15.
    #[arg(long, default_value_t = 5)]
    pub scatter_epochs: u32,
    /// Rewrite REPORT.md alone, from summary.json and the figures manifest.json lists: for a
    /// committed reference folder (results/reference/*), which keeps no trials.csv.
    #[arg(long)]
    pub report_only: bool,
}

pub(super) fn paper_all(args: &PaperArgs) -> Result<()> {
    let sim = SimArgs::defaults_with(args.run.seed, args.run.threads, args.out.join("sim"));
    paper_sim(&sim)?;
    println!();
    let lab = LabArgs::defaults_with(args.run.seed, args.run.threads, args.out.join("lab"));
    paper_lab(&lab)?;
    println!();
    let perception = super::perception::PerceptionArgs::defaults_with(args.run.threads, args.out.join("perception"));
    super::perception::perception(&perception)?;
    eprintln!("\nAll paper studies are in {}.", args.out.display());
    Ok(())
}

pub(super) fn paper_sim(args: &SimArgs) -> Result<()> {
    args.flags.check("paper sim", false, true)?;
    // One scene for both oracles: the kinematic one takes its gripper span from it.
    let (scene, scene_source) = SceneSpec::locate(args.scene.scene.as_deref())?;
    let mut study = args.study(&scene);
    study.learners = super::bench::named_learners(&study.learners, &|| Arc::from(study.oracle.build()), study.seed, None)?;
    let mut inputs = InputSources::from([("scene".to_string(), scene_source)]);
    let objects = args.objects(&mut inputs)?;
    let what = if study.oracle.label() == "physics" { "simulation study (physics)" } else { "simulation study" };
    let bar = progress_bar(study.total_interactions(), what, "interactions");
    let options = SimRunOptions {
        out: args.out(),
        threads: args.run.threads,
        scatter_epochs: args.scatter_epochs,
        objects,
        inputs,
        resume: args.flags.resume,
        replays: args.flags.replays.options(),
    };
    if let Some(shard) = args.flags.shard {
        let report = run::run_sim_shard(&study, &options, shard, &|| bar.inc(1))?;
        bar.finish_and_clear();
        print_replays(options.replays.as_ref());
        return finish_shard(&report, "the simulation study");
    }
    let output = run::run_sim(&study, &options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_sim_summary(&output.summary, &output.path);
    print_replays(options.replays.as_ref());
    Ok(())
}

pub(super) fn paper_lab(args: &LabArgs) -> Result<()> {
    let (spec, scene_source) = SceneSpec::locate(args.scene.scene.as_deref())?;
    let study = args.study(&spec);
    let (objects, objects_source) = args.load_objects()?;
    let inputs = InputSources::from([("scene".to_string(), scene_source), ("objects".to_string(), objects_source)]);
    let total = (objects.len() * study.condition_count() * study.runs * study.trials) as u64;
    let bar = progress_bar(total, "laboratory experiment", "trials");
    let options = LabRunOptions {
        out: args.out.clone(),
        threads: args.run.threads,
        resume: args.flags.resume,
        inputs,
        replays: args.flags.replays.options(),
    };
    if let Some(shard) = args.flags.shard {
        let report = run::run_lab_shard(&study, &spec, &objects, &options, shard, &|| bar.inc(1))?;
        bar.finish_and_clear();
        print_replays(options.replays.as_ref());
        return finish_shard(&report, "the laboratory experiment");
    }
    let output = run::run_lab(&study, &spec, &objects, &options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_lab_summary(&output.summary, &output.path, output.resumed_jobs);
    print_replays(options.replays.as_ref());
    Ok(())
}

pub(super) fn figures(args: &FiguresArgs) -> Result<()> {
    let files = if args.report_only { report::rewrite_report(&args.run)? } else { report::redraw(&args.run, args.scatter_epochs)? };
    println!("redrew {} files in {}", files.len(), args.run.display());
    Ok(())
}
