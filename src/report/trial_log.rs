//! A simulation run's `trials.csv` read back as logged trials (who chose, what was seen,
//! what was done, with which propensity, what happened): the input of off-policy
//! evaluation. Every problem names the file, the line (the header is line 1) and the column.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// One row of `trials.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedTrial {
    /// Its line in the file (the header is line 1).
    pub line: usize,
    /// The learner's key.
    pub learner: String,
    /// The epoch.
    pub epoch: u32,
    /// The record's role (`learn`, `explore`, `test`, `probe`, `independent`).
    pub role: String,
    /// The true object's extents (`true_h_mm, true_w_mm, true_l_mm`).
    pub truth: Vec<f64>,
    /// The percept, in the oracle's percept order.
    pub percept: Vec<f64>,
    /// The action, in the action space's order.
    pub action: Vec<f64>,
    /// Whether the grasp succeeded.
    pub success: bool,
    /// The density with which the logging policy drew the action, where it was logged.
    pub propensity: Option<f64>,
    /// The grasp's quality in [0, 1] (the `quality` column); a log written before the column
    /// existed, or an empty cell, gives the outcome as 0 or 1.
    pub quality: f64,
}

/// The rows of `path` (a simulation run's `trials.csv`) with the percept columns `percepts`
/// and the action columns `actions`.
pub fn read_trial_log(path: &Path, percepts: &[String], actions: &[String]) -> Result<Vec<LoggedTrial>> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| data(path, None, None, e.to_string()))?;
    let header = reader.headers().map_err(|e| data(path, Some(1), None, e.to_string()))?.clone();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| data(path, Some(1), Some(name), "no such column (is this a simulation run's trials.csv?)".into()))
    };
    let [learner, epoch, role, success, propensity] = ["learner", "epoch", "role", "success", "propensity"].map(column);
    let (learner, epoch, role, success, propensity) = (learner?, epoch?, role?, success?, propensity?);
    let percept_at: Vec<usize> = percepts.iter().map(|n| column(n)).collect::<Result<_>>()?;
    let action_at: Vec<usize> = actions.iter().map(|n| column(n)).collect::<Result<_>>()?;
    let truth_at: Vec<usize> = ["true_h_mm", "true_w_mm", "true_l_mm"].iter().map(|n| column(n)).collect::<Result<_>>()?;
    let quality = header.iter().position(|h| h == "quality");
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| data(path, Some(line), None, e.to_string()))?;
        let cell = |at: usize| record.get(at).unwrap_or("");
        let real = |at: usize| -> Result<f64> {
            cell(at)
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| data(path, Some(line), Some(&header[at]), format!("'{}' is not a finite number", cell(at))))
        };
        let epoch_value =
            cell(epoch).parse::<u32>().map_err(|_| data(path, Some(line), Some("epoch"), format!("'{}' is not an epoch", cell(epoch))))?;
        let success_value = match cell(success) {
            "1" => true,
            "0" => false,
            other => return Err(data(path, Some(line), Some("success"), format!("'{other}' is not 0 or 1"))),
        };
        rows.push(LoggedTrial {
            line,
            learner: cell(learner).to_string(),
            epoch: epoch_value,
            role: cell(role).to_string(),
            truth: truth_at.iter().map(|&a| real(a)).collect::<Result<_>>()?,
            percept: percept_at.iter().map(|&a| real(a)).collect::<Result<_>>()?,
            action: action_at.iter().map(|&a| real(a)).collect::<Result<_>>()?,
            success: success_value,
            propensity: if cell(propensity).is_empty() { None } else { Some(real(propensity)?) },
            quality: match quality.filter(|&q| !cell(q).is_empty()) {
                Some(q) => real(q)?,
                None => f64::from(u8::from(success_value)),
            },
        });
    }
    Ok(rows)
}

/// A data error at `path`.
pub(crate) fn data(path: &Path, row: Option<usize>, column: Option<&str>, reason: String) -> Error {
    Error::Data { path: PathBuf::from(path), row, column: column.map(String::from), reason }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log(text: &str) -> Result<Vec<LoggedTrial>> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trials.csv");
        std::fs::write(&path, text).unwrap();
        read_trial_log(&path, &["w_mm".into()], &["theta_deg".into()])
    }

    const HEAD: &str = "learner,epoch,role,true_h_mm,true_w_mm,true_l_mm,w_mm,theta_deg,success,propensity";

    #[test]
    fn the_quality_column_is_read_and_an_old_log_gets_the_outcome() {
        let rows = log(&format!(
            "{HEAD},object_name,mode,quality\nie,0,learn,1,2,3,2,10,1,0.5,box,Success,0.75\nie,0,learn,1,2,3,2,80,0,,box,TooWide,0\n"
        ))
        .unwrap();
        assert_eq!(rows.iter().map(|r| r.quality).collect::<Vec<_>>(), [0.75, 0.0]);
        let old = log(&format!("{HEAD}\nie,0,learn,1,2,3,2,10,1,0.5\nie,1,learn,1,2,3,2,80,0,\n")).unwrap();
        assert_eq!(old.iter().map(|r| r.quality).collect::<Vec<_>>(), [1.0, 0.0]);
        let bad = log(&format!("{HEAD},quality\nie,0,learn,1,2,3,2,10,1,0.5,lots\n")).unwrap_err().to_string();
        assert!(bad.contains("line 2") && bad.contains("quality") && bad.contains("'lots'"), "{bad}");
    }
}
