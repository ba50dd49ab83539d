//! `graspbench objects procedural` and `graspbench objects suite`: object suites with frozen
//! splits.

use super::flags::{SceneFlag, SeedThreadFlags};
use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use graspbench::objects::suite::{Split, SuiteFile};
use graspbench::objects::{LoadOptions, MeshObject};
use graspbench::run::{build_folder_suite, build_procedural_suite, ProceduralSuiteOptions, SuiteBuild, SuiteMeasurement};
use graspbench::scene::{Mount, SceneSpec};
use std::path::{Path, PathBuf};

/// `graspbench objects procedural`.
#[derive(Debug, Args)]
#[command(after_help = "Example:\n  graspbench objects procedural --count 200 --seed 1 --dir suites/procedural-s1\n\n\
                        Each object's difficulty is the success rate of --trials uniformly random actions in the \
                        physics trial; its complexity is 1 - volume / convex-hull volume. Objects are binned by \
                        quantiles of both into --grid cells; --novel-cells whole cells (no two sharing a bin) are \
                        held out as test_novel, a fifth of every other cell as test_similar.")]
pub struct ProceduralArgs {
    /// Objects to generate.
    #[arg(long, default_value_t = 200)]
    pub count: u32,
    /// The suite folder to write (replaced whole if it exists; written under a hidden name first).
    #[arg(long)]
    pub dir: PathBuf,
    /// How the objects are measured and split.
    #[command(flatten)]
    pub measure: MeasureFlags,
}

/// How a suite's objects are measured and split (`objects procedural`, `objects suite create`).
#[derive(Debug, Args)]
pub struct MeasureFlags {
    /// Random-action physics trials per object, for its difficulty.
    #[arg(long, default_value_t = 24)]
    pub trials: u32,
    /// Grid cells, complexity x difficulty.
    #[arg(long, default_value = "4x4", value_parser = parse_grid)]
    pub grid: [usize; 2],
    /// Occupied cells held out whole as test_novel.
    #[arg(long, default_value_t = 3)]
    pub novel_cells: usize,
    /// What carries the gripper in the difficulty trials.
    #[arg(long, value_enum, default_value_t = Mount::Arm)]
    pub mount: Mount,
    /// The scene.
    #[command(flatten)]
    pub scene: SceneFlag,
    /// Seed and threads.
    #[command(flatten)]
    pub run: SeedThreadFlags,
}

impl MeasureFlags {
    /// The library's measurement, with the command line recorded as the suite's source.
    fn measurement(&self) -> Result<SuiteMeasurement> {
        let (scene, _) = SceneSpec::locate(self.scene.scene.as_deref())?;
        Ok(SuiteMeasurement {
            seed: self.run.seed,
            trials: self.trials,
            grid: self.grid,
            novel_cells: self.novel_cells,
            scene,
            mount: self.mount,
            threads: self.run.threads,
            command: std::iter::once("graspbench".to_string()).chain(std::env::args().skip(1)).collect::<Vec<_>>().join(" "),
        })
    }
}

/// `graspbench objects suite`.
#[derive(Debug, Args)]
pub struct SuiteArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: SuiteCommand,
}

/// The `objects suite` subcommands.
#[derive(Debug, Subcommand)]
pub enum SuiteCommand {
    /// Per split and grid cell, how many objects a suite holds, with its hash.
    List {
        /// The suite folder (holding suite.toml).
        dir: PathBuf,
    },
    /// Check a suite: its file, the objects' bytes against its hash, and that every object loads.
    Check {
        /// The suite folder (holding suite.toml).
        dir: PathBuf,
    },
    /// Make a suite of a folder's objects as they are (`objects add`, `objects import-urdf` or
    /// your own meshes with sidecars): measure each one's complexity and difficulty, split
    /// them, and write suite.toml into the folder.
    Create {
        /// The objects folder.
        dir: PathBuf,
        /// The suite's name (default: the folder's name).
        #[arg(long)]
        name: Option<String>,
        /// How the objects are measured and split.
        #[command(flatten)]
        measure: MeasureFlags,
    },
}

fn parse_grid(s: &str) -> std::result::Result<[usize; 2], String> {
    let parts: Vec<&str> = s.split(['x', 'X']).collect();
    let n = |t: &str| t.trim().parse::<usize>().map_err(|_| format!("'{s}' is not a grid such as 4x4"));
    match parts.as_slice() {
        [a, b] => Ok([n(a)?, n(b)?]),
        _ => Err(format!("'{s}' is not a grid such as 4x4")),
    }
}

pub(super) fn procedural(args: &ProceduralArgs) -> Result<()> {
    let options = ProceduralSuiteOptions { count: args.count, dir: args.dir.clone(), measurement: args.measure.measurement()? };
    let bar = super::output::progress_bar(u64::from(args.count), "objects", "measured");
    let started = std::time::Instant::now();
    let build = build_procedural_suite(&options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_build(&build, started);
    Ok(())
}

/// `objects suite create`.
fn create(dir: &Path, name: Option<&str>, measure: &MeasureFlags) -> Result<()> {
    let folder_name = dir.canonicalize().ok().and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()));
    let name = name.map(str::to_string).or(folder_name).unwrap_or_else(|| "suite".into());
    let count = graspbench::objects::mesh_files(dir)?.len();
    let bar = super::output::progress_bar(count as u64, "objects", "measured");
    let started = std::time::Instant::now();
    let build = build_folder_suite(dir, &name, &measure.measurement()?, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_build(&build, started);
    Ok(())
}

/// What a suite build kept and left out, its speed, and the suite.
fn print_build(build: &SuiteBuild, started: std::time::Instant) {
    for r in &build.rejected {
        eprintln!("left out {}: {}", r.name, r.reason);
    }
    let secs = started.elapsed().as_secs_f64();
    println!(
        "{} objects ({} left out) in {}, {} trials in {secs:.1} s ({:.1} trials/s)",
        build.suite.objects.len(),
        build.rejected.len(),
        build.dir.display(),
        build.trials_run,
        build.trials_run as f64 / secs.max(1e-9)
    );
    print_suite(&build.suite);
}

pub(super) fn suite(args: &SuiteArgs) -> Result<()> {
    match &args.command {
        SuiteCommand::List { dir } => {
            print_suite(&SuiteFile::load(dir)?);
            Ok(())
        }
        SuiteCommand::Check { dir } => check(dir),
        SuiteCommand::Create { dir, name, measure } => create(dir, name.as_deref(), measure),
    }
}

fn check(dir: &std::path::Path) -> Result<()> {
    let suite = SuiteFile::load(dir)?;
    suite.verify_hash(dir)?;
    let mut failed = 0;
    for o in &suite.objects {
        if let Err(e) = MeshObject::load(&dir.join(&o.mesh), &LoadOptions::default()) {
            eprintln!("error: {}: {e}", o.name);
            failed += 1;
        }
    }
    if failed > 0 {
        bail!("{failed} of {} objects of {} do not load", suite.objects.len(), dir.display());
    }
    println!("ok: {} objects, hash {}", suite.objects.len(), suite.suite.hash);
    Ok(())
}

/// The suite's splits, its grid's occupancy (objects per cell, `*` marking held-out cells) and
/// the spread of random-action success.
fn print_suite(suite: &SuiteFile) {
    let h = &suite.suite;
    println!("suite {} (format {}, seed {}), {}", h.name, h.format, h.seed, h.hash);
    for split in Split::ALL {
        println!("  {:<13} {:>5} objects", split.as_str(), suite.split(split).count());
    }
    let [nc, nd] = h.grid;
    println!("  objects per cell (rows: difficulty bin, easiest first; columns: complexity bin; * held out):");
    for d in 0..nd {
        let row: Vec<String> = (0..nc)
            .map(|c| {
                let n = suite.objects.iter().filter(|o| o.cell == [c, d]).count();
                let mark = if h.novel_cells.contains(&[c, d]) { "*" } else { " " };
                format!("{n:>4}{mark}")
            })
            .collect();
        println!("    {}", row.join(""));
    }
    let mut success: Vec<f64> = suite.objects.iter().map(|o| o.random_success).collect();
    success.sort_by(f64::total_cmp);
    if let (Some(lo), Some(hi)) = (success.first(), success.last()) {
        let median = success[success.len() / 2];
        println!("  random-action success: {lo:.2} to {hi:.2} (median {median:.2}, {} trials each)", h.difficulty_trials);
    }
}
