//! Object meshes: import, validation, convex decomposition, and the paper's six objects.
//!
//! An object is a mesh file (OBJ, STL ASCII or binary, PLY) with a TOML [`Sidecar`] beside it
//! (`objects/stapler.obj` + `objects/stapler.toml`). Loading it ([`MeshObject::load`]):
//!
//! 1. reads the file within [`ReadLimits`] (a streamed pre-scan refuses oversized files before
//!    they are read) and builds one [`Mesh`] in metres, re-centred at its volume centroid,
//!    refusing what cannot be an object and warning about what is suspicious;
//! 2. decomposes it into convex hulls with parry's VHACD ([`decompose()`]), cached on disk under
//!    a blake3 key of the mesh bytes, units and parameters, and reports the fit;
//! 3. builds the collision shapes: the compound of hulls for the dynamic body and the triangle
//!    mesh for the scanner (its [`ObjectGeometry::visual_shape`]); the sidecar's mass and
//!    friction are the object's ([`ObjectGeometry::mass_kg`], [`ObjectGeometry::friction`]),
//!    which [`crate::scene::Scene::build`] applies.
//!
//! **The object frame** (what [`ObjectGeometry`] promises the scene): x = w, y = l, z = h as in
//! the file; the origin at the volume centroid in x and y and at mid-height in z, so that the
//! object rests on its lowest face at z = −h/2. The centre of mass is the hulls' (for a closed
//! mesh within a voxel of the volume centroid, [`MeshObject::centre_of_mass`]).
//!
//! [`check_path`] gives the one-line verdicts of `graspbench objects check`, [`ObjectCatalog`] the
//! object sources of the protocols, [`generate`] the paper's six objects and [`settle()`] the
//! drop test on the foam pad.

pub use crate::scene::{check_name, check_object_arg};
pub use add::{add_object, Added, NewObject};
pub use catalog::{ObjectCatalog, PAPER_OBJECTS};
pub use check::{check_file, check_path, mesh_files, CheckLine, Verdict};
pub use decompose::{decompose, Decomposition, DecompositionReport, Hull};
pub use embedded::{embedded_objects, user_cache_dir, ObjectsDir, DEFAULT_OBJECTS, EMBEDDED_OBJECTS};
pub use mesh::{Mesh, MeshStats, Units, GRIPPER_MAX_OPENING_M};
pub use read::{Format, RawMesh, ReadLimits};
pub use resolve::{resolve_object, ResolvedObject};
pub use scale::{check_factor as check_scale, Scale, MAX_SCALE};
pub use settle::{settle, settle_at, SettleReport};
pub use sidecar::{Sidecar, VhacdParams, DEFAULT_DENSITY_KG_PER_M3, DEFAULT_FRICTION};
pub use source::{ObjectDims, ObjectSource, RandomBoxes, TableObject};
pub use task_suite::{hash_task_objects, SplitRule, SuiteSource, TaskObject, TaskSuite};

mod add;
mod catalog;
mod check;
pub mod decompose;
mod embedded;
pub mod generate;
mod mesh;
pub mod procedural;
mod read;
mod resolve;
mod scale;
mod settle;
mod shapes;
mod sidecar;
mod source;
pub mod suite;
mod task_suite;
mod topology;
pub mod urdf;

use crate::error::{Error, Result};
use crate::scene::ObjectGeometry;
use rapier3d::prelude::{ColliderBuilder, SharedShape, Vector};
use std::path::{Path, PathBuf};

/// How objects are loaded.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LoadOptions {
    /// Size limits checked before a file is read.
    pub limits: ReadLimits,
    /// Where decompositions are cached; `None`: a `.cache` folder beside each mesh.
    pub cache_dir: Option<PathBuf>,
    /// Neither read nor write the cache.
    pub no_cache: bool,
    /// Multiply every mesh's coordinates by this (one factor, or one per axis) before reading
    /// them in its units, in place of its sidecar's `scale` (the URDF `<mesh scale>`
    /// convention; `objects check --scale`).
    pub scale: Option<Scale>,
}

impl LoadOptions {
    /// The cache folder for a mesh at `mesh_path`, if caching is on.
    pub fn cache_for(&self, mesh_path: &Path) -> Option<PathBuf> {
        if self.no_cache {
            return None;
        }
        Some(self.cache_dir.clone().unwrap_or_else(|| mesh_path.parent().unwrap_or(Path::new(".")).join(".cache")))
    }
}

/// A loaded object: its mesh, sidecar, decomposition and collision shapes.
#[derive(Debug, Clone)]
pub struct MeshObject {
    /// The mesh file.
    pub path: PathBuf,
    /// Its sidecar (assumed values when the mesh has none: see `notes`).
    pub sidecar: Sidecar,
    /// Whether the sidecar came from a file.
    pub has_sidecar: bool,
    /// The validated mesh, in the mesh frame (origin at the centroid).
    pub mesh: Mesh,
    /// The convex hulls and the report on them.
    pub decomposition: Decomposition,
    /// Mass, kg (the sidecar's, or its density times the mesh volume).
    pub mass_kg: f64,
    /// Every warning: the mesh's, the sidecar's and the decomposition's.
    pub warnings: Vec<String>,
    /// Remarks that are not problems (assumed units, split polygons...).
    pub notes: Vec<String>,
    /// The object-frame origin in the mesh frame, m.
    frame_origin_m: [f64; 3],
    compound: SharedShape,
    trimesh: SharedShape,
}

impl MeshObject {
    /// Loads the mesh at `path` with the sidecar beside it (or assumed values if there is none).
    pub fn load(path: &Path, options: &LoadOptions) -> Result<MeshObject> {
        let fail = |reason: String| Error::Mesh { path: path.to_path_buf(), reason };
        let sidecar_path = Sidecar::path_for(path);
        let raw = read::read_raw(path, &options.limits)?;
        let mut notes = Vec::new();
        let mut warnings = Vec::new();
        let (sidecar, has_sidecar) = if sidecar_path.is_file() {
            let s = Sidecar::load(&sidecar_path)?;
            let file = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
            if s.mesh != file {
                return Err(Error::Config {
                    path: sidecar_path,
                    line: None,
                    field: Some("mesh".into()),
                    reason: format!("describes '{}', not '{file}'", s.mesh),
                });
            }
            (s, true)
        } else {
            let scale = options.scale.unwrap_or(Scale::ONE);
            let units = guess_units(&raw, scale);
            if units == Units::M {
                warnings.push("no sidecar, and in millimetres it would be under 5 mm across: read as metres".to_string());
            }
            notes.push(format!("no sidecar: read as {}, density {} kg/m³", units.as_str(), sidecar::DEFAULT_DENSITY_KG_PER_M3));
            (Sidecar::assumed(path, units), false)
        };
        let mut sidecar = sidecar;
        if let Some(scale) = options.scale {
            sidecar.scale = scale;
        }
        if !sidecar.scale.is_one() {
            notes.push(format!("coordinates times {}", sidecar.scale));
        }
        let mesh = Mesh::from_raw_scaled(raw, sidecar.units, sidecar.scale).map_err(fail)?;
        if mesh.stats.polygons_split > 0 {
            notes.push(format!("{} quads or polygons split", mesh.stats.polygons_split));
        }
        if let Some(recorded) = sidecar.centroid_offset {
            let moved = (0..3).map(|k| ((recorded[k] - mesh.centroid_offset[k]) * sidecar.scale.0[k]).powi(2)).sum::<f64>().sqrt()
                * sidecar.units.scale();
            if moved > 1e-4 {
                warnings.push(format!(
                    "the centroid is {:.1} mm from the centroid_offset recorded in the sidecar: the mesh changed since it was added",
                    moved * 1000.0
                ));
            }
        }
        let decomposition = decompose::decompose(&mesh, &sidecar.vhacd, options.cache_for(path).as_deref()).map_err(fail)?;
        MeshObject::assemble(path.to_path_buf(), sidecar, has_sidecar, mesh, decomposition, warnings, notes).map_err(fail)
    }

    /// Loads the object a sidecar describes: the sidecar at `sidecar_path` and the mesh it
    /// names beside it (`objects/stapler.toml` → `objects/stapler.obj`).
    pub fn from_sidecar(sidecar_path: &Path, options: &LoadOptions) -> Result<MeshObject> {
        let sidecar = Sidecar::load(sidecar_path)?;
        MeshObject::load(&sidecar_path.with_file_name(&sidecar.mesh), options)
    }

    fn assemble(
        path: PathBuf,
        sidecar: Sidecar,
        has_sidecar: bool,
        mesh: Mesh,
        decomposition: Decomposition,
        mut warnings: Vec<String>,
        mut notes: Vec<String>,
    ) -> std::result::Result<MeshObject, String> {
        let mid_z = (mesh.stats.min_m[2] + mesh.stats.max_m[2]) / 2.0;
        let frame_origin_m = [0.0, 0.0, mid_z];
        let shift = frame_origin_m.map(|c| -c);
        let (compound, feet) = shapes::compound(&decomposition.hulls, shift)?;
        if feet > 0 {
            notes.push(format!("{feet} contact {} under faces of more than 4 corners", if feet == 1 { "foot" } else { "feet" }));
        }
        let points: Vec<Vector> = mesh.vertices.iter().map(|v| Vector::new(v[0] as f32, v[1] as f32, (v[2] - mid_z) as f32)).collect();
        let trimesh = SharedShape::trimesh(points, mesh.triangles.clone()).map_err(|e| format!("no triangle mesh for the scanner: {e}"))?;
        let volume = if mesh.stats.closed { mesh.stats.volume_m3 } else { decomposition.report.hull_volume_m3 };
        let mass_kg = sidecar.mass_kg.unwrap_or_else(|| sidecar.density_kg_per_m3.unwrap_or(sidecar::DEFAULT_DENSITY_KG_PER_M3) * volume);
        let mut all = mesh.warnings.clone();
        all.append(&mut warnings);
        all.extend(decomposition.report.warnings.iter().cloned());
        Ok(MeshObject { path, sidecar, has_sidecar, mesh, decomposition, mass_kg, warnings: all, notes, frame_origin_m, compound, trimesh })
    }

    /// The compound of convex hulls (object frame), for the dynamic body.
    pub fn compound(&self) -> SharedShape {
        self.compound.clone()
    }

    /// The triangle mesh (object frame), for the scanner.
    pub fn trimesh(&self) -> SharedShape {
        self.trimesh.clone()
    }

    /// The mesh's volume centroid in the object frame, m.
    pub fn centre_of_mass(&self) -> [f64; 3] {
        self.frame_origin_m.map(|c| -c)
    }

    /// The object-frame origin in the mesh frame (centroid origin), m.
    pub fn frame_origin_m(&self) -> [f64; 3] {
        self.frame_origin_m
    }

    /// The extents as the protocols see them, mm.
    pub fn dims(&self) -> ObjectDims {
        let [h, w, l] = self.extents();
        ObjectDims { h_mm: h * 1000.0, w_mm: w * 1000.0, l_mm: l * 1000.0 }
    }
}

impl ObjectGeometry for MeshObject {
    fn collider(&self) -> ColliderBuilder {
        ColliderBuilder::new(self.compound.clone())
    }
    fn extents(&self) -> [f64; 3] {
        let e = self.mesh.stats.extents_m();
        [e[2], e[0], e[1]]
    }
    fn name(&self) -> String {
        self.sidecar.name.clone()
    }
    /// The sidecar's mass (or its density times the mesh volume).
    fn mass_kg(&self) -> Option<f64> {
        Some(self.mass_kg)
    }
    /// The sidecar's friction.
    fn friction(&self) -> Option<f64> {
        Some(self.sidecar.friction)
    }
    /// The triangle mesh: the scanner sees the concavities the hulls fill.
    fn visual_shape(&self) -> Option<SharedShape> {
        Some(self.trimesh.clone())
    }
}

/// The units of a mesh without a sidecar, whose coordinates are multiplied by `scale`:
/// millimetres, unless it would then be under 5 mm across and in metres it is a plausible size.
pub fn guess_units(raw: &RawMesh, scale: Scale) -> Units {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in raw.positions.iter().filter(|p| p.iter().all(|c| c.is_finite())) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let largest = (0..3).map(|k| scale.0[k] * (hi[k] - lo[k])).fold(0.0, f64::max);
    if largest * 0.001 < mesh::MIN_PLAUSIBLE_M && (mesh::MIN_PLAUSIBLE_M..=mesh::MAX_PLAUSIBLE_M).contains(&largest) {
        Units::M
    } else {
        Units::Mm
    }
}
