//! The laboratory experiment: a tiny study is deterministic across thread counts, and an
//! interrupted run resumed from its checkpoint writes what an uninterrupted run writes.

use crate::util::{graspbench, temp_dir, text};
use graspbench::experiment::LabStudy;
use graspbench::objects::TableObject;
use graspbench::run::{run_lab, LabRunOptions};
use graspbench::scene::{Primitive, SceneSpec};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

fn lab() -> SceneSpec {
    SceneSpec::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml"))).unwrap()
}

/// Two runs of four trials per condition on a box (primitives keep the test fast).
fn tiny() -> (LabStudy, Vec<TableObject>) {
    let study = LabStudy { runs: 2, trials: 4, window: 2, seed: 7, ..LabStudy::default() };
    let object = TableObject::shaped("box", Arc::new(Primitive::Box { h: 0.04, w: 0.05, l: 0.09 }));
    (study, vec![object])
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

#[test]
fn the_lab_is_deterministic_and_resumes_to_identical_results() {
    let (study, objects) = tiny();
    let spec = lab();
    let dir = temp_dir("lab-resume");
    let options =
        |out: &str, threads, resume| LabRunOptions { out: dir.join(out), threads, resume, inputs: Default::default(), replays: None };

    let whole = run_lab(&study, &spec, &objects, &options("whole", 1, false), &|| {}).unwrap();
    let two = run_lab(&study, &spec, &objects, &options("two", 2, false), &|| {}).unwrap();
    assert_eq!(read(&whole.path, "trials.csv"), read(&two.path, "trials.csv"), "1 vs 2 threads");
    assert_eq!(whole.summary.objects, two.summary.objects);
    let rows = read(&whole.path, "trials.csv").lines().count();
    assert_eq!(rows, 1 + 3 * 2 * 4, "header + conditions (IE-ID3, random, IE-ID3 with the shape attributes) × runs × trials");
    assert_shape_condition_is_paired(&read(&whole.path, "trials.csv"));

    // Kill the run after a few trials: the run folder must not appear, a hidden checkpoint stays.
    let done = AtomicUsize::new(0);
    let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_lab(&study, &spec, &objects, &options("resumed", 1, false), &|| {
            if done.fetch_add(1, Ordering::SeqCst) == 9 {
                panic!("simulated kill");
            }
        })
    }));
    assert!(killed.is_err());
    assert!(!dir.join("resumed").exists(), "no half-written run folder");
    let checkpoint = dir.join(".resumed.resume");
    let jobs =
        std::fs::read_dir(&checkpoint).unwrap().filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with('o')).count();
    assert!((1..6).contains(&jobs), "some but not all jobs checkpointed: {jobs}");

    let resumed = run_lab(&study, &spec, &objects, &options("resumed", 2, true), &|| {}).unwrap();
    assert_eq!(resumed.resumed_jobs, jobs);
    assert_eq!(read(&whole.path, "trials.csv"), read(&resumed.path, "trials.csv"));
    assert_eq!(whole.summary.objects, resumed.summary.objects);
    assert!(!checkpoint.exists(), "the checkpoint is removed once the run is committed");
    for file in ["summary.json", "manifest.json", "REPORT.md"] {
        assert!(resumed.path.join(file).is_file(), "{file}");
    }

    // A resume with another configuration is refused, naming the checkpoint.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_lab(&study, &spec, &objects, &options("other", 1, false), &|| panic!("simulated kill"))
    }));
    let other = LabStudy { seed: 8, ..study };
    let err = run_lab(&other, &spec, &objects, &options("other", 1, true), &|| {}).unwrap_err().to_string();
    assert!(err.contains(".other.resume") && err.contains("another configuration"), "{err}");
}

/// The shape condition's rows carry ε1, ε2 and the concavity, and see the extents the
/// learning condition saw in the same run and trial (the same placements and scans); the
/// learning condition's rows leave the shape columns empty.
fn assert_shape_condition_is_paired(csv: &str) {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let key = |r: &Vec<&str>| (r[col("run")].to_string(), r[col("trial")].to_string());
    let extents = |r: &Vec<&str>| ["seen_h_mm", "seen_w_mm", "seen_l_mm"].map(|c| r[col(c)].to_string());
    let of = |condition: &str| -> BTreeMap<(String, String), Vec<&str>> {
        rows.iter().filter(|r| r[col("condition")] == condition).map(|r| (key(r), r.clone())).collect()
    };
    let (without, with) = (of("ie_id3"), of("ie_id3_shape"));
    assert_eq!(with.len(), 8, "2 runs × 4 trials with the shape attributes");
    for (k, r) in &with {
        assert_eq!(extents(r), extents(&without[k]), "run/trial {k:?}: the same scan");
        assert!(r[col("concavity")].parse::<f64>().unwrap().is_finite(), "{k:?}: a concavity");
        assert!(without[k][col("concavity")].is_empty(), "{k:?}: no shape attributes without them");
    }
}

#[test]
fn paper_lab_cli_refuses_unknown_objects_and_bad_sizes() {
    let o = graspbench(&["paper", "lab", "--object", "teapot", "--runs", "1", "--trials", "10", "--out", "/nonexistent/x"]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("teapot") && err.contains("stapler"), "{err}");
    let o = graspbench(&["paper", "lab", "--trials", "5", "--out", "/nonexistent/x"]);
    let (_, err) = text(&o);
    assert!(!o.status.success() && err.contains("trials"), "{err}");
}

#[test]
fn physics_sim_study_runs_through_the_cli() {
    let dir = temp_dir("sim-physics");
    let out = dir.join("run");
    let o = graspbench(&[
        "paper",
        "sim",
        "--oracle",
        "physics",
        "--mount",
        "free",
        "--epochs",
        "1",
        "--interactions",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (stdout, err) = text(&o);
    assert!(o.status.success(), "{stdout}\n{err}");
    let summary: serde_json::Value = serde_json::from_str(&read(&out, "summary.json")).unwrap();
    assert!(summary["oracle_reading"].as_str().unwrap().starts_with("physics"), "{summary}");
    let rows = read(&out, "trials.csv").lines().count();
    // 3 learners × 3 interactions × (IE-ID3, random: attempt + probe + independent; open loop: explore + test + independent).
    assert_eq!(rows, 1 + 3 * 3 * 3);
}
