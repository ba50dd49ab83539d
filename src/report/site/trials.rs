//! What the site reads from a run's `trials.csv`: per learner, attempts and successes per
//! object and its failed attempts by failure mode (columns found by name, so logs with more
//! columns read the same).

use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// One learner's attempts in a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LearnerTrials {
    /// Per object name: (attempts, successes).
    pub per_object: BTreeMap<String, (usize, usize)>,
    /// Per failure mode: failed attempts.
    pub failure_modes: BTreeMap<String, usize>,
}

/// `learner`'s attempts in the log at `path`; `None` when the run kept no log.
pub fn read_trials(path: &Path, learner: &str) -> Result<Option<LearnerTrials>> {
    if !path.exists() {
        return Ok(None);
    }
    let bad = |reason: String| Error::Results { path: path.to_path_buf(), reason };
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    let header = reader.headers().map_err(|e| bad(e.to_string()))?.clone();
    let column = |name: &str| header.iter().position(|h| h == name).ok_or_else(|| bad(format!("no `{name}` column")));
    let (c_learner, c_success) = (column("learner")?, column("success")?);
    let c_object = column("object_name").ok();
    let c_mode = column("mode").ok();
    let mut out = LearnerTrials::default();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(format!("row {}: {e}", i + 2)))?;
        if record.get(c_learner) != Some(learner) {
            continue;
        }
        let success = record.get(c_success) == Some("1");
        let object = c_object.and_then(|c| record.get(c)).unwrap_or("?").to_string();
        let entry = out.per_object.entry(object).or_default();
        entry.0 += 1;
        entry.1 += usize::from(success);
        if !success {
            let mode = c_mode.and_then(|c| record.get(c)).filter(|m| !m.is_empty()).unwrap_or("unrecorded");
            *out.failure_modes.entry(mode.to_string()).or_default() += 1;
        }
    }
    Ok(Some(out))
}
