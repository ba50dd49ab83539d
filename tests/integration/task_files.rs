//! Your own folder as a task: `task new` writes a versioned task file whose hash covers the
//! objects' bytes and splits; `bench --task-file` runs it, scoring every split and object, and
//! `leaderboard` ranks the run.

use crate::util::{graspbench, temp_dir, text};
use std::path::Path;

/// Five of the paper's objects (mesh and sidecar) copied into `dir`.
pub(crate) fn five_meshes(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("objects");
    for name in ["balsa_block", "eraser", "flashlight", "spool", "stapler"] {
        for ext in ["obj", "toml"] {
            std::fs::copy(source.join(format!("{name}.{ext}")), dir.join(format!("{name}.{ext}"))).unwrap();
        }
    }
}

#[test]
fn a_task_made_from_a_folder_of_five_meshes_runs_through_bench_and_leaderboard() {
    let root = temp_dir("task-new");
    five_meshes(&root.join("objs"));
    let task_file = root.join("tasks").join("my-task.json");
    std::fs::create_dir_all(task_file.parent().unwrap()).unwrap();
    let (objs, tf) = (root.join("objs"), task_file.to_str().unwrap().to_string());
    let o = graspbench(&[
        "task",
        "new",
        "--objects",
        objs.to_str().unwrap(),
        "--seed",
        "3",
        "--out",
        &tf,
        "--epochs",
        "2",
        "--interactions",
        "24",
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let task: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&task_file).unwrap()).unwrap();
    let suite = &task["study"]["objects"];
    assert_eq!(suite["folder"], "../objs", "the folder is written relative to the task file");
    let splits: Vec<&str> = suite["objects"].as_array().unwrap().iter().map(|o| o["split"].as_str().unwrap()).collect();
    assert_eq!(splits.iter().filter(|s| **s == "train").count(), 3, "{splits:?}");
    assert!(splits.contains(&"test_similar") && splits.contains(&"test_novel"), "{splits:?}");

    let run = root.join("run");
    let o = graspbench(&[
        "bench",
        "--task-file",
        &tf,
        "--learner",
        "ie_id3",
        "--learner",
        "random",
        "--out",
        run.to_str().unwrap(),
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["task"], "my-task");
    for learner in ["ie_id3", "random"] {
        let l = &summary["learners"][learner];
        for split in ["train", "test_similar", "test_novel"] {
            let rate = l["splits"][split]["mean_hit_rate"].as_f64().unwrap_or_else(|| panic!("{learner} {split}: {l}"));
            assert!((0.0..=1.0).contains(&rate), "{learner} {split} {rate}");
        }
        let objects = l["objects"].as_object().unwrap();
        assert!(!objects.is_empty() && objects.values().all(|o| o["hit_rate"].as_f64().is_some()), "{objects:?}");
        let gap = &l["generalisation_gap"];
        let (mean, ci) = (gap["mean"].as_f64().unwrap(), gap["ci95"].as_array().unwrap());
        assert!(ci[0].as_f64().unwrap() <= mean && mean <= ci[1].as_f64().unwrap(), "{gap}");
    }
    let trials = std::fs::read_to_string(run.join("trials.csv")).unwrap();
    assert!(["eraser", "spool", "stapler"].iter().any(|n| trials.contains(n)), "trials.csv names the objects");

    let board = root.join("board.md");
    let o = graspbench(&["leaderboard", run.to_str().unwrap(), "--out", board.to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    let md = std::fs::read_to_string(&board).unwrap();
    assert!(md.contains("# Leaderboard: my-task") && md.contains("## Splits") && md.contains("## Objects"), "{md}");
    assert!(md.contains("`ie_id3`") && md.contains("`random`") && !md.contains("NaN"), "{md}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root.join("board.json")).unwrap()).unwrap();
    assert!(json["rows"][0]["splits"]["test_novel"]["mean_hit_rate"].is_f64(), "{json}");

    // A changed mesh no longer matches the task's hash: the run is refused, naming the field.
    std::fs::write(objs.join("eraser.obj"), std::fs::read_to_string(objs.join("eraser.obj")).unwrap() + "\n# edited\n").unwrap();
    let o = graspbench(&["bench", "--task-file", &tf, "--learner", "random", "--out", root.join("run2").to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success() && err.contains("objects.hash"), "{err}");
}

#[test]
fn bad_task_files_and_splits_are_refused_by_name() {
    let root = temp_dir("task-new-bad");
    five_meshes(&root.join("objs"));
    let objs = root.join("objs");
    let out = root.join("t.json");
    let o = graspbench(&["task", "new", "--objects", objs.to_str().unwrap(), "--split", "train=0.5", "--out", out.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success() && err.contains("sum to 1"), "{err}");
    std::fs::write(&out, "{\"id\": 3}").unwrap();
    let o = graspbench(&["bench", "--task-file", out.to_str().unwrap(), "--learner", "random"]);
    let (_, err) = text(&o);
    assert!(!o.status.success() && err.contains("t.json") && err.contains("not a task definition"), "{err}");
}
