//! Adding a mesh to an objects folder (`graspbench objects add`, and every object that
//! `objects import-urdf` brings in): validate it, copy it in, write its sidecar with the
//! centring offset, and prepare its convex decomposition. The folder is left as it was when
//! the object turns out unusable.

use super::mesh::{Mesh, Units};
use super::scale::Scale;
use super::sidecar::{Sidecar, VhacdParams, DEFAULT_DENSITY_KG_PER_M3};
use super::{LoadOptions, MeshObject};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// An object to add: the mesh file it comes from and the sidecar's fields.
#[derive(Debug, Clone, PartialEq)]
pub struct NewObject {
    /// The object's name: lowercase letters, digits, `_` and `-`.
    pub name: String,
    /// The mesh file to copy in (.obj, .stl or .ply).
    pub mesh: PathBuf,
    /// Units of the mesh's coordinates (after `scale`).
    pub units: Units,
    /// The factor of the file's coordinates (the URDF `<mesh scale>` convention).
    pub scale: Scale,
    /// Mass, kg; without it the mass is `density_kg_per_m3` (1000 when that is absent too)
    /// times the mesh's volume.
    pub mass_kg: Option<f64>,
    /// Density, kg/m³.
    pub density_kg_per_m3: Option<f64>,
    /// Coulomb friction coefficient of the surface.
    pub friction: f64,
    /// Free text for the sidecar.
    pub notes: String,
    /// Where the mesh came from.
    pub source: String,
    /// The mesh's licence (an SPDX name).
    pub license: String,
}

/// An object added to a folder.
#[derive(Debug)]
pub struct Added {
    /// The object as it loads from the folder.
    pub object: MeshObject,
    /// Its mesh in the folder.
    pub mesh: PathBuf,
    /// Its sidecar.
    pub sidecar: PathBuf,
}

impl NewObject {
    /// The sidecar this object gets, with the centring offset of its mesh; an error names the
    /// field (`mass_kg`, `friction`, ...) that is out of range.
    fn sidecar(&self, mesh_name: String, options: &LoadOptions) -> Result<Sidecar> {
        let mesh = Mesh::load_scaled(&self.mesh, self.units, self.scale, &options.limits)?;
        let sidecar = Sidecar {
            name: self.name.clone(),
            mesh: mesh_name,
            units: self.units,
            scale: self.scale,
            mass_kg: self.mass_kg,
            density_kg_per_m3: if self.mass_kg.is_none() {
                Some(self.density_kg_per_m3.unwrap_or(DEFAULT_DENSITY_KG_PER_M3))
            } else {
                None
            },
            friction: self.friction,
            notes: self.notes.clone(),
            source: self.source.clone(),
            license: self.license.clone(),
            centroid_offset: Some(mesh.centroid_offset.map(|c| (c * 1e4).round() / 1e4)),
            vhacd: VhacdParams::default(),
        };
        sidecar.validate().map_err(|(field, reason)| Error::Object { given: self.name.clone(), reason: format!("{field}: {reason}") })?;
        Ok(sidecar)
    }
}

/// Adds `new` to the objects folder `dir` (created if missing) as `<name>.<ext>` beside
/// `<name>.toml`. An object of the same name is an error unless `replace`; what it replaces
/// is restored if the new object does not load.
pub fn add_object(dir: &Path, new: &NewObject, replace: bool, options: &LoadOptions) -> Result<Added> {
    crate::scene::check_name(&new.name).map_err(|reason| Error::Object { given: new.name.clone(), reason })?;
    let ext = new.mesh.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let dest = dir.join(format!("{}.{ext}", new.name));
    let sidecar_path = Sidecar::path_for(&dest);
    if sidecar_path.exists() && !replace {
        return Err(Error::Object {
            given: new.name.clone(),
            reason: format!("{} exists: choose another name, or replace it", sidecar_path.display()),
        });
    }
    let sidecar = new.sidecar(format!("{}.{ext}", new.name), options)?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let previous = (std::fs::read(&sidecar_path).ok(), std::fs::read(&dest).ok());
    let copied = !same_file(&new.mesh, &dest);
    if copied {
        std::fs::copy(&new.mesh, &dest).map_err(|e| Error::io(&dest, e))?;
    }
    sidecar.write(&sidecar_path)?;
    match MeshObject::load(&dest, options) {
        Ok(object) => Ok(Added { object, mesh: dest, sidecar: sidecar_path }),
        Err(e) => {
            // Leave the folder as it was: the object either works or is not added.
            let _ = std::fs::remove_file(&sidecar_path);
            if copied {
                let _ = std::fs::remove_file(&dest);
            }
            if let (Some(sidecar), Some(mesh)) = previous {
                let _ = crate::files::write_atomic(&sidecar_path, &sidecar);
                let _ = crate::files::write_atomic(&dest, &mesh);
            }
            Err(e)
        }
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}
