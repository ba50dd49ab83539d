//! `graspbench site`: the static website of run folders.

use anyhow::Result;
use clap::Args;
use graspbench::report::site::build_site;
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
}

pub(super) fn site(args: &SiteArgs) -> Result<()> {
    let start = Instant::now();
    let report = build_site(&args.runs, &args.out)?;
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
