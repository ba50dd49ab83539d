//! `graspbench crosscheck`: physics against the kinematic model on random boxes.

use super::paper::progress_bar;
use anyhow::{Context, Result};
use clap::Args;
use graspbench::experiment::{cross_check, summarize_cross_check, BandSummary, CrossCheckRow};
use graspbench::report::RunDir;
use graspbench::scene::SceneSpec;
use graspbench::trial::Mount;
use std::fmt::Write as _;
use std::path::PathBuf;

/// `graspbench crosscheck`.
#[derive(Debug, Args)]
pub struct CrossCheckArgs {
    /// The scene file.
    /// Default: scenes/lab.toml in the working directory, else the copy built into graspbench.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Random boxes (section 3.4's distribution) per band of φ.
    #[arg(long, default_value_t = 500)]
    pub per_band: usize,
    /// What carries the gripper: the arm (reach and link collisions count) or a free gripper.
    #[arg(long, value_enum, default_value_t = Mount::Arm)]
    pub mount: Mount,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// The run folder to write (replaced if it exists).
    #[arg(long, default_value = "results/crosscheck")]
    pub out: PathBuf,
}

const BANDS: [[f64; 2]; 2] = [[0.0, 45.0], [45.0, 90.0]];

pub(super) fn crosscheck(args: &CrossCheckArgs) -> Result<()> {
    let (spec, scene_source) = SceneSpec::locate(args.scene.as_deref())?;
    anyhow::ensure!(args.per_band > 0, "--per-band must be at least 1");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(args.threads).build().context("building the thread pool")?;
    let bar = progress_bar((args.per_band * BANDS.len()) as u64, "cross-check", "trials");
    let started = std::time::Instant::now();
    let rows = pool.install(|| cross_check(&spec, args.mount, args.per_band, &BANDS, args.seed, &|| bar.inc(1)));
    bar.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();
    let bands = summarize_cross_check(&rows, &BANDS);

    let run = RunDir::create(&args.out)?;
    let mut csv = csv::Writer::from_path(run.path().join("rows.csv")).context("rows.csv")?;
    for r in &rows {
        csv.serialize(FlatRow::from(r)).context("rows.csv")?;
    }
    csv.flush().context("rows.csv")?;
    let summary = serde_json::json!({ "bands": bands, "mount": format!("{:?}", args.mount), "per_band": args.per_band, "seed": args.seed, "wall_s": wall_s, "trials_per_s": rows.len() as f64 / wall_s, "threads": pool.current_num_threads() });
    run.write_json("summary.json", &summary)?;
    run.write_text("REPORT.md", &report(&bands, &rows, args, &scene_source, wall_s))?;
    let path = run.commit()?;
    for b in &bands {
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
        "{} trials in {wall_s:.1} s ({:.1} trials/s on {} threads); report in {}",
        rows.len(),
        rows.len() as f64 / wall_s,
        pool.current_num_threads(),
        path.join("REPORT.md").display()
    );
    Ok(())
}

/// One CSV row (the csv crate cannot flatten arrays).
#[derive(serde::Serialize)]
struct FlatRow<'a> {
    index: usize,
    phi_band_lo_deg: f64,
    h_mm: f64,
    w_mm: f64,
    l_mm: f64,
    theta_deg: f64,
    phi_deg: f64,
    physics: &'a str,
    kinematic: u8,
    band_rule: u8,
    extent_mm: f64,
    band_extent_mm: f64,
    pushed_mm: f64,
    pushed_yaw_deg: f64,
    turned_in_close_deg: f64,
    final_gap_mm: f64,
    approach_stopped_early: u8,
    wall_ms: f64,
}

impl<'a> From<&'a CrossCheckRow> for FlatRow<'a> {
    fn from(r: &'a CrossCheckRow) -> Self {
        FlatRow {
            index: r.index,
            phi_band_lo_deg: r.band_deg[0],
            h_mm: r.hwl_mm[0],
            w_mm: r.hwl_mm[1],
            l_mm: r.hwl_mm[2],
            theta_deg: r.theta_deg,
            phi_deg: r.phi_deg,
            physics: &r.physics,
            kinematic: u8::from(r.kinematic),
            band_rule: u8::from(r.band_rule),
            extent_mm: r.extent_mm,
            band_extent_mm: r.band_extent_mm,
            pushed_mm: r.pushed_mm,
            pushed_yaw_deg: r.pushed_yaw_deg,
            turned_in_close_deg: r.turned_in_close_deg,
            final_gap_mm: r.final_gap_mm,
            approach_stopped_early: u8::from(r.approach_stopped_early),
            wall_ms: r.wall_ms,
        }
    }
}

fn report(bands: &[BandSummary], rows: &[CrossCheckRow], args: &CrossCheckArgs, scene: &str, wall_s: f64) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Physics against the kinematic model\n");
    let _ = writeln!(
        md,
        "{} random boxes of the section 3.4 distribution per band of φ, θ uniform in [0°, 90°], scene `{}`, {:?} mount, seed {}; {:.1} s wall ({:.1} trials/s).\n",
        args.per_band,
        scene,
        args.mount,
        args.seed,
        wall_s,
        rows.len() as f64 / wall_s
    );
    let _ = writeln!(md, "The kinematic rule is the simulation study's default reading (extent along the closing axis < the 70 mm span). The width-aware rule measures that extent only within the band the fingers sweep (their width).\n");
    for b in bands {
        let _ = writeln!(md, "## φ in [{:.0}°, {:.0}°]\n", b.band_deg[0], b.band_deg[1]);
        let _ = writeln!(md, "Physics outcomes: {}\n", b.outcomes.iter().map(|(k, v)| format!("{k} {v}")).collect::<Vec<_>>().join(", "));
        for (name, a) in [("kinematic rule", &b.kinematic), ("width-aware rule", &b.band_rule)] {
            let _ = writeln!(md, "**{name}**: agreement {:.1}% of {}\n", 100.0 * a.agreement, a.n);
            let _ = writeln!(md, "| | physics success | physics failure |\n|---|---|---|");
            let _ = writeln!(md, "| rule: success | {} | {} |", a.confusion[0][0], a.confusion[0][1]);
            let _ = writeln!(md, "| rule: failure | {} | {} |\n", a.confusion[1][0], a.confusion[1][1]);
            if !a.disagreements.is_empty() {
                let _ = writeln!(md, "Disagreements by cause:\n");
                for (k, v) in &a.disagreements {
                    let _ = writeln!(md, "- {k}: {v}");
                }
                md.push('\n');
            }
        }
    }
    md
}
