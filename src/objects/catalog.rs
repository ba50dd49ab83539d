//! Object sources for the protocols: the paper's six objects, or every mesh in a folder, drawn
//! at random from a seeded stream.

use super::check::mesh_files;
use super::{LoadOptions, MeshObject};
use super::{ObjectSource, TableObject};
use crate::error::{Error, Result};
use crate::seed::ExpRng;
use rand::Rng;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The names of the paper's six objects (section 3.3, figure 7), as committed in `objects/`.
pub const PAPER_OBJECTS: [&str; 6] = ["balsa_block", "eraser", "flashlight", "spool", "screwdriver", "stapler"];

/// A set of loaded objects.
#[derive(Debug, Clone)]
pub struct ObjectCatalog {
    objects: Vec<Arc<MeshObject>>,
    skipped: Vec<(PathBuf, String)>,
}

impl ObjectCatalog {
    /// The paper's six objects from `dir` (each `<name>.toml` and the mesh it names); any one
    /// missing or unusable is an error.
    pub fn paper(dir: &Path, options: &LoadOptions) -> Result<ObjectCatalog> {
        let objects = PAPER_OBJECTS
            .par_iter()
            .map(|name| MeshObject::from_sidecar(&dir.join(format!("{name}.toml")), options).map(Arc::new))
            .collect::<Result<Vec<_>>>()?;
        Ok(ObjectCatalog { objects, skipped: Vec::new() })
    }

    /// Every mesh in `dir` (sidecars where present, assumed values otherwise), in file-name
    /// order. Unusable meshes are skipped and listed in [`ObjectCatalog::skipped`]; a folder
    /// with no usable mesh is an error.
    pub fn from_dir(dir: &Path, options: &LoadOptions) -> Result<ObjectCatalog> {
        let files = mesh_files(dir)?;
        let loaded: Vec<_> = files.par_iter().map(|f| (f.clone(), MeshObject::load(f, options))).collect();
        let mut objects = Vec::new();
        let mut skipped = Vec::new();
        for (path, result) in loaded {
            match result {
                Ok(o) => objects.push(Arc::new(o)),
                Err(e) => skipped.push((path, e.to_string())),
            }
        }
        if objects.is_empty() {
            return Err(Error::Mesh { path: dir.to_path_buf(), reason: format!("no usable mesh among {} files", files.len()) });
        }
        Ok(ObjectCatalog { objects, skipped })
    }

    /// The objects, in load order.
    pub fn objects(&self) -> &[Arc<MeshObject>] {
        &self.objects
    }

    /// Meshes that could not be loaded, with the reason.
    pub fn skipped(&self) -> &[(PathBuf, String)] {
        &self.skipped
    }

    /// The object called `name`.
    pub fn get(&self, name: &str) -> Option<&Arc<MeshObject>> {
        self.objects.iter().find(|o| o.sidecar.name == name)
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// Whether there are none (never, for a catalog that loaded).
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// One object drawn uniformly from `rng`.
    pub fn draw(&self, rng: &mut ExpRng) -> &Arc<MeshObject> {
        &self.objects[rng.random_range(0..self.objects.len())]
    }
}

impl ObjectSource for ObjectCatalog {
    fn next_object(&self, rng: &mut ExpRng) -> TableObject {
        let object = self.draw(rng);
        TableObject::shaped(&object.sidecar.name, object.clone())
    }
}
