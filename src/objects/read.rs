//! Mesh files into one raw triangle list, in the file's own units: OBJ (tobj), STL ASCII and
//! binary (stl_io), PLY ASCII and binary (ply-rs-bw).
//!
//! A streamed pre-scan runs first and refuses a file whose size or triangle count is over the
//! limits before it is read into memory, so that time and memory stay bounded whatever the file
//! holds. Every problem is one [`Error::Mesh`] line; nothing here panics on any bytes.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufRead, BufReader, Cursor, Read};
use std::path::Path;

/// The file formats graspbench reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ (text).
    Obj,
    /// STL, ASCII or binary.
    Stl,
    /// Stanford PLY, ASCII or binary.
    Ply,
}

impl Format {
    /// The format a file name claims (its extension, any case), if it is a mesh.
    pub fn of(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "obj" => Some(Format::Obj),
            "stl" => Some(Format::Stl),
            "ply" => Some(Format::Ply),
            _ => None,
        }
    }
}

/// Limits on what is read, checked before the file is loaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReadLimits {
    /// Most triangles (after splitting polygons) a mesh may have.
    pub max_triangles: usize,
    /// Largest file, bytes.
    pub max_file_bytes: u64,
}

impl Default for ReadLimits {
    fn default() -> Self {
        ReadLimits { max_triangles: 200_000, max_file_bytes: 256 << 20 }
    }
}

/// A mesh as read: positions in the file's units and triangles (polygons already split).
#[derive(Debug, Clone, PartialEq)]
pub struct RawMesh {
    /// Vertex positions, in the file's units.
    pub positions: Vec<[f64; 3]>,
    /// Triangles, indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// How many quads or larger polygons were split into triangles.
    pub polygons_split: usize,
    /// blake3 of the file's bytes.
    pub hash: [u8; 32],
    /// What was read, for reports (`OBJ`, `binary STL`, ...).
    pub kind: &'static str,
}

fn fail(path: &Path, reason: impl Into<String>) -> Error {
    Error::Mesh { path: path.to_path_buf(), reason: one_line(&reason.into()) }
}

/// A message on one line of at most 240 characters (the readers' messages span lines).
fn one_line(text: &str) -> String {
    let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
    match flat.char_indices().nth(240) {
        Some((cut, _)) => format!("{}...", &flat[..cut]),
        None => flat,
    }
}

/// Reads a mesh file (its format from the extension) within `limits`.
pub fn read_raw(path: &Path, limits: &ReadLimits) -> Result<RawMesh> {
    let format = Format::of(path).ok_or_else(|| fail(path, "not a mesh file: expected an .obj, .stl or .ply extension"))?;
    let len = std::fs::metadata(path).map_err(|e| Error::io(path, e))?.len();
    if len == 0 {
        return Err(fail(path, "empty file"));
    }
    if len > limits.max_file_bytes {
        return Err(fail(path, format!("{} MB is larger than the {} MB graspbench reads", len >> 20, limits.max_file_bytes >> 20)));
    }
    let scan = prescan(path, format, len)?;
    if scan.triangles > limits.max_triangles as u64 {
        let noun = if format == Format::Ply { "faces (so at least as many triangles)" } else { "triangles" };
        return Err(fail(path, too_many_triangles(&format!("{} {noun}", scan.triangles), limits.max_triangles)));
    }
    if scan.vertices > 3 * limits.max_triangles as u64 {
        return Err(fail(path, format!("{} vertices is more than the {} graspbench loads", scan.vertices, 3 * limits.max_triangles)));
    }
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let hash = *blake3::hash(&bytes).as_bytes();
    let (positions, triangles, polygons_split, kind) = match (format, scan.binary_stl) {
        (Format::Obj, _) => read_obj(path, &bytes)?,
        (Format::Stl, true) => read_stl(path, bytes, true)?,
        (Format::Stl, false) => read_stl(path, bytes, false)?,
        (Format::Ply, _) => read_ply(path, &bytes, limits.max_triangles)?,
    };
    let polygons_split = polygons_split.max(scan.polygons);
    if positions.is_empty() && triangles.is_empty() {
        let what =
            if scan.vertices > 0 { format!("{} vertices but no faces (a point cloud?)", scan.vertices) } else { no_geometry(format) };
        return Err(fail(path, what));
    }
    if triangles.is_empty() {
        return Err(fail(path, format!("{} vertices but no faces (a point cloud?)", positions.len().max(scan.vertices as usize))));
    }
    Ok(RawMesh { positions, triangles, polygons_split, hash, kind })
}

/// The refusal of a mesh over the triangle limit, with what to do about it.
fn too_many_triangles(count: &str, max: usize) -> String {
    format!(
        "{count} is more than the {max} graspbench loads: decimate the mesh first (e.g. MeshLab's Quadric Edge \
         Collapse or Blender's Decimate modifier), or raise --max-triangles"
    )
}

fn no_geometry(format: Format) -> String {
    match format {
        Format::Obj => "no vertices or faces: is it an OBJ file?".into(),
        Format::Stl => "no triangles".into(),
        Format::Ply => "no vertices or faces".into(),
    }
}

/// What the pre-scan found.
struct Scan {
    triangles: u64,
    vertices: u64,
    polygons: usize,
    binary_stl: bool,
}

/// Counts triangles and vertices without loading the file: the header for binary STL and
/// PLY, one streamed pass over the lines for OBJ and ASCII STL.
fn prescan(path: &Path, format: Format, len: u64) -> Result<Scan> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = BufReader::with_capacity(1 << 16, file);
    let mut scan = Scan { triangles: 0, vertices: 0, polygons: 0, binary_stl: false };
    match format {
        Format::Obj => {
            let (mut line_no, mut short_face) = (0usize, None);
            for_each_line(path, &mut reader, |line| {
                line_no += 1;
                let mut words = line.split(|b| b.is_ascii_whitespace()).filter(|w| !w.is_empty());
                match words.next() {
                    Some(b"v") => scan.vertices += 1,
                    Some(b"f") => {
                        let n = words.count() as u64;
                        if n < 3 && short_face.is_none() {
                            short_face = Some((line_no, n, String::from_utf8_lossy(line).trim().chars().take(40).collect::<String>()));
                        }
                        scan.triangles += n.saturating_sub(2);
                        scan.polygons += usize::from(n > 3);
                    }
                    _ => {}
                }
            })?;
            if let Some((n, count, text)) = short_face {
                return Err(fail(path, format!("line {n}: a face needs at least three vertex indices, this one has {count}: '{text}'")));
            }
        }
        Format::Stl => {
            let mut head = Vec::with_capacity(1024);
            reader.by_ref().take(1024).read_to_end(&mut head).map_err(|e| Error::io(path, e))?;
            let count = (head.len() >= 84).then(|| u32::from_le_bytes([head[80], head[81], head[82], head[83]]) as u64);
            let texty = head.starts_with(b"solid") && !head.contains(&0);
            let utf8 = match std::str::from_utf8(&head) {
                Ok(s) => Some(s),
                // A multi-byte character cut by the 1 KB window is still text.
                Err(e) if e.error_len().is_none() => std::str::from_utf8(&head[..e.valid_up_to()]).ok(),
                Err(_) => None,
            };
            let looks_ascii = texty && utf8.is_some_and(|s| s.contains("facet") || s.contains("endsolid"));
            if count.is_some_and(|n| 84 + 50 * n == len) && !looks_ascii {
                scan.binary_stl = true;
                scan.triangles = count.unwrap_or(0);
            } else if texty {
                let mut all = Cursor::new(head).chain(reader);
                for_each_line(path, &mut all, |line| {
                    if line.trim_ascii_start().starts_with(b"facet") {
                        scan.triangles += 1;
                    }
                })?;
                scan.vertices = 3 * scan.triangles;
            } else if let Some(n) = count {
                let needed = 84 + 50 * n;
                let record = if (len.saturating_sub(84)) % 50 != 0 { ", and it ends inside a 50-byte triangle record" } else { "" };
                return Err(fail(
                    path,
                    format!("binary STL header says {n} triangles (84 + 50 x {n} = {needed} bytes) but the file has {len} bytes{record}"),
                ));
            } else {
                return Err(fail(path, format!("{len} bytes is too short for a binary STL (its header alone is 84) and not an ASCII STL")));
            }
        }
        Format::Ply => {
            let mut magic = [0u8; 4];
            if reader.read_exact(&mut magic).is_err() || &magic[..3] != b"ply" || !matches!(magic[3], b'\n' | b'\r') {
                return Err(fail(path, "not a PLY file: it does not start with the line 'ply'"));
            }
            let mut header = Cursor::new(magic.to_vec()).chain(reader);
            let header = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new()
                .read_ply_header(&mut header)
                .map_err(|e| fail(path, format!("PLY header: {e}")))?;
            scan.vertices = header.elements.get("vertex").map_or(0, |e| e.count as u64);
            scan.triangles = header.elements.get("face").map_or(0, |e| e.count as u64);
        }
    }
    Ok(scan)
}

/// Calls `f` on every line (bytes, without the newline), reading at most one line into memory.
fn for_each_line(path: &Path, reader: &mut impl BufRead, mut f: impl FnMut(&[u8])) -> Result<()> {
    let mut line = Vec::with_capacity(256);
    loop {
        line.clear();
        // A line is read in bounded pieces so that a file without newlines cannot fill memory.
        let n = reader.by_ref().take(1 << 20).read_until(b'\n', &mut line).map_err(|e| Error::io(path, e))?;
        if n == 0 {
            return Ok(());
        }
        f(&line);
    }
}

type Parsed = (Vec<[f64; 3]>, Vec<[u32; 3]>, usize, &'static str);

fn read_obj(path: &Path, bytes: &[u8]) -> Result<Parsed> {
    if let Some(at) = bytes.iter().position(|&b| b == 0) {
        return Err(fail(path, format!("not a text OBJ file: binary data (byte {at} is NUL)")));
    }
    let text =
        std::str::from_utf8(bytes).map_err(|e| fail(path, format!("not a text OBJ file: invalid UTF-8 at byte {}", e.valid_up_to())))?;
    let options = tobj::LoadOptions { triangulate: true, single_index: false, ignore_points: true, ignore_lines: true };
    // Materials are never read: an OBJ names its .mtl, which graspbench has no use for.
    let loaded = tobj::load_obj_buf(&mut Cursor::new(bytes), &options, |_| Err(tobj::LoadError::OpenFileFailed));
    let (models, _) = loaded.map_err(|e| fail(path, diagnose_obj(text).unwrap_or_else(|| format!("OBJ: {e}"))))?;
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let base = positions.len() as u32;
        positions.extend(model.mesh.positions.chunks_exact(3).map(|p| [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]));
        triangles.extend(model.mesh.indices.chunks_exact(3).map(|t| [base + t[0], base + t[1], base + t[2]]));
    }
    if positions.iter().flatten().any(|c| !c.is_finite()) {
        if let Some(reason) = diagnose_obj(text) {
            return Err(fail(path, reason));
        }
    }
    Ok((positions, triangles, 0, "OBJ"))
}

/// Finds the first line of an OBJ file that tobj refused (or that holds a non-finite
/// coordinate) and says what is wrong with it.
fn diagnose_obj(text: &str) -> Option<String> {
    let kinds = ["v", "vt", "vn"];
    let mut totals = [0isize; 3];
    for line in text.lines() {
        if let Some(k) = line.split_whitespace().next().and_then(|w| kinds.iter().position(|&k| k == w)) {
            totals[k] += 1;
        }
    }
    let names = ["vertices", "texture coordinates", "normals"];
    let mut so_far = [0isize; 3];
    let show = |s: &str| s.trim().chars().take(40).collect::<String>();
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let coords: Vec<&str> = words.take(3).collect();
                if coords.len() < 3 {
                    return Some(format!("line {n}: a vertex needs three numbers: '{}'", show(line)));
                }
                for c in coords {
                    match c.parse::<f32>() {
                        Err(_) => return Some(format!("line {n}: '{}' is not a number", show(c))),
                        Ok(v) if !v.is_finite() => {
                            return Some(format!("line {n}: vertex coordinate '{}' is not a finite number", show(c)))
                        }
                        Ok(_) => {}
                    }
                }
                so_far[0] += 1;
            }
            Some("vt") => so_far[1] += 1,
            Some("vn") => so_far[2] += 1,
            Some("f") => {
                for token in words {
                    for (k, part) in token.split('/').enumerate().take(3) {
                        if part.is_empty() && k > 0 {
                            continue;
                        }
                        let Ok(x) = part.parse::<isize>() else {
                            return Some(format!("line {n}: '{}' is not a face index", show(token)));
                        };
                        if x == 0 {
                            return Some(format!("line {n}: face index 0 (OBJ indices start at 1)"));
                        }
                        if x > totals[k] {
                            return Some(format!("line {n}: face index {x} but the file has {} {}", totals[k], names[k]));
                        }
                        if x < 0 && -x > so_far[k] {
                            return Some(format!(
                                "line {n}: relative index {x} reaches before the first of the {} {} above it",
                                so_far[k], names[k]
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}

fn read_stl(path: &Path, mut bytes: Vec<u8>, binary: bool) -> Result<Parsed> {
    if binary && bytes.starts_with(b"solid") {
        // Some exporters begin a binary header with "solid"; stl_io would take it for ASCII.
        bytes[..5].copy_from_slice(b"     ");
    } else if !binary && bytes.get(5).is_some_and(|&b| b != b' ') {
        // `solid` with no name: stl_io wants "solid ".
        bytes.insert(5, b' ');
    }
    let kind = if binary { "binary STL" } else { "ASCII STL" };
    let mesh = stl_io::read_stl(&mut Cursor::new(bytes)).map_err(|e| fail(path, format!("{kind}: {e}")))?;
    let positions = mesh.vertices.iter().map(|v| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])]).collect();
    let triangles = mesh.faces.iter().map(|f| f.vertices.map(|i| i as u32)).collect();
    Ok((positions, triangles, 0, kind))
}

fn read_ply(path: &Path, bytes: &[u8], max_triangles: usize) -> Result<Parsed> {
    use ply_rs_bw::ply::{DefaultElement, Property};
    let ply = ply_rs_bw::parser::Parser::<DefaultElement>::new()
        .read_ply(&mut Cursor::new(bytes))
        .map_err(|e| fail(path, format!("PLY: {e}")))?;
    let scalar = |p: Option<&Property>| -> Option<f64> {
        Some(match p? {
            Property::Char(v) => f64::from(*v),
            Property::UChar(v) => f64::from(*v),
            Property::Short(v) => f64::from(*v),
            Property::UShort(v) => f64::from(*v),
            Property::Int(v) => f64::from(*v),
            Property::UInt(v) => f64::from(*v),
            Property::Float(v) => f64::from(*v),
            Property::Double(v) => *v,
            _ => return None,
        })
    };
    let list = |p: &Property| -> Option<Vec<i64>> {
        Some(match p {
            Property::ListChar(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListUChar(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListShort(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListUShort(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListInt(v) => v.iter().map(|&i| i64::from(i)).collect(),
            Property::ListUInt(v) => v.iter().map(|&i| i64::from(i)).collect(),
            _ => return None,
        })
    };
    let vertices = ply.payload.get("vertex").map(Vec::as_slice).unwrap_or_default();
    let mut positions = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        let p = [scalar(v.get("x")), scalar(v.get("y")), scalar(v.get("z"))];
        match p {
            [Some(x), Some(y), Some(z)] => positions.push([x, y, z]),
            _ => return Err(fail(path, format!("PLY: vertex {i} has no numeric x, y and z properties"))),
        }
    }
    let faces = ply.payload.get("face").map(Vec::as_slice).unwrap_or_default();
    let lists = faces
        .iter()
        .enumerate()
        .map(|(i, f)| {
            f.get("vertex_indices")
                .or_else(|| f.get("vertex_index"))
                .and_then(list)
                .ok_or_else(|| fail(path, format!("PLY: face {i} has no integer vertex_indices list")))
        })
        .collect::<Result<Vec<_>>>()?;
    // The header counts faces; each of n corners becomes n − 2 triangles.
    let expanded: usize = lists.iter().map(|idx| idx.len().saturating_sub(2)).sum();
    if expanded > max_triangles {
        return Err(fail(path, too_many_triangles(&format!("{expanded} triangles (from {} faces)", lists.len()), max_triangles)));
    }
    let mut triangles = Vec::with_capacity(expanded);
    let mut polygons = 0;
    for (i, idx) in lists.into_iter().enumerate() {
        if idx.len() < 3 {
            return Err(fail(path, format!("PLY: face {i} has {} corners: a face needs at least three", idx.len())));
        }
        if let Some(bad) = idx.iter().find(|&&k| k < 0 || k >= positions.len() as i64) {
            return Err(fail(path, format!("PLY: face {i} refers to vertex {bad} but there are {} vertices", positions.len())));
        }
        polygons += usize::from(idx.len() > 3);
        for k in 2..idx.len() {
            triangles.push([idx[0] as u32, idx[k - 1] as u32, idx[k] as u32]);
        }
    }
    let kind = match ply.header.encoding {
        ply_rs_bw::ply::Encoding::Ascii => "ASCII PLY",
        _ => "binary PLY",
    };
    Ok((positions, triangles, polygons, kind))
}
