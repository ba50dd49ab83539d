//! Checkpoints of long runs: one file per finished job in a hidden folder beside the run
//! folder, `.<name>.resume/`, each written atomically, with the configuration that made them.
//! A run that is killed leaves no run folder, only its checkpoint; resuming with the same
//! configuration loads the finished jobs and runs the rest, and because every job is
//! deterministic from its configuration the results equal an uninterrupted run's.
//!
//! Job files are TOML, which (unlike JSON) keeps NaN and infinities: a perception failure's
//! NaN percept survives the round trip bit for bit.

use crate::error::{Error, Result};
use crate::files::write_atomic;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::fs;
use std::path::{Path, PathBuf};

/// An open checkpoint folder.
#[derive(Debug)]
pub struct CheckpointDir {
    dir: PathBuf,
}

/// A job file's one table (TOML documents are tables).
#[derive(Serialize, Deserialize)]
struct JobFile<T> {
    job: T,
}

impl CheckpointDir {
    /// The hidden checkpoint folder of the run at `out`.
    pub fn dir_of(out: &Path) -> Result<PathBuf> {
        let name = out
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| Error::Results { path: out.to_path_buf(), reason: "the output path must end in a folder name".into() })?;
        let parent = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Ok(parent.join(format!(".{name}.resume")))
    }

    /// Opens the checkpoint of the run at `out`: fresh (an old one removed) unless `resume`,
    /// in which case an existing one must have been made with `config` (`fields` names, for
    /// the error, what the configuration holds).
    pub fn open<C: Serialize + DeserializeOwned + PartialEq>(out: &Path, config: &C, resume: bool, fields: &str) -> Result<CheckpointDir> {
        let dir = Self::dir_of(out)?;
        let config_path = dir.join("config.json");
        if resume && dir.exists() {
            let text = fs::read_to_string(&config_path).map_err(|e| Error::io(&config_path, e))?;
            let old: C = serde_json::from_str(&text)
                .map_err(|e| Error::Results { path: config_path.clone(), reason: format!("not a checkpoint of this kind of run: {e}") })?;
            if &old != config {
                return Err(Error::Results {
                    path: dir,
                    reason: format!("the checkpoint was made with another configuration ({fields}); run without --resume to start over"),
                });
            }
            return Ok(CheckpointDir { dir });
        }
        if dir.exists() {
            fs::remove_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        }
        fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let json = serde_json::to_string(config).map_err(|e| Error::Results { path: config_path.clone(), reason: e.to_string() })?;
        write_atomic(&config_path, json.as_bytes())?;
        Ok(CheckpointDir { dir })
    }

    /// A folder of job files without a configuration of its own (a shard's `jobs/`), created
    /// if missing.
    pub fn at(dir: PathBuf) -> Result<CheckpointDir> {
        fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(CheckpointDir { dir })
    }

    /// The finished job `name`, if its file reads back whole and `valid` accepts it. A file
    /// that does not (it cannot be half-written, but it may have been damaged) means the job
    /// runs again.
    pub fn load<T: DeserializeOwned>(&self, name: &str, valid: impl Fn(&T) -> bool) -> Option<T> {
        let text = fs::read_to_string(self.path(name)).ok()?;
        let file: JobFile<T> = toml::from_str(&text).ok()?;
        valid(&file.job).then_some(file.job)
    }

    /// Records job `name` as finished with `value`.
    pub fn save<T: Serialize>(&self, name: &str, value: &T) -> Result<()> {
        let path = self.path(name);
        let text = toml::to_string(&JobFile { job: value }).map_err(|e| Error::Results { path: path.clone(), reason: e.to_string() })?;
        write_atomic(&path, text.as_bytes())
    }

    /// Deletes the checkpoint (the run folder now holds everything).
    pub fn remove(self) -> Result<()> {
        fs::remove_dir_all(&self.dir).map_err(|e| Error::io(&self.dir, e))
    }

    /// The folder itself (a run may keep logs there until it commits).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.toml"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_round_trip_with_nan_and_a_changed_configuration_is_refused() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        let cp = CheckpointDir::open(&out, &1u32, false, "test").unwrap();
        let value = vec![f64::NAN, -0.0, 0.1 + 0.2, f64::INFINITY];
        cp.save("a", &value).unwrap();
        let back: Vec<f64> = cp.load("a", |_| true).unwrap();
        assert_eq!(back.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), value.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        assert!(cp.load::<Vec<f64>>("a", |v| v.len() == 3).is_none());
        assert!(cp.load::<Vec<f64>>("missing", |_| true).is_none());
        let resumed = CheckpointDir::open(&out, &1u32, true, "test").unwrap();
        assert!(resumed.load::<Vec<f64>>("a", |_| true).is_some());
        let e = CheckpointDir::open(&out, &2u32, true, "test").unwrap_err().to_string();
        assert!(e.contains("another configuration (test)"), "{e}");
        let fresh = CheckpointDir::open(&out, &2u32, false, "test").unwrap();
        assert!(fresh.load::<Vec<f64>>("a", |_| true).is_none());
        fresh.remove().unwrap();
        assert!(!CheckpointDir::dir_of(&out).unwrap().exists());
    }
}
