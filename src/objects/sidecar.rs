//! The TOML sidecar beside each mesh (`stapler.obj` → `stapler.toml`): name, units, mass or
//! density, friction, notes, source, licence, the centring offset recorded when the object was
//! added, and optional VHACD parameters. Unknown fields are errors.

use super::mesh::Units;
use super::scale::Scale;
use crate::error::{Error, Result};
use crate::scene::check_name;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Density assumed when a mesh has no sidecar, or `objects add` is given no mass, kg/m³.
pub const DEFAULT_DENSITY_KG_PER_M3: f64 = 1000.0;
/// Friction assumed when a mesh has no sidecar.
pub const DEFAULT_FRICTION: f64 = 0.5;

/// An object's sidecar file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sidecar {
    /// The object's name (`stapler`): lowercase letters, digits, `_` and `-`.
    pub name: String,
    /// The mesh file, beside the sidecar (`stapler.obj`).
    pub mesh: String,
    /// Units of the mesh's coordinates (after `scale`).
    pub units: Units,
    /// The factor the file's coordinates are multiplied by before they are read in `units`
    /// (the URDF `<mesh scale>` convention: a unitless mesh meant 50 mm across has
    /// `scale = 50` in mm), or one per axis (`scale = [0.015, 0.015, 0.03]`); 1 when absent.
    #[serde(default = "unit_scale", skip_serializing_if = "Scale::is_one")]
    pub scale: Scale,
    /// Mass, kg (give this or `density_kg_per_m3`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Density, kg/m³: the mass is this times the mesh's volume.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_kg_per_m3: Option<f64>,
    /// Coulomb friction coefficient of the object's surface.
    pub friction: f64,
    /// Free text: what it is, how it was measured.
    #[serde(default)]
    pub notes: String,
    /// Where the mesh came from.
    pub source: String,
    /// The mesh's licence (an SPDX name, e.g. `CC0-1.0`).
    pub license: String,
    /// Where the mesh's centroid lies in the file's coordinates, in the file's units, as
    /// recorded by `objects add`; loading warns if the mesh no longer agrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centroid_offset: Option<[f64; 3]>,
    /// Convex decomposition parameters.
    #[serde(default)]
    pub vhacd: VhacdParams,
}

/// Parameters of parry's VHACD, each with a default suited to hand-sized objects.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VhacdParams {
    /// Voxels along the largest extent.
    pub resolution: u32,
    /// Largest concavity kept inside one hull, as a fraction of the largest extent.
    pub concavity: f64,
    /// Most hulls.
    pub max_convex_hulls: u32,
    /// Bias toward cutting along symmetry planes.
    pub alpha: f64,
    /// Bias toward cutting along revolution axes.
    pub beta: f64,
    /// Sparsity of the search for cutting planes.
    pub plane_downsampling: u32,
    /// Sparsity of the voxels used for the hulls during the search.
    pub convex_hull_downsampling: u32,
}

impl Default for VhacdParams {
    fn default() -> Self {
        VhacdParams {
            resolution: 64,
            concavity: 0.01,
            max_convex_hulls: 16,
            alpha: 0.05,
            beta: 0.05,
            plane_downsampling: 4,
            convex_hull_downsampling: 4,
        }
    }
}

impl VhacdParams {
    /// Refuses values VHACD cannot use.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let bad = |f: &str, v: String, e: &str| Err(format!("vhacd.{f} = {v}: expected {e}"));
        if !(8..=512).contains(&self.resolution) {
            return bad("resolution", self.resolution.to_string(), "8 to 512");
        }
        if !(self.concavity > 0.0 && self.concavity <= 1.0) {
            return bad("concavity", self.concavity.to_string(), "more than 0 and at most 1");
        }
        if !(1..=1024).contains(&self.max_convex_hulls) {
            return bad("max_convex_hulls", self.max_convex_hulls.to_string(), "1 to 1024");
        }
        for (f, v) in [("alpha", self.alpha), ("beta", self.beta)] {
            if !(0.0..=1.0).contains(&v) {
                return bad(f, v.to_string(), "0 to 1");
            }
        }
        for (f, v) in [("plane_downsampling", self.plane_downsampling), ("convex_hull_downsampling", self.convex_hull_downsampling)] {
            if !(1..=64).contains(&v) {
                return bad(f, v.to_string(), "1 to 64");
            }
        }
        Ok(())
    }
}

impl Sidecar {
    /// The sidecar assumed for a bare mesh: its file stem as the name, default density and
    /// friction.
    pub fn assumed(mesh_path: &Path, units: Units) -> Sidecar {
        let file = mesh_path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
        let stem = mesh_path.file_stem().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
        Sidecar {
            name: stem,
            mesh: file,
            units,
            scale: Scale::ONE,
            mass_kg: None,
            density_kg_per_m3: Some(DEFAULT_DENSITY_KG_PER_M3),
            friction: DEFAULT_FRICTION,
            notes: String::new(),
            source: "unknown".into(),
            license: "unknown".into(),
            centroid_offset: None,
            vhacd: VhacdParams::default(),
        }
    }

    /// The sidecar path for a mesh: the same stem with `.toml`.
    pub fn path_for(mesh_path: &Path) -> PathBuf {
        mesh_path.with_extension("toml")
    }

    /// Reads and validates a sidecar.
    pub fn load(path: &Path) -> Result<Sidecar> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let sidecar: Sidecar = toml::from_str(&text).map_err(|e| Error::Config {
            path: path.to_path_buf(),
            line: e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1),
            field: None,
            reason: e.message().trim().to_string(),
        })?;
        sidecar.validate().map_err(|(field, reason)| Error::Config { path: path.to_path_buf(), line: None, field: Some(field), reason })?;
        Ok(sidecar)
    }

    /// Checks every value; the error names the field.
    pub fn validate(&self) -> std::result::Result<(), (String, String)> {
        let err = |f: &str, r: String| Err((f.to_string(), r));
        if let Err(r) = check_name(&self.name) {
            return err("name", r);
        }
        if Path::new(&self.mesh).file_name().map(|f| f.to_string_lossy() != self.mesh.as_str()).unwrap_or(true) {
            return err("mesh", format!("'{}' must be a file name beside the sidecar", self.mesh));
        }
        match (self.mass_kg, self.density_kg_per_m3) {
            (Some(_), Some(_)) => return err("mass_kg", "give mass_kg or density_kg_per_m3, not both".into()),
            (None, None) => return err("mass_kg", "give mass_kg or density_kg_per_m3".into()),
            (Some(m), None) if !(m.is_finite() && m > 0.0 && m <= 10.0) => {
                return err("mass_kg", format!("{m}: expected more than 0 and at most 10 kg"))
            }
            (None, Some(d)) if !(d.is_finite() && (1.0..=25_000.0).contains(&d)) => {
                return err("density_kg_per_m3", format!("{d}: expected 1 to 25000 kg/m³"))
            }
            _ => {}
        }
        if let Err(r) = self.scale.check() {
            return err("scale", r);
        }
        if !(self.friction.is_finite() && (0.0..=3.0).contains(&self.friction)) {
            return err("friction", format!("{}: expected 0 to 3", self.friction));
        }
        if let Some(c) = self.centroid_offset {
            if c.iter().any(|v| !v.is_finite()) {
                return err("centroid_offset", "must be three finite numbers".into());
            }
        }
        self.vhacd.validate().map_err(|r| ("vhacd".to_string(), r))
    }

    /// The sidecar as TOML, with a header comment.
    pub fn to_toml(&self) -> String {
        let body = toml::to_string(self).unwrap_or_default();
        format!("# graspbench object sidecar (see objects/README.md); units of every value are in its name or in `units`.\n{body}")
    }

    /// Writes the sidecar to `path`.
    pub fn write(&self, path: &Path) -> Result<()> {
        crate::files::write_atomic(path, self.to_toml().as_bytes())
    }
}

fn unit_scale() -> Scale {
    Scale::ONE
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_refuses_unknown_fields() {
        let mut s = Sidecar::assumed(Path::new("objects/cube.obj"), Units::Mm);
        s.source = "test".into();
        let back: Sidecar = toml::from_str(&s.to_toml()).unwrap();
        assert_eq!(back, s);
        let text = s.to_toml().replace("friction = 0.5", "friction = 0.5\ncolour = \"red\"");
        assert!(toml::from_str::<Sidecar>(&text).unwrap_err().to_string().contains("colour"));
        let partial: Sidecar =
            toml::from_str(&format!("{}\n[vhacd]\nresolution = 32\n", s.to_toml().split("[vhacd]").next().unwrap())).unwrap();
        assert_eq!(partial.vhacd.resolution, 32);
        assert_eq!(partial.vhacd.max_convex_hulls, VhacdParams::default().max_convex_hulls);
    }

    #[test]
    fn validation_names_the_field() {
        let mut s = Sidecar::assumed(Path::new("cube.obj"), Units::Mm);
        s.mass_kg = Some(0.1);
        assert_eq!(s.validate().unwrap_err().0, "mass_kg");
        s.density_kg_per_m3 = None;
        s.friction = -1.0;
        assert_eq!(s.validate().unwrap_err().0, "friction");
        s.friction = 0.5;
        s.name = "Bad Name".into();
        assert_eq!(s.validate().unwrap_err().0, "name");
    }
}
