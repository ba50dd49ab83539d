//! The design's promises that a reader could otherwise only check by hand: layers import
//! downwards only (docs/ARCHITECTURE.md), and the scene file is the one source of the
//! gripper's span.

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
