//! `--replay-dir` on the studies: recording changes no result (the run folder is byte for
//! byte the one without replays, timing aside); the files are the selected trials (in each
//! recorded job the first K whose outcome matches, read back from `trials.csv`); and the
//! selection is the same on 1 and 2 threads and in shards.

use crate::shards::assert_same_run;
use crate::util::{graspbench, temp_dir, text};
use graspbench::experiment::{LabStudy, SimStudy};
use graspbench::objects::TableObject;
use graspbench::oracle::{OracleSpec, Perception, ReplaySelection};
use graspbench::report::replays::{replay_stem, ReplayFormat};
use graspbench::run::{run_lab, run_lab_shard, run_sim, LabRunOptions, ReplayOptions, Shard, SimRunOptions};
use graspbench::scene::{Mount, Primitive, SceneSpec};
use graspbench::trial::OutcomeFilter;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Two runs of six trials per condition on a box, perceived truly (fast in a debug build).
fn lab() -> (LabStudy, Vec<TableObject>) {
    // True perception (fast) has no shape attributes, so the shape condition is off: the
    // paper's two conditions, jobs o0-c0-r* and o0-c1-r*.
    let study =
        LabStudy { runs: 2, trials: 6, window: 2, seed: 3, perception: Perception::Truth, shape_comparison: false, ..LabStudy::default() };
    let object = TableObject::shaped("box", Arc::new(Primitive::Box { h: 0.04, w: 0.05, l: 0.09 }));
    (study, vec![object])
}

fn replays(dir: PathBuf, first: usize, outcome: Option<OutcomeFilter>, runs: u32) -> ReplayOptions {
    ReplayOptions::new(dir, ReplaySelection { first, outcome }, runs, ReplayFormat::Json)
}

fn lab_options(out: PathBuf, threads: usize, replays: Option<ReplayOptions>) -> LabRunOptions {
    LabRunOptions { out, threads, resume: false, inputs: Default::default(), replays }
}

/// The rows of a CSV file as maps from column to value (no quoted fields in these files).
fn rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines.map(|l| header.iter().map(|h| h.to_string()).zip(l.split(',').map(String::from)).collect()).collect()
}

/// The file stems in `dir` with extension `ext`.
fn stems(dir: &Path, ext: &str) -> BTreeSet<String> {
    let Ok(entries) = std::fs::read_dir(dir) else { return BTreeSet::new() };
    entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect()
}

/// The laboratory replays `trials.csv` says the selection keeps: in each job of a run below
/// `runs`, the first `first` trials whose outcome `keeps`.
fn expected_lab(csv: &Path, first: usize, runs: u32, keeps: impl Fn(&str) -> bool) -> BTreeSet<String> {
    let mut per_job: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for r in rows(csv) {
        let run: u32 = r["run"].parse().unwrap();
        let condition = if r["condition"] == "ie_id3" { 0 } else { 1 };
        let job = format!("o0-c{condition}-r{run}");
        let kept = per_job.entry(job.clone()).or_default();
        if run < runs && keeps(&r["outcome"]) && kept.len() < first {
            kept.push(replay_stem(&job, r["trial"].parse().unwrap(), &r["outcome"]));
        }
    }
    per_job.into_values().flatten().collect()
}

#[test]
fn lab_replays_are_the_first_matching_trials_and_change_nothing() {
    let (study, objects) = lab();
    let spec = SceneSpec::embedded();
    let dir = temp_dir("replays-lab");
    let bare = run_lab(&study, &spec, &objects, &lab_options(dir.join("bare"), 2, None), &|| {}).unwrap();
    let csv = bare.path.join("trials.csv");

    // The first two trials of run 0 of each condition, whatever their outcome.
    let first = replays(dir.join("first"), 2, None, 1);
    let recorded = run_lab(&study, &spec, &objects, &lab_options(dir.join("recorded"), 1, Some(first.clone())), &|| {}).unwrap();
    assert_same_run(&bare.path, &recorded.path, "paper lab with --replay-dir");
    let want = expected_lab(&csv, 2, 1, |_| true);
    assert_eq!(want.len(), 4, "two conditions × two trials: {want:?}");
    assert_eq!(stems(&first.dir, "json"), want);
    assert_eq!(stems(&first.dir, "svg"), want);
    assert_eq!(first.written().len(), 8, "a JSON and an SVG per trial");

    // The first two failures of every run, on 1 and on 2 threads, and from two shards.
    let failure = Some(OutcomeFilter::Failure);
    let want = expected_lab(&csv, 2, 2, |o| o != "Success");
    assert!(!want.is_empty(), "the random condition fails some grasps");
    let mut seen = Vec::new();
    for threads in [1, 2] {
        let r = replays(dir.join(format!("failures-{threads}")), 2, failure, 2);
        let out = run_lab(&study, &spec, &objects, &lab_options(dir.join(format!("f{threads}")), threads, Some(r.clone())), &|| {});
        assert_same_run(&bare.path, &out.unwrap().path, &format!("paper lab, failures replayed on {threads} threads"));
        assert_eq!(stems(&r.dir, "json"), want, "{threads} threads");
        seen.push(r.dir);
    }
    let sharded = replays(dir.join("failures-sharded"), 2, failure, 2);
    for index in 0..2 {
        let options = lab_options(dir.join(format!("shard-{index}")), 1, Some(sharded.clone()));
        run_lab_shard(&study, &spec, &objects, &options, Shard { index, count: 2 }, &|| {}).unwrap();
    }
    assert_eq!(stems(&sharded.dir, "json"), want, "two shards into one folder");

    // A replay is the trial's, the same on any number of threads: identity, outcome, frames.
    let name = want.iter().next().unwrap();
    let read = |d: &Path| -> serde_json::Value {
        let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join(format!("{name}.json"))).unwrap()).unwrap();
        v["report"].as_object_mut().unwrap().remove("wall_ms");
        v
    };
    let (one, two) = (read(&seen[0]), read(&seen[1]));
    assert_eq!(one, two, "{name}: 1 vs 2 threads");
    assert_eq!(one, read(&sharded.dir), "{name}: sharded");
    assert_eq!(one["kind"], "trial");
    assert_eq!(one["trial"]["study"], "lab");
    assert_eq!(one["trial"]["object"], "box");
    assert_eq!(one["report"]["outcome"], one["trial"]["outcome"]);
    assert!(one["frames"].as_array().unwrap().len() > 10 && !one["meshes"].as_array().unwrap().is_empty());
}

#[test]
fn physics_sim_replays_are_the_first_rows_of_each_epoch_and_change_nothing() {
    let dir = temp_dir("replays-sim");
    let physics = OracleSpec::physics_at(SceneSpec::embedded(), Mount::Free, Perception::Truth);
    let study = SimStudy { epochs: 2, interactions: 2, classification_window: 2, oracle: physics, ..SimStudy::default() };
    let options = |out: &str, replays| SimRunOptions {
        out: dir.join(out),
        threads: 2,
        scatter_epochs: 1,
        objects: None,
        inputs: Default::default(),
        resume: false,
        replays,
    };
    let bare = run_sim(&study, &options("bare", None), &|| {}).unwrap();
    let r = replays(dir.join("replays"), 3, None, 1);
    let recorded = run_sim(&study, &options("recorded", Some(r.clone())), &|| {}).unwrap();
    assert_same_run(&bare.path, &recorded.path, "paper sim --oracle physics with --replay-dir");

    // Epoch 0 of each learner (l0, l1, l2): its first three rows of trials.csv.
    let mut want = BTreeSet::new();
    let mut index: BTreeMap<(String, String), u32> = BTreeMap::new();
    let learners: Vec<String> = study.learners.iter().map(|l| l.key().to_string()).collect();
    for row in rows(&bare.path.join("trials.csv")) {
        let k = index.entry((row["learner"].clone(), row["epoch"].clone())).or_default();
        if row["epoch"] == "0" && *k < 3 {
            let l = learners.iter().position(|n| *n == row["learner"]).unwrap();
            let success = row["success"] == "1";
            want.insert((format!("l{l}-e0-{k}"), success));
        }
        *k += 1;
    }
    let got: BTreeSet<(String, bool)> = stems(&r.dir, "json")
        .into_iter()
        .map(|s| {
            let (head, outcome) = s.rsplit_once('-').unwrap();
            (head.to_string(), outcome == "success")
        })
        .collect();
    assert_eq!(got, want, "the first three attempts of epoch 0, with their success");
}

#[test]
fn replay_flags_are_checked_before_a_study_runs() {
    let dir = temp_dir("replays-cli");
    let out = dir.join("sim").to_string_lossy().into_owned();
    let replay_dir = dir.join("replays").to_string_lossy().into_owned();
    let o = graspbench(&["paper", "sim", "--epochs", "1", "--interactions", "2", "--out", &out, "--replay-dir", &replay_dir]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("replay_dir") && err.contains("physics"), "{err}");
    let o = graspbench(&["paper", "lab", "--replay-dir", &replay_dir, "--replay-outcome", "teleported", "--out", &out]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("teleported") && err.contains("empty_close") && err.contains("failure"), "{err}");
    let o = graspbench(&["paper", "lab", "--replay-first", "2", "--out", &out]);
    assert!(!o.status.success(), "--replay-first without --replay-dir");
    assert!(!Path::new(&out).exists() && !Path::new(&replay_dir).exists(), "nothing ran");
}
