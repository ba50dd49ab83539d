//! Trial rows on their way to `trials.csv`: each finished job's rows go to a file of their
//! own (`<job>.csv`, no header) as the job finishes, so a run holds only its jobs' small
//! summaries however many trials it makes, and the rows files are joined in job order at the
//! end ([`crate::report::write_trials_from_rows`]): the same bytes whatever the thread count
//! or the shards.
//!
//! A run that keeps a checkpoint keeps the rows in it (`<checkpoint>/rows/`), so a resumed
//! run has them for the jobs it loads; a shard folder carries its jobs' rows in `rows/` for
//! the merge; a run without a checkpoint spools them into a hidden folder beside its output
//! (`.<name>.rows-…`), removed when the run ends.

use crate::error::{Error, Result};
use crate::files::{output_name, parent_of, write_atomic};
use std::fs;
use std::path::{Path, PathBuf};

/// A folder of per-job row files.
#[derive(Debug)]
pub struct RowSpool {
    dir: PathBuf,
    /// The folder's owner when it is a temporary one (deleted with the spool; nothing resumes
    /// from it).
    temporary: Option<tempfile::TempDir>,
}

/// The name of a shard folder's (and a checkpoint's) rows folder.
pub(super) const ROWS_DIR: &str = "rows";

impl RowSpool {
    /// The rows folder `dir` (a checkpoint's or a shard's), created if missing; its files are
    /// written atomically and fsynced, as the job files beside them.
    pub fn at(dir: PathBuf) -> Result<RowSpool> {
        fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(RowSpool { dir, temporary: None })
    }

    /// A fresh hidden folder beside the run at `out` (`.<name>.rows-…`), deleted when the
    /// spool is dropped; one a killed run left is cleared by the next run of that name. Nothing
    /// resumes from it, so its files are written plainly, without the fsync a checkpoint needs.
    pub fn beside(out: &Path) -> Result<RowSpool> {
        let parent = parent_of(out);
        let prefix = format!(".{}.rows-", output_name(out)?);
        let temp = tempfile::Builder::new().prefix(&prefix).tempdir_in(parent).map_err(|e| Error::io(parent, e))?;
        Ok(RowSpool { dir: temp.path().to_path_buf(), temporary: Some(temp) })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where job `name`'s rows are.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.csv"))
    }

    /// Whether job `name`'s rows were written.
    pub fn has(&self, name: &str) -> bool {
        self.path(name).is_file()
    }

    /// Writes job `name`'s rows; into a checkpoint atomically, so a killed run leaves whole
    /// files or none.
    pub fn save(&self, name: &str, rows: &[u8]) -> Result<()> {
        let path = self.path(name);
        match self.temporary {
            Some(_) => fs::write(&path, rows).map_err(|e| Error::io(&path, e)),
            None => write_atomic(&path, rows),
        }
    }

    /// Copies job `name`'s rows into the spool `to` (a checkpoint's into a shard folder).
    pub fn copy_to(&self, name: &str, to: &RowSpool) -> Result<()> {
        let target = to.path(name);
        fs::copy(self.path(name), &target).map_err(|e| Error::io(&target, e))?;
        Ok(())
    }
}

/// Where the row files of a run's jobs are: one spool, or (a merge) each shard's.
#[derive(Debug, Clone, Default)]
pub struct RowFiles {
    dirs: Vec<PathBuf>,
}

impl RowFiles {
    /// The row files in `dirs`.
    pub fn new(dirs: Vec<PathBuf>) -> RowFiles {
        RowFiles { dirs }
    }

    /// The row files of jobs `names` (in the order given), each from the first folder that
    /// has it; a job without one is an error naming it.
    pub fn parts<'a>(&self, names: impl IntoIterator<Item = &'a str>) -> Result<Vec<PathBuf>> {
        names
            .into_iter()
            .map(|name| {
                let file = format!("{name}.csv");
                self.dirs.iter().map(|d| d.join(&file)).find(|p| p.is_file()).ok_or_else(|| Error::Results {
                    path: self.dirs.first().cloned().unwrap_or_default(),
                    reason: format!("job {name} finished but its trial rows ({file}) are missing"),
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_found_by_job_and_a_missing_one_is_named() {
        let root = tempfile::tempdir().unwrap();
        let (a, b) = (RowSpool::at(root.path().join("a")).unwrap(), RowSpool::at(root.path().join("b")).unwrap());
        a.save("l0-e0", b"x\n").unwrap();
        b.save("l0-e1", b"y\n").unwrap();
        assert!(a.has("l0-e0") && !a.has("l0-e1"));
        let files = RowFiles::new(vec![a.dir().to_path_buf(), b.dir().to_path_buf()]);
        assert_eq!(files.parts(["l0-e1", "l0-e0"]).unwrap(), vec![b.path("l0-e1"), a.path("l0-e0")]);
        let e = files.parts(["l0-e2"]).unwrap_err().to_string();
        assert!(e.contains("job l0-e2") && e.contains("l0-e2.csv"), "{e}");
    }

    #[test]
    fn a_spool_beside_the_output_is_hidden_and_goes_when_dropped() {
        let root = tempfile::tempdir().unwrap();
        let spool = RowSpool::beside(&root.path().join("run")).unwrap();
        let dir = spool.dir().to_path_buf();
        assert!(dir.file_name().unwrap().to_str().unwrap().starts_with(".run.rows-"));
        spool.save("j", b"1\n").unwrap();
        drop(spool);
        assert!(!dir.exists());
    }
}
