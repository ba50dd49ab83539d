//! `graspbench figures`: a run folder's figures and `REPORT.md` drawn again from its
//! `summary.json` and `trials.csv` alone (figures are pure functions of results files, so
//! nothing is simulated again).

use super::markdown::sim_report;
use super::sim_figures::write_sim_figures;
use super::{lab_report, read_trials_scatter, write_lab_figures};
use crate::error::{Error, Result};
use crate::experiment::{LabSummary, LabTrial, SimSummary};
use std::fs;
use std::path::Path;

/// Redraws the figures and `REPORT.md` of the simulation or laboratory run in `run` (which
/// one, `summary.json` tells), drawing figure 15 from the first `scatter_epochs` epochs.
/// Returns the files written.
pub fn redraw(run: &Path, scatter_epochs: u32) -> Result<Vec<String>> {
    let summary_path = run.join("summary.json");
    let text = fs::read_to_string(&summary_path).map_err(|e| Error::io(&summary_path, e))?;
    let mut files = match serde_json::from_str::<LabSummary>(&text) {
        Ok(lab) => {
            let trials = read_lab_trials(&run.join("trials.csv"))?;
            let mut files = write_lab_figures(run, &lab, &trials)?;
            write_report(run, &lab_report(&lab, &trials, &files))?;
            files.push("REPORT.md".into());
            files
        }
        Err(_) => {
            let summary: SimSummary = serde_json::from_str(&text).map_err(|e| Error::Results {
                path: summary_path.clone(),
                reason: format!("neither a simulation nor a laboratory summary: {e}"),
            })?;
            let scatter = read_trials_scatter(&run.join("trials.csv"), scatter_epochs)?;
            let mut files = write_sim_figures(run, &summary, &scatter)?;
            write_report(run, &sim_report(&summary, &files))?;
            files.push("REPORT.md".into());
            files
        }
    };
    files.dedup();
    Ok(files)
}

/// Rewrites the `REPORT.md` of the simulation or laboratory run in `run` from its
/// `summary.json` and the file list of its `manifest.json`, drawing nothing: a committed
/// reference folder keeps no `trials.csv`, and a change to the report's wording must still
/// reach it. A laboratory report needs its trials, so it is refused without them.
pub fn rewrite_report(run: &Path) -> Result<Vec<String>> {
    let read = |name: &str| -> Result<String> {
        let path = run.join(name);
        fs::read_to_string(&path).map_err(|e| Error::io(&path, e))
    };
    let manifest_path = run.join("manifest.json");
    let bad_manifest = |reason: String| Error::Results { path: manifest_path.clone(), reason };
    let manifest: serde_json::Value = serde_json::from_str(&read("manifest.json")?).map_err(|e| bad_manifest(e.to_string()))?;
    let files: Vec<String> =
        serde_json::from_value(manifest["files"].clone()).map_err(|e| bad_manifest(format!("no list of files: {e}")))?;
    let text = read("summary.json")?;
    if serde_json::from_str::<LabSummary>(&text).is_ok() {
        if !run.join("trials.csv").is_file() {
            return Err(Error::Results { path: run.join("trials.csv"), reason: "a laboratory report needs its trials".into() });
        }
        return redraw(run, 0);
    }
    let summary: SimSummary = serde_json::from_str(&text)
        .map_err(|e| Error::Results { path: run.join("summary.json"), reason: format!("not a simulation summary: {e}") })?;
    write_report(run, &sim_report(&summary, &files))?;
    Ok(vec!["REPORT.md".into()])
}

/// The laboratory trials of a run's `trials.csv`.
fn read_lab_trials(path: &Path) -> Result<Vec<LabTrial>> {
    let data_err = |row: Option<usize>, reason: String| Error::Data { path: path.to_path_buf(), row, column: None, reason };
    let mut reader = csv::Reader::from_path(path).map_err(|e| data_err(None, e.to_string()))?;
    reader
        .deserialize()
        .enumerate()
        .map(|(i, row)| row.map_err(|e| data_err(Some(i + 2), format!("not a laboratory trial row: {e}"))))
        .collect()
}

fn write_report(run: &Path, text: &str) -> Result<()> {
    let path = run.join("REPORT.md");
    crate::files::write_atomic(&path, text.as_bytes())
}
