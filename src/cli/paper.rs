//! `graspbench paper` and `graspbench figures`: the paper's studies and redrawing their figures.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use graspbench::experiment::{SimStudy, SimSummary};
use graspbench::learn::{Id3Params, LearnerKind, LearnerParams};
use graspbench::oracle::{KinematicOracle, OracleReading};
use graspbench::report::{self, SimRunOptions};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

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
    /// Master seed of every random stream.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

/// The paper's studies.
#[derive(Debug, Subcommand)]
pub enum PaperStudy {
    /// Section 3.4: IE-ID3 vs open loop vs random on random boxes with the kinematic
    /// oracle (figures 12–16 and the 250-interaction classification test).
    Sim(SimArgs),
}

/// `graspbench paper sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// Independent epochs per learner (the paper: 200).
    #[arg(long, default_value_t = 200)]
    pub epochs: usize,
    /// Interactions per epoch (the paper: 300).
    #[arg(long, default_value_t = 300)]
    pub interactions: usize,
    /// Master seed of every random stream.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// The run folder to write (replaced if it exists).
    #[arg(long, default_value = "results/paper/sim")]
    pub out: PathBuf,
    /// How to read the paper's "rotation(θ, z) followed by rotation(φ, x)".
    #[arg(long, value_enum, default_value_t = OracleReading::RzRxW)]
    pub reading: OracleReading,
    /// Learners to compare.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = LearnerKind::ALL.to_vec())]
    pub learners: Vec<LearnerKind>,
    /// Interval-estimation α (the paper: 0.125).
    #[arg(long, default_value_t = 0.125)]
    pub ie_alpha: f64,
    /// C4.5 pruning confidence factor (the paper: 0.025).
    #[arg(long, default_value_t = 0.025, conflicts_with = "no_prune")]
    pub prune_alpha: f64,
    /// Keep the full, unpruned trees.
    #[arg(long)]
    pub no_prune: bool,
    /// Interactions counted in the classification test (the paper: 250).
    #[arg(long, default_value_t = 250)]
    pub classification_window: usize,
    /// Epochs whose learned actions are drawn in figure 15.
    #[arg(long, default_value_t = 5)]
    pub scatter_epochs: u32,
}

impl SimArgs {
    fn defaults_with(seed: u64, threads: usize, out: PathBuf) -> Self {
        let mut args = SimArgs::parse_from_defaults();
        args.seed = seed;
        args.threads = threads;
        args.out = out;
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

    fn study(&self) -> SimStudy {
        SimStudy {
            seed: self.seed,
            epochs: self.epochs,
            interactions: self.interactions,
            classification_window: self.classification_window.min(self.interactions),
            learners: self.learners.clone(),
            learner_params: LearnerParams {
                ie_alpha: self.ie_alpha,
                tree: Id3Params { prune_confidence: (!self.no_prune).then_some(self.prune_alpha), ..Id3Params::default() },
            },
            oracle: KinematicOracle { reading: self.reading, ..KinematicOracle::default() },
            ..SimStudy::default()
        }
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
}

pub(super) fn paper_all(args: &PaperArgs) -> Result<()> {
    let sim = SimArgs::defaults_with(args.seed, args.threads, args.out.join("sim"));
    paper_sim(&sim)?;
    eprintln!("\nAll paper studies are in {} (the laboratory experiment arrives with the physics trial).", args.out.display());
    Ok(())
}

pub(super) fn progress_bar(len: u64, what: &str, unit: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template(&format!("{{spinner}} {what} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{elapsed}}, eta {{eta}})"))
            .expect("invariant: the template is valid")
            .progress_chars("=> "),
    );
    bar
}

pub(super) fn paper_sim(args: &SimArgs) -> Result<()> {
    let study = args.study();
    let bar = progress_bar(study.total_epochs(), "simulation study", "epochs");
    let options = SimRunOptions { out: args.out.clone(), threads: args.threads, scatter_epochs: args.scatter_epochs };
    let output = report::run_sim(&study, &options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    print_sim_summary(&output.summary, &output.path);
    Ok(())
}

fn print_sim_summary(s: &SimSummary, path: &Path) {
    println!(
        "Section 3.4 simulation study: {} epochs × {} interactions, seed {}, reading {}",
        s.epochs, s.interactions, s.seed, s.oracle_reading
    );
    println!("{:<10} {:>14} {:>26}", "learner", "mean hit rate", "cumulative successes @end");
    for (k, l) in &s.learners {
        println!("{:<10} {:>14.3} {:>26.1}", k, l.mean_hit_rate, l.cumulative_successes.last().copied().unwrap_or(f64::NAN));
    }
    if let (Some(ie), Some(ol)) = (s.learners.get("ie_id3"), s.learners.get("open_loop")) {
        println!("IE-ID3 / open loop mean hit rate: {:.2}× (paper: \"almost twice\")", ie.mean_hit_rate / ol.mean_hit_rate);
    }
    if let Some(c) = &s.classification {
        println!(
            "classification, first {} interactions: IE-ID3 {:.2}, open loop {:.2}, 99% CI of the difference [{:.2}, {:.2}] (paper: 175.12, 151.12, [18.35, 29.47])",
            c.window, c.mean_ie_id3, c.mean_open_loop, c.ci99[0], c.ci99[1]
        );
    }
    if let Some(c) = &s.classification_independent {
        println!(
            "classification, independent uniform cases: IE-ID3 {:.2}, open loop {:.2}, 99% CI [{:.2}, {:.2}]",
            c.mean_ie_id3, c.mean_open_loop, c.ci99[0], c.ci99[1]
        );
    }
    println!("simulated in {:.2} s wall ({:.0} attempts/s); results in {}", s.wall_s, s.attempts_per_s, path.display());
}

pub(super) fn figures(args: &FiguresArgs) -> Result<()> {
    let summary_path = args.run.join("summary.json");
    let text = std::fs::read_to_string(&summary_path).with_context(|| format!("{}: cannot read", summary_path.display()))?;
    let summary: SimSummary =
        serde_json::from_str(&text).with_context(|| format!("{}: not a simulation summary", summary_path.display()))?;
    let scatter = report::read_trials_scatter(&args.run.join("trials.csv"), args.scatter_epochs)?;
    let mut files = report::figures::write_sim_figures(&args.run, &summary, &scatter)?;
    std::fs::write(args.run.join("REPORT.md"), report::markdown::sim_report(&summary, &files))
        .with_context(|| format!("{}: cannot write REPORT.md", args.run.display()))?;
    files.push("REPORT.md".into());
    println!("redrew {} files in {}", files.len(), args.run.display());
    Ok(())
}
