//! Object meshes: the paper's six (load, decompose, settle), `objects check` on malformed and
//! unusual files, arbitrary bytes, a 2-million-triangle mesh, the decomposition cache, catalogs
//! and `objects add`.

use super::util::{graspbench, temp_dir, text, TestDir};
use graspbench::objects::generate::cube;
use graspbench::objects::ObjectSource;
use graspbench::objects::{
    check_file, settle, settle_at, LoadOptions, Mesh, MeshObject, ObjectCatalog, ReadLimits, Units, Verdict, PAPER_OBJECTS,
};
use graspbench::scan::scan;
use graspbench::scene::{ObjectGeometry, Placement, Primitive, Scene, SceneSpec};
use graspbench::seed::ExpRng;
use graspbench::seed::{Purpose, SeedStream};
use rand::{Rng, SeedableRng};
use rapier3d::math::{Pose, Vector};
use rapier3d::parry::query::Ray;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fixtures() -> PathBuf {
    root().join("tests/fixtures/meshes")
}

fn cached(dir: &Path) -> LoadOptions {
    LoadOptions { cache_dir: Some(dir.to_path_buf()), ..LoadOptions::default() }
}

fn no_cache() -> LoadOptions {
    LoadOptions { no_cache: true, ..LoadOptions::default() }
}

/// The six objects: name, (h, w, l) mm, mass kg.
const SIX: [(&str, [f64; 3], f64); 6] = [
    ("balsa_block", [40.0, 60.0, 100.0], 0.03),
    ("eraser", [35.0, 50.0, 125.0], 0.06),
    ("flashlight", [31.4, 31.4, 150.0], 0.12),
    ("spool", [59.9, 59.9, 70.0], 0.08),
    ("screwdriver", [29.9, 29.9, 200.0], 0.10),
    ("stapler", [40.0, 40.0, 150.0], 0.25),
];

#[test]
fn the_six_objects_load_decompose_and_settle_without_warnings() {
    let cache = temp_dir("objects-six");
    let spec = SceneSpec::load(&root().join("scenes/lab.toml")).unwrap();
    let catalog = ObjectCatalog::paper(&root().join("objects"), &cached(&cache)).unwrap();
    assert_eq!(catalog.len(), 6);
    for (name, dims, mass) in SIX {
        let o = catalog.get(name).unwrap_or_else(|| panic!("{name} missing"));
        assert!(o.warnings.is_empty(), "{name}: {:?}", o.warnings);
        assert!(o.has_sidecar && o.mesh.stats.closed && o.mesh.stats.bodies == 1, "{name}");
        let e = o.extents().map(|v| v * 1000.0);
        assert!((0..3).all(|k| (e[k] - dims[k]).abs() < 0.1), "{name}: {e:?}");
        assert!(e.iter().any(|&v| v < 70.0), "{name} fits no 70 mm gripper: {e:?}");
        assert_eq!(o.mass_kg, mass, "{name}");
        let r = &o.decomposition.report;
        assert!(r.hulls >= 1 && (0.97..=1.05).contains(&r.volume_ratio), "{name}: {r:?}");
        // The hulls and the scanner's triangle mesh share the object frame, resting at z = -h/2.
        let aabb = o.compound().compute_local_aabb();
        assert!((f64::from(aabb.mins.z) + e[0] / 2000.0).abs() < 5e-4, "{name}: {aabb:?}");
        let c = o.centre_of_mass();
        let ray = Ray::new(Vector::new(c[0] as f32, c[1] as f32, 1.0), Vector::new(0.0, 0.0, -1.0));
        let on_mesh = o.trimesh().cast_ray(&Pose::IDENTITY, &ray, 2.0, true).unwrap();
        let on_hulls = o.compound().cast_ray(&Pose::IDENTITY, &ray, 2.0, true).unwrap();
        assert!((on_mesh - on_hulls).abs() < 1e-3, "{name}: the ray meets the mesh at {on_mesh} and the hulls at {on_hulls}");
        let rest = settle(&spec, o, 2.0);
        assert!(rest.settled, "{name} does not settle: {rest:?}");
        assert!(rest.rest_time_s < 1.8 && rest.tilt_deg < 1.0, "{name}: {rest:?}");
        assert!((rest.origin_height_mm - rest.half_height_mm).abs() < 1.0, "{name} sinks or floats: {rest:?}");
        // Elsewhere on the pad it must hold still too, without a tremble. (A 0.25 kg object
        // used to tremble at about 1 mm/s at some placements: a limit cycle between the pad's
        // spring and a second, stiff support, the pad's contact with the table. The pad now
        // hangs on its spring and joint limit alone; measured, release build, 2 s drops, last
        // 0.5 s, no extra pad substeps: at most 0.007 mm/s at these placements, and 0.51 mm/s
        // for the spool at the centre, rocking on its end caps' rims, under the 1 mm/s rest
        // threshold that `settle` checks.)
        for (xy_m, yaw_deg) in [([0.03, -0.02], 37.0), ([-0.05, 0.04], 90.0), ([0.0, 0.05], 143.0)] {
            let placed = settle_at(&spec, o, &Placement { xy_m, yaw_rad: f64::to_radians(yaw_deg) }, 2.0);
            let still =
                placed.late_drift_mm < 0.1 && placed.late_turn_deg < 0.1 && placed.tilt_deg < 1.0 && placed.late_max_speed_mm_s < 0.5;
            assert!(still && (placed.yaw_deg - yaw_deg).abs() < 0.5, "{name} at {xy_m:?}, {yaw_deg} deg: {placed:?}");
        }
        eprintln!(
            "{name}: {} hulls, hull/mesh {:.3}, convex/mesh {:.3}, {:.3} s; rests after {:.2} s, tilt {:.2} deg, yaw {:.2} deg, origin {:.2} mm above the pad",
            r.hulls, r.volume_ratio, r.convex_hull_ratio, r.seconds, rest.rest_time_s, rest.tilt_deg, rest.yaw_deg, rest.origin_height_mm
        );
    }
    // The spool's end caps make it very concave, and the hulls keep the concavity.
    let spool = &catalog.get("spool").unwrap().decomposition.report;
    assert!(spool.convex_hull_ratio > 2.0 && spool.hulls >= 3, "{spool:?}");
}

#[test]
fn check_prints_one_ok_line_per_committed_object() {
    let cache = temp_dir("objects-check-six");
    let o = graspbench(&["objects", "check", root().join("objects").to_str().unwrap(), "--cache-dir", cache.to_str().unwrap()]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 6, "{out}");
    for (line, name) in lines.iter().zip(["balsa_block", "eraser", "flashlight", "screwdriver", "spool", "stapler"]) {
        assert!(line.contains(&format!("{name}.obj: ok: {name}:")), "{line}");
    }
}

#[test]
fn generate_rewrites_the_committed_files_byte_for_byte() {
    let out = temp_dir("objects-generate");
    let o = graspbench(&["objects", "generate", "--out", out.to_str().unwrap(), "--no-cache"]);
    assert!(o.status.success(), "{:?}", text(&o));
    for name in PAPER_OBJECTS {
        for ext in ["obj", "toml"] {
            let file = format!("{name}.{ext}");
            assert_eq!(fs::read(out.join(&file)).unwrap(), fs::read(root().join("objects").join(&file)).unwrap(), "{file} differs");
        }
    }
    let list = graspbench(&["objects", "list", "--dir", out.to_str().unwrap()]);
    assert!(list.status.success() && text(&list).0.lines().count() == 7, "{:?}", text(&list));
}

/// A binary STL of `tris`, its header starting with `header`, claiming `count` triangles.
fn binary_stl(tris: &[[[f32; 3]; 3]], header: &[u8], count: u32) -> Vec<u8> {
    let mut b = vec![b' '; 80];
    b[..header.len()].copy_from_slice(header);
    b.extend(count.to_le_bytes());
    for t in tris {
        b.extend([0f32; 3].iter().chain(t.iter().flatten()).flat_map(|f| f.to_le_bytes()));
        b.extend([0u8; 2]);
    }
    b
}

/// The 50 mm cube of the fixtures as triangles.
fn cube_triangles() -> Vec<[[f32; 3]; 3]> {
    let (v, t) = cube(50.0);
    t.iter().map(|t| t.map(|i| v[i as usize].map(|c| c as f32))).collect()
}

/// A little-endian binary PLY of the cube.
fn binary_ply() -> Vec<u8> {
    let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n\
                  element face 12\nproperty list uchar uint vertex_indices\nend_header\n"
        .to_vec();
    let (v, t) = cube(50.0);
    for p in v {
        b.extend(p.iter().flat_map(|&c| (c as f32).to_le_bytes()));
    }
    for t in t {
        b.push(3);
        b.extend(t.iter().flat_map(|i| i.to_le_bytes()));
    }
    b
}

/// The fixtures folder plus binary files, in a temp copy.
fn malformed_folder(name: &str) -> TestDir {
    let dir = temp_dir(name);
    for entry in fs::read_dir(fixtures()).unwrap() {
        let p = entry.unwrap().path();
        fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
    }
    let cube = cube_triangles();
    let garbage: Vec<u8> = (0..600u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
    fs::write(dir.join("garbage.obj"), &garbage).unwrap();
    fs::write(dir.join("garbage.ply"), &garbage).unwrap();
    fs::write(dir.join("wrong_count.stl"), binary_stl(&cube[..2], b"binary", 10)).unwrap();
    let mut truncated = binary_stl(&cube[..2], b"binary", 2);
    truncated.truncate(truncated.len() - 7);
    fs::write(dir.join("truncated.stl"), truncated).unwrap();
    fs::write(dir.join("tiny.stl"), b"twenty bytes of junk").unwrap();
    fs::write(dir.join("solid_header_binary.stl"), binary_stl(&cube, b"solid exported by a CAD tool", 12)).unwrap();
    fs::write(dir.join("cube_binary.ply"), binary_ply()).unwrap();
    fs::write(dir.join("short_face.obj"), "v 0 0 0\nv 50 0 0\nv 0 50 0\nv 0 0 50\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4\nf 1 4 3\n").unwrap();
    dir
}

#[test]
fn malformed_files_get_one_clear_line_each() {
    let dir = malformed_folder("objects-malformed");
    let expected: &[(&str, &str, &str)] = &[
        ("bad_index.ply", "error", "PLY: face 5 refers to vertex 9 but there are 8 vertices"),
        ("bad_relative.obj", "error", "line 6: relative index -9 reaches before the first of the 4 vertices"),
        ("bad_sidecar.obj", "error", "bad_sidecar.toml: line 8: unknown field `colour`"),
        ("block_m.obj", "warning", "no sidecar, and in millimetres it would be under 5 mm across: read as metres"),
        (
            "block_m_as_mm.obj",
            "error",
            "0.05 units across, read as mm: largest extent 0.050 mm, implausibly small for a 70 mm gripper; likely in metres (that would be 50 mm): say units = \"m\" in its sidecar (objects add: --units m)",
        ),
        ("block_m_declared.obj", "ok", "block_m_declared: 50.0 x 50.0 x 50.0 mm"),
        ("block_mm.obj", "ok", "block_mm: 50.0 x 50.0 x 50.0 mm"),
        ("crlf_tabs.obj", "ok", "crlf_tabs: 50.0 x 50.0 x 50.0 mm"),
        ("cube.ply", "ok", "6 quads or polygons split"),
        ("cube_binary.ply", "ok", "cube_binary: 50.0 x 50.0 x 50.0 mm"),
        ("empty.obj", "error", "empty file"),
        ("garbage.obj", "error", "not a text OBJ file: binary data (byte 0 is NUL)"),
        ("garbage.ply", "error", "not a PLY file"),
        ("huge.obj", "error", "implausibly large (over 5 m)"),
        ("inf.obj", "error", "line 2: vertex coordinate 'inf' is not a finite number"),
        ("inside_out.obj", "warning", "faces wound inwards (inside out): all flipped"),
        ("nan.obj", "error", "line 3: vertex coordinate 'nan' is not a finite number"),
        ("only_vertices.obj", "error", "4 vertices but no faces"),
        ("open_box.obj", "warning", "open surface: 4 edges border a hole"),
        ("out_of_range.obj", "error", "line 7: face index 9 but the file has 4 vertices"),
        ("polygon.obj", "ok", "polygon: 40.0 x 43.3 x 50.0 mm"),
        ("quads.obj", "ok", "quads: 50.0 x 50.0 x 50.0 mm"),
        ("relative.obj", "ok", "relative: 50.0 x 50.0 x 50.0 mm"),
        ("short_face.obj", "error", "line 8: a face needs at least three vertex indices, this one has 2: 'f 1 4'"),
        ("single_triangle.obj", "error", "flat: a surface 0.00 mm thick at most, not a solid (1 triangle)"),
        ("solid_header_binary.stl", "ok", "solid_header_binary: 50.0 x 50.0 x 50.0 mm"),
        ("tetra_ascii.stl", "ok", "tetra_ascii: 40.0 x 40.0 x 40.0 mm"),
        ("text_garbage.obj", "error", "no vertices or faces: is it an OBJ file?"),
        ("tiny.stl", "error", "20 bytes is too short for a binary STL"),
        (
            "truncated.stl",
            "error",
            "header says 2 triangles (84 + 50 x 2 = 184 bytes) but the file has 177 bytes, and it ends inside a 50-byte triangle record",
        ),
        ("two_bodies.obj", "warning", "2 separate bodies (the two largest are 200.0 mm apart)"),
        ("wrong_count.stl", "error", "binary STL header says 10 triangles (84 + 50 x 10 = 584 bytes) but the file has 184 bytes"),
        ("zero_index.obj", "error", "line 5: face index 0 (OBJ indices start at 1)"),
    ];
    let o = graspbench(&["objects", "check", dir.to_str().unwrap(), "--no-cache"]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}{err}");
    let unusable = expected.iter().filter(|e| e.1 == "error").count();
    assert_eq!(err.trim(), format!("error: {unusable} of {} meshes are unusable", expected.len()), "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), expected.len(), "one line per mesh, README.txt skipped:\n{out}");
    for ((file, verdict, what), line) in expected.iter().zip(&lines) {
        let head = format!("{}: {verdict}: ", dir.join(file).display());
        assert!(line.starts_with(&head) && line.contains(what), "{file}: expected {verdict} '{what}', got\n{line}");
    }
}

#[test]
fn unusual_but_legal_files_load_as_the_same_cube() {
    let dir = malformed_folder("objects-legal");
    let reference = Mesh::load(&dir.join("block_mm.obj"), Units::Mm, &ReadLimits::default()).unwrap();
    let mut want: Vec<[i64; 3]> = reference.vertices.iter().map(|v| v.map(|c| (c * 1e6).round() as i64)).collect();
    want.sort();
    for (file, units) in [
        ("relative.obj", Units::Mm),
        ("quads.obj", Units::Mm),
        ("crlf_tabs.obj", Units::Mm),
        ("cube.ply", Units::Mm),
        ("cube_binary.ply", Units::Mm),
        ("solid_header_binary.stl", Units::Mm),
        ("block_m.obj", Units::M),
    ] {
        let m = Mesh::load(&dir.join(file), units, &ReadLimits::default()).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(m.warnings.is_empty() && m.stats.closed && m.stats.triangles == 12, "{file}: {:?} {:?}", m.warnings, m.stats);
        assert!((m.stats.volume_m3 - 1.25e-4).abs() < 1e-10, "{file}: {}", m.stats.volume_m3);
        let mut got: Vec<[i64; 3]> = m.vertices.iter().map(|v| v.map(|c| (c * 1e6).round() as i64)).collect();
        got.sort();
        assert_eq!(got, want, "{file}");
        let scale = if units == Units::M { 0.001 } else { 1.0 };
        assert_eq!(m.centroid_offset.map(|c| (c / scale * 1e6).round() / 1e6), [25.0; 3], "{file}");
    }
    let hex = Mesh::load(&dir.join("polygon.obj"), Units::Mm, &ReadLimits::default()).unwrap();
    let hexagon_prism = 1.5 * 3f64.sqrt() * 25.0 * 25.0 * 40.0 * 1e-9;
    assert!(hex.warnings.is_empty() && (hex.stats.volume_m3 - hexagon_prism).abs() < 1e-12 && hex.stats.polygons_split == 8);
}

#[test]
fn arbitrary_bytes_never_panic() {
    let dir = temp_dir("objects-fuzz");
    let seeds: Vec<Vec<u8>> =
        ["quads.obj", "cube.ply", "tetra_ascii.stl", "crlf_tabs.obj"].iter().map(|f| fs::read(fixtures().join(f)).unwrap()).collect();
    let mut seeds = seeds;
    seeds.push(binary_stl(&cube_triangles(), b"solid", 12));
    seeds.push(binary_ply());
    let mut rng = ExpRng::seed_from_u64(5);
    for i in 0..240 {
        let mut bytes = seeds[i % seeds.len()].clone();
        match rng.random_range(0..4) {
            0 => bytes = (0..rng.random_range(0..400)).map(|_| rng.random()).collect(),
            1 => bytes.truncate(rng.random_range(0..bytes.len())),
            _ => {
                for _ in 0..rng.random_range(1..8) {
                    let at = rng.random_range(0..bytes.len());
                    bytes[at] = *b"0123456789-.e /\nfv\0\xff".get(rng.random_range(0..20)).unwrap_or(&b'9');
                }
            }
        }
        let ext = ["obj", "stl", "ply"][(i / seeds.len()) % 3];
        let path = dir.join(format!("f{i}.{ext}"));
        fs::write(&path, &bytes).unwrap();
        let line = check_file(&path, &no_cache(), None);
        assert!(!line.text.contains("internal failure"), "{line}");
        assert!(!line.text.is_empty() && !line.text.contains('\n'), "{line}");
    }
}

/// A flat grid of 1001 x 1001 vertices folded into a 2-million-triangle OBJ.
fn two_million_triangle_obj(path: &Path) {
    use std::io::Write;
    let mut f = std::io::BufWriter::new(fs::File::create(path).unwrap());
    let n = 1001;
    for y in 0..n {
        for x in 0..n {
            writeln!(f, "v {} {} {}", x as f64 * 0.1, y as f64 * 0.1, ((x * 7 + y * 13) % 10) as f64 * 2.0).unwrap();
        }
    }
    for y in 0..n - 1 {
        for x in 0..n - 1 {
            let a = y * n + x + 1;
            writeln!(f, "f {a} {} {}\nf {} {} {a}", a + 1, a + n + 1, a + n + 1, a + n).unwrap();
        }
    }
}

#[test]
fn two_million_triangles_are_refused_quickly_with_the_reason() {
    let dir = temp_dir("objects-2m");
    let obj = dir.join("scan.obj");
    two_million_triangle_obj(&obj);
    let stl = dir.join("scan.stl");
    let mut header = binary_stl(&[], b"binary", 2_000_000);
    header.truncate(84);
    fs::write(&stl, &header).unwrap();
    fs::OpenOptions::new().write(true).open(&stl).unwrap().set_len(84 + 50 * 2_000_000).unwrap(); // sparse
    for path in [&obj, &stl] {
        let start = Instant::now();
        let e = Mesh::load(path, Units::Mm, &ReadLimits::default()).unwrap_err().to_string();
        let s = start.elapsed().as_secs_f64();
        eprintln!("{}: refused in {s:.3} s ({} MB)", path.display(), fs::metadata(path).unwrap().len() >> 20);
        assert!(e.contains("2000000 triangles is more than the 200000 graspbench loads: decimate the mesh first"), "{e}");
        assert!(s < 10.0, "{s} s");
    }
}

#[test]
#[ignore = "loads 2 million triangles (2.3 s and 0.36 GB in release, under 4 s in the test profile); run with --ignored --nocapture for the timings"]
fn two_million_triangles_load_when_the_limit_is_raised() {
    let dir = temp_dir("objects-2m-load");
    let obj = dir.join("scan.obj");
    two_million_triangle_obj(&obj);
    let start = Instant::now();
    let limits = ReadLimits { max_triangles: 2_000_000, ..ReadLimits::default() };
    let m = Mesh::load(&obj, Units::Mm, &limits).unwrap();
    eprintln!("loaded and validated {} triangles in {:.2} s: {:?}", m.stats.triangles, start.elapsed().as_secs_f64(), m.warnings);
    assert_eq!(m.stats.triangles, 2_000_000);
}

#[test]
fn the_cache_makes_the_second_stapler_load_20_times_faster() {
    let cache = temp_dir("objects-cache");
    let stapler = root().join("objects/stapler.obj");
    let start = Instant::now();
    let first = MeshObject::load(&stapler, &cached(&cache)).unwrap();
    let t1 = start.elapsed().as_secs_f64();
    assert!(!first.decomposition.report.from_cache);
    let t2 = (0..3)
        .map(|_| {
            let start = Instant::now();
            let again = MeshObject::load(&stapler, &cached(&cache)).unwrap();
            assert!(again.decomposition.report.from_cache && again.decomposition.hulls == first.decomposition.hulls);
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    eprintln!("stapler: first load {:.1} ms, second {:.2} ms ({:.0}x)", t1 * 1e3, t2 * 1e3, t1 / t2);
    assert!(t1 >= 20.0 * t2, "first {t1} s, second {t2} s");
    let files: Vec<PathBuf> = fs::read_dir(&cache).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(files.len(), 1, "{files:?}");
    fs::write(&files[0], "{ not json").unwrap();
    let recomputed = MeshObject::load(&stapler, &cached(&cache)).unwrap();
    let r = &recomputed.decomposition.report;
    assert!(!r.from_cache && r.cache_note.as_deref().is_some_and(|n| n.contains("unusable")), "{r:?}");
    assert!(recomputed.warnings.is_empty());
    assert!(MeshObject::load(&stapler, &cached(&cache)).unwrap().decomposition.report.from_cache);
}

#[test]
fn a_single_hull_spool_warns_of_the_filled_concavity() {
    let dir = temp_dir("objects-spool-one-hull");
    fs::copy(root().join("objects/spool.obj"), dir.join("spool.obj")).unwrap();
    let sidecar = fs::read_to_string(root().join("objects/spool.toml")).unwrap().replace("max_convex_hulls = 16", "max_convex_hulls = 1");
    fs::write(dir.join("spool.toml"), sidecar).unwrap();
    let line = check_file(&dir.join("spool.obj"), &no_cache(), None);
    assert_eq!(line.verdict, Verdict::Warning, "{line}");
    assert!(line.text.contains("its single hull holds 137% more than the mesh: it fills a concavity"), "{line}");
}

#[test]
fn catalogs_draw_reproducibly_from_a_seeded_stream() {
    let cache = temp_dir("objects-catalog");
    let paper = ObjectCatalog::paper(&root().join("objects"), &cached(&cache)).unwrap();
    let draw = |seed| {
        let mut rng = ExpRng::seed_from_u64(seed);
        (0..60).map(|_| paper.draw(&mut rng).sidecar.name.clone()).collect::<Vec<_>>()
    };
    assert_eq!(draw(3), draw(3));
    assert_ne!(draw(3), draw(4));
    assert!(PAPER_OBJECTS.iter().all(|n| draw(3).iter().any(|d| d == n)));
    let dims = paper.next_object(&mut ExpRng::seed_from_u64(1)).dims;
    assert!(SIX.iter().any(|s| (s.1[0] - dims.h_mm).abs() < 0.1 && (s.1[2] - dims.l_mm).abs() < 0.1), "{dims:?}");

    let mixed = ObjectCatalog::from_dir(&fixtures(), &no_cache()).unwrap();
    assert_eq!(mixed.len() + mixed.skipped().len(), 25);
    assert!(mixed.get("quads").is_some() && mixed.get("nan").is_none());
    assert!(mixed.skipped().iter().any(|(p, why)| p.ends_with("nan.obj") && why.contains("not a finite number")));
}

#[test]
fn add_validates_copies_records_and_refuses_cleanly() {
    let dir = temp_dir("objects-add");
    let cache = dir.join("cache");
    let run = |args: &[&str]| {
        let mut all = vec!["objects", "add"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--dir", dir.to_str().unwrap(), "--cache-dir", cache.to_str().unwrap()]);
        graspbench(&all)
    };
    let block = fixtures().join("block_mm.obj");
    let o = run(&[block.to_str().unwrap(), "--name", "block", "--units", "mm", "--mass", "0.1", "--license", "CC0-1.0"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}{err}");
    assert!(out.contains("centroid at (25.0000, 25.0000, 25.0000) mm") && out.contains("decomposition: 1 hull,"), "{out}");
    let sidecar = fs::read_to_string(dir.join("block.toml")).unwrap();
    assert!(sidecar.contains("centroid_offset = [25.0, 25.0, 25.0]") && sidecar.contains("mass_kg = 0.1"), "{sidecar}");
    assert_eq!(fs::read(dir.join("block.obj")).unwrap(), fs::read(&block).unwrap());
    let again = run(&[block.to_str().unwrap(), "--name", "block", "--units", "mm"]);
    assert_eq!(again.status.code(), Some(1));
    assert!(text(&again).1.contains("block.toml exists: choose another --name, or --force"), "{:?}", text(&again));

    let metres = fixtures().join("block_m.obj");
    let wrong = run(&[metres.to_str().unwrap(), "--name", "block-m", "--units", "mm"]);
    let (_, err) = text(&wrong);
    assert_eq!(wrong.status.code(), Some(1));
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("likely in metres (that would be 50 mm): say units = \"m\" in its sidecar (objects add: --units m)"), "{err}");
    assert!(!dir.join("block-m.toml").exists() && !dir.join("block-m.obj").exists());
    let bad = run(&[block.to_str().unwrap(), "--name", "Block", "--units", "mm"]);
    assert!(text(&bad).1.contains("'Block' is not an object name"), "{:?}", text(&bad));

    let check = graspbench(&["objects", "check", dir.to_str().unwrap(), "--cache-dir", cache.to_str().unwrap()]);
    let (out, _) = text(&check);
    assert!(check.status.success() && out.lines().count() == 1 && out.contains("block.obj: ok: block:") && out.contains("cached"), "{out}");
}

/// Runs `graspbench` with `args`; its stdout, failing the test with its stderr.
fn run_ok(args: &[&str]) -> String {
    let o = graspbench(args);
    let (out, err) = text(&o);
    assert!(o.status.success(), "graspbench {}: {out}{err}", args.join(" "));
    out
}

/// The scanned points of a `graspbench scan` output folder, m.
fn read_xyz(path: &Path) -> Vec<[f64; 3]> {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

#[test]
fn a_mesh_added_with_objects_add_is_immediately_usable_by_trial_and_scan() {
    let dir = temp_dir("objects-add-use");
    let (incoming, objects) = (dir.join("incoming"), dir.join("objects"));
    fs::create_dir_all(&incoming).unwrap();
    // A 40 x 60 x 100 mm block (h x w x l) as a bare mesh, as a user would bring one.
    let mesh = incoming.join("block.obj");
    fs::copy(root().join("objects/balsa_block.obj"), &mesh).unwrap();
    let scene = root().join("scenes/lab.toml");
    let (scene, objects_s) = (scene.to_str().unwrap(), objects.to_str().unwrap());
    let added =
        run_ok(&["objects", "add", mesh.to_str().unwrap(), "--name", "my-block", "--units", "mm", "--mass", "0.15", "--dir", objects_s]);
    assert!(added.contains("added") && added.contains("mass 0.150 kg"), "{added}");

    let out = run_ok(&["trial", "--scene", scene, "--objects", objects_s, "--object", "my-block", "--theta", "0", "--phi", "0", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"));
    assert_eq!(v["object"], "my-block", "{v}");
    assert_eq!(v["outcome"], "Success", "the fingers close across its 60 mm width: {v}");
    // The decomposition `objects add` cached beside the mesh served the trial.
    assert_eq!(fs::read_dir(objects.join(".cache")).unwrap().count(), 1);

    let scan_dir = dir.join("scan");
    let out = run_ok(&["scan", "--scene", scene, "--objects", objects_s, "--object", "my-block", "--out", scan_dir.to_str().unwrap()]);
    assert!(out.contains("scanned my-block"), "{out}");
    let fit: serde_json::Value = serde_json::from_str(&fs::read_to_string(scan_dir.join("fit.json")).unwrap()).unwrap();
    let hwl: Vec<f64> = fit["hwl"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let truth: Vec<f64> = fit["true_hwl"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    for (k, want) in [0.040, 0.060, 0.100].into_iter().enumerate() {
        assert!((truth[k] - want).abs() < 1e-4, "true {truth:?}");
        assert!(hwl[k].is_finite() && (hwl[k] - want).abs() < 0.003, "fitted {hwl:?}, true {truth:?}");
    }
    // A path to the mesh works too, with its sidecar beside it.
    let out = run_ok(&["trial", "--scene", scene, "--object", objects.join("my-block.obj").to_str().unwrap(), "--json"]);
    assert!(out.contains("\"object\":\"my-block\""), "{out}");
}

#[test]
fn trial_and_scan_use_the_committed_objects_and_the_scan_sees_the_spools_concavity() {
    let cache = temp_dir("objects-cli-committed");
    let (scene, objects) = (root().join("scenes/lab.toml"), root().join("objects"));
    let common = ["--scene", scene.to_str().unwrap(), "--objects", objects.to_str().unwrap(), "--cache-dir", cache.to_str().unwrap()];
    let mut args = vec!["trial", "--object", "stapler", "--json"];
    args.extend_from_slice(&common);
    let v: serde_json::Value = serde_json::from_str(&run_ok(&args)).unwrap();
    assert_eq!(v["object"], "stapler");
    assert_eq!(v["outcome"], "Success", "{v}");
    // The scene file's default object may be a name too.
    let named = cache.join("stapler-scene.toml");
    fs::write(&named, fs::read_to_string(&scene).unwrap().replace("shape = \"box:40x60x100\"", "shape = \"stapler\"")).unwrap();
    let mut args = vec!["trial", "--json", "--scene", named.to_str().unwrap()];
    args.extend_from_slice(&common[2..]);
    let w: serde_json::Value = serde_json::from_str(&run_ok(&args)).unwrap();
    assert_eq!((&w["object"], &w["outcome"], &w["finger_forces_n"]), (&v["object"], &v["outcome"], &v["finger_forces_n"]));

    let out = cache.join("scan-spool");
    let mut args = vec!["scan", "--object", "spool", "--out", out.to_str().unwrap()];
    args.extend_from_slice(&common);
    run_ok(&args);
    // The spool lies along y: 60 mm end caps 8 mm thick at |y| 27 to 35 mm, a 30 mm core
    // between them. On the pad's top (20 mm) the caps reach 80 mm and the core 65 mm.
    let points = read_xyz(&out.join("points_raw.xyz"));
    let median = |lo: f64, hi: f64| {
        let mut z: Vec<f64> = points.iter().filter(|p| p[0].abs() < 0.004 && (lo..hi).contains(&p[1].abs())).map(|p| p[2]).collect();
        assert!(z.len() >= 10, "{} points at |y| {lo} to {hi}", z.len());
        z.sort_by(f64::total_cmp);
        z[z.len() / 2]
    };
    let (core, caps) = (median(0.0, 0.020), median(0.029, 0.034));
    eprintln!("spool scan: core top {:.1} mm, caps {:.1} mm above the table", core * 1e3, caps * 1e3);
    assert!((core - 0.065).abs() < 0.0015 && (caps - 0.080).abs() < 0.0015, "core {core}, caps {caps}");
}

#[test]
fn the_scanner_sees_the_spools_triangle_mesh_and_the_dynamics_do_not() {
    let cache = temp_dir("objects-visual");
    let spec = SceneSpec::load(&root().join("scenes/lab.toml")).unwrap();
    let spool = MeshObject::load(&root().join("objects/spool.obj"), &cached(&cache)).unwrap();
    let mut scene = Scene::build(&spec, &spool, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 });
    let visual = scene.object_visual.expect("a mesh object has a visual collider");
    // The sidecar's mass and friction, with nothing copied into the spec; the visual collider
    // adds no mass.
    let body = &scene.world.bodies[scene.object.0];
    assert_eq!(body.mass(), 0.08);
    assert_eq!(scene.world.colliders[scene.object.1].friction(), 0.4);
    assert_eq!(spec.object.mass_kg, 0.2);
    scene.settle(50);
    let w = &scene.world;
    assert!(w.narrow_phase.contact_pairs_with(visual).next().is_none() && w.narrow_phase.intersection_pairs_with(visual).next().is_none());
    assert!(w.narrow_phase.contact_pairs_with(scene.object.1).any(|p| p.has_any_active_contact()), "the hulls rest on the pad");

    let mut rng = SeedStream::new(3).stream(0, Purpose::Oracle);
    let r = scan(w, &spec.scan_arm, &spec.scanner, &[], &mut rng).unwrap();
    let pose = *w.bodies[scene.object.0].position();
    let top = |shape: &rapier3d::prelude::SharedShape, x: f64, y: f64| {
        let ray = Ray::new(Vector::new(x as f32, y as f32, 1.0), Vector::new(0.0, 0.0, -1.0));
        shape.cast_ray(&pose, &ray, 2.0, true).map(|t| 1.0 - f64::from(t))
    };
    // Where the hulls and the triangle mesh differ by over 2 mm seen from above (the caps'
    // rounded rims), the scan must read the mesh.
    let (mut differ, mut on_mesh, mut on_hulls) = (0, 0, 0);
    for p in r.image.points() {
        let (Some(mesh), Some(hulls)) = (top(&spool.trimesh(), p.x, p.y), top(&spool.compound(), p.x, p.y)) else { continue };
        if (mesh - hulls).abs() > 0.002 {
            differ += 1;
            on_mesh += usize::from((p.z - mesh).abs() < 0.0015);
            on_hulls += usize::from((p.z - hulls).abs() < (p.z - mesh).abs());
        }
    }
    eprintln!("spool: {differ} scanned points where hulls and mesh differ by over 2 mm; {on_mesh} read the mesh (within 1.5 mm), {on_hulls} lie nearer the hulls");
    assert!(
        differ >= 50 && on_mesh as f64 >= 0.95 * differ as f64 && on_hulls as f64 <= 0.01 * differ as f64,
        "{differ} {on_mesh} {on_hulls}"
    );

    // A primitive's scene has no visual collider.
    let boxed = Scene::build(&spec, &Primitive::parse("box:40x60x100").unwrap(), &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 });
    assert!(boxed.object_visual.is_none() && boxed.world.colliders.len() == 3);
}

#[test]
fn every_committed_object_is_scanned_and_fitted() {
    use graspbench::scan::process;
    use graspbench::shape::{fit_superquadric, FitOptions};
    let cache = temp_dir("objects-scanned");
    let spec = SceneSpec::load(&root().join("scenes/lab.toml")).unwrap();
    let catalog = ObjectCatalog::paper(&root().join("objects"), &cached(&cache)).unwrap();
    let sc = &spec.scanner;
    for o in catalog.objects() {
        let name = &o.sidecar.name;
        let mut scene = Scene::build(&spec, o.as_ref(), &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.3 });
        scene.settle(50);
        let mut rng = SeedStream::new(1).stream(0, Purpose::Oracle);
        let result = scan(&scene.world, &spec.scan_arm, sc, &[], &mut rng).unwrap_or_else(|e| panic!("{name}: {e}"));
        let points = process(&result.image, scene.foam_top_z, sc.background_tolerance_m, sc.erosion_radius, sc.target_points);
        assert!(points.subsampled.len() > 200, "{name}: {} points", points.subsampled.len());
        let fit = fit_superquadric(&points.subsampled, &FitOptions::on_table(scene.foam_top_z)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let [h, w, l] = fit.hwl.map(|v| v * 1e3);
        let truth = o.extents().map(|v| v * 1e3);
        eprintln!("{name}: fitted h, w, l = {h:.1}, {w:.1}, {l:.1} mm; true {truth:.1?}");
        // The height never above the object's (the scanner sees it from above, resting on
        // the pad), and each extent within the object's tolerance of the truth.
        assert!(h < truth[0] + 3.0, "{name}: h {h} above the true {}", truth[0]);
        let (low, high) = fit_bounds(name, truth);
        for (k, v) in [h, w, l].into_iter().enumerate() {
            assert!(v >= low[k] && v <= high[k], "{name}: fitted {:?} mm, extent {k} outside [{:.1}, {:.1}]", [h, w, l], low[k], high[k]);
        }
    }
}

#[test]
fn ply_faces_are_limited_by_the_triangles_they_expand_to() {
    // 10 faces of 255 corners: 10 faces pass a 1,000-triangle limit, their 2,530 triangles do not.
    let dir = temp_dir("objects-ply-fan");
    let path = dir.join("fan.ply");
    let mut text = String::from("ply\nformat ascii 1.0\nelement vertex 255\nproperty float x\nproperty float y\nproperty float z\n");
    text.push_str("element face 10\nproperty list uchar int vertex_indices\nend_header\n");
    for k in 0..255 {
        let a = f64::from(k) / 255.0 * std::f64::consts::TAU;
        text.push_str(&format!("{} {} {}\n", 30.0 * a.cos(), 30.0 * a.sin(), f64::from(k % 2) * 20.0));
    }
    let corners: Vec<String> = (0..255).map(|k| k.to_string()).collect();
    for _ in 0..10 {
        text.push_str(&format!("255 {}\n", corners.join(" ")));
    }
    fs::write(&path, text).unwrap();
    let limits = ReadLimits { max_triangles: 1000, ..ReadLimits::default() };
    let e = Mesh::load(&path, Units::Mm, &limits).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: 2530 triangles (from 10 faces) is more than the 1000 graspbench loads: decimate the mesh first (e.g. MeshLab's \
             Quadric Edge Collapse or Blender's Decimate modifier), or raise --max-triangles",
            path.display()
        )
    );
}

/// Where each committed object's fitted (h, w, l) must lie, mm, given its true extents: the
/// largest error seen today with about half again as margin. Today's fits (yaw 0.3 rad,
/// seed 1) against the truth: balsa block 39.9 / 61.1 / 101.6 (40 / 60 / 100), eraser
/// 34.7 / 45.0 / 119.4 (35 / 50 / 125), flashlight 29.2 / 26.5 / 143.2 (31.4 / 31.4 / 150),
/// screwdriver 29.6 / 29.1 / 199.7 (29.9 / 29.9 / 200), stapler 37.5 / 38.2 / 159.8
/// (40 / 40 / 150). The spool's convex fit follows its core rather than its end caps
/// (51.1 / 30.1 / 51.8 against 59.9 / 59.9 / 70), so it is held only to lie between 40% and
/// 100% of each true extent.
fn fit_bounds(name: &str, truth: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let tolerance: [f64; 3] = match name {
        "balsa_block" => [2.0, 2.0, 3.0],
        "eraser" => [1.0, 8.0, 9.0],
        "flashlight" => [4.0, 8.0, 10.0],
        // One superquadric for a 30 mm handle and a 6 mm shaft: since the scan window holds
        // the whole shaft (its tip is 149 mm from the centroid), the fit spans both and comes
        // out thinner than the handle; the percept's extents are the points' enclosure
        // (tests/integration/perception.rs holds them to max(5%, 3 mm)).
        "screwdriver" => [1.5, 6.0, 6.0],
        "stapler" => [4.0, 3.0, 15.0],
        "spool" => return (truth.map(|t| 0.4 * t), truth),
        other => panic!("{other}: no tolerance stated for this committed object"),
    };
    (std::array::from_fn(|k| truth[k] - tolerance[k]), std::array::from_fn(|k| truth[k] + tolerance[k]))
}

/// A capsule lying along y as an OBJ in mm: radius `r`, straight part `2 * half`, `seg`
/// segments around (a vertex, not a facet, at the bottom: it balances on an edge) and
/// `rings` rings per cap, faces wound outwards.
fn capsule_obj(r: f64, half: f64, seg: usize, rings: usize) -> String {
    use std::f64::consts::FRAC_PI_2;
    let mut profile = vec![(-half - r, 0.0)];
    profile.extend((1..=rings).map(|i| {
        let t = i as f64 * FRAC_PI_2 / rings as f64;
        (-half - r * t.cos(), r * t.sin())
    }));
    profile.extend((0..rings).map(|i| {
        let t = FRAC_PI_2 + i as f64 * FRAC_PI_2 / rings as f64;
        (half - r * t.cos(), r * t.sin())
    }));
    profile.push((half + r, 0.0));
    let (mut vertices, mut rows): (Vec<[f64; 3]>, Vec<Vec<usize>>) = (Vec::new(), Vec::new());
    for &(y, rho) in &profile {
        let n = if rho == 0.0 { 1 } else { seg };
        rows.push((0..n).map(|k| vertices.len() + k).collect());
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / seg as f64;
            vertices.push([rho * a.cos(), y, rho * a.sin()]);
        }
    }
    let mut faces = Vec::new();
    let mut tri = |a: usize, b: usize, c: usize| {
        let (p, q, s) = (vertices[a], vertices[b], vertices[c]);
        let (u, v) = ([q[0] - p[0], q[1] - p[1], q[2] - p[2]], [s[0] - p[0], s[1] - p[1], s[2] - p[2]]);
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        let outward: f64 = (0..3).map(|i| n[i] * (p[i] + q[i] + s[i])).sum();
        faces.push(if outward > 0.0 { [a, b, c] } else { [a, c, b] });
    };
    for pair in rows.windows(2) {
        let (p, q) = (&pair[0], &pair[1]);
        for k in 0..seg {
            let k1 = (k + 1) % seg;
            match (p.len(), q.len()) {
                (1, _) => tri(p[0], q[k], q[k1]),
                (_, 1) => tri(q[0], p[k], p[k1]),
                _ => {
                    tri(p[k], p[k1], q[k]);
                    tri(q[k], p[k1], q[k1]);
                }
            }
        }
    }
    let mut obj: String = vertices.iter().map(|v| format!("v {:.4} {:.4} {:.4}\n", v[0], v[1], v[2])).collect();
    obj.extend(faces.iter().map(|f| format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1)));
    obj
}

#[test]
fn a_capsule_that_trial_settles_and_grasps_is_not_reported_as_jitter_by_settle() {
    let dir = temp_dir("objects-capsule");
    let objects = dir.join("objects");
    fs::create_dir_all(&objects).unwrap();
    fs::write(objects.join("capsule.obj"), capsule_obj(20.0, 30.0, 24, 8)).unwrap();
    let sidecar = "name = \"capsule\"\nmesh = \"capsule.obj\"\nunits = \"mm\"\nmass_kg = 0.1\nfriction = 0.5\nnotes = \"\"\nsource = \"a test\"\nlicense = \"CC0-1.0\"\n";
    fs::write(objects.join("capsule.toml"), sidecar).unwrap();
    let path = objects.to_str().unwrap();
    // --settle without a value drops it on the default scene's pad, as `trial` does.
    let out = run_ok(&["objects", "check", path, "--settle", "--no-cache"]);
    assert!(out.contains("capsule.obj: ok: capsule: 40.0 x 40.0 x 100.0 mm"), "{out}");
    assert!(out.contains("at rest through a trial's approach (0.10-0.70 s), then moves"), "{out}");
    assert!(!out.contains("jitter"), "{out}");
    // The trial meets it at rest and grasps it.
    let trial: serde_json::Value =
        serde_json::from_str(&run_ok(&["trial", "--objects", path, "--object", "capsule", "--theta", "0", "--phi", "0", "--json"]))
            .unwrap();
    assert_eq!(trial["outcome"], "Success", "{trial}");
    assert!(trial["pushed_m"].as_f64().unwrap() < 1e-3, "{trial}");
    // The same verdict from the library, and a scene file still works as the value.
    let scene = root().join("scenes/lab.toml");
    let r = settle(&SceneSpec::load(&scene).unwrap(), &MeshObject::load(&objects.join("capsule.obj"), &no_cache()).unwrap(), 2.0);
    assert!(r.still_for_a_trial() && !r.settled, "{r:?}");
    let out = run_ok(&["objects", "check", path, "--no-cache", "--settle", scene.to_str().unwrap()]);
    assert!(out.contains("at rest through a trial's approach"), "{out}");
}
