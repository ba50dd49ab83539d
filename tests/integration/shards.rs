//! Shards of every study (`paper sim` on either oracle, `paper lab`, `crosscheck`; `bench`
//! has its own test in bench.rs): for N = 1, 2, 3 and 7 the merge of the N shard folders is
//! byte for byte the unsharded run folder, timing aside; a shard killed mid-run and resumed
//! merges the same; and a merge names the shard that is missing, doubled, foreign or failed.

use crate::util::{graspbench, temp_dir, text};
use graspbench::experiment::{LabStudy, SimStudy};
use graspbench::objects::TableObject;
use graspbench::oracle::{OracleSpec, Perception};
use graspbench::run::{
    merge, run_crosscheck, run_crosscheck_shard, run_lab, run_lab_shard, run_sim, run_sim_shard, CrossCheckRunOptions, LabRunOptions,
    Shard, SimRunOptions,
};
use graspbench::scene::{Mount, Primitive, SceneSpec};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// The shard counts every study is merged from.
const COUNTS: [usize; 4] = [1, 2, 3, 7];

/// Fields that measure the machine or the command line, not the results.
const TIMING: [&str; 8] =
    ["wall_s", "attempts_per_s", "trials_per_s", "threads", "finished_unix_s", "command", "resumed_jobs", "merged_shards"];

fn untimed(value: Value) -> Value {
    match value {
        Value::Object(map) => {
            Value::Object(map.into_iter().filter(|(k, _)| !TIMING.contains(&k.as_str())).map(|(k, v)| (k, untimed(v))).collect())
        }
        Value::Array(items) => Value::Array(items.into_iter().map(untimed).collect()),
        other => other,
    }
}

/// Every file of a run folder, by relative path, with its timing taken out (JSON fields
/// above; the report's sentence with the wall time). Figures and CSV files stay as bytes.
fn contents(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let bytes = std::fs::read(&path).unwrap();
            let name = path.strip_prefix(dir).unwrap().to_path_buf();
            let kept = match path.extension().and_then(|e| e.to_str()) {
                Some("json") => serde_json::to_vec(&untimed(serde_json::from_slice(&bytes).unwrap())).unwrap(),
                Some("md") => {
                    String::from_utf8(bytes).unwrap().lines().filter(|l| !l.contains(" s wall")).collect::<Vec<_>>().join("\n").into_bytes()
                }
                _ => bytes,
            };
            out.insert(name, kept);
        }
    }
    out
}

/// Asserts that two run folders hold the same files with the same bytes, timing aside.
pub(crate) fn assert_same_run(whole: &Path, merged: &Path, what: &str) {
    let (a, b) = (contents(whole), contents(merged));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "{what}: the files differ");
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{what}: {} differs from the unsharded run's", name.display());
    }
    assert!(a.contains_key(Path::new("summary.json")), "{what}: no summary");
}

/// Runs shards 0..n into `dir/n-<i>` with `run_shard`, merges them into `dir/merged-n` and
/// compares with the unsharded run folder `whole`.
fn merge_matches(dir: &Path, whole: &Path, what: &str, run_shard: impl Fn(Shard, PathBuf)) {
    for n in COUNTS {
        let shards: Vec<PathBuf> = (0..n).map(|i| dir.join(format!("{n}-{i}"))).collect();
        for (i, out) in shards.iter().enumerate() {
            run_shard(Shard { index: i, count: n }, out.clone());
        }
        let merged = dir.join(format!("merged-{n}"));
        // Given in any order.
        let reversed: Vec<PathBuf> = shards.iter().rev().cloned().collect();
        merge(&reversed, &merged).unwrap_or_else(|e| panic!("{what}, {n} shards: {e}"));
        assert_same_run(whole, &merged, &format!("{what} from {n} shards"));
    }
}

fn sim_options(out: PathBuf, threads: usize, resume: bool) -> SimRunOptions {
    SimRunOptions { out, threads, scatter_epochs: 2, objects: None, inputs: Default::default(), resume, replays: None }
}

/// Three learners × three epochs of 30 interactions on the kinematic oracle.
fn small_sim() -> SimStudy {
    SimStudy { epochs: 3, interactions: 30, classification_window: 25, ..SimStudy::default() }
}

#[test]
fn kinematic_sim_shards_merge_into_the_unsharded_run() {
    let dir = temp_dir("shards-sim");
    let study = small_sim();
    let whole = run_sim(&study, &sim_options(dir.join("whole"), 2, false), &|| {}).unwrap().path;
    merge_matches(&dir, &whole, "paper sim", |shard, out| {
        run_sim_shard(&study, &sim_options(out, 1, false), shard, &|| {}).unwrap();
    });
}

#[test]
fn physics_sim_shards_merge_into_the_unsharded_run() {
    let dir = temp_dir("shards-sim-physics");
    let physics = OracleSpec::physics_at(SceneSpec::embedded(), Mount::Free, Perception::Truth);
    let study = SimStudy { epochs: 1, interactions: 3, classification_window: 3, oracle: physics, ..SimStudy::default() };
    let whole = run_sim(&study, &sim_options(dir.join("whole"), 2, false), &|| {}).unwrap().path;
    // Three jobs: seven shards leave four of them empty, which merge all the same.
    merge_matches(&dir, &whole, "paper sim --oracle physics", |shard, out| {
        run_sim_shard(&study, &sim_options(out, 1, false), shard, &|| {}).unwrap();
    });
}

/// One run of four trials per condition on a box, perceived truly (fast in a debug build;
/// true perception has no shape attributes, so no shape condition).
fn tiny_lab() -> (LabStudy, Vec<TableObject>) {
    let study =
        LabStudy { runs: 2, trials: 4, window: 2, seed: 7, perception: Perception::Truth, shape_comparison: false, ..LabStudy::default() };
    let object = TableObject::shaped("box", Arc::new(Primitive::Box { h: 0.04, w: 0.05, l: 0.09 }));
    (study, vec![object])
}

fn lab_options(out: PathBuf, resume: bool) -> LabRunOptions {
    LabRunOptions { out, threads: 1, resume, inputs: Default::default(), replays: None }
}

#[test]
fn lab_shards_merge_into_the_unsharded_run() {
    let dir = temp_dir("shards-lab");
    let (study, objects) = tiny_lab();
    let spec = SceneSpec::embedded();
    let whole = run_lab(&study, &spec, &objects, &lab_options(dir.join("whole"), false), &|| {}).unwrap().path;
    merge_matches(&dir, &whole, "paper lab", |shard, out| {
        run_lab_shard(&study, &spec, &objects, &lab_options(out, false), shard, &|| {}).unwrap();
    });
}

#[test]
fn lab_shards_with_the_shape_condition_merge_into_the_unsharded_run() {
    // Scanned, so the third condition (IE-ID3 with the shape attributes) runs: 3 jobs of 2 trials.
    let dir = temp_dir("shards-lab-shape");
    let study = LabStudy { runs: 1, trials: 2, window: 2, seed: 7, ..LabStudy::default() };
    let objects = vec![TableObject::shaped("box", Arc::new(Primitive::Box { h: 0.04, w: 0.05, l: 0.09 }))];
    let spec = SceneSpec::embedded();
    let whole = run_lab(&study, &spec, &objects, &lab_options(dir.join("whole"), false), &|| {}).unwrap();
    let shape = whole.summary.objects["box"].learning_shape.as_ref().expect("the shape condition ran");
    assert_eq!((shape.learner.as_str(), shape.per_run.len()), ("ie_id3_shape", 1));
    merge_matches(&dir, &whole.path, "paper lab with the shape condition", |shard, out| {
        run_lab_shard(&study, &spec, &objects, &lab_options(out, false), shard, &|| {}).unwrap();
    });
}

fn crosscheck_options(out: PathBuf, resume: bool) -> CrossCheckRunOptions {
    CrossCheckRunOptions { per_band: 2, mount: Mount::Free, seed: 3, threads: 1, out, scene_label: "embedded".into(), resume }
}

#[test]
fn crosscheck_shards_merge_into_the_unsharded_run() {
    let dir = temp_dir("shards-crosscheck");
    let spec = SceneSpec::embedded();
    let whole = run_crosscheck(&spec, &crosscheck_options(dir.join("whole"), false), &|| {}).unwrap().path;
    // rows.csv carries each trial's own wall time: compare everything else byte for byte.
    let strip_wall = |dir: &Path| {
        let text = std::fs::read_to_string(dir.join("rows.csv")).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let wall = header.iter().position(|h| *h == "wall_ms").expect("rows.csv has wall_ms");
        let kept: Vec<String> = text
            .lines()
            .map(|l| l.split(',').enumerate().filter(|(i, _)| *i != wall).map(|(_, c)| c).collect::<Vec<_>>().join(","))
            .collect();
        std::fs::write(dir.join("rows.csv"), kept.join("\n")).unwrap();
    };
    strip_wall(&whole);
    for n in COUNTS {
        let shards: Vec<PathBuf> = (0..n).map(|i| dir.join(format!("{n}-{i}"))).collect();
        for (i, out) in shards.iter().enumerate() {
            run_crosscheck_shard(&spec, &crosscheck_options(out.clone(), false), Shard { index: i, count: n }, &|| {}).unwrap();
        }
        let merged = dir.join(format!("merged-{n}"));
        merge(&shards, &merged).unwrap();
        strip_wall(&merged);
        assert_same_run(&whole, &merged, &format!("crosscheck from {n} shards"));
    }
}

#[test]
fn a_killed_shard_resumed_merges_into_the_unsharded_run() {
    let dir = temp_dir("shards-killed");
    let study = small_sim();
    let whole = run_sim(&study, &sim_options(dir.join("whole"), 1, false), &|| {}).unwrap().path;
    let shards: Vec<PathBuf> = (0..2).map(|i| dir.join(format!("s{i}"))).collect();
    run_sim_shard(&study, &sim_options(shards[0].clone(), 1, false), Shard { index: 0, count: 2 }, &|| {}).unwrap();
    // Shard 1/2 owns four epochs of 30 interactions; kill it in its third.
    let ticks = AtomicUsize::new(0);
    let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_sim_shard(&study, &sim_options(shards[1].clone(), 1, false), Shard { index: 1, count: 2 }, &|| {
            if ticks.fetch_add(1, Ordering::SeqCst) == 70 {
                panic!("simulated kill");
            }
        })
    }));
    assert!(killed.is_err());
    assert!(!shards[1].exists(), "no half-written shard folder");
    let checkpoint = dir.join(".s1.resume");
    let saved =
        std::fs::read_dir(&checkpoint).unwrap().filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with('l')).count();
    assert_eq!(saved, 2, "the two epochs that finished before the kill are checkpointed");
    // A merge without the killed shard names it.
    let err = merge(&shards[..1], &dir.join("early")).unwrap_err().to_string();
    assert!(err.contains("shard 1/2 is missing from the merge"), "{err}");
    // Resumed, it runs only the other two epochs (2 × 30 interactions, seen as progress).
    let resumed_ticks = AtomicUsize::new(0);
    run_sim_shard(&study, &sim_options(shards[1].clone(), 2, true), Shard { index: 1, count: 2 }, &|| {
        resumed_ticks.fetch_add(1, Ordering::SeqCst);
    })
    .unwrap();
    assert_eq!(resumed_ticks.load(Ordering::SeqCst), 4 * 30, "progress counts the loaded epochs too");
    assert!(!checkpoint.exists());
    merge(&shards, &dir.join("merged")).unwrap();
    assert_same_run(&whole, &dir.join("merged"), "a killed and resumed shard");
    // A resume of another configuration is refused.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_sim_shard(&study, &sim_options(dir.join("other"), 1, false), Shard { index: 0, count: 2 }, &|| panic!("simulated kill"))
    }));
    let other = SimStudy { seed: 2, ..small_sim() };
    let err =
        run_sim_shard(&other, &sim_options(dir.join("other"), 1, true), Shard { index: 0, count: 2 }, &|| {}).unwrap_err().to_string();
    assert!(err.contains(".other.resume") && err.contains("another configuration"), "{err}");
}

/// The fixture learner that misbehaves on cue (tests/fixtures/learners/misbehave.py).
fn misbehave(args: &str) -> String {
    format!("exec:python3 {}/tests/fixtures/learners/misbehave.py {args}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn cli_shards_of_paper_sim_merge_and_a_failed_job_reruns_with_resume() {
    let dir = temp_dir("shards-cli");
    let path = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let flaky = misbehave("crash_once 2 2");
    let sim = |extra: &[&str]| {
        let mut args = vec!["paper", "sim", "--epochs", "3", "--interactions", "20", "--threads", "1"];
        args.extend(["--learner", "random", "--learner", &flaky]);
        args.extend(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_graspbench"))
            .args(&args)
            .env("MISBEHAVE_MARKER", dir.join("marker"))
            .output()
            .expect("the binary runs")
    };
    // Shard 1/2 holds job l1-e2 (the sixth of six), in which the flaky learner crashes once.
    let first = sim(&["--shard", "1/2", "--out", &path("s1")]);
    let (out, err) = text(&first);
    assert!(!first.status.success(), "{out}\n{err}");
    assert!(out.contains("shard 1/2 of the simulation study: 2 jobs done, 1 failed"), "{out}");
    assert!(err.contains("rerun the same command with --resume"), "{err}");
    let s0 = sim(&["--shard", "0/2", "--out", &path("s0")]);
    assert!(s0.status.success(), "{:?}", text(&s0));
    // The merge refuses the failed job, naming its shard.
    let o = graspbench(&["merge", &path("s0"), &path("s1"), "--out", &path("early")]);
    let err = text(&o).1;
    assert!(!o.status.success() && err.contains("shard 1/2 failed job l1-e2") && err.contains("s1"), "{err}");
    // --resume reruns just that job; the merge is the unsharded run.
    let again = sim(&["--shard", "1/2", "--resume", "--out", &path("s1")]);
    assert!(again.status.success(), "{:?}", text(&again));
    assert!(text(&again).0.contains("3 jobs done, 0 failed"), "{:?}", text(&again));
    let o = graspbench(&["merge", &path("s1"), &path("s0"), "--out", &path("merged")]);
    assert!(o.status.success(), "{:?}", text(&o));
    let whole = sim(&["--out", &path("whole")]);
    assert!(whole.status.success(), "{:?}", text(&whole));
    assert_same_run(&dir.join("whole"), &dir.join("merged"), "paper sim through the CLI");

    // Shards that ran on different kinds of machine merge with a warning.
    let index = dir.join("s0").join("shard.json");
    let mut file: Value = serde_json::from_str(&std::fs::read_to_string(&index).unwrap()).unwrap();
    assert_eq!(file["machine"], graspbench::run::machine_type());
    file["machine"] = "riscv64".into();
    std::fs::write(&index, serde_json::to_string(&file).unwrap()).unwrap();
    let o = graspbench(&["merge", &path("s0"), &path("s1"), "--out", &path("mixed")]);
    let err = text(&o).1;
    assert!(o.status.success() && err.contains("warning: the shards ran on different kinds of machine: riscv64 (1 shards"), "{err}");
    assert_same_run(&dir.join("whole"), &dir.join("mixed"), "a merge across machine kinds");

    // Shards of another study, or of another configuration, are named.
    let lab = graspbench(&["crosscheck", "--per-band", "1", "--mount", "free", "--shard", "0/2", "--out", &path("c0")]);
    assert!(lab.status.success(), "{:?}", text(&lab));
    let o = graspbench(&["merge", &path("s0"), &path("c0"), "--out", &path("bad")]);
    let err = text(&o).1;
    assert!(!o.status.success() && err.contains("a shard of `crosscheck`, not of `paper sim`"), "{err}");
    let other = graspbench(&[
        "paper",
        "sim",
        "--epochs",
        "2",
        "--interactions",
        "20",
        "--learner",
        "random",
        "--shard",
        "1/2",
        "--out",
        &path("o1"),
    ]);
    assert!(other.status.success(), "{:?}", text(&other));
    let o = graspbench(&["merge", &path("s0"), &path("o1"), "--out", &path("bad")]);
    let err = text(&o).1;
    assert!(!o.status.success() && err.contains("is of another run than"), "{err}");
    // A shard folder that lost a job file is named.
    let job = std::fs::read_dir(dir.join("s0").join("jobs")).unwrap().next().unwrap().unwrap().path();
    std::fs::remove_file(&job).unwrap();
    let o = graspbench(&["merge", &path("s0"), &path("s1"), "--out", &path("bad")]);
    let err = text(&o).1;
    let name = job.file_stem().unwrap().to_str().unwrap();
    assert!(!o.status.success() && err.contains(&format!("shard 0/2 lacks job {name}")), "{err}");
}

#[test]
fn a_study_is_written_in_the_manifest_layout_whatever_its_oracle() {
    // The kinematic model under `oracle`; a physics study's scene, mount and perception under
    // `physics` beside the scene's kinematic model: the layout of the committed manifests.
    let kinematic = small_sim();
    let json = serde_json::to_value(&kinematic).unwrap();
    assert_eq!(json["oracle"]["span_mm"], 70.0);
    assert!(json.get("physics").is_none());
    let physics = OracleSpec::physics_at(SceneSpec::embedded(), Mount::Arm, Perception::Scan);
    let study = SimStudy { oracle: physics, ..small_sim() };
    let json = serde_json::to_value(&study).unwrap();
    assert_eq!(json["oracle"], serde_json::to_value(&kinematic).unwrap()["oracle"]);
    assert_eq!((json["physics"]["mount"].as_str(), json["physics"]["perception"].as_str()), (Some("arm"), Some("scan")));
    assert_eq!(json["physics"]["objects"], "random boxes of section 3.4");
    for s in [kinematic, study] {
        assert_eq!(serde_json::from_value::<SimStudy>(serde_json::to_value(&s).unwrap()).unwrap(), s);
    }
}

#[test]
fn a_shard_that_holds_another_shards_job_is_named() {
    let dir = temp_dir("shards-doubled-job");
    let study = SimStudy { epochs: 2, interactions: 10, classification_window: 10, ..SimStudy::default() };
    let shards: Vec<PathBuf> = (0..2).map(|i| dir.join(format!("s{i}"))).collect();
    for (i, out) in shards.iter().enumerate() {
        run_sim_shard(&study, &sim_options(out.clone(), 1, false), Shard { index: i, count: 2 }, &|| {}).unwrap();
    }
    // Job l0-e1 (position 1) is shard 1/2's; copy it into shard 0/2 as if it ran there too.
    let index = shards[0].join("shard.json");
    let mut file: Value = serde_json::from_str(&std::fs::read_to_string(&index).unwrap()).unwrap();
    file["done"].as_array_mut().unwrap().push("l0-e1".into());
    std::fs::write(&index, serde_json::to_string(&file).unwrap()).unwrap();
    std::fs::copy(shards[1].join("jobs/l0-e1.toml"), shards[0].join("jobs/l0-e1.toml")).unwrap();
    let err = merge(&shards, &dir.join("merged")).unwrap_err().to_string();
    assert!(err.contains("shard 0/2 holds job l0-e1, which is shard 1/2's") && err.contains("s0"), "{err}");
    // A job name the run does not have is named too.
    let done = file["done"].as_array_mut().unwrap();
    done.pop();
    done.push("l9-e9".into());
    std::fs::write(&index, serde_json::to_string(&file).unwrap()).unwrap();
    let err = merge(&shards, &dir.join("merged")).unwrap_err().to_string();
    assert!(err.contains("shard 0/2 holds job l9-e9, which is no job of this run"), "{err}");
    assert!(!dir.join("merged").exists(), "nothing written");
}
