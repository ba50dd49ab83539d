//! Files every layer writes: atomic writes (a temporary file in the target's folder, fsynced,
//! renamed over the target) and the advisory lock that keeps two runs out of one output.
//!
//! This is a bottom-layer module: it knows paths and bytes, nothing of runs or objects, so the
//! object cache, the run folders and the laboratory checkpoint share one implementation.

use crate::error::{Error, Result};
use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically: a reader sees the old file or the whole new one, and
/// after a crash the new one is either absent or complete on disk.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], with the content streamed by `fill` into a buffered writer (for
/// files too large to build in memory first, such as a run's `trials.csv`).
pub fn write_atomic_with(path: &Path, fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    write_atomic_send(path, |w| fill(w))
}

/// [`write_atomic_with`] for writers that must be `Send` (Parquet's `ArrowWriter`).
pub fn write_atomic_send(path: &Path, fill: impl FnOnce(&mut (dyn Write + Send)) -> std::io::Result<()>) -> Result<()> {
    let dir = parent_of(path);
    let prefix = format!(".{}.", path.file_name().map_or("file".into(), |n| n.to_string_lossy()));
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // Results are for reading by others too (a cluster's shared folder): rw-r--r--, as a
    // plain file create gives, not the temporary file's private rw-------.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o644));
    let temp = builder.tempfile_in(dir).map_err(|e| Error::io(dir, e))?;
    let mut writer = BufWriter::with_capacity(1 << 16, temp);
    fill(&mut writer).map_err(|e| Error::io(path, e))?;
    let temp = writer.into_inner().map_err(|e| Error::io(path, e.into_error()))?;
    temp.as_file().sync_all().map_err(|e| Error::io(path, e))?;
    temp.persist(path).map_err(|e| Error::io(path, e.error))?;
    sync_dir(dir);
    Ok(())
}

/// Flushes a folder's entries (a rename inside it) to disk; where folders cannot be opened
/// (Windows) the rename is as durable as the platform makes it.
pub fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// The folder holding `path` (`.` for a bare file name).
pub fn parent_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// The last component of an output path (`results/run` → `run`), which names the hidden files
/// beside it; an error for paths such as `..` or `/` that end in no name.
pub fn output_name(target: &Path) -> Result<&str> {
    target
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| Error::Results { path: target.to_path_buf(), reason: "the output path must end in a folder name".into() })
}

/// An advisory lock on an output path: the file `.<name>.lock` beside it, created with
/// `create_new` and holding the owner's process id. A second run for the same output finds
/// the file and fails at once; a lock whose process is gone (killed) is stale and taken over.
/// Dropping the lock removes the file.
#[derive(Debug)]
pub struct OutputLock {
    file: PathBuf,
    target: PathBuf,
}

impl OutputLock {
    /// Takes the lock on `target` (which need not exist; its parent folder is created).
    pub fn acquire(target: &Path) -> Result<OutputLock> {
        let name = output_name(target)?;
        let dir = parent_of(target);
        fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let file = dir.join(format!(".{name}.lock"));
        for _ in 0..2 {
            match OpenOptions::new().write(true).create_new(true).open(&file) {
                Ok(mut f) => {
                    writeln!(f, "{}", std::process::id()).map_err(|e| Error::io(&file, e))?;
                    return Ok(OutputLock { file, target: target.to_path_buf() });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let owner = fs::read_to_string(&file).ok().and_then(|t| t.trim().parse::<u32>().ok());
                    match owner {
                        Some(pid) if process_alive(pid) => {
                            return Err(Error::Locked { path: target.to_path_buf(), pid, lock: file });
                        }
                        // Stale (its process is gone) or unreadable (a crash between create
                        // and write): taken over.
                        _ => {
                            let _ = fs::remove_file(&file);
                        }
                    }
                }
                Err(e) => return Err(Error::io(&file, e)),
            }
        }
        Err(Error::Results { path: file, reason: "the lock file keeps reappearing: another run is starting".into() })
    }

    /// The output the lock protects.
    pub fn target(&self) -> &Path {
        &self.target
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.file);
    }
}

/// Whether process `pid` is running. Where the platform cannot tell (no `/proc`), every owner
/// is taken to be alive, so a lock is never stolen from a live run.
fn process_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_writes_replace_whole_files_and_leave_no_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.json");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "second");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            assert_eq!(fs::metadata(&path).unwrap().permissions().mode() & 0o777, 0o644, "readable by others, as results are shared");
        }
        let e = write_atomic(&dir.path().join("missing/a.json"), b"x").unwrap_err().to_string();
        assert!(e.contains("missing"), "{e}");
    }

    #[test]
    fn a_second_lock_names_the_owner_and_a_stale_one_is_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("run");
        let first = OutputLock::acquire(&target).unwrap();
        let e = OutputLock::acquire(&target).unwrap_err().to_string();
        assert!(e.starts_with(&format!("another graspbench run (pid {}) is writing {}", std::process::id(), target.display())), "{e}");
        drop(first);
        let lock = dir.path().join(".run.lock");
        assert!(!lock.exists());
        // A pid above the kernel's limit (2^22) names no process.
        fs::write(&lock, "4194305\n").unwrap();
        let taken = OutputLock::acquire(&target).unwrap();
        assert_eq!(fs::read_to_string(&lock).unwrap().trim(), std::process::id().to_string());
        drop(taken);
    }
}
