//! A submission bundle (`graspbench submit`): one JSON file holding a benchmark run's
//! `summary.json`, `manifest.json`, `task.json` and `trials.csv` as they are on disk, the
//! learners' identities (their specs; for `exec:` learners the blake3 of every file their
//! command line names) and the version of the graspbench that packed it. Its own hash (blake3
//! of the file's bytes) chooses the epochs [`super::verify`] re-runs.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The format's name and version, the bundle's first field.
pub const BUNDLE_FORMAT: &str = "graspbench-submission/1";

/// The run files a bundle holds, by name.
pub const BUNDLE_FILES: [&str; 4] = ["summary.json", "manifest.json", "task.json", "trials.csv"];

/// A graspbench binary: its crate version, commit and whether it was built from uncommitted
/// sources.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct BinaryId {
    /// The crate version.
    pub crate_version: String,
    /// The git commit, when known.
    pub commit: Option<String>,
    /// Whether its sources had uncommitted changes (`None`: built outside git).
    pub dirty: Option<bool>,
}

impl BinaryId {
    /// This binary's.
    pub fn current() -> BinaryId {
        let build = super::Build::current();
        BinaryId { crate_version: build.crate_version, commit: build.commit, dirty: crate::report::build_dirty() }
    }
}

/// A learner as submitted: its key and spec, and for an `exec:` learner the hash of each file
/// its command line names.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LearnerIdentity {
    /// Its key in the results.
    pub key: String,
    /// Its spec as the run was given it.
    pub spec: String,
    /// Per word of an `exec:` command that names a file: blake3 of the file (empty for a
    /// built-in).
    pub files: BTreeMap<String, String>,
}

impl LearnerIdentity {
    /// `spec` keyed `key`, its command's files hashed as they are now.
    pub fn of(key: &str, spec: &str) -> LearnerIdentity {
        LearnerIdentity { key: key.to_string(), spec: spec.to_string(), files: command_files(spec) }
    }
}

/// The words of an `exec:` spec's command that name files, each with the blake3 of its bytes.
fn command_files(spec: &str) -> BTreeMap<String, String> {
    let Some((_, command)) = spec.split_once("exec:") else { return BTreeMap::new() };
    command
        .split_whitespace()
        .filter(|w| Path::new(w).is_file())
        .filter_map(|w| std::fs::read(w).ok().map(|bytes| (w.to_string(), blake3::hash(&bytes).to_hex().to_string())))
        .collect()
}

/// A submission: everything [`super::verify`] needs to re-run a sample of the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bundle {
    /// [`BUNDLE_FORMAT`].
    pub format: String,
    /// The graspbench that packed it.
    pub packed_by: BinaryId,
    /// The run's learners, in its order.
    pub learners: Vec<LearnerIdentity>,
    /// The run's files ([`BUNDLE_FILES`]), by name, as their text.
    pub files: BTreeMap<String, String>,
}

impl Bundle {
    /// The text of the run file `name`.
    pub fn file(&self, name: &str) -> Result<&str> {
        self.files.get(name).map(String::as_str).ok_or_else(|| Error::InvalidParam {
            name: "bundle".into(),
            value: name.into(),
            expected: format!("a bundle holding {}", BUNDLE_FILES.join(", ")),
        })
    }

    /// The bundle as written: pretty JSON with a final newline.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut text = serde_json::to_string_pretty(self).expect("invariant: a bundle serialises");
        text.push('\n');
        text.into_bytes()
    }

    /// blake3 of [`Bundle::to_bytes`].
    pub fn hash(&self) -> String {
        blake3::hash(&self.to_bytes()).to_hex().to_string()
    }

    /// Reads the bundle at `path`.
    pub fn read(path: &Path) -> Result<Bundle> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let bundle: Bundle = serde_json::from_str(&text)
            .map_err(|e| Error::Results { path: path.to_path_buf(), reason: format!("not a submission bundle: {e}") })?;
        if bundle.format != BUNDLE_FORMAT {
            return Err(Error::Results {
                path: path.to_path_buf(),
                reason: format!("format `{}`, this graspbench reads `{BUNDLE_FORMAT}`", bundle.format),
            });
        }
        Ok(bundle)
    }
}

/// Packs the benchmark run folder `run` into a bundle. Its learners are read from the
/// manifest's configuration (specs) and the summary (keys, in the same order).
pub fn pack(run: &Path) -> Result<Bundle> {
    let mut files = BTreeMap::new();
    for name in BUNDLE_FILES {
        let path = run.join(name);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        files.insert(name.to_string(), text);
    }
    let manifest: serde_json::Value = serde_json::from_str(&files["manifest.json"])
        .map_err(|e| Error::Results { path: run.join("manifest.json"), reason: format!("not JSON: {e}") })?;
    let specs = manifest_learners(&manifest).ok_or_else(|| Error::Results {
        path: run.join("manifest.json"),
        reason: "no `config.learners`: not a benchmark run's manifest".into(),
    })?;
    let learners = specs
        .iter()
        .map(|spec| {
            let key = crate::learn::LearnerSpec::parse(spec).map(|s| s.key().to_string()).unwrap_or_else(|_| spec.clone());
            LearnerIdentity::of(&key, spec)
        })
        .collect();
    Ok(Bundle { format: BUNDLE_FORMAT.into(), packed_by: BinaryId::current(), learners, files })
}

/// The learner specs of a benchmark manifest's configuration.
pub(crate) fn manifest_learners(manifest: &serde_json::Value) -> Option<Vec<String>> {
    let list = manifest.get("config")?.get("learners")?.as_array()?;
    list.iter().map(|s| s.as_str().map(String::from)).collect()
}

/// Writes `bundle` at `path`, atomically; returns the path.
pub fn write_bundle(bundle: &Bundle, path: &Path) -> Result<PathBuf> {
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    crate::files::write_atomic(path, &bundle.to_bytes())?;
    Ok(path.to_path_buf())
}
