//! `graspbench objects import-urdf`: many URDF objects brought into one objects folder in
//! parallel, each read ([`crate::objects::urdf`]), added (validated, copied, decomposed) or
//! listed with the reason it was not; the list is written beside the objects as
//! `import.json`, so nothing is dropped silently.

use super::thread_pool;
use crate::error::{Error, Result};
use crate::objects::urdf::{object_name, read_urdf, UrdfObject};
use crate::objects::{add_object, LoadOptions, NewObject, Units};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The import's record file, written into the objects folder.
pub const IMPORT_RECORD: &str = "import.json";

/// What to import and the defaults for what a URDF leaves out.
#[derive(Debug, Clone)]
pub struct UrdfImportOptions {
    /// URDF files, or folders searched (recursively) for `*.urdf`.
    pub sources: Vec<PathBuf>,
    /// The objects folder to add them to (created if missing).
    pub dir: PathBuf,
    /// Licence of every imported mesh (an SPDX name).
    pub license: String,
    /// Where they came from, recorded in each sidecar beside the URDF's own path.
    pub source: Option<String>,
    /// Friction of an object whose URDF gives no `<lateral_friction>`.
    pub friction: f64,
    /// Density, kg/m³, of an object whose URDF gives no positive mass.
    pub density_kg_per_m3: f64,
    /// Replace objects of the same name already in the folder.
    pub replace: bool,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// How meshes are read and their decompositions cached.
    pub load: LoadOptions,
}

/// One URDF brought in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Imported {
    /// The object's name in the folder.
    pub name: String,
    /// The URDF it came from.
    pub urdf: PathBuf,
}

/// One URDF left out, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NotImported {
    /// The URDF.
    pub urdf: PathBuf,
    /// Why it could not be imported.
    pub reason: String,
}

/// What an import did: every URDF found is in exactly one of the two lists.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UrdfImport {
    /// Objects added, in the order of their URDFs' paths.
    pub imported: Vec<Imported>,
    /// URDFs left out, with their reasons.
    pub rejected: Vec<NotImported>,
}

/// Imports every URDF of `options.sources` into `options.dir` and writes `import.json` there.
/// `progress` is called once per URDF (from worker threads). An error is returned only when
/// no URDF is found or the folder cannot be written; a URDF that fails is in `rejected`.
pub fn import_urdfs(options: &UrdfImportOptions, progress: &(dyn Fn() + Sync)) -> Result<UrdfImport> {
    let urdfs = find_urdfs(&options.sources)?;
    std::fs::create_dir_all(&options.dir).map_err(|e| Error::io(&options.dir, e))?;
    let named = name_each(&urdfs);
    let outcomes: Vec<std::result::Result<Imported, NotImported>> = thread_pool(options.threads)?.install(|| {
        named
            .par_iter()
            .map(|(urdf, name)| {
                let out = match name {
                    Ok((name, object)) => import_one(urdf, name, object, options),
                    Err(reason) => Err(reason.clone()),
                };
                progress();
                out.map(|name| Imported { name, urdf: urdf.clone() }).map_err(|reason| NotImported { urdf: urdf.clone(), reason })
            })
            .collect()
    });
    let (mut imported, mut rejected) = (Vec::new(), Vec::new());
    for o in outcomes {
        match o {
            Ok(i) => imported.push(i),
            Err(r) => rejected.push(r),
        }
    }
    let import = UrdfImport { imported, rejected };
    let record = serde_json::to_string_pretty(&import).map_err(|e| Error::Results { path: options.dir.clone(), reason: e.to_string() })?;
    crate::files::write_atomic(&options.dir.join(IMPORT_RECORD), record.as_bytes())?;
    Ok(import)
}

/// Every `*.urdf` of the sources (files as given, folders searched recursively), sorted; an
/// error when there is none or a source does not exist.
pub fn find_urdfs(sources: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    for source in sources {
        if source.is_dir() {
            collect_urdfs(source, &mut found)?;
        } else if source.is_file() {
            found.push(source.clone());
        } else {
            return Err(Error::io(source, std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or folder")));
        }
    }
    found.sort();
    found.dedup();
    if found.is_empty() {
        let given = sources.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
        return Err(Error::InvalidParam { name: "URDF".into(), value: given, expected: "URDF files or folders holding *.urdf".into() });
    }
    Ok(found)
}

fn collect_urdfs(dir: &Path, found: &mut Vec<PathBuf>) -> Result<()> {
    for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        if path.is_dir() {
            collect_urdfs(&path, found)?;
        } else if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf")) {
            found.push(path);
        }
    }
    Ok(())
}

/// A URDF read and named, or the reason it cannot be imported.
type Named = std::result::Result<(String, UrdfObject), String>;

/// Each URDF read, with its object's name (its robot's, else its file stem), or why it cannot
/// be imported: the second URDF to claim a name is refused, naming the first.
fn name_each(urdfs: &[PathBuf]) -> Vec<(PathBuf, Named)> {
    let mut first: BTreeMap<String, PathBuf> = BTreeMap::new();
    urdfs
        .iter()
        .map(|urdf| {
            let stem = urdf.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            let name = read_urdf(urdf).and_then(|o| {
                let n = object_name(&o.robot, &stem);
                match first.get(&n) {
                    Some(earlier) => Err(format!("a second object named '{n}' (the first is {})", earlier.display())),
                    None => {
                        first.insert(n.clone(), urdf.clone());
                        Ok((n, o))
                    }
                }
            });
            (urdf.clone(), name)
        })
        .collect()
}

/// Reads and adds one URDF's object as `name`; the error is the reason it was left out.
fn import_one(urdf: &Path, name: &str, o: &UrdfObject, options: &UrdfImportOptions) -> std::result::Result<String, String> {
    // The URDF's last three path components (`random_urdfs/000/000.urdf`): where it lies in
    // its set, without the importing machine's folders.
    let parts: Vec<String> = urdf.components().rev().take(3).map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
    let short = parts.into_iter().rev().collect::<Vec<_>>().join("/");
    let origin = match &options.source {
        Some(s) => format!("{s}: {short}"),
        None => format!("imported from URDF {short}"),
    };
    let new = NewObject {
        name: name.to_string(),
        mesh: o.mesh.clone(),
        units: Units::M,
        scale: o.scale,
        mass_kg: o.mass_kg,
        density_kg_per_m3: Some(options.density_kg_per_m3),
        friction: o.friction.unwrap_or(options.friction),
        notes: format!(
            "URDF robot '{}'; mass {}; friction {}",
            o.robot,
            if o.mass_kg.is_some() { "from <inertial><mass>" } else { "from the import's density" },
            if o.friction.is_some() { "from <contact><lateral_friction>" } else { "the import's default" }
        ),
        source: origin,
        license: options.license.clone(),
    };
    add_object(&options.dir, &new, options.replace, &options.load).map(|_| name.to_string()).map_err(|e| e.to_string())
}
