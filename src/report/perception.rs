//! The perception study's files: `scans.csv` (one row per scan), the table in `REPORT.md`
//! and the figure `perception.svg`/`.png` (per object and extent, the error of the perceived
//! extent against the true one over every yaw and seed). Pure functions of the scans and the
//! summary.

use super::plot::draw::write_both;
use super::plot::model::{Figure, IntervalFigure, IntervalRow, LegendEntry, Mark, INK, MID_GRAY, VERMILLION};
use crate::error::{Error, Result};
use crate::experiment::{PerceptionObjectSummary, PerceptionScan, PerceptionSummary};
use plotters::style::RGBColor;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// A row of `scans.csv`: the scan with its extents spelled out (CSV has no arrays).
#[derive(Serialize)]
struct ScanRow<'a> {
    object: &'a str,
    yaw_deg: f64,
    seed: u64,
    true_h_mm: f64,
    true_w_mm: f64,
    true_l_mm: f64,
    h_mm: Option<f64>,
    w_mm: Option<f64>,
    l_mm: Option<f64>,
    superquadric_h_mm: Option<f64>,
    superquadric_w_mm: Option<f64>,
    superquadric_l_mm: Option<f64>,
    eps1: Option<f64>,
    eps2: Option<f64>,
    concavity: Option<f64>,
    yaw_error_deg: Option<f64>,
    points: usize,
    failure: Option<&'a str>,
}

/// Writes `scans.csv` at `path` (atomically: whole or absent).
pub fn write_perception_csv(path: &Path, scans: &[PerceptionScan]) -> Result<()> {
    let fail = |e: csv::Error| Error::Results { path: path.to_path_buf(), reason: e.to_string() };
    let mut w = csv::Writer::from_writer(Vec::new());
    for s in scans {
        let at = |v: Option<[f64; 3]>, k: usize| v.map(|v| v[k]);
        w.serialize(ScanRow {
            object: &s.object,
            yaw_deg: s.yaw_deg,
            seed: s.seed,
            true_h_mm: s.true_hwl_mm[0],
            true_w_mm: s.true_hwl_mm[1],
            true_l_mm: s.true_hwl_mm[2],
            h_mm: at(s.hwl_mm, 0),
            w_mm: at(s.hwl_mm, 1),
            l_mm: at(s.hwl_mm, 2),
            superquadric_h_mm: at(s.superquadric_hwl_mm, 0),
            superquadric_w_mm: at(s.superquadric_hwl_mm, 1),
            superquadric_l_mm: at(s.superquadric_hwl_mm, 2),
            eps1: s.eps.map(|e| e[0]),
            eps2: s.eps.map(|e| e[1]),
            concavity: s.concavity,
            yaw_error_deg: s.yaw_error_deg,
            points: s.points,
            failure: s.failure.as_deref(),
        })
        .map_err(fail)?;
    }
    let bytes = w.into_inner().map_err(|e| Error::Results { path: path.to_path_buf(), reason: e.to_string() })?;
    crate::files::write_atomic_with(path, |out| out.write_all(&bytes))
}

/// `h`, `w`, `l`.
const EXTENTS: [&str; 3] = ["h", "w", "l"];

/// The table of the study, one row per object and extent (markdown).
pub fn perception_table(summary: &PerceptionSummary) -> String {
    let s = &summary.study;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "| object | extent | true (mm) | perceived mean (mm) | spread (sd, %) | range (mm) | worst error (mm) | worst error (%) | superquadric mean (mm) | within ±max({}%, {} mm) | spread ≤ {}% |",
        s.tolerance_pct, s.tolerance_mm, s.spread_pct
    );
    let _ = writeln!(md, "|---|---|---:|---:|---:|---:|---:|---:|---:|---|---|");
    for o in &summary.objects {
        if o.failed == o.scans {
            let _ = writeln!(
                md,
                "| {} | h, w, l | {:.1?} | no percept in {} scans | | | | | | **no** | **no** |",
                o.object, o.true_hwl_mm, o.scans
            );
            continue;
        }
        for (k, name) in EXTENTS.iter().enumerate() {
            let tol = s.tolerance_pct / 100.0 * o.true_hwl_mm[k];
            let within = o.failed == 0 && o.worst_error_mm[k].abs() <= tol.max(s.tolerance_mm);
            let _ = writeln!(
                md,
                "| {} | {name} | {:.1} | {:.1} | {:.2} | {:.1} | {:+.1} | {:.1} | {:.1} | {} | {} |",
                o.object,
                o.true_hwl_mm[k],
                o.mean_hwl_mm[k],
                o.spread_pct[k],
                o.range_mm[k],
                o.worst_error_mm[k],
                o.worst_error_pct[k],
                o.superquadric_mean_hwl_mm[k],
                yes_no(within),
                yes_no(o.spread_pct[k] <= s.spread_pct && o.failed < o.scans),
            );
        }
    }
    md
}

fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "**no**"
    }
}

/// The shape attributes per object (markdown): ε1, ε2 and the concavity, mean ± sd.
pub fn shape_table(objects: &[PerceptionObjectSummary]) -> String {
    let mut md = String::from("| object | ε1 | ε2 | concavity | worst w-axis error (°) | failed scans |\n|---|---:|---:|---:|---:|---:|\n");
    for o in objects {
        let _ = writeln!(
            md,
            "| {} | {:.2} ± {:.2} | {:.2} ± {:.2} | {:.3} ± {:.3} | {:.2} | {} of {} |",
            o.object,
            o.eps_mean[0],
            o.eps_sd[0],
            o.eps_mean[1],
            o.eps_sd[1],
            o.concavity_mean,
            o.concavity_sd,
            o.worst_yaw_error_deg,
            o.failed,
            o.scans
        );
    }
    md
}

/// `REPORT.md` of a perception run.
pub fn perception_report(summary: &PerceptionSummary, files: &[String]) -> String {
    let s = &summary.study;
    let yaws = s.yaw_max_deg / s.yaw_step_deg + 1.0;
    let mut md = String::from("# Perception study: the scan percept over yaw and noise\n\n");
    let _ = writeln!(
        md,
        "Each object scanned on the pad at yaws 0°–{}° in steps of {}° ({yaws:.0} yaws) with noise seeds {:?} (seed s is `graspbench scan --seed s`), {:.1} s wall on {} threads. The perceived extents are the enclosing extents of the cleaned scan points in the fitted frame; the superquadric's own extents are given beside them. Spread: the standard deviation over every yaw and seed, in % of the true extent; range: max − min.\n",
        s.yaw_max_deg, s.yaw_step_deg, s.seeds, summary.wall_s, summary.threads
    );
    let verdict = if summary.passed { "**Every object passes**" } else { "**Not every object passes**" };
    let _ = writeln!(
        md,
        "{verdict}: every perceived extent within max({}%, {} mm) of the true overall extent, and its spread at most {}%.\n",
        s.tolerance_pct, s.tolerance_mm, s.spread_pct
    );
    md.push_str(&perception_table(summary));
    md.push_str("\n## Shape attributes (section 4.1)\n\n");
    md.push_str(&shape_table(&summary.objects));
    let failures: Vec<&PerceptionObjectSummary> = summary.objects.iter().filter(|o| o.failure.is_some()).collect();
    if !failures.is_empty() {
        md.push_str("\n## Scans with no percept\n\n");
        for o in failures {
            let _ = writeln!(md, "- {} ({} of {} scans): {}", o.object, o.failed, o.scans, o.failure.as_deref().unwrap_or_default());
        }
    }
    md.push_str("\n## Files\n\n");
    for f in files {
        let _ = writeln!(md, "- `{f}`");
    }
    md
}

/// Colours of h, w and l in the figure.
const EXTENT_COLORS: [RGBColor; 3] = [MID_GRAY, INK, VERMILLION];

/// The figure: per object and extent, the mean error of the perceived extent (dot) and its
/// smallest to largest error over every yaw and seed (bar), % of the true extent.
fn perception_figure(summary: &PerceptionSummary, scans: &[PerceptionScan]) -> Figure {
    let mut rows = Vec::new();
    for o in &summary.objects {
        for (k, name) in EXTENTS.iter().enumerate() {
            let errors: Vec<f64> = scans
                .iter()
                .filter(|s| s.object == o.object)
                .filter_map(|s| s.hwl_mm.map(|h| 100.0 * (h[k] - o.true_hwl_mm[k]) / o.true_hwl_mm[k]))
                .collect();
            if errors.is_empty() {
                continue;
            }
            let mean = errors.iter().sum::<f64>() / errors.len() as f64;
            let lo = errors.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = errors.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            rows.push(IntervalRow {
                label: format!("{} {name} ({:.0} mm)", o.object, o.true_hwl_mm[k]),
                value: mean,
                lo,
                hi,
                color: EXTENT_COLORS[k],
            });
        }
    }
    let reach = rows.iter().map(|r| r.lo.abs().max(r.hi.abs())).fold(summary.study.tolerance_pct, f64::max) + 1.0;
    let s = &summary.study;
    Figure::Intervals(IntervalFigure {
        title: "Perceived extents against the true overall extents".into(),
        note: format!(
            "yaws 0–{}° every {}°, seeds {:?}; dot: mean error, bar: smallest to largest; tolerance ±max({}%, {} mm)",
            s.yaw_max_deg, s.yaw_step_deg, s.seeds, s.tolerance_pct, s.tolerance_mm
        ),
        legend: EXTENTS.iter().zip(EXTENT_COLORS).map(|(n, c)| LegendEntry { label: (*n).into(), mark: Mark::Dot(c) }).collect(),
        x_label: "perceived − true (% of the true extent)".into(),
        x_range: -reach..reach,
        rows,
        reference: Some(0.0),
    })
}

/// Writes `perception.svg` and `perception.png` into `dir`; returns their names.
pub fn write_perception_figure(dir: &Path, summary: &PerceptionSummary, scans: &[PerceptionScan]) -> Result<Vec<String>> {
    let rows = 3 * summary.objects.len() as u32;
    let size = (1000, 160 + 26 * rows.max(3));
    Ok(write_both(dir, "perception", size, &perception_figure(summary, scans))?.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{summarize_perception, PerceptionStudy};

    fn scan(object: &str, yaw: f64, l: f64) -> PerceptionScan {
        PerceptionScan {
            object: object.into(),
            yaw_deg: yaw,
            seed: 1,
            true_hwl_mm: [40.0, 40.0, 150.0],
            hwl_mm: Some([41.0, 40.5, l]),
            superquadric_hwl_mm: Some([39.0, 38.0, 149.0]),
            eps: Some([0.1, 0.2]),
            concavity: Some(0.05),
            yaw_error_deg: Some(0.2),
            points: 2000,
            failure: None,
        }
    }

    #[test]
    fn the_table_and_the_csv_show_every_object_and_extent() {
        let scans = vec![scan("stapler", 0.0, 150.0), scan("stapler", 7.5, 153.0)];
        let summary = summarize_perception(&PerceptionStudy::default(), &scans, 1.0, 2);
        let md = perception_report(&summary, &["scans.csv".into()]);
        // l: mean 151.5, sd of (150, 153) = 2.12 mm = 1.41%, worst +3.0 mm (2.0%).
        assert!(md.contains("| stapler | l | 150.0 | 151.5 | 1.41 | 3.0 | +3.0 | 2.0 | 149.0 | yes | yes |"), "{md}");
        assert!(md.contains("**Every object passes**"));
        assert!(md.contains("| stapler | 0.10 ± 0.00 | 0.20 ± 0.00 | 0.050 ± 0.000 | 0.20 | 0 of 2 |"), "{md}");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scans.csv");
        write_perception_csv(&path, &scans).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("object,yaw_deg,seed,true_h_mm,true_w_mm,true_l_mm,h_mm,w_mm,l_mm,"), "{text}");
        assert_eq!(text.lines().count(), 3);
        let Figure::Intervals(f) = perception_figure(&summary, &scans) else { panic!("an interval figure") };
        assert_eq!(f.rows.len(), 3);
        // l errors 0% and +2%: mean +1%.
        assert!((f.rows[2].value - 1.0).abs() < 1e-9 && (f.rows[2].hi - 2.0).abs() < 1e-9);
    }
}
