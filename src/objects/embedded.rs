//! The paper's six objects built into the binary (`objects/*.obj` and their sidecars), so that
//! an installed `graspbench` runs anywhere, and the one rule for which objects folder a command
//! uses ([`ObjectsDir::locate`]).
//!
//! Loading works on files (a sidecar names its mesh beside it, decompositions are cached beside
//! the meshes), so the built-in objects are written once into a user cache folder,
//! `$XDG_CACHE_HOME/graspbench/objects-<hash>/` or `~/.cache/graspbench/objects-<hash>/`, where
//! their convex decompositions are then cached too. The hash is of the built-in bytes, so a
//! binary with other objects never reads another's files. Where no cache folder can be
//! written, they go to a temporary folder that lives as long as the [`ObjectsDir`]: nothing is
//! cached and each run decomposes them again.

use crate::error::{Error, Result};
use crate::scene::EMBEDDED;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The default objects folder, relative to the working directory (the repository root).
pub const DEFAULT_OBJECTS: &str = "objects";

/// The built-in files: each of the paper's six meshes and its sidecar, by file name.
pub const EMBEDDED_OBJECTS: [(&str, &[u8]); 12] = [
    ("balsa_block.obj", include_bytes!("../../objects/balsa_block.obj")),
    ("balsa_block.toml", include_bytes!("../../objects/balsa_block.toml")),
    ("eraser.obj", include_bytes!("../../objects/eraser.obj")),
    ("eraser.toml", include_bytes!("../../objects/eraser.toml")),
    ("flashlight.obj", include_bytes!("../../objects/flashlight.obj")),
    ("flashlight.toml", include_bytes!("../../objects/flashlight.toml")),
    ("screwdriver.obj", include_bytes!("../../objects/screwdriver.obj")),
    ("screwdriver.toml", include_bytes!("../../objects/screwdriver.toml")),
    ("spool.obj", include_bytes!("../../objects/spool.obj")),
    ("spool.toml", include_bytes!("../../objects/spool.toml")),
    ("stapler.obj", include_bytes!("../../objects/stapler.obj")),
    ("stapler.toml", include_bytes!("../../objects/stapler.toml")),
];

/// An objects folder a command reads, and where it came from.
#[derive(Debug, Clone)]
pub struct ObjectsDir {
    path: PathBuf,
    source: String,
    /// The temporary folder holding the built-in objects when no cache folder was writable.
    _temporary: Option<Arc<tempfile::TempDir>>,
}

impl ObjectsDir {
    /// The objects folder of a command: `given`; else [`DEFAULT_OBJECTS`] if the working
    /// directory has one; else the built-in objects ([`ObjectsDir::embedded`]).
    pub fn locate(given: Option<&Path>) -> Result<ObjectsDir> {
        match given {
            Some(p) => Ok(ObjectsDir::folder(p)),
            None if Path::new(DEFAULT_OBJECTS).is_dir() => Ok(ObjectsDir::folder(Path::new(DEFAULT_OBJECTS))),
            None => ObjectsDir::embedded(),
        }
    }

    /// A folder on disk, used as it is.
    pub fn folder(path: &Path) -> ObjectsDir {
        ObjectsDir { path: path.to_path_buf(), source: path.display().to_string(), _temporary: None }
    }

    /// The built-in objects, written into the user cache folder (or a temporary one).
    pub fn embedded() -> Result<ObjectsDir> {
        ObjectsDir::embedded_in(user_cache_dir().as_deref())
    }

    /// The built-in objects written under `cache_root` (`None`, or a root that cannot be
    /// written: a temporary folder).
    pub fn embedded_in(cache_root: Option<&Path>) -> Result<ObjectsDir> {
        let source = EMBEDDED.to_string();
        if let Some(root) = cache_root {
            let dir = root.join(format!("objects-{}", embedded_hash()));
            if write_embedded(&dir).is_ok() {
                return Ok(ObjectsDir { path: dir, source, _temporary: None });
            }
        }
        let temp = tempfile::Builder::new().prefix("graspbench-objects-").tempdir().map_err(|e| Error::io(std::env::temp_dir(), e))?;
        write_embedded(temp.path())?;
        Ok(ObjectsDir { path: temp.path().to_path_buf(), source, _temporary: Some(Arc::new(temp)) })
    }

    /// The folder to read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where it came from, for the manifest: the path given or found, or [`EMBEDDED`].
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Whether these are the built-in objects.
    pub fn is_embedded(&self) -> bool {
        self.source == EMBEDDED
    }
}

/// graspbench's folder in the user's cache: `$XDG_CACHE_HOME/graspbench`, else
/// `$HOME/.cache/graspbench`; `None` if neither variable is set to an absolute path.
pub fn user_cache_dir() -> Option<PathBuf> {
    let var = |name: &str| std::env::var_os(name).map(PathBuf::from).filter(|p| p.is_absolute());
    var("XDG_CACHE_HOME").or_else(|| var("HOME").map(|h| h.join(".cache"))).map(|c| c.join("graspbench"))
}

/// The first 16 hex digits of the blake3 hash of every built-in file's name and bytes.
fn embedded_hash() -> String {
    let mut h = blake3::Hasher::new();
    for (name, bytes) in EMBEDDED_OBJECTS {
        h.update(name.as_bytes());
        h.update(&(bytes.len() as u64).to_le_bytes());
        h.update(bytes);
    }
    h.finalize().to_hex()[..16].to_string()
}

/// Writes every built-in file into `dir` that is not already there with the same bytes.
fn write_embedded(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    for (name, bytes) in EMBEDDED_OBJECTS {
        let path = dir.join(name);
        if std::fs::read(&path).ok().as_deref() != Some(bytes) {
            crate::files::write_atomic(&path, bytes)?;
        }
    }
    Ok(())
}

/// The objects called `names` among the ones built into graspbench (a task's objects never
/// depend on the working directory).
pub fn embedded_objects(names: &[String]) -> Result<Vec<super::TableObject>> {
    let dir = ObjectsDir::embedded()?;
    let catalog = super::ObjectCatalog::from_dir(dir.path(), &super::LoadOptions::default())?;
    names
        .iter()
        .map(|name| {
            let object = catalog.get(name).ok_or_else(|| Error::InvalidParam {
                name: "objects".into(),
                value: name.clone(),
                expected: "an object built into graspbench".into(),
            })?;
            Ok(super::TableObject::shaped(name, object.clone()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objects::{Sidecar, PAPER_OBJECTS};

    #[test]
    fn the_built_in_objects_are_the_committed_six() {
        for name in PAPER_OBJECTS {
            for ext in ["obj", "toml"] {
                let file = format!("{name}.{ext}");
                let (_, bytes) = EMBEDDED_OBJECTS.iter().find(|(n, _)| *n == file).unwrap_or_else(|| panic!("{file} is not built in"));
                let committed = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("objects").join(&file)).unwrap();
                assert_eq!(*bytes, committed.as_slice(), "{file}");
            }
        }
    }

    #[test]
    fn built_in_objects_are_written_once_and_a_missing_cache_falls_back_to_a_temporary_folder() {
        let root = tempfile::tempdir().unwrap();
        let dir = ObjectsDir::embedded_in(Some(root.path())).unwrap();
        assert!(dir.is_embedded() && dir.path().starts_with(root.path()), "{dir:?}");
        for name in PAPER_OBJECTS {
            let sidecar = Sidecar::load(&dir.path().join(format!("{name}.toml"))).unwrap();
            assert!(dir.path().join(&sidecar.mesh).is_file(), "{name}");
        }
        let again = ObjectsDir::embedded_in(Some(root.path())).unwrap();
        assert_eq!(again.path(), dir.path());
        // A root that is a file cannot hold folders.
        let file = root.path().join("plain-file");
        std::fs::write(&file, "x").unwrap();
        let temp = ObjectsDir::embedded_in(Some(&file)).unwrap();
        assert!(temp.is_embedded() && !temp.path().starts_with(root.path()) && temp.path().join("spool.obj").is_file());
        let temp_path = temp.path().to_path_buf();
        drop(temp);
        assert!(!temp_path.exists(), "the temporary folder goes with its ObjectsDir");
        assert_eq!(ObjectsDir::locate(Some(Path::new("my-objects"))).unwrap().source(), "my-objects");
    }
}
