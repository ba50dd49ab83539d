//! The one [`Mesh`] type: a triangle mesh in metres, re-centred at its centroid, validated.
//!
//! Loading welds duplicate vertices (STL repeats them), drops zero-area faces, makes the
//! winding consistent (and outward), and then refuses what cannot be an object (no faces,
//! non-finite or out-of-range values, a flat surface, a size that only makes sense in other
//! units) or warns about what is suspicious (holes, non-manifold edges, several bodies,
//! re-wound faces, an implausible size for a 70 mm gripper).

use super::read::{read_raw, RawMesh, ReadLimits};
use super::scale::Scale;
use super::topology::{bodies, orient, weld};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The gripper's largest opening, m: an object none of whose extents fits cannot be grasped.
pub const GRIPPER_MAX_OPENING_M: f64 = 0.070;
/// Below this largest extent an object is implausible (likely in metres read as mm), m.
pub const MIN_PLAUSIBLE_M: f64 = 0.005;
/// Above this largest extent an object is implausible for the gripper, m (a warning).
pub const MAX_PLAUSIBLE_M: f64 = 0.5;
/// Above this largest extent a mesh is refused (likely in mm read as metres), m.
pub const MAX_USABLE_M: f64 = 5.0;

/// The length unit of a mesh file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Millimetres.
    Mm,
    /// Metres.
    M,
}

impl Units {
    /// Metres per unit.
    pub fn scale(self) -> f64 {
        match self {
            Units::Mm => 0.001,
            Units::M => 1.0,
        }
    }
    /// `mm` or `m`.
    pub fn as_str(self) -> &'static str {
        match self {
            Units::Mm => "mm",
            Units::M => "m",
        }
    }
}

impl std::str::FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "mm" => Ok(Units::Mm),
            "m" => Ok(Units::M),
            _ => Err(format!("'{s}' is not a unit: expected mm or m")),
        }
    }
}

/// What loading found out about a mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshStats {
    /// Vertices after welding.
    pub vertices: usize,
    /// Triangles after dropping zero-area ones.
    pub triangles: usize,
    /// Lowest corner of the bounding box in the mesh frame, m.
    pub min_m: [f64; 3],
    /// Highest corner of the bounding box in the mesh frame, m.
    pub max_m: [f64; 3],
    /// Enclosed volume, m³ (approximate for an open surface).
    pub volume_m3: f64,
    /// Surface area, m².
    pub area_m2: f64,
    /// Closed and manifold: every edge shared by exactly two faces.
    pub closed: bool,
    /// Edge-connected bodies.
    pub bodies: usize,
    /// Edges used by only one face.
    pub boundary_edges: usize,
    /// Edges used by more than two faces.
    pub nonmanifold_edges: usize,
    /// Zero-area faces dropped.
    pub degenerate_removed: usize,
    /// Faces whose winding was reversed to agree with their neighbours (or to face out).
    pub faces_rewound: usize,
    /// Quads and larger polygons split into triangles.
    pub polygons_split: usize,
}

impl MeshStats {
    /// The bounding-box extents along x, y, z, m.
    pub fn extents_m(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| self.max_m[k] - self.min_m[k])
    }

    /// The extents as the percept reports them, `[h, w, l]` in mm: h vertical (z), w ≤ l the
    /// shorter and the longer horizontal extent, whichever of x and y each lies along (the
    /// convention of `shape::percept`, of the learners' percepts and of every listing).
    pub fn hwl_mm(&self) -> [f64; 3] {
        let [x, y, z] = self.extents_m().map(|e| e * 1000.0);
        [z, x.min(y), x.max(y)]
    }
}

/// A validated triangle mesh in metres, its origin at the centroid (the volume centroid of a
/// closed mesh, the area centroid of an open one).
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Vertex positions in the mesh frame, m.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles, wound counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Where the centroid lies in the file's coordinates, in the file's units: loading
    /// subtracted it.
    pub centroid_offset: [f64; 3],
    /// The file's units.
    pub units: Units,
    /// The factors the file's coordinates were multiplied by (along x, y, z) before being read
    /// in `units` (the URDF `<mesh scale>` convention; 1 for most meshes).
    pub scale: Scale,
    /// What loading found.
    pub stats: MeshStats,
    /// Problems that do not make the mesh unusable.
    pub warnings: Vec<String>,
    /// blake3 of the source bytes (the file, or the generated geometry).
    pub source_hash: [u8; 32],
    /// What was read (`OBJ`, `binary STL`, `generated`...).
    pub kind: &'static str,
}

impl Mesh {
    /// Reads and validates a mesh file whose coordinates are in `units`.
    pub fn load(path: &Path, units: Units, limits: &ReadLimits) -> Result<Mesh> {
        Mesh::load_scaled(path, units, Scale::ONE, limits)
    }

    /// Reads and validates a mesh file whose coordinates times `scale` are in `units`.
    pub fn load_scaled(path: &Path, units: Units, scale: Scale, limits: &ReadLimits) -> Result<Mesh> {
        let raw = read_raw(path, limits)?;
        Mesh::from_raw_scaled(raw, units, scale).map_err(|reason| Error::Mesh { path: path.to_path_buf(), reason })
    }

    /// Validates vertices (in `units`) and triangles built in memory; `label` names them in errors.
    pub fn from_triangles(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>, units: Units, label: &str) -> Result<Mesh> {
        let mut hasher = blake3::Hasher::new();
        positions.iter().flatten().for_each(|c| {
            hasher.update(&c.to_le_bytes());
        });
        triangles.iter().flatten().for_each(|i| {
            hasher.update(&i.to_le_bytes());
        });
        let raw = RawMesh { positions, triangles, polygons_split: 0, hash: *hasher.finalize().as_bytes(), kind: "generated" };
        Mesh::from_raw(raw, units).map_err(|reason| Error::Mesh { path: label.into(), reason })
    }

    /// Validates a raw mesh; the error is the one-line reason it is unusable.
    pub fn from_raw(raw: RawMesh, units: Units) -> std::result::Result<Mesh, String> {
        Mesh::from_raw_scaled(raw, units, Scale::ONE)
    }

    /// Validates a raw mesh whose coordinates times `scale` are in `units`.
    pub fn from_raw_scaled(raw: RawMesh, units: Units, file_scale: Scale) -> std::result::Result<Mesh, String> {
        file_scale.check()?;
        let n = raw.positions.len();
        if let Some(i) = raw.positions.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
            return Err(format!("vertex {} of {n} has a non-finite coordinate {:?}", i + 1, raw.positions[i]));
        }
        if let Some((t, &bad)) =
            raw.triangles.iter().enumerate().find_map(|(t, tri)| tri.iter().find(|&&i| i as usize >= n).map(|i| (t, i)))
        {
            return Err(format!("triangle {} refers to vertex {} but there are {n}", t + 1, bad as u64 + 1));
        }
        let scale = file_scale.times(units.scale()).0;
        let (mut vertices, triangles) = weld(&raw.positions, &raw.triangles, scale);
        let (min, max) = bounds(&vertices);
        let largest = (0..3).map(|k| max[k] - min[k]).fold(0.0, f64::max);
        if largest == 0.0 {
            return Err("every vertex is at the same point".into());
        }
        check_size(largest, units, file_scale)?;
        let eps = 1e-12 * largest * largest;
        let before = triangles.len();
        let mut triangles: Vec<[u32; 3]> = triangles.into_iter().filter(|t| area(&vertices, t) > eps).collect();
        let degenerate_removed = before - triangles.len();
        if triangles.is_empty() {
            return Err(format!("all {before} faces have zero area"));
        }
        let thickness = min_thickness(&vertices, &triangles);
        if thickness < (1e-4f64).max(1e-3 * largest) {
            return Err(format!(
                "flat: a surface {:.2} mm thick at most, not a solid ({} triangle{})",
                thickness * 1000.0,
                triangles.len(),
                if triangles.len() == 1 { "" } else { "s" }
            ));
        }
        let mut warnings = Vec::new();
        if largest > MAX_PLAUSIBLE_M {
            warnings.push(format!("largest extent {:.0} mm: implausibly large for a 70 mm gripper (wrong units?)", largest * 1000.0));
        }
        let topo = orient(&mut triangles);
        let bodies = bodies(&vertices, &triangles);
        let closed = topo.boundary == 0 && topo.nonmanifold == 0;
        let (mut volume, mut centroid) = volume_and_centroid(&vertices, &triangles, [0, 1, 2].map(|k| (min[k] + max[k]) / 2.0));
        let mut faces_rewound = topo.rewound;
        if topo.rewound > 0 {
            warnings.push(format!("{} faces re-wound to agree with their neighbours", topo.rewound));
        }
        if closed && volume < 0.0 {
            triangles.iter_mut().for_each(|t| t.swap(1, 2));
            volume = -volume;
            faces_rewound = triangles.len();
            warnings.push("faces wound inwards (inside out): all flipped".into());
        }
        if topo.conflicts > 0 {
            warnings.push(format!("{} edges join faces that cannot be wound consistently (non-orientable)", topo.conflicts));
        }
        let area_m2: f64 = triangles.iter().map(|t| area(&vertices, t)).sum();
        if !closed {
            if topo.boundary > 0 {
                warnings.push(format!("open surface: {} edges border a hole, so the volume and centroid are approximate", topo.boundary));
            }
            if topo.nonmanifold > 0 {
                warnings.push(format!("non-manifold: {} edges are shared by more than two faces", topo.nonmanifold));
            }
            centroid = area_centroid(&vertices, &triangles);
            volume = volume.abs();
        }
        if bodies.count > 1 {
            warnings.push(format!("{} separate bodies ({}): they would move as one rigid object", bodies.count, bodies.gap));
        }
        if degenerate_removed > 0 {
            warnings.push(format!("{degenerate_removed} zero-area faces removed"));
        }
        let smallest = (0..3).map(|k| max[k] - min[k]).fold(f64::INFINITY, f64::min).min(thickness);
        if smallest > GRIPPER_MAX_OPENING_M {
            warnings.push(format!("no extent fits the 70 mm gripper (the smallest is {:.0} mm)", smallest * 1000.0));
        }
        for v in &mut vertices {
            (0..3).for_each(|k| v[k] -= centroid[k]);
        }
        let (min_m, max_m) = bounds(&vertices);
        let stats = MeshStats {
            vertices: vertices.len(),
            triangles: triangles.len(),
            min_m,
            max_m,
            volume_m3: volume,
            area_m2,
            closed,
            bodies: bodies.count,
            boundary_edges: topo.boundary,
            nonmanifold_edges: topo.nonmanifold,
            degenerate_removed,
            faces_rewound,
            polygons_split: raw.polygons_split,
        };
        Ok(Mesh {
            vertices,
            triangles,
            centroid_offset: std::array::from_fn(|k| centroid[k] / scale[k]),
            units,
            scale: file_scale,
            stats,
            warnings,
            source_hash: raw.hash,
            kind: raw.kind,
        })
    }

    /// The vertices as rapier/parry points (f32).
    pub fn points(&self) -> Vec<rapier3d::math::Vector> {
        self.vertices.iter().map(|v| rapier3d::math::Vector::new(v[0] as f32, v[1] as f32, v[2] as f32)).collect()
    }

    /// Mass, centre of mass and inertia of the mesh filled with `density_kg_per_m3`.
    pub fn mass_properties(&self, density_kg_per_m3: f64) -> rapier3d::parry::mass_properties::MassProperties {
        rapier3d::parry::mass_properties::MassProperties::from_trimesh(density_kg_per_m3 as f32, &self.points(), &self.triangles)
    }
}

/// The scale that makes a mesh whose largest extent is `largest_m` (read in its units,
/// already times `scale`) about `target_m` across (`50`, or `X,Y,Z` per axis).
fn scale_for(largest_m: f64, scale: Scale, target_m: f64) -> String {
    let k = target_m / largest_m;
    if scale.is_uniform() {
        short_number(scale.0[0] * k)
    } else {
        scale.0.map(|s| short_number(s * k)).join(",")
    }
}

/// `x` to three significant digits, without trailing zeros (`50`, `0.05`, `1000`, `1.27`).
fn short_number(x: f64) -> String {
    if !(x.is_finite() && x > 0.0) {
        return x.to_string();
    }
    let digits = (2 - x.log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A hand-sized target for the scale hint, m.
const HINT_SIZE_M: f64 = 0.05;

/// Refuses sizes that only make sense in other units or at another scale, saying which
/// sidecar field or flag fixes it.
fn check_size(largest: f64, units: Units, scale: Scale) -> std::result::Result<(), String> {
    let mm = largest * 1000.0;
    let across = short_number(largest / (units.scale() * scale.largest()));
    let other = match units {
        Units::Mm => largest * 1000.0,
        Units::M => largest / 1000.0,
    };
    let plausible_other = (MIN_PLAUSIBLE_M..=MAX_PLAUSIBLE_M).contains(&other);
    let scaled = if scale.is_one() { String::new() } else { format!(" at scale {scale}") };
    let hint = |u: &str| {
        let short = if u == "metres" { "m" } else { "mm" };
        if plausible_other {
            format!(
                "; likely in {u} (that would be {:.0} mm): say units = \"{short}\" in its sidecar (objects add: --units {short})",
                other * 1000.0
            )
        } else {
            format!(
                "; if it is unitless or in other units, pass --scale S (its coordinates times S are read as {}; \
                 scale = S in a sidecar): --scale {} makes it about {:.0} mm across",
                units.as_str(),
                scale_for(largest, scale, HINT_SIZE_M),
                HINT_SIZE_M * 1000.0
            )
        }
    };
    if largest < MIN_PLAUSIBLE_M {
        return Err(format!(
            "{across} units across, read as {}{scaled}: largest extent {mm:.3} mm, implausibly small for a 70 mm gripper{}",
            units.as_str(),
            hint("metres")
        ));
    }
    if largest > MAX_USABLE_M {
        return Err(format!(
            "{across} units across, read as {}{scaled}: largest extent {:.4e} m, implausibly large (over 5 m){}",
            units.as_str(),
            largest,
            hint("millimetres")
        ));
    }
    Ok(())
}

fn bounds(v: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for p in v {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    (min, max)
}

fn vec3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

fn area(v: &[[f64; 3]], t: &[u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| vec3(v[i as usize]));
    (b - a).cross(&(c - a)).norm() / 2.0
}

/// The thinnest extent of the used vertices along their principal axes, m.
fn min_thickness(v: &[[f64; 3]], triangles: &[[u32; 3]]) -> f64 {
    let mut used = vec![false; v.len()];
    triangles.iter().flatten().for_each(|&i| used[i as usize] = true);
    let pts: Vec<Vector3<f64>> = v.iter().zip(&used).filter(|(_, &u)| u).map(|(p, _)| vec3(*p)).collect();
    let mean = pts.iter().sum::<Vector3<f64>>() / pts.len() as f64;
    let cov = pts.iter().fold(Matrix3::zeros(), |acc, p| acc + (p - mean) * (p - mean).transpose());
    let eigen = cov.symmetric_eigen();
    (0..3)
        .map(|k| {
            let axis = eigen.eigenvectors.column(k);
            let (lo, hi) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let d = p.dot(&axis);
                (lo.min(d), hi.max(d))
            });
            hi - lo
        })
        .fold(f64::INFINITY, f64::min)
}

/// Signed volume and volume centroid, from tetrahedra to `reference`.
fn volume_and_centroid(v: &[[f64; 3]], triangles: &[[u32; 3]], reference: [f64; 3]) -> (f64, [f64; 3]) {
    let r = vec3(reference);
    let (mut vol, mut moment) = (0.0, Vector3::zeros());
    for t in triangles {
        let [a, b, c] = t.map(|i| vec3(v[i as usize]) - r);
        let dv = a.dot(&b.cross(&c)) / 6.0;
        vol += dv;
        moment += dv * (a + b + c) / 4.0;
    }
    let c = if vol.abs() > 0.0 { moment / vol + r } else { r };
    (vol, [c.x, c.y, c.z])
}

fn area_centroid(v: &[[f64; 3]], triangles: &[[u32; 3]]) -> [f64; 3] {
    let (mut total, mut m) = (0.0, Vector3::zeros());
    for t in triangles {
        let a = area(v, t);
        total += a;
        m += a * t.iter().map(|&i| vec3(v[i as usize])).sum::<Vector3<f64>>() / 3.0;
    }
    let c = m / total;
    [c.x, c.y, c.z]
}

#[cfg(test)]
mod tests {
    use super::super::generate::cube;
    use super::*;

    #[test]
    fn a_cube_is_closed_and_centred() {
        let (v, t) = cube(50.0);
        let m = Mesh::from_triangles(v, t, Units::Mm, "cube").unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        assert!(m.stats.closed);
        assert!((m.stats.volume_m3 - 1.25e-4).abs() < 1e-12);
        assert_eq!(m.centroid_offset, [25.0, 25.0, 25.0]);
        assert!((m.stats.min_m[2] + 0.025).abs() < 1e-12);
    }

    #[test]
    fn inside_out_and_mixed_windings_are_fixed() {
        let (v, mut t) = cube(50.0);
        t.iter_mut().for_each(|t| t.swap(1, 2));
        let m = Mesh::from_triangles(v.clone(), t, Units::Mm, "cube").unwrap();
        assert!(m.stats.volume_m3 > 0.0 && m.warnings.iter().any(|w| w.contains("inside out")));
        let (_, mut t) = cube(50.0);
        t[3].swap(1, 2);
        let m = Mesh::from_triangles(v, t, Units::Mm, "cube").unwrap();
        assert!((m.stats.volume_m3 - 1.25e-4).abs() < 1e-12);
        assert_eq!(m.stats.faces_rewound, 1);
    }

    #[test]
    fn sizes_in_the_wrong_units_are_refused_with_a_hint() {
        let (v, t) = cube(0.05);
        let e = Mesh::from_triangles(v, t, Units::Mm, "c").unwrap_err().to_string();
        assert!(e.contains("likely in metres") && e.contains("units = \"m\""), "{e}");
        let (v, t) = cube(50.0);
        let e = Mesh::from_triangles(v, t, Units::M, "c").unwrap_err().to_string();
        assert!(e.contains("likely in millimetres"), "{e}");
    }
}
