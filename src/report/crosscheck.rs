//! The cross-check's files: one CSV row per trial and `REPORT.md`.

use crate::error::{Error, Result};
use crate::experiment::{BandSummary, CrossCheckRow};
use std::fmt::Write as _;
use std::path::Path;

/// What the cross-check's report says about how it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossCheckConfig {
    /// Random boxes per band of φ.
    pub per_band: usize,
    /// The scene file it ran on (a path, or where the default came from).
    pub scene: String,
    /// What carried the gripper.
    pub mount: crate::scene::Mount,
    /// Master seed.
    pub seed: u64,
    /// The gripper's maximum opening in the scene, mm (the kinematic rule's span).
    pub span_mm: f64,
}

/// Writes one row per trial to `path`.
pub fn write_crosscheck_rows(path: &Path, rows: &[CrossCheckRow]) -> Result<()> {
    let err = |e: csv::Error| Error::Results { path: path.to_path_buf(), reason: e.to_string() };
    let mut csv = csv::Writer::from_path(path).map_err(err)?;
    for r in rows {
        csv.serialize(FlatRow::from(r)).map_err(err)?;
    }
    csv.flush().map_err(|e| Error::io(path, e))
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

/// The cross-check's `REPORT.md`: per band of φ the physics outcomes and, for each rule, its
/// agreement with physics, the confusion table and the disagreements by cause. `scene` names
/// the scene file, `span_mm` is its gripper's maximum opening.
pub fn crosscheck_report(bands: &[BandSummary], rows: &[CrossCheckRow], config: &CrossCheckConfig, wall_s: f64) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Physics against the kinematic model\n");
    let _ = writeln!(
        md,
        "{} random boxes of the section 3.4 distribution per band of φ, θ uniform in [0°, 90°], scene `{}`, {:?} mount, seed {}; {:.1} s wall ({:.1} trials/s).\n",
        config.per_band,
        config.scene,
        config.mount,
        config.seed,
        wall_s,
        rows.len() as f64 / wall_s
    );
    let _ = writeln!(
        md,
        "The kinematic rule is the simulation study's default reading (extent along the closing axis < the {} mm span). The width-aware rule measures that extent only within the band the fingers sweep (their width).\n",
        config.span_mm
    );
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
