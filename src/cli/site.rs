//! `graspbench site`: the static website of run folders.

use anyhow::Result;
use clap::Args;
use graspbench::report::site::{build_site_with, SiteOptions};
use std::path::PathBuf;
use std::time::Instant;

/// `graspbench site`.
#[derive(Debug, Args)]
#[command(
    after_help = "Example (the reference site, from the committed results):\n  graspbench site results/bench/sim-kinematic-v1 results/bench/sim-physics-v1 results/reference/sim results/reference/sim-physics results/reference/lab --out site/\n\nOpen site/index.html in a browser (file:// works; no server is needed)."
)]
pub struct SiteArgs {
    /// Benchmark run folders (grouped into one leaderboard per task definition) and study run
    /// folders (`paper …`: their figures).
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// The site's folder (created; the files it writes are replaced).
    #[arg(long, default_value = "site")]
    pub out: PathBuf,
    /// A replay folder (a study's --replay-dir): an index and a page per trial, failures
    /// first; repeat for several.
    #[arg(long = "replays")]
    pub replays: Vec<PathBuf>,
    /// Rerun's web viewer to vendor into the site: the `rerun_notebook/static` folder of the
    /// rerun-notebook wheel of the rerun-sdk release that wrote the recordings
    /// (scripts/site fetches it); without it replays show their SVG strips.
    #[arg(long)]
    pub viewer: Option<PathBuf>,
}

pub(super) fn site(args: &SiteArgs) -> Result<()> {
    let start = Instant::now();
    let options = SiteOptions { replays: args.replays.clone(), viewer: args.viewer.clone() };
    let report = build_site_with(&args.runs, &args.out, &options)?;
    println!(
        "wrote {} pages, {:.1} MB in all, into {} in {:.1} s; open {}",
        report.pages,
        report.bytes as f64 / 1e6,
        report.out.display(),
        start.elapsed().as_secs_f64(),
        report.out.join("index.html").display()
    );
    Ok(())
}
