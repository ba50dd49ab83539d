//! TEMPORARY (not to be committed): replaced by the figures helper's modules.
use crate::error::Result;
use crate::experiment::{LabSummary, LabTrial};
use std::path::Path;
/// Temporary.
pub fn write_lab_figures(_dir: &Path, _s: &LabSummary, _t: &[LabTrial]) -> Result<Vec<String>> {
    Ok(vec![])
}
/// Temporary.
pub fn lab_report(s: &LabSummary, _t: &[LabTrial], _f: &[String]) -> String {
    format!("{s:#?}")
}
