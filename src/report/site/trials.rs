//! What the site reads from a run's `trials.csv`: per learner, its scheduled attempts and
//! successes per object with how the failed ones ended, and its failed attempts by failure mode.
//! Columns are found by name, so logs with more columns read the same, and both logs read: a
//! simulation task's (`learner`, `object_name`, `mode`, `role`) and a laboratory task's
//! (`condition`, `object`, `outcome`). Probes and independent test cases (the `role`s that are
//! scored but never learned from) are left out: the counts are the attempts the learner chose.

use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// Roles in `trials.csv` that are not a learner's scheduled attempts.
const UNSCHEDULED_ROLES: [&str; 2] = ["probe", "independent"];

/// Attempts on one object.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjectTally {
    /// Scheduled attempts.
    pub attempts: usize,
    /// Those that succeeded.
    pub successes: usize,
    /// Failed attempts by failure mode.
    pub modes: BTreeMap<String, usize>,
}

impl ObjectTally {
    /// Successes per attempt (0 without attempts).
    pub fn rate(&self) -> f64 {
        self.successes as f64 / self.attempts.max(1) as f64
    }

    /// The failure modes, most frequent first (ties by name), as `mode ×n`, joined.
    pub fn main_modes(&self, most: usize) -> String {
        let mut modes: Vec<(&String, &usize)> = self.modes.iter().collect();
        modes.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
        let shown: Vec<String> = modes.iter().take(most).map(|(m, n)| format!("{m} ×{n}")).collect();
        if shown.is_empty() {
            "none".into()
        } else {
            shown.join(", ")
        }
    }
}

/// One learner's attempts in a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LearnerTrials {
    /// Per object name.
    pub per_object: BTreeMap<String, ObjectTally>,
    /// Per failure mode: failed attempts, over every object.
    pub failure_modes: BTreeMap<String, usize>,
}

/// Every learner's attempts in the log at `path`, by learner key; `None` when the run kept
/// no log. A log without its learner, object or success column is an error naming the file.
pub fn read_run_trials(path: &Path) -> Result<Option<BTreeMap<String, LearnerTrials>>> {
    if !path.exists() {
        return Ok(None);
    }
    let bad = |reason: String| Error::Results { path: path.to_path_buf(), reason };
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    let header = reader.headers().map_err(|e| bad(e.to_string()))?.clone();
    let find = |names: &[&str]| names.iter().find_map(|n| header.iter().position(|h| h == *n));
    let need = |names: &[&str]| find(names).ok_or_else(|| bad(format!("no `{}` column", names.join("` or `"))));
    let (c_learner, c_object, c_success) = (need(&["learner", "condition"])?, need(&["object_name", "object"])?, need(&["success"])?);
    let (c_mode, c_role) = (find(&["mode", "outcome"]), find(&["role"]));
    let mut out: BTreeMap<String, LearnerTrials> = BTreeMap::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(format!("row {}: {e}", i + 2)))?;
        let field = |c: usize| record.get(c).unwrap_or("");
        if c_role.is_some_and(|c| UNSCHEDULED_ROLES.contains(&field(c))) {
            continue;
        }
        let success = matches!(field(c_success), "1" | "true");
        let learner = out.entry(field(c_learner).to_string()).or_default();
        let tally = learner.per_object.entry(field(c_object).to_string()).or_default();
        tally.attempts += 1;
        tally.successes += usize::from(success);
        if !success {
            let mode = c_mode.map(field).filter(|m| !m.is_empty()).unwrap_or("unrecorded");
            *tally.modes.entry(mode.to_string()).or_default() += 1;
            *learner.failure_modes.entry(mode.to_string()).or_default() += 1;
        }
    }
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_logs_read_and_probes_are_left_out() {
        let dir = tempfile::tempdir().unwrap();
        let sim = dir.path().join("sim.csv");
        std::fs::write(
            &sim,
            "learner,epoch,object,role,success,object_name,mode\n\
             random,0,0,learn,0,spool,EmptyClose\nrandom,0,0,probe,0,spool,EmptyClose\n\
             random,0,1,learn,1,cup,Success\nrandom,0,1,learn,0,cup,Slipped\nrandom,0,1,independent,0,cup,Slipped\n",
        )
        .unwrap();
        let all = read_run_trials(&sim).unwrap().unwrap();
        let random = &all["random"];
        assert_eq!(random.per_object["spool"], ObjectTally { attempts: 1, successes: 0, modes: [("EmptyClose".into(), 1)].into() });
        assert_eq!((random.per_object["cup"].attempts, random.per_object["cup"].successes), (2, 1));
        assert_eq!(random.failure_modes.values().sum::<usize>(), 2);
        let lab = dir.path().join("lab.csv");
        std::fs::write(&lab, "object,condition,run,trial,success,outcome\nspool,ie_id3,0,0,true,Success\nspool,ie_id3,0,1,false,Dropped\n")
            .unwrap();
        let all = read_run_trials(&lab).unwrap().unwrap();
        assert_eq!(all["ie_id3"].per_object["spool"].main_modes(2), "Dropped ×1");
        assert!(read_run_trials(&dir.path().join("none.csv")).unwrap().is_none());
        std::fs::write(&lab, "a,b\n1,2\n").unwrap();
        let err = read_run_trials(&lab).unwrap_err().to_string();
        assert!(err.contains("lab.csv") && err.contains("`learner` or `condition`"), "{err}");
    }

    #[test]
    fn main_modes_are_the_most_frequent_first() {
        let t = ObjectTally { attempts: 6, successes: 1, modes: [("A".into(), 1), ("B".into(), 3), ("C".into(), 1)].into() };
        assert_eq!(t.main_modes(2), "B ×3, A ×1");
        assert_eq!(ObjectTally::default().main_modes(2), "none");
    }
}
