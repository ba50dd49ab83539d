//! What the studies print: progress bars, each study's summary on stdout, where replays
//! went and what a shard holds. Every command that runs or merges a study prints through
//! these, so a run and a merge of it print alike.

use anyhow::{bail, Result};
use graspbench::bench::BenchSummary;
use graspbench::experiment::{LabConditionSummary, LabSummary, PerceptionSummary, SimSummary};
use graspbench::report;
use graspbench::report::hit_rate_cell;
use graspbench::report::text_table::{text_table, Align::Left, Align::Right};
use graspbench::run::{CrossCheckRunOutput, ReplayOptions, ShardReport};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;

/// A progress bar of `len` `unit`s of `what`, on stderr.
pub(super) fn progress_bar(len: u64, what: &str, unit: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template(&format!("{{spinner}} {what} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{elapsed}}, eta {{eta}})"))
            .expect("invariant: the template is valid")
            .progress_chars("=> "),
    );
    bar
}

/// Prints a laboratory run's table: per object and condition, the cumulative success and its interval.
pub(super) fn print_lab_summary(s: &LabSummary, path: &Path, resumed: usize) {
    println!(
        "Sections 3.2–3.3 laboratory experiment in physics: {} runs × {} trials per object and condition, seed {}",
        s.runs, s.trials, s.seed
    );
    println!("{:<12} {:>22} {:>22} {:>14} {:>22}", "object", "learning (95% CI)", "random (95% CI)", "paper", "learning + shape");
    for name in &s.object_order {
        let o = &s.objects[name];
        let cell = |c: &LabConditionSummary| format!("{:.2} [{:.2}, {:.2}]", c.cumulative, c.ci95[0], c.ci95[1]);
        let paper = o.paper.map_or("—".to_string(), |p| format!("{:.2} / {:.2}", p[0], p[1]));
        let shape = o.learning_shape.as_ref().map_or("—".to_string(), cell);
        println!("{:<12} {:>22} {:>22} {:>14} {:>22}", name, cell(&o.learning), cell(&o.random), paper, shape);
    }
    let resumed = if resumed > 0 { format!(", {resumed} jobs from the checkpoint") } else { String::new() };
    println!(
        "{:.1} s wall for the trials on {} threads ({:.1} trials/s{resumed}); results in {}",
        s.wall_s,
        s.threads,
        s.trials_per_s,
        path.display()
    );
}

/// Prints a simulation run's hit rates and the classification tests against the paper's.
pub(super) fn print_sim_summary(s: &SimSummary, path: &Path) {
    println!(
        "Section 3.4 simulation study: {} epochs × {} interactions, seed {}, reading {}",
        s.epochs, s.interactions, s.seed, s.oracle_reading
    );
    let rows: Vec<Vec<String>> = s
        .learners
        .iter()
        .map(|(k, l)| {
            let end = l.cumulative_successes.last().map_or("—".to_string(), |c| format!("{c:.1}"));
            vec![k.clone(), format!("{:.3}", l.mean_hit_rate), end]
        })
        .collect();
    print!("{}", text_table(&["learner", "mean hit rate", "cumulative successes @end"], &rows, &[Left, Right, Right]));
    if let (Some(ie), Some(ol)) = (s.learners.get("ie_id3"), s.learners.get("open_loop")) {
        println!("IE-ID3 / open loop mean hit rate: {:.2}× (paper: \"almost twice\")", ie.mean_hit_rate / ol.mean_hit_rate);
    }
    if let Some(c) = s.greedy_successes.as_ref().filter(|_| report::markdown::on_the_papers_objects(s)) {
        let p = report::markdown::PAPER_CLASSIFICATION;
        println!(
            "successful greedy grasps, first {} interactions: IE-ID3 {:.2}, open loop {:.2}, 99% CI of the difference [{:.2}, {:.2}] (paper, first {}: {:.2}, {:.2}, [{:.2}, {:.2}])",
            c.window, c.mean_ie_id3, c.mean_open_loop, c.ci99[0], c.ci99[1], p.window, p.mean_ie_id3, p.mean_open_loop, p.ci99[0], p.ci99[1]
        );
    }
    if let Some(c) = &s.classification {
        println!(
            "correct classifications, first {} interactions: IE-ID3 {:.2}, open loop {:.2}, 99% CI of the difference [{:.2}, {:.2}]",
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

/// The first failed epoch's error of a benchmark, for the message that says some failed.
pub(super) fn first_failure(summary: &BenchSummary) -> String {
    summary.learners.values().flat_map(|l| &l.failures).map(|f| f.error.clone()).next().unwrap_or_default()
}

/// Prints a benchmark run's score per learner.
pub(super) fn print_bench_summary(s: &BenchSummary, out: &Path) {
    println!("{} ({} epochs, seed {}, hash {})", s.task, s.epochs, s.seed, &s.task_hash[..12.min(s.task_hash.len())]);
    let rows: Vec<Vec<String>> = s
        .learners
        .iter()
        .map(|(k, l)| {
            let normalized = l.normalized_score.map_or("—".to_string(), |v| format!("{v:.3}"));
            let score = hit_rate_cell(l.mean_hit_rate, l.hit_rate_ci95, l.failed_epochs, s.epochs);
            vec![k.clone(), score, normalized, l.failed_epochs.to_string()]
        })
        .collect();
    print!("{}", text_table(&["learner", "mean hit rate [95% CI]", "normalised", "failed"], &rows, &[Left, Right, Right, Right]));
    if s.learners.values().any(|l| l.normalized_score.is_none()) {
        println!("(normalised —: the run needs both random and clairvoyant, the range it normalises by, without failures)");
    }
    let resumed = if s.resumed_epochs > 0 { format!(", {} epochs resumed from the checkpoint", s.resumed_epochs) } else { String::new() };
    println!("{:.2} s wall ({:.0} attempts/s{resumed}); results in {}", s.wall_s, s.attempts_per_s, out.display());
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

/// Prints what shard `report` of `what` holds; an error if a job failed (with the command
/// that reruns just those).
pub(super) fn finish_shard(report: &ShardReport, what: &str) -> Result<()> {
    println!("shard {} of {what}: {} jobs done, {} failed; in {}", report.shard, report.done, report.failed.len(), report.path.display());
    if let Some(first) = report.failed.first() {
        bail!(
            "{} jobs of shard {} failed (the first: {first}); rerun the same command with --resume to run only those",
            report.failed.len(),
            report.shard
        );
    }
    Ok(())
}

/// Prints where the replays went (stderr: stdout stays the study's summary).
pub(super) fn print_replays(replays: Option<&ReplayOptions>) {
    let Some(replays) = replays else { return };
    let files = replays.written();
    let trials = files.iter().filter(|f| f.extension().is_some_and(|x| x == "json")).count();
    eprintln!("replays: {trials} trials in {} ({} files)", replays.dir().display(), files.len());
    // The files to open: the recordings if any, else the SVG strips.
    let shown = if files.iter().any(|f| f.extension().is_some_and(|x| x == "rrd")) { "rrd" } else { "svg" };
    for file in files.iter().filter(|f| f.extension().is_some_and(|x| x == shown)) {
        eprintln!("  {}", file.display());
    }
}

/// Prints a perception run's table: per object, the mean percept, its spread and worst error.
pub(super) fn print_perception_summary(s: &PerceptionSummary, path: &Path) {
    let st = &s.study;
    println!(
        "Perception study: yaws 0–{}° every {}°, seeds {:?}; spread = sd over yaws and seeds, % of the true extent",
        st.yaw_max_deg, st.yaw_step_deg, st.seeds
    );
    println!(
        "{:<12} {:>20} {:>20} {:>20} {:>20} {:>8}",
        "object", "true h/w/l mm", "mean h/w/l mm", "spread h/w/l %", "worst err h/w/l %", "passes"
    );
    for o in &s.objects {
        let three = |v: [f64; 3], d: usize| format!("{:.d$}/{:.d$}/{:.d$}", v[0], v[1], v[2]);
        let passes = if o.accurate && o.steady { "yes" } else { "no" };
        if o.failed == o.scans {
            println!("{:<12} {:>20} {:>20} {:>20} {:>20} {:>8}", o.object, three(o.true_hwl_mm, 1), "no percept", "—", "—", passes);
            println!("  {}: {}", o.object, o.failure.as_deref().unwrap_or_default());
            continue;
        }
        println!(
            "{:<12} {:>20} {:>20} {:>20} {:>20} {:>8}",
            o.object,
            three(o.true_hwl_mm, 1),
            three(o.mean_hwl_mm, 1),
            three(o.spread_pct, 2),
            three(o.worst_error_pct, 1),
            passes
        );
        if let Some(f) = &o.failure {
            println!("  {}: {} of {} scans gave no percept: {f}", o.object, o.failed, o.scans);
        }
    }
    println!(
        "{} scans in {:.1} s wall on {} threads; results in {}",
        s.objects.iter().map(|o| o.scans).sum::<usize>(),
        s.wall_s,
        s.threads,
        path.display()
    );
}
