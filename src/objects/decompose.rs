//! The convex decomposition of a mesh for its dynamic body: parry's VHACD, cached on disk.
//!
//! The cache file is `<cache dir>/<key>.json`, where the key is a blake3 hash of the mesh
//! file's bytes, its units and the VHACD parameters; it holds the hull vertices and triangles in
//! the mesh frame. A missing, stale or corrupt file is recomputed (and rewritten atomically);
//! a cache that cannot be written is noted, never an error.

use super::mesh::Mesh;
use super::sidecar::VhacdParams;
use rapier3d::math::Vector;
use rapier3d::parry::transformation::vhacd::{VHACDParameters, VHACD};
use rapier3d::parry::transformation::voxelization::FillMode;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// Bump when the cache format or the way hulls are computed changes.
const CACHE_VERSION: u32 = 1;
/// Hulls holding this much more than the mesh fill a concavity that matters.
pub const OVERFILL_RATIO: f64 = 1.10;
/// Hulls holding less than this fraction of the mesh have lost parts of it.
pub const UNDERFILL_RATIO: f64 = 0.90;

/// One convex part, in the mesh frame (m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hull {
    /// Vertices, m.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles of its surface.
    pub indices: Vec<[u32; 3]>,
}

impl Hull {
    /// Volume enclosed by the hull's triangles, m³.
    pub fn volume_m3(&self) -> f64 {
        let p = |i: u32| {
            let v = self.vertices[i as usize];
            nalgebra::Vector3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
        };
        self.indices.iter().map(|t| p(t[0]).dot(&p(t[1]).cross(&p(t[2]))) / 6.0).sum::<f64>().abs()
    }
}

/// How good a decomposition is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DecompositionReport {
    /// Number of convex hulls.
    pub hulls: usize,
    /// Their summed volume, m³.
    pub hull_volume_m3: f64,
    /// The mesh's volume, m³.
    pub mesh_volume_m3: f64,
    /// Hull volume over mesh volume (1 is a perfect fit; more fills concavities).
    pub volume_ratio: f64,
    /// The single convex hull's volume over the mesh's: how concave the mesh is.
    pub convex_hull_ratio: f64,
    /// Largest difference between the faces of the hulls' and the mesh's bounding boxes, mm.
    pub bounds_error_mm: f64,
    /// Loaded from the cache rather than computed.
    pub from_cache: bool,
    /// Why the cache was not used or not written, if so.
    pub cache_note: Option<String>,
    /// Time taken (loading or computing), s.
    pub seconds: f64,
    /// Problems with the fit.
    pub warnings: Vec<String>,
}

/// The hulls and their report.
#[derive(Debug, Clone)]
pub struct Decomposition {
    /// The convex parts, in the mesh frame.
    pub hulls: Vec<Hull>,
    /// How good they are.
    pub report: DecompositionReport,
}

#[derive(Serialize, Deserialize)]
struct CacheFile {
    version: u32,
    key: String,
    hulls: Vec<Hull>,
}

/// The cache key of a mesh decomposed with `params`.
pub fn cache_key(mesh: &Mesh, params: &VhacdParams) -> String {
    let mut h = blake3::Hasher::new();
    h.update(format!("graspbench-vhacd-{CACHE_VERSION}").as_bytes());
    h.update(&mesh.source_hash);
    h.update(mesh.units.as_str().as_bytes());
    // Keys of unscaled meshes are unchanged from before scales existed, and those of uniformly
    // scaled ones from before per-axis scales.
    if !mesh.scale.is_one() {
        let factors: &[f64] = if mesh.scale.is_uniform() { &mesh.scale.0[..1] } else { &mesh.scale.0 };
        factors.iter().for_each(|s| {
            h.update(&s.to_le_bytes());
        });
    }
    h.update(serde_json::to_string(params).unwrap_or_default().as_bytes());
    h.finalize().to_hex().to_string()
}

/// The decomposition of `mesh`, from `<cache_dir>/<key>.json` when it is there and sound,
/// computed (and written there) otherwise; `None` never touches the disk. The error is the
/// one-line reason no decomposition exists.
pub fn decompose(mesh: &Mesh, params: &VhacdParams, cache_dir: Option<&Path>) -> std::result::Result<Decomposition, String> {
    let start = Instant::now();
    let key = cache_key(mesh, params);
    let file = cache_dir.map(|d| d.join(format!("{key}.json")));
    let mut note = None;
    let cached = match &file {
        Some(f) if f.exists() => match read_cache(f, &key) {
            Ok(h) => Some(h),
            Err(why) => {
                note = Some(format!("cache file {} was unusable ({why}): recomputed", f.display()));
                None
            }
        },
        _ => None,
    };
    let from_cache = cached.is_some();
    let hulls = match cached {
        Some(h) => h,
        None => {
            let hulls = compute_hulls(mesh, params)?;
            if let Some(f) = &file {
                if let Err(e) = write_cache(f, &key, &hulls) {
                    note = Some(format!("could not write the cache: {e}"));
                }
            }
            hulls
        }
    };
    let report = assess(mesh, &hulls, from_cache, note, start.elapsed().as_secs_f64());
    Ok(Decomposition { hulls, report })
}

fn read_cache(path: &Path, key: &str) -> std::result::Result<Vec<Hull>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let file: CacheFile = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    if file.version != CACHE_VERSION || file.key != key {
        return Err("written for another mesh or version".into());
    }
    if file.hulls.is_empty() {
        return Err("no hulls".into());
    }
    for h in &file.hulls {
        let n = h.vertices.len() as u32;
        if n < 4
            || h.indices.is_empty()
            || h.vertices.iter().flatten().any(|c| !c.is_finite())
            || h.indices.iter().flatten().any(|&i| i >= n)
        {
            return Err("a malformed hull".into());
        }
    }
    Ok(file.hulls)
}

fn write_cache(path: &Path, key: &str, hulls: &[Hull]) -> crate::Result<()> {
    let dir = crate::files::parent_of(path);
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, e))?;
    let text = serde_json::to_string(&CacheFile { version: CACHE_VERSION, key: key.to_string(), hulls: hulls.to_vec() })
        .map_err(|e| crate::Error::Results { path: path.to_path_buf(), reason: e.to_string() })?;
    // Atomic, so that a reader never sees half a file.
    crate::files::write_atomic(path, text.as_bytes())
}

/// Runs VHACD (exact hulls from the mesh's own triangles) and merges its hulls down to
/// `params.max_convex_hulls`; a panic inside parry becomes an error.
pub fn compute_hulls(mesh: &Mesh, params: &VhacdParams) -> std::result::Result<Vec<Hull>, String> {
    let p = VHACDParameters {
        concavity: params.concavity as f32,
        alpha: params.alpha as f32,
        beta: params.beta as f32,
        resolution: params.resolution,
        plane_downsampling: params.plane_downsampling,
        convex_hull_downsampling: params.convex_hull_downsampling,
        fill_mode: FillMode::FloodFill { detect_cavities: false },
        convex_hull_approximation: true,
        max_convex_hulls: params.max_convex_hulls,
    };
    let points = mesh.points();
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // A convex mesh is its own hull. (VHACD would split it: it compares the hull of voxel
        // centres with the voxels' volume, which differ by half a voxel all round.)
        if let Some(h) = hull_of(&points) {
            if mesh.stats.closed && h.volume_m3() <= CONVEX_RATIO * mesh.stats.volume_m3 {
                return vec![h];
            }
        }
        let d = VHACD::decompose(&p, &points, &mesh.triangles, true);
        let parts = d
            .compute_exact_convex_hulls(&points, &mesh.triangles)
            .into_iter()
            .filter(|(v, i)| v.len() >= 4 && !i.is_empty())
            .map(|(v, i)| Hull { vertices: v.iter().map(|p| [p.x, p.y, p.z]).collect(), indices: i })
            .filter(|h| h.volume_m3() > 0.0)
            .collect();
        merge_hulls(parts, MERGE_FILL * mesh.stats.volume_m3, params.max_convex_hulls as usize)
    }));
    let hulls = run.map_err(|e| format!("the convex decomposition failed inside parry: {}", panic_text(&*e)))?;
    if hulls.is_empty() {
        return Err("the convex decomposition found no solid part (is the mesh closed?)".into());
    }
    Ok(hulls)
}

/// A closed mesh whose convex hull holds at most this much more is treated as convex.
const CONVEX_RATIO: f64 = 1.01;
/// Two hulls are merged when their joint hull adds less than this fraction of the mesh volume.
const MERGE_FILL: f64 = 0.005;

/// The convex hull of points, if they span a volume.
fn hull_of(points: &[Vector]) -> Option<Hull> {
    let (v, i) = rapier3d::parry::transformation::try_convex_hull(points).ok()?;
    let h = Hull { vertices: v.iter().map(|p| [p.x, p.y, p.z]).collect(), indices: i };
    (h.vertices.len() >= 4 && h.volume_m3() > 0.0).then_some(h)
}

/// Greedily merges the pair of hulls whose joint hull adds the least volume, while that is
/// under `tolerance` (m³) (VHACD's extra cuts through convex regions give hulls with seams) or
/// there are more than `max` hulls (parry's VHACD takes its `max_convex_hulls` only as a
/// recursion depth, and can return up to four times as many).
fn merge_hulls(mut hulls: Vec<Hull>, tolerance: f64, max: usize) -> Vec<Hull> {
    while hulls.len() > 1 {
        let volumes: Vec<f64> = hulls.iter().map(Hull::volume_m3).collect();
        let mut best: Option<(usize, usize, Hull, f64)> = None;
        for i in 0..hulls.len() {
            for j in i + 1..hulls.len() {
                let pts: Vec<Vector> = hulls[i].vertices.iter().chain(&hulls[j].vertices).map(|v| Vector::new(v[0], v[1], v[2])).collect();
                let Some(joint) = hull_of(&pts) else { continue };
                let added = joint.volume_m3() - volumes[i] - volumes[j];
                if (added < tolerance || hulls.len() > max) && best.as_ref().is_none_or(|b| added < b.3) {
                    best = Some((i, j, joint, added));
                }
            }
        }
        let Some((i, j, joint, _)) = best else { break };
        hulls.remove(j);
        hulls[i] = joint;
    }
    hulls
}

/// The text of a caught panic.
pub fn panic_text(e: &(dyn std::any::Any + Send)) -> String {
    e.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| e.downcast_ref::<String>().cloned()).unwrap_or_else(|| "a panic".into())
}

fn assess(mesh: &Mesh, hulls: &[Hull], from_cache: bool, cache_note: Option<String>, seconds: f64) -> DecompositionReport {
    let hull_volume: f64 = hulls.iter().map(Hull::volume_m3).sum();
    let mesh_volume = mesh.stats.volume_m3;
    let ratio = if mesh_volume > 0.0 { hull_volume / mesh_volume } else { f64::NAN };
    let convex = hull_of(&mesh.points()).map_or(f64::NAN, |h| h.volume_m3());
    let convex_ratio = if mesh_volume > 0.0 { convex / mesh_volume } else { f64::NAN };
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for v in hulls.iter().flat_map(|h| &h.vertices) {
        for k in 0..3 {
            lo[k] = lo[k].min(f64::from(v[k]));
            hi[k] = hi[k].max(f64::from(v[k]));
        }
    }
    let faces = ["-x", "-y", "-z", "+x", "+y", "+z"];
    let diffs: Vec<f64> = (0..6).map(|f| if f < 3 { lo[f] - mesh.stats.min_m[f] } else { mesh.stats.max_m[f - 3] - hi[f - 3] }).collect();
    let (worst, err) = diffs.iter().enumerate().map(|(f, d)| (f, d.abs())).fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let mut warnings = Vec::new();
    if mesh.stats.closed {
        if ratio > OVERFILL_RATIO {
            let (which, fill) = if hulls.len() == 1 {
                ("its single hull holds".to_string(), "it fills")
            } else {
                (format!("the {} hulls hold", hulls.len()), "they fill")
            };
            warnings.push(format!(
                "{which} {:.0}% more than the mesh: {fill} a concavity (its convex hull would hold {:.0}% more); \
                 lower vhacd.concavity, or raise vhacd.max_convex_hulls or vhacd.resolution",
                (ratio - 1.0) * 100.0,
                (convex_ratio - 1.0) * 100.0
            ));
        } else if ratio < UNDERFILL_RATIO {
            warnings.push(format!(
                "the hulls hold only {:.0}% of the mesh's volume: thin parts are lost; raise vhacd.resolution",
                ratio * 100.0
            ));
        }
    }
    if !mesh.stats.closed && hull_volume < 0.5 * convex {
        warnings.push(format!(
            "the hulls hold only {:.0}% of the mesh's convex hull: a thin shell around an open surface, not a solid",
            100.0 * hull_volume / convex
        ));
    }
    let extent = mesh.stats.extents_m();
    let tolerance = (0.001f64).max(0.02 * extent[worst % 3]);
    if err > tolerance {
        let how = if diffs[worst] > 0.0 { "inside" } else { "outside" };
        warnings.push(format!(
            "the hulls end {:.1} mm {how} the mesh at its {} face{}",
            err * 1000.0,
            faces[worst],
            if worst == 2 { ": the object will not rest where it looks" } else { "" }
        ));
    }
    DecompositionReport {
        hulls: hulls.len(),
        hull_volume_m3: hull_volume,
        mesh_volume_m3: mesh_volume,
        volume_ratio: ratio,
        convex_hull_ratio: convex_ratio,
        bounds_error_mm: err * 1000.0,
        from_cache,
        cache_note,
        seconds,
        warnings,
    }
}
