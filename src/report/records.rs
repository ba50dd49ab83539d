//! Writing results: a run folder that is complete or absent, the per-trial CSV, and the
//! manifest that says how the run was made.

use crate::error::{Error, Result};
use crate::experiment::{EpochResult, RecordKind, TrialRecord};
use crate::files::{output_name, parent_of, sync_dir, write_atomic, write_atomic_with, OutputLock};
use crate::learn::LearnerSpec;
use crate::report::plot::model::ScatterPoint;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// A run folder under construction. Files are written into a hidden sibling
/// `.<name>.partial-<pid>`; [`commit`](RunDir::commit) renames it into place, replacing any
/// previous run of that name. Dropped uncommitted (an error, a panic), the partial folder
/// is removed; killed outright, it stays hidden and is cleared by the next run of that
/// name. Readers therefore never see a half-written run. The run holds the
/// [`OutputLock`] on `target` until it is committed or dropped, so a second run for the same
/// folder fails at once instead of clearing this one's partial folder as stale.
#[derive(Debug)]
pub struct RunDir {
    target: PathBuf,
    partial: PathBuf,
    committed: bool,
    _lock: OutputLock,
}

impl RunDir {
    /// Starts a run that will end up at `target`, taking the lock on it.
    pub fn create(target: &Path) -> Result<Self> {
        RunDir::with_lock(OutputLock::acquire(target)?)
    }

    /// Starts a run under a lock taken earlier (a study that locks its output before it
    /// starts computing, so a clash is reported at once rather than when it finishes).
    pub fn with_lock(lock: OutputLock) -> Result<Self> {
        let target = lock.target().to_path_buf();
        let target = target.as_path();
        let name = output_name(target)?;
        let parent = parent_of(target);
        fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        clear_stale_partials(parent, name);
        let partial = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if partial.exists() {
            fs::remove_dir_all(&partial).map_err(|e| Error::io(&partial, e))?;
        }
        fs::create_dir_all(&partial).map_err(|e| Error::io(&partial, e))?;
        Ok(RunDir { target: target.to_path_buf(), partial, committed: false, _lock: lock })
    }

    /// Where to write files now.
    pub fn path(&self) -> &Path {
        &self.partial
    }

    /// Where the run will be once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes `value` as pretty JSON to `name` inside the run.
    pub fn write_json<T: Serialize>(&self, name: &str, value: &T) -> Result<()> {
        let path = self.partial.join(name);
        let text = serde_json::to_string_pretty(value).map_err(|e| Error::Results { path: path.clone(), reason: e.to_string() })?;
        self.write_text(name, &(text + "\n"))
    }

    /// Writes `text` to `name` inside the run (atomically and fsynced, as every run file).
    pub fn write_text(&self, name: &str, text: &str) -> Result<()> {
        write_atomic(&self.partial.join(name), text.as_bytes())
    }

    /// Moves the finished run into place and returns its final path.
    pub fn commit(mut self) -> Result<PathBuf> {
        let old = self.partial.with_file_name(format!(
            ".{}.old-{}",
            self.target.file_name().and_then(|n| n.to_str()).unwrap_or("run"),
            std::process::id()
        ));
        sync_dir(&self.partial);
        if self.target.exists() {
            fs::rename(&self.target, &old).map_err(|e| Error::io(&self.target, e))?;
        }
        fs::rename(&self.partial, &self.target).map_err(|e| Error::io(&self.target, e))?;
        if old.exists() {
            fs::remove_dir_all(&old).map_err(|e| Error::io(&old, e))?;
        }
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for RunDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.partial);
        }
    }
}

/// Removes `.<name>.partial-*`, `.<name>.old-*` and `.<name>.rows-*` (a run's spooled trial
/// rows) folders left by killed runs.
fn clear_stale_partials(parent: &Path, name: &str) {
    let Ok(entries) = fs::read_dir(parent) else { return };
    let stale = [format!(".{name}.partial-"), format!(".{name}.old-"), format!(".{name}.rows-")];
    for entry in entries.flatten() {
        let file = entry.file_name();
        let file = file.to_string_lossy();
        if stale.iter().any(|prefix| file.starts_with(prefix.as_str())) {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

/// Where a run's inputs came from, by input (`scene`, `objects`): a path or `"embedded"`.
pub type InputSources = BTreeMap<String, String>;

/// Whether the build's sources had uncommitted changes, as `build.rs` recorded it.
pub fn build_dirty() -> Option<bool> {
    option_env!("GRASPBENCH_GIT_DIRTY").and_then(|d| d.parse().ok())
}

/// How a run was made: enough to rerun it.
#[derive(Debug, Clone, Serialize)]
pub struct Manifest<C: Serialize> {
    /// The graspbench version that wrote the run.
    pub crate_version: &'static str,
    /// The git commit graspbench was built from, when known.
    pub commit: Option<&'static str>,
    /// Whether the sources the binary was built from (`src/`, the Cargo files, `build.rs`,
    /// `scenes/`, `objects/`, the embedded recording script) had uncommitted changes when it
    /// was built (so `commit` alone does not reproduce it); results and docs do not count;
    /// `null` when built outside git.
    pub dirty: Option<bool>,
    /// Where each input came from: `scene` and `objects` map to the path read or to
    /// `"embedded"` (the copies built into the binary). Empty when the study reads no files.
    pub inputs: InputSources,
    /// The command line.
    pub command: Vec<String>,
    /// Which study.
    pub study: &'static str,
    /// The full configuration.
    pub config: C,
    /// Master seed.
    pub seed: u64,
    /// Worker threads used.
    pub threads: usize,
    /// Wall time of the whole command, seconds.
    pub wall_s: f64,
    /// Seconds since the Unix epoch when the run finished.
    pub finished_unix_s: u64,
    /// Files in the run folder.
    pub files: Vec<String>,
}

impl<C: Serialize> Manifest<C> {
    /// A manifest for the running process.
    pub fn new(study: &'static str, config: C, seed: u64, threads: usize, wall_s: f64, files: Vec<String>) -> Self {
        Manifest {
            crate_version: env!("CARGO_PKG_VERSION"),
            commit: option_env!("GRASPBENCH_GIT_COMMIT").filter(|c| !c.is_empty()),
            dirty: build_dirty(),
            inputs: InputSources::new(),
            command: std::env::args().collect(),
            study,
            config,
            seed,
            threads,
            wall_s,
            finished_unix_s: std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()),
            files,
        }
    }

    /// The manifest with the sources of the run's inputs.
    pub fn with_inputs(mut self, inputs: &InputSources) -> Self {
        self.inputs = inputs.clone();
        self
    }
}

/// Writes every attempt of every epoch to `path` as CSV. Columns: `learner, epoch,
/// interaction, object, role`, the true extents (`true_h_mm, true_w_mm, true_l_mm`), the
/// percept (`percept_names`), the action (`action_names`), `predicted_p, success,
/// closing_extent_mm, propensity` (empty where the learner does not know it), `object_name,
/// mode` and `quality` (the grasp's quality in [0, 1]); each column added later was added
/// last, so readers of older logs keep working. Reals are written with six decimals at most,
/// the propensity (a density that can be small) with seven significant digits.
///
/// The file is [`trials_header`] followed by each epoch's [`trial_rows`]: a run that writes
/// each epoch's rows out as it finishes and joins them at the end
/// ([`write_trials_from_rows`]) writes the same bytes.
pub fn write_trials_csv(path: &Path, results: &[EpochResult], percept_names: &[String], action_names: &[String]) -> Result<()> {
    let header = trials_header(percept_names, action_names)?;
    write_atomic_with(path, |out| {
        out.write_all(&header)?;
        results.iter().try_for_each(|e| write_rows(&mut *out, &e.records).map_err(std::io::Error::other))
    })
}

/// The header line of `trials.csv` ([`write_trials_csv`] lists the columns).
pub fn trials_header(percept_names: &[String], action_names: &[String]) -> Result<Vec<u8>> {
    let mut header: Vec<&str> = vec!["learner", "epoch", "interaction", "object", "role", "true_h_mm", "true_w_mm", "true_l_mm"];
    header.extend(percept_names.iter().map(String::as_str));
    header.extend(action_names.iter().map(String::as_str));
    header.extend(["predicted_p", "success", "closing_extent_mm", "propensity", "object_name", "mode", "quality"]);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&header).map_err(csv_error)?;
    w.into_inner().map_err(|e| csv_error(e.into_error()))
}

/// The lines of `trials.csv` that `records` make, without the header: what one epoch adds
/// to the file.
pub fn trial_rows(records: &[TrialRecord]) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    write_rows(&mut bytes, records).map_err(csv_error)?;
    Ok(bytes)
}

/// Writes `trials.csv` at `path` from its header and the row files `parts` ([`trial_rows`]
/// of each epoch, in the order they are to appear), streamed: the run never holds the rows.
pub fn write_trials_from_rows(path: &Path, header: &[u8], parts: &[PathBuf]) -> Result<()> {
    write_atomic_with(path, |out| {
        out.write_all(header)?;
        for part in parts {
            let mut file = fs::File::open(part).map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", part.display())))?;
            std::io::copy(&mut file, out)?;
        }
        Ok(())
    })
}

fn csv_error(e: impl std::fmt::Display) -> Error {
    Error::Results { path: PathBuf::from("trials.csv"), reason: e.to_string() }
}

fn write_rows(out: &mut dyn std::io::Write, records: &[TrialRecord]) -> csv::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    let mut fields: Vec<String> = Vec::new();
    for r in records {
        fields.clear();
        fields.extend([
            r.learner.key().to_string(),
            r.epoch.to_string(),
            r.interaction.to_string(),
            r.object.to_string(),
            r.kind.key().to_string(),
        ]);
        fields.extend([r.dims.h_mm, r.dims.w_mm, r.dims.l_mm].iter().chain(&r.percept.0).chain(&r.action.0).map(|&v| decimal(v, 6)));
        fields.extend([decimal(r.predicted, 6), u8::from(r.success).to_string(), decimal(r.closing_extent_mm, 6)]);
        fields.push(r.propensity.map_or_else(String::new, |p| format!("{p:.6e}")));
        fields.extend([r.object_name.to_string(), r.mode.to_string(), decimal(r.quality, 6)]);
        w.write_record(&fields)?;
    }
    w.flush()?;
    Ok(())
}

/// `v` with at most `places` decimals and no trailing zeros: the log stays readable and about
/// half the size of shortest-round-trip floats, at a resolution (1e-6 mm, 1e-6 degree) far
/// below anything the study can distinguish.
fn decimal(v: f64, places: usize) -> String {
    let mut s = format!("{v:.places$}");
    if s.contains('.') {
        let trimmed = s.trim_end_matches('0').trim_end_matches('.').len();
        s.truncate(trimmed);
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// The actions each tree learner learned from (IE-ID3's attempts, open loop's exploration),
/// as (x = θ, y = l) points for figure 15, from the first `epochs` epochs.
pub fn scatter_from_results(results: &[EpochResult], epochs: u32) -> BTreeMap<String, Vec<ScatterPoint>> {
    let points: Vec<Vec<ScatterPoint>> = results.iter().map(|e| epoch_scatter(e, epochs)).collect();
    collect_scatter(results.iter().zip(&points).map(|(e, p)| (e.learner.key(), p.as_slice())))
}

/// One epoch's share of [`scatter_from_results`] (none from epoch `epochs` on, or for the
/// random learner): what a run keeps of an epoch's records for figure 15.
pub fn epoch_scatter(e: &EpochResult, epochs: u32) -> Vec<ScatterPoint> {
    if e.epoch >= epochs || e.learner.key() == LearnerSpec::RANDOM {
        return Vec::new();
    }
    let learned = e.records.iter().filter(|r| matches!(r.kind, RecordKind::Attempt(role) if role.learns()));
    learned.map(|r| ScatterPoint { x: r.action.0[0], y: r.percept.0[2], success: r.success }).collect()
}

/// The figure-15 points by learner from each epoch's [`epoch_scatter`] (learner key, points),
/// in job order: the map [`scatter_from_results`] makes.
pub fn collect_scatter<'a>(epochs: impl IntoIterator<Item = (&'a str, &'a [ScatterPoint])>) -> BTreeMap<String, Vec<ScatterPoint>> {
    let mut out: BTreeMap<String, Vec<ScatterPoint>> = BTreeMap::new();
    for (key, points) in epochs.into_iter().filter(|(_, p)| !p.is_empty()) {
        out.entry(key.to_string()).or_default().extend_from_slice(points);
    }
    out
}

/// Reads the figure-15 points back from a run's `trials.csv` (first `epochs` epochs).
pub fn read_trials_scatter(path: &Path, epochs: u32) -> Result<BTreeMap<String, Vec<ScatterPoint>>> {
    let mut reader =
        csv::Reader::from_path(path).map_err(|e| Error::Data { path: path.into(), row: None, column: None, reason: e.to_string() })?;
    let headers =
        reader.headers().map_err(|e| Error::Data { path: path.into(), row: Some(1), column: None, reason: e.to_string() })?.clone();
    let col = |name: &str| {
        headers.iter().position(|h| h == name).ok_or_else(|| Error::Data {
            path: path.into(),
            row: Some(1),
            column: Some(name.into()),
            reason: "missing column in trials.csv".into(),
        })
    };
    let (c_learner, c_epoch, c_role, c_theta, c_l, c_success) =
        (col("learner")?, col("epoch")?, col("role")?, col("theta_deg")?, col("l_mm")?, col("success")?);
    let mut out: BTreeMap<String, Vec<ScatterPoint>> = BTreeMap::new();
    for (i, rec) in reader.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| Error::Data { path: path.into(), row: Some(line), column: None, reason: e.to_string() })?;
        let num = |c: usize| -> Result<f64> {
            rec[c].parse::<f64>().map_err(|_| Error::Data {
                path: path.into(),
                row: Some(line),
                column: Some(headers[c].to_string()),
                reason: format!("'{}' is not a number", &rec[c]),
            })
        };
        let learns = matches!(RecordKind::from_key(&rec[c_role]), Some(RecordKind::Attempt(role)) if role.learns());
        if !learns || &rec[c_learner] == "random" || num(c_epoch)? >= f64::from(epochs) {
            continue;
        }
        out.entry(rec[c_learner].to_string()).or_default().push(ScatterPoint {
            x: num(c_theta)?,
            y: num(c_l)?,
            success: num(c_success)? > 0.5,
        });
    }
    Ok(out)
}

/// Writes one row per trial.
pub fn write_lab_trials_csv(path: &Path, trials: &[crate::experiment::LabTrial]) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| Error::Results { path: path.to_path_buf(), reason: e.to_string() })?;
    for t in trials {
        w.serialize(t).map_err(|e| Error::Results { path: path.to_path_buf(), reason: e.to_string() })?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::decimal;

    #[test]
    fn decimals_are_trimmed() {
        assert_eq!(decimal(52.5, 6), "52.5");
        assert_eq!(decimal(1.0, 6), "1");
        assert_eq!(decimal(0.1234567, 6), "0.123457");
        assert_eq!(decimal(-0.0000001, 6), "0");
        assert_eq!(decimal(90.0, 6), "90");
    }
}
