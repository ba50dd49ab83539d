//! The committed reference results are what the code computes: each test reruns the
//! configuration in a reference folder's `manifest.json` and compares with its committed
//! `summary.json` (timings aside).
//!
//! The kinematic study reruns at full size. The physics references rerun at reduced size:
//! the study on physics for its first few interactions of every epoch (each epoch's first
//! k interactions do not depend on how many follow), the laboratory experiment for run 0 of
//! one object, the cross-check at full size only on request. Set `GRASPBENCH_FULL_REFERENCES=1`
//! to rerun every physics reference at full size (minutes).
//!
//! The references live in `results/reference/`, where no run writes by default (runs write
//! `results/paper/`, which git ignores), so the README's main job leaves the checkout clean.
//! When a change moves the numbers on purpose, regenerate the references from a clean tree
//! (`cargo run --release -- paper sim --out results/reference/sim`, `paper sim --oracle physics
//! --out results/reference/sim-physics`, `paper lab --out results/reference/lab`, `paper
//! perception --out results/reference/perception`, `crosscheck --per-band 500`; the full-size
//! `paper sim --oracle physics --full --out results/reference/sim-physics-full` takes 20 minutes
//! on 2 cores, or shards), and commit only the files git already tracks. A change to a
//! simulation report's wording alone needs no rerun: `graspbench figures --report-only FOLDER`.

use super::util::temp_dir;
use graspbench::experiment::{cross_check, summarize, summarize_cross_check, LabJob, LabStudy, SimStudy, SimSummary};
use graspbench::objects::TableObject;
use graspbench::objects::{LoadOptions, ObjectCatalog};
use graspbench::oracle::{Perception, PhysicsOracle};
use graspbench::report::markdown::sim_report;
use graspbench::run::{run_sim, SimRunOptions};
use graspbench::scene::Mount;
use graspbench::scene::SceneSpec;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn full_size() -> bool {
    std::env::var_os("GRASPBENCH_FULL_REFERENCES").is_some_and(|v| v == "1")
}

/// `value` without the fields that measure the machine rather than the results.
fn without_timings(mut value: Value) -> Value {
    if let Some(map) = value.as_object_mut() {
        for key in ["wall_s", "attempts_per_s", "trials_per_s", "threads"] {
            map.remove(key);
        }
    }
    value
}

fn regenerate_hint(folder: &str, command: &str) -> String {
    format!("{folder} is not what the code computes; if the change is meant, regenerate it with `cargo run --release -- {command}`")
}

#[test]
fn the_kinematic_sim_reference_is_reproduced() {
    let folder = root().join("results/reference/sim");
    let manifest = json(&folder.join("manifest.json"));
    let study: SimStudy = serde_json::from_value(manifest["config"].clone()).unwrap();
    let dir = temp_dir("reference-sim");
    let out = dir.join("run");
    let options = SimRunOptions {
        out: out.clone(),
        threads: 2,
        scatter_epochs: 20,
        objects: None,
        inputs: Default::default(),
        resume: false,
        replays: None,
    };
    let run = run_sim(&study, &options, &|| {}).unwrap();
    let committed = without_timings(json(&folder.join("summary.json")));
    let rerun = without_timings(serde_json::to_value(&run.summary).unwrap());
    assert!(committed == rerun, "{}", regenerate_hint("results/reference/sim", "paper sim --out results/reference/sim"));
    // The committed report is the report of the committed summary.
    let summary: SimSummary = serde_json::from_value(json(&folder.join("summary.json"))).unwrap();
    let files: Vec<String> = serde_json::from_value(manifest["files"].clone()).unwrap();
    let report = std::fs::read_to_string(folder.join("REPORT.md")).unwrap();
    assert!(
        sim_report(&summary, &files) == report,
        "{}",
        regenerate_hint("results/reference/sim/REPORT.md", "paper sim --out results/reference/sim")
    );
}

/// The first `k` entries of every per-interaction curve of every learner.
fn curves(summary: &Value, k: usize) -> Vec<(String, Vec<f64>)> {
    let mut out = Vec::new();
    for learner in ["ie_id3", "open_loop", "random"] {
        let l = &summary[learner];
        let mut add = |name: String, curve: &Value| {
            let values: Vec<f64> =
                curve.as_array().unwrap_or_else(|| panic!("{name}")).iter().take(k).map(|v| v.as_f64().unwrap()).collect();
            out.push((name, values));
        };
        for key in ["hit_rate", "cumulative_successes", "classification_rate", "classification_rate_independent"] {
            add(format!("{learner}.{key}"), &l[key]);
        }
        for (role, curve) in l["streams"].as_object().unwrap() {
            add(format!("{learner}.streams.{role}"), curve);
        }
    }
    out
}

#[test]
fn the_physics_sim_reference_is_reproduced_at_reduced_size() {
    physics_sim_reference("results/reference/sim-physics", "paper sim --oracle physics --out results/reference/sim-physics", 4);
}

/// The full-size study (200 epochs × 300 interactions, 20 minutes on 2 cores) is rerun for
/// the first interaction of each of its epochs (1,800 trials).
#[test]
fn the_full_size_physics_sim_reference_is_reproduced_at_reduced_size() {
    physics_sim_reference(
        "results/reference/sim-physics-full",
        "paper sim --oracle physics --full --out results/reference/sim-physics-full",
        1,
    );
}

/// Reruns the physics study of the reference folder `name` (made by `command`) for the first
/// `reduced` interactions of every epoch (all of them with `GRASPBENCH_FULL_REFERENCES=1`)
/// and compares its curves with the committed summary's.
fn physics_sim_reference(name: &str, command: &str, reduced: usize) {
    let folder = root().join(name);
    let config = json(&folder.join("manifest.json"))["config"].clone();
    let full: SimStudy = serde_json::from_value(config.clone()).unwrap();
    let physics = &config["physics"];
    assert_eq!(physics["objects"], "random boxes of section 3.4", "the reference grasps random boxes");
    let oracle = PhysicsOracle::new(
        serde_json::from_value::<SceneSpec>(physics["scene"].clone()).unwrap(),
        serde_json::from_value::<Mount>(physics["mount"].clone()).unwrap(),
        serde_json::from_value::<Perception>(physics["perception"].clone()).unwrap(),
    );
    let k = if full_size() { full.interactions } else { reduced };
    let study = SimStudy { interactions: k, classification_window: full.classification_window.min(k), ..full.clone() };
    let rerun = serde_json::to_value(summarize(&study, &study.run_on(&oracle, &full.objects, &|| {}).unwrap())).unwrap();
    let committed = json(&folder.join("summary.json"));
    let hint = regenerate_hint(name, command);
    let (ours, theirs) = (curves(&rerun, k), curves(&committed, k));
    let moved: Vec<&str> = ours.iter().zip(&theirs).filter(|(a, b)| a != b).map(|(a, _)| a.0.as_str()).collect();
    assert!(ours.len() == theirs.len() && moved.is_empty(), "{hint}: the first {k} interactions of {moved:?} moved");
    if full_size() {
        assert!(without_timings(rerun) == without_timings(committed), "{hint}");
    }
}

/// The paper object `name`, its collision shapes cached under `cache`.
fn lab_object(name: &str, cache: &Path) -> TableObject {
    let options = LoadOptions { cache_dir: Some(cache.to_path_buf()), ..LoadOptions::default() };
    let catalog = ObjectCatalog::paper(&root().join("objects"), &options).unwrap();
    TableObject::shaped(name, catalog.get(name).unwrap_or_else(|| panic!("no {name} in objects/")).clone())
}

#[test]
fn the_lab_reference_is_reproduced_at_reduced_size() {
    let folder = root().join("results/reference/lab");
    let config = json(&folder.join("manifest.json"))["config"].clone();
    let study: LabStudy = serde_json::from_value(config["study"].clone()).unwrap();
    let spec: SceneSpec = serde_json::from_value(config["scene"].clone()).unwrap();
    let summary = json(&folder.join("summary.json"));
    let oracle = study.oracle(&spec);
    let names: Vec<String> = serde_json::from_value(config["objects"].clone()).unwrap();
    let (objects, runs) = if full_size() { (names, study.runs as u32) } else { (vec!["balsa_block".to_string()], 1) };
    let cache = temp_dir("reference-lab-cache");
    for name in &objects {
        let object = lab_object(name, &cache);
        // The shape condition (IE-ID3 with the shape attributes) is the third where it ran.
        let keys: &[&str] = if study.shape_comparison { &["learning", "random", "learning_shape"] } else { &["learning", "random"] };
        for (condition, &key) in keys.iter().enumerate() {
            for run in 0..runs {
                let job_oracle = study.oracle_for(&oracle, condition);
                let trials = study.run_job(job_oracle.as_ref(), &object, LabJob { object: 0, condition, run }, &|| {}).unwrap();
                let cumulative = trials.iter().filter(|t| t.success).count() as f64 / trials.len() as f64;
                let committed = summary["objects"][name][key]["per_run"][run as usize].as_f64().unwrap();
                assert_eq!(
                    cumulative,
                    committed,
                    "{name} {key} run {run}: {}",
                    regenerate_hint("results/reference/lab", "paper lab --out results/reference/lab")
                );
            }
        }
    }
}

#[test]
fn the_crosscheck_reference_is_reproduced_on_request() {
    // Its summary holds only per-band totals over every trial, so it reruns whole (about
    // 1000 physics trials): only with GRASPBENCH_FULL_REFERENCES=1.
    if !full_size() {
        eprintln!("skipped: set GRASPBENCH_FULL_REFERENCES=1 to rerun the cross-check reference");
        return;
    }
    let folder = root().join("results/crosscheck");
    let committed = json(&folder.join("summary.json"));
    let spec = SceneSpec::load(&root().join("scenes/lab.toml")).unwrap();
    let mount: Mount = serde_json::from_value(Value::String(committed["mount"].as_str().unwrap().to_lowercase())).unwrap();
    let bands: Vec<[f64; 2]> =
        committed["bands"].as_array().unwrap().iter().map(|b| serde_json::from_value(b["band_deg"].clone()).unwrap()).collect();
    let per_band = committed["per_band"].as_u64().unwrap() as usize;
    let rows = cross_check(&spec, mount, per_band, &bands, committed["seed"].as_u64().unwrap(), &|| {});
    let rerun = serde_json::to_value(summarize_cross_check(&rows, &bands)).unwrap();
    assert!(rerun == committed["bands"], "{}", regenerate_hint("results/crosscheck", "crosscheck --per-band 500 --out results/crosscheck"));
}

/// The committed reference leaderboards were scored on today's task definitions: a change to
/// what a task measures must come with a new task version (and new references), never
/// silently under the old id.
#[test]
fn the_reference_leaderboards_match_todays_task_definitions() {
    for id in ["sim-kinematic-v1", "sim-physics-v1"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("results/bench").join(id).join("summary.json");
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let task = graspbench::bench::Task::find(id).unwrap();
        assert_eq!(summary["task_hash"].as_str(), Some(task.hash().as_str()), "{id}: the definition changed; make {id} a new version");
    }
}

/// `git ARGS` in `dir`, its stdout; `None` when git is missing or fails.
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let o = std::process::Command::new("git").args(args).current_dir(dir).output().ok()?;
    o.status.success().then(|| String::from_utf8_lossy(&o.stdout).into_owned())
}

#[test]
fn the_main_job_leaves_a_fresh_clone_clean() {
    let dir = temp_dir("fresh-clone");
    let clone = dir.join("clone");
    if git(&dir, &["clone", "--quiet", root().to_str().unwrap(), clone.to_str().unwrap()]).is_none() {
        eprintln!("skipped: no git, or the source tree is not a repository");
        return;
    }
    // The paper job's simulation study, shortened, from the clone: it writes its default
    // folder, results/paper/sim, as `cargo run --release -- paper` does.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_graspbench"))
        .args(["paper", "sim", "--epochs", "2", "--interactions", "20", "--threads", "1"])
        .current_dir(&clone)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(clone.join("results/paper/sim/summary.json").is_file());
    assert_eq!(git(&clone, &["status", "--porcelain"]).unwrap(), "", "the run changed the checkout");
    // Every folder the paper job writes by default is ignored; the references are tracked elsewhere.
    for out in ["results/paper/sim", "results/paper/lab", "results/paper/perception", "results/paper/sim-physics"] {
        assert!(git(&clone, &["check-ignore", "-q", out]).is_some(), "{out} is not ignored");
    }
    let tracked = git(&clone, &["ls-files", "results/reference/sim/REPORT.md", "results/paper"]).unwrap();
    assert_eq!(tracked.trim(), "results/reference/sim/REPORT.md");
}
