//! The design's promises that a reader could otherwise only check by hand: layers import
//! downwards only (docs/ARCHITECTURE.md), no two files import each other, no source file is
//! over 500 lines, and the scene file is the one source of the gripper's span.

use super::util::{graspbench, temp_dir, text};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// Each top-level module of `src/` and its layer: a module may import only modules of a lower
/// layer (and itself). The same table is drawn in docs/ARCHITECTURE.md.
const LAYERS: [(&str, u8); 20] = [
    ("error", 0),
    ("math", 1),
    ("seed", 1),
    ("files", 1),
    ("learn", 2),
    ("stats", 2),
    ("robot", 3),
    ("shape", 3),
    ("scene", 4),
    ("objects", 5),
    ("scan", 5),
    ("trial", 6),
    ("oracle", 7),
    ("experiment", 8),
    ("report", 9),
    ("bench", 11),
    ("run", 10),
    ("cli", 12),
    ("lib", 13),
    ("main", 13),
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file under `src/` belongs to.
fn module_of(src: &Path, file: &Path) -> String {
    let first = file.strip_prefix(src).unwrap().components().next().unwrap();
    first.as_os_str().to_string_lossy().trim_end_matches(".rs").to_string()
}

/// Every `crate::<module>` a file names outside comments, with its line.
fn imports(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = line.trim_start();
        if code.starts_with("//") {
            continue;
        }
        let code = code.split(" //").next().unwrap_or(code);
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            let name: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            if !name.is_empty() && name.chars().next().is_some_and(|c| c.is_ascii_lowercase()) {
                found.push((i + 1, name));
            }
        }
    }
    found
}

#[test]
fn layers_import_downwards_only() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let layer: BTreeMap<&str, u8> = LAYERS.into_iter().collect();
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut upward = Vec::new();
    for file in &files {
        let from = module_of(&src, file);
        let Some(&rank) = layer.get(from.as_str()) else { panic!("{}: module `{from}` has no layer in LAYERS", file.display()) };
        for (line, to) in imports(&fs::read_to_string(file).unwrap()) {
            // Names re-exported at the crate root (`crate::Error`, `crate::Result`) are the
            // error module's.
            let Some(&target) = layer.get(to.as_str()) else { continue };
            if to != from && target >= rank {
                upward.push(format!("{}:{line}: {from} (layer {rank}) imports crate::{to} (layer {target})", file.display()));
            }
        }
    }
    assert!(upward.is_empty(), "imports that do not point down the layers:\n{}", upward.join("\n"));
    assert!(files.len() > 50, "read {} files", files.len());
}

#[test]
fn the_layer_check_sees_an_upward_import() {
    let found =
        imports("use crate::trial::PreparedTrial;\n// use crate::report::x;\nlet a = crate::scene::Scene::build(s); // crate::cli\n");
    assert_eq!(found, vec![(1, "trial".to_string()), (3, "scene".to_string())]);
}

/// A small kinematic study's summary with the scene at `scene`.
fn kinematic_summary(dir: &Path, name: &str, scene: &Path) -> serde_json::Value {
    let out = dir.join(name);
    let o = graspbench(&[
        "paper",
        "sim",
        "--epochs",
        "3",
        "--interactions",
        "60",
        "--classification-window",
        "50",
        "--threads",
        "1",
        "--scene",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o).1);
    serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn the_scene_files_gripper_span_drives_the_kinematic_study() {
    let dir = temp_dir("span-from-scene");
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lab.toml");
    let text = fs::read_to_string(&committed).unwrap();
    assert!(text.contains("max_opening_mm = 70.0"));
    let narrow = dir.join("narrow.toml");
    fs::write(&narrow, text.replace("max_opening_mm = 70.0", "max_opening_mm = 50.0")).unwrap();
    let (wide, narrow) = (kinematic_summary(&dir, "wide", &committed), kinematic_summary(&dir, "narrow", &narrow));
    let rate = |s: &serde_json::Value| s["random_action_success_rate"]["rz-rx-w"].as_f64().unwrap();
    // A 50 mm gripper clears fewer boxes: random actions succeed less often, and every
    // learner's hit rate moves.
    assert!(rate(&narrow) < rate(&wide) - 0.05, "{} vs {}", rate(&narrow), rate(&wide));
    for learner in ["ie_id3", "open_loop", "random"] {
        let hit = |s: &serde_json::Value| s[learner]["mean_hit_rate"].as_f64().unwrap();
        assert_ne!(hit(&narrow), hit(&wide), "{learner}");
    }
}

/// Files longer than 500 lines that other work splits (issue 28 leaves them to it).
const LONG_FILES: [&str; 3] = ["scene/spec.rs", "shape/superquadric_fit.rs", "experiment/physics_check.rs"];

/// Pairs of files that still import each other, left to the work that owns them.
/// The leaderboard and its aggregates (issue 35) are next: the table and the aggregates want
/// one shared data file.
const MUTUAL_IMPORTS: [[&str; 2]; 2] = [["trial/outcome.rs", "trial/phases.rs"], ["report/aggregates.rs", "report/leaderboard.rs"]];

/// A file's name under `src/`, with `/` between folders.
fn relative(src: &Path, file: &Path) -> String {
    file.strip_prefix(src).unwrap().components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect::<Vec<_>>().join("/")
}

/// The module path of a file under `src/` (`run/shard.rs`: run, shard; `run/mod.rs`: run).
fn module_path(rel: &str) -> Vec<String> {
    let mut parts: Vec<String> = rel.trim_end_matches(".rs").split('/').map(String::from).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        parts.pop();
    }
    parts
}

/// The file under `src/` that holds the longest prefix of module path `path`, if any.
fn file_of(src: &Path, path: &[String]) -> Option<String> {
    (1..=path.len()).rev().find_map(|n| {
        let dir = path[..n].join("/");
        [format!("{dir}.rs"), format!("{dir}/mod.rs")].into_iter().find(|f| src.join(f).is_file())
    })
}

/// The files a file imports (`super::x::…` and `crate::x::…`, outside comments and tests).
fn imported_files(src: &Path, rel: &str, text: &str) -> std::collections::BTreeSet<String> {
    let me = module_path(rel);
    let parent: Vec<String> = me[..me.len().saturating_sub(1)].to_vec();
    let code = text.split("#[cfg(test)]").next().unwrap_or(text);
    let mut found = std::collections::BTreeSet::new();
    for line in code.lines().map(str::trim_start).filter(|l| !l.starts_with("//")) {
        for (prefix, base) in [("crate::", Vec::new()), ("super::", parent.clone())] {
            let mut rest = line;
            while let Some(at) = rest.find(prefix) {
                rest = &rest[at + prefix.len()..];
                let names: Vec<String> = rest
                    .split("::")
                    .map(|p| p.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect::<String>())
                    .take_while(|p| p.chars().next().is_some_and(|c| c.is_ascii_lowercase()))
                    .collect();
                let path: Vec<String> = base.iter().cloned().chain(names).collect();
                if let Some(file) = file_of(src, &path).filter(|f| f != rel) {
                    found.insert(file);
                }
            }
        }
    }
    found
}

#[test]
fn no_source_file_is_over_500_lines() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let long: Vec<String> = files
        .iter()
        .map(|f| (relative(&src, f), fs::read_to_string(f).unwrap().lines().count()))
        .filter(|(rel, n)| *n > 500 && !LONG_FILES.contains(&rel.as_str()))
        .map(|(rel, n)| format!("{rel}: {n} lines"))
        .collect();
    assert!(long.is_empty(), "files over 500 lines (split them by concept):\n{}", long.join("\n"));
}

#[test]
fn no_two_files_import_each_other() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let hub = |rel: &str| rel.ends_with("mod.rs") || rel == "lib.rs" || rel == "main.rs";
    let imports: BTreeMap<String, std::collections::BTreeSet<String>> = files
        .iter()
        .map(|f| relative(&src, f))
        .filter(|rel| !hub(rel))
        .map(|rel| {
            let found = imported_files(&src, &rel, &fs::read_to_string(src.join(&rel)).unwrap());
            (rel, found)
        })
        .collect();
    let mut pairs = Vec::new();
    for (a, theirs) in &imports {
        for b in theirs.iter().filter(|b| a < *b) {
            let allowed = MUTUAL_IMPORTS.iter().any(|p| (p[0] == a && p[1] == b) || (p[1] == a && p[0] == b));
            if imports.get(b).is_some_and(|back| back.contains(a)) && !allowed {
                pairs.push(format!("{a} <-> {b}"));
            }
        }
    }
    assert!(pairs.is_empty(), "files that import each other (move what both need into a file of its own):\n{}", pairs.join("\n"));
    assert!(imports["run/runner.rs"].contains("run/shard.rs"), "{:?}", imports["run/runner.rs"]);
}
