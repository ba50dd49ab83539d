//! Fuzzing the inputs a user hands graspbench, bounded by case count (so it runs with every
//! `cargo test`): mutated scene files and mutated mesh files (OBJ, STL, PLY). The property is
//! the same for each: no panic and no hang; an accepted input is within its limits; a refused
//! one gets one line that names the file. (The learner protocol's lines are fuzzed beside
//! their parser, in `src/learn/exec_fuzz.rs`.)

use super::util::temp_dir;
use graspbench::objects::{Mesh, ReadLimits, Units};
use graspbench::scene::spec::{TrialWork, EMBEDDED_SCENE, MAX_SCAN_SAMPLES, MAX_TRIAL_STEPS, MAX_TRIAL_SUBSTEPS};
use graspbench::scene::SceneSpec;
use proptest::prelude::*;
use std::path::Path;

/// Values a fuzzed field takes: extremes of every kind, wrong types, and random numbers.
fn value() -> impl Strategy<Value = String> {
    let fixed = prop::sample::select(vec![
        "0",
        "-1",
        "0.0",
        "-0.0",
        "1e-12",
        "1e-300",
        "5e-324",
        "1e12",
        "1e308",
        "1.8e308",
        "nan",
        "inf",
        "-inf",
        "+inf",
        "18446744073709551615",
        "18446744073709551616",
        "-9223372036854775808",
        "\"fast\"",
        "\"\"",
        "[]",
        "[1e300, 1e300]",
        "[0.0, 0.0]",
        "[nan, 1]",
        "true",
        "{}",
        "1_000_000",
        "0x10",
        "\"box:0x0x0\"",
        "\"box:1e9x1e9x1e9\"",
        "\"sphere:-5\"",
        "\"extents_and_shape\"",
        "\"../../etc/passwd\"",
        "2026-01-01",
    ])
    .prop_map(str::to_string);
    prop_oneof![
        4 => fixed,
        2 => any::<f64>().prop_map(|x| format!("{x:?}")),
        1 => any::<u64>().prop_map(|x| x.to_string()),
        1 => (-30i32..30).prop_map(|e| format!("1e{e}")),
    ]
}

/// One edit of a text: a field's value replaced, a byte range cut, text inserted, a line doubled.
#[derive(Debug, Clone)]
enum Edit {
    Value(usize, String),
    Cut(usize, usize),
    Insert(usize, String),
    Double(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        6 => (any::<usize>(), value()).prop_map(|(i, v)| Edit::Value(i, v)),
        1 => (any::<usize>(), 0usize..40).prop_map(|(i, n)| Edit::Cut(i, n)),
        1 => (any::<usize>(), "(\\PC|[\\[\\]=\"\n#.]){0,12}").prop_map(|(i, s)| Edit::Insert(i, s)),
        1 => any::<usize>().prop_map(Edit::Double),
    ]
}

/// The largest char boundary of `s` at or below `i`.
fn boundary(s: &str, i: usize) -> usize {
    (0..=i.min(s.len())).rev().find(|&k| s.is_char_boundary(k)).unwrap_or(0)
}

/// Applies `e` to `text` (indices taken modulo what is there).
fn apply(text: &str, e: &Edit) -> String {
    let lines: Vec<&str> = text.split('\n').collect();
    match e {
        Edit::Value(i, v) => {
            let fields: Vec<usize> =
                (0..lines.len()).filter(|&k| lines[k].contains('=') && !lines[k].trim_start().starts_with('#')).collect();
            let Some(&k) = fields.get(i % fields.len().max(1)) else { return text.to_string() };
            let key = lines[k].split('=').next().unwrap_or("");
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            out[k] = format!("{key}= {v}");
            out.join("\n")
        }
        Edit::Cut(i, n) => {
            let a = boundary(text, i % text.len().max(1));
            let b = boundary(text, a + n);
            format!("{}{}", &text[..a], &text[b..])
        }
        Edit::Insert(i, s) => {
            let a = boundary(text, i % text.len().max(1));
            format!("{}{s}{}", &text[..a], &text[a..])
        }
        Edit::Double(i) => {
            let k = i % lines.len();
            let mut out: Vec<&str> = lines.clone();
            out.insert(k, lines[k]);
            out.join("\n")
        }
    }
}

fn mutated(base: &'static str) -> impl Strategy<Value = String> {
    prop::collection::vec(edit(), 1..5).prop_map(move |edits| edits.iter().fold(base.to_string(), |t, e| apply(&t, e)))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_mutated_scene_file_is_refused_in_one_line_naming_it_or_is_within_every_cap(text in mutated(EMBEDDED_SCENE)) {
        match SceneSpec::parse(&text, Path::new("fuzz/scene.toml")) {
            Ok(spec) => {
                let w = TrialWork::of(&spec);
                prop_assert!(w.steps() <= MAX_TRIAL_STEPS && w.substeps() <= MAX_TRIAL_SUBSTEPS, "{w:?}");
                prop_assert!(w.scan_samples <= MAX_SCAN_SAMPLES, "{w:?}");
                prop_assert!(spec.integration.dt_s.is_finite() && spec.trial.settle_s.is_finite());
            }
            Err(e) => {
                let m = e.to_string();
                prop_assert!(m.starts_with("fuzz/scene.toml"), "{m}");
                prop_assert!(m.len() > "fuzz/scene.toml: ".len() && !m.contains('\n') && m.len() < 2000, "{m}");
            }
        }
    }
}

/// Small meshes of each format the readers take, as text (binary STL is built below).
const OBJ: &str = "# a tetrahedron, mm\nv 0 0 0\nv 40 0 0\nv 0 40 0\nv 0 0 40\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
const STL: &str = "solid t\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 40 0\nvertex 40 0 0\nendloop\nendfacet\n\
facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 40 0 0\nvertex 0 0 40\nendloop\nendfacet\n\
facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 40\nvertex 0 40 0\nendloop\nendfacet\n\
facet normal 1 1 1\nouter loop\nvertex 40 0 0\nvertex 0 40 0\nvertex 0 0 40\nendloop\nendfacet\nendsolid t\n";
const PLY: &str = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n40 0 0\n0 40 0\n0 0 40\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

/// A binary STL of `n` triangles (the header's count may lie about it).
fn binary_stl(count: u32, triangles: &[[f32; 9]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&count.to_le_bytes());
    for t in triangles {
        b.extend_from_slice(&[0u8; 12]);
        for v in t {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

/// Flips, cuts or inserts bytes.
fn mutate_bytes(mut bytes: Vec<u8>, edits: &[(usize, u8, u8)]) -> Vec<u8> {
    for &(at, kind, byte) in edits {
        let i = at % (bytes.len() + 1);
        match kind % 3 {
            0 if i < bytes.len() => bytes[i] = byte,
            1 if i < bytes.len() => {
                bytes.remove(i);
            }
            _ => bytes.insert(i, byte),
        }
    }
    bytes
}

/// A mesh file's refusal: one line naming the file.
fn check_mesh(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), TestCaseError> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    let limits = ReadLimits { max_triangles: 1000, max_file_bytes: 1 << 20 };
    if let Err(e) = Mesh::load(&path, Units::Mm, &limits) {
        let m = e.to_string();
        prop_assert!(m.starts_with(&path.display().to_string()), "{m}");
        prop_assert!(!m.contains('\n') && m.len() < 2000, "{m}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_mutated_mesh_file_loads_or_is_refused_in_one_line_naming_it(
        text_edits in prop::collection::vec(edit(), 1..4),
        byte_edits in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..8),
        count in prop_oneof![Just(4u32), Just(0u32), Just(u32::MAX), 0u32..5000],
        coords in prop::collection::vec(prop_oneof![Just(f32::NAN), Just(f32::INFINITY), Just(1e30f32), -50.0f32..50.0], 9..37),
    ) {
        let dir = temp_dir("fuzz-mesh");
        for (name, base) in [("m.obj", OBJ), ("m.stl", STL), ("m.ply", PLY)] {
            let text = text_edits.iter().fold(base.to_string(), |t, e| apply(&t, e));
            check_mesh(&dir, name, text.as_bytes())?;
            check_mesh(&dir, name, &mutate_bytes(base.as_bytes().to_vec(), &byte_edits))?;
        }
        let triangles: Vec<[f32; 9]> = coords.chunks_exact(9).map(|c| std::array::from_fn(|k| c[k])).collect();
        check_mesh(&dir, "b.stl", &binary_stl(count, &triangles))?;
        check_mesh(&dir, "b.stl", &mutate_bytes(binary_stl(triangles.len() as u32, &triangles), &byte_edits))?;
        let _ = std::fs::remove_dir_all(&dir);
    }
}
