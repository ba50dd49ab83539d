//! `graspbench submit` and `verify`: an honest bundle is accepted (and its unpacked run is
//! marked verified on the leaderboard); an edited summary.json, an edited trials.csv, a bundle
//! of another task version and bundles of a dirty or a different build are each refused with
//! a reason naming the part that failed.

use super::util::{graspbench, temp_dir, text};
use graspbench::run::{pack, unpack, verify, BinaryId, Bundle, Refusal, VerifyOptions};
use serde_json::Value;
use std::sync::OnceLock;

/// A small run (2 epochs × 30 interactions of two learners), packed, with its build declared
/// clean, and the verifier that build is (so the test does not depend on whether this
/// checkout has uncommitted changes: `verify` compares the two identities it is given).
fn honest() -> (Bundle, BinaryId) {
    static RUN: OnceLock<(Bundle, BinaryId)> = OnceLock::new();
    RUN.get_or_init(|| {
        let out = temp_dir("verify-run");
        let o = graspbench(&[
            "bench",
            "--task",
            "sim-kinematic-v1",
            "--epochs",
            "2",
            "--interactions",
            "30",
            "--learner",
            "ie_id3",
            "--learner",
            "random",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{:?}", text(&o));
        packed_clean(&out)
    })
    .clone()
}

fn edit_json(bundle: &mut Bundle, name: &str, edit: impl FnOnce(&mut Value)) {
    let mut value: Value = serde_json::from_str(&bundle.files[name]).unwrap();
    edit(&mut value);
    bundle.files.insert(name.to_string(), serde_json::to_string_pretty(&value).unwrap());
}

fn refusal(bundle: &Bundle, verifier: &BinaryId) -> Refusal {
    let options = VerifyOptions { epochs_per_learner: 3, verifier: verifier.clone() };
    verify(bundle, &options).unwrap().expect_err("the bundle must be refused")
}

#[test]
fn an_honest_bundle_is_accepted_and_its_run_ranks_as_verified() {
    let (bundle, verifier) = honest();
    let options = VerifyOptions { epochs_per_learner: 3, verifier: verifier.clone() };
    let accepted = verify(&bundle, &options).unwrap().unwrap_or_else(|r| panic!("refused: {r}"));
    assert_eq!(accepted.rerun.len(), 4, "both epochs of both learners: {:?}", accepted.rerun);
    assert_eq!(accepted.bundle_hash, bundle.hash());
    let dir = temp_dir("verify-unpacked");
    let run = dir.join("run");
    unpack(&bundle, &accepted, &run, &verifier).unwrap();
    let board = graspbench::report::leaderboard(std::slice::from_ref(&run)).unwrap();
    assert!(board.rows.iter().all(|r| r.verified), "{:?}", board.rows);
    let json = serde_json::to_value(&board).unwrap();
    assert_eq!(json["rows"][0]["verified"], Value::Bool(true));
    // An edit after verification unmarks the run.
    let summary = std::fs::read_to_string(run.join("summary.json")).unwrap();
    std::fs::write(run.join("summary.json"), summary.replacen("\"wall_s\"", "\"wall_s\" ", 1)).unwrap();
    let board = graspbench::report::leaderboard(&[run]).unwrap();
    assert!(board.rows.iter().all(|r| !r.verified));
}

#[test]
fn an_edited_summary_is_refused_naming_summary_json() {
    let (mut bundle, verifier) = honest();
    edit_json(&mut bundle, "summary.json", |s| {
        let m = s["learners"]["random"]["mean_hit_rate"].as_f64().unwrap();
        s["learners"]["random"]["mean_hit_rate"] = (m + 0.1).into();
    });
    let r = refusal(&bundle, &verifier);
    assert_eq!(r.part, "summary.json", "{r}");
    assert!(r.reason.contains("`random`") && r.reason.contains("mean hit rate"), "{r}");
    // Consistent edits (one epoch's hit rate and the mean with it) are caught by the re-run.
    let (mut bundle, _) = honest();
    edit_json(&mut bundle, "summary.json", |s| {
        let l = &mut s["learners"]["ie_id3"];
        let (a, b) = (l["per_epoch_hit_rate"][0].as_f64().unwrap() + 0.2, l["per_epoch_hit_rate"][1].as_f64().unwrap());
        l["per_epoch_hit_rate"][0] = a.into();
        l["mean_hit_rate"] = ((a + b) / 2.0).into();
        let ci = graspbench::experiment::mean_ci95(&[a, b]);
        l["hit_rate_ci95"] = serde_json::json!(ci);
    });
    let r = refusal(&bundle, &verifier);
    assert_eq!(r.part, "summary.json", "{r}");
    assert!(r.reason.contains("epoch 0") && r.reason.contains("re-run"), "{r}");
}

#[test]
fn an_edited_trials_log_is_refused_naming_trials_csv() {
    let (mut bundle, verifier) = honest();
    let csv = bundle.files["trials.csv"].clone();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let success = lines[0].split(',').position(|h| h == "success").unwrap();
    let mut fields: Vec<String> = lines[1].split(',').map(String::from).collect();
    fields[success] = if fields[success] == "1" { "0".into() } else { "1".into() };
    lines[1] = fields.join(",");
    bundle.files.insert("trials.csv".into(), lines.join("\n") + "\n");
    let r = refusal(&bundle, &verifier);
    assert_eq!(r.part, "trials.csv", "{r}");
    assert!(r.reason.contains("re-run gives"), "{r}");
}

#[test]
fn a_bundle_of_another_task_version_is_refused_naming_task_json() {
    let (mut bundle, verifier) = honest();
    edit_json(&mut bundle, "task.json", |t| t["study"]["protocol"]["successes_to_retire"] = 4.into());
    let task: graspbench::experiment::Task = serde_json::from_str(&bundle.files["task.json"]).unwrap();
    edit_json(&mut bundle, "summary.json", |s| s["task_hash"] = task.hash().into());
    let r = refusal(&bundle, &verifier);
    assert_eq!(r.part, "task.json", "{r}");
    assert!(r.reason.contains("another version of task sim-kinematic-v1"), "{r}");
}

#[test]
fn bundles_of_a_dirty_or_a_different_build_are_refused_naming_the_manifest() {
    let (mut dirty, verifier) = honest();
    edit_json(&mut dirty, "manifest.json", |m| m["dirty"] = Value::Bool(true));
    let r = refusal(&dirty, &verifier);
    assert_eq!(r.part, "manifest.json", "{r}");
    assert!(r.reason.contains("dirty build"), "{r}");

    let (mut other, _) = honest();
    let commit = "0".repeat(40);
    edit_json(&mut other, "manifest.json", |m| m["commit"] = commit.clone().into());
    edit_json(&mut other, "summary.json", |s| s["commit"] = commit.clone().into());
    let r = refusal(&other, &verifier);
    assert_eq!(r.part, "manifest.json", "{r}");
    assert!(r.reason.contains("a different build") && r.reason.contains(&commit), "{r}");
}

#[test]
fn submit_and_verify_through_the_binary_refuse_a_forged_build_with_exit_status_one() {
    let (mut bundle, _) = honest();
    edit_json(&mut bundle, "manifest.json", |m| m["commit"] = "1".repeat(40).into());
    let dir = temp_dir("verify-cli");
    let path = dir.join("forged.json");
    std::fs::write(&path, bundle.to_bytes()).unwrap();
    let o = graspbench(&["verify", path.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("refused") && err.contains("manifest.json"), "{err}");
    let out = dir.join("bundle.json");
    let run = temp_dir("verify-cli-run");
    let o = graspbench(&[
        "bench",
        "--task",
        "sim-kinematic-v1",
        "--epochs",
        "1",
        "--interactions",
        "10",
        "--learner",
        "random",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let o = graspbench(&["submit", run.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    let read = Bundle::read(&out).unwrap();
    assert_eq!(read.learners[0].key, "random");
    assert_eq!(read.files.len(), 4);
}

/// The run at `out` packed, its build declared clean, with the verifier that build is.
fn packed_clean(out: &std::path::Path) -> (Bundle, BinaryId) {
    let mut bundle = pack(out).unwrap();
    edit_json(&mut bundle, "manifest.json", |m| m["dirty"] = Value::Bool(false));
    let manifest: Value = serde_json::from_str(&bundle.files["manifest.json"]).unwrap();
    let verifier = BinaryId {
        crate_version: manifest["crate_version"].as_str().unwrap().to_string(),
        commit: manifest["commit"].as_str().map(String::from),
        dirty: Some(false),
    };
    (bundle, verifier)
}

#[test]
fn a_laboratory_bundle_is_verified_by_re_running_a_sample_of_its_runs() {
    let out = temp_dir("verify-lab");
    let o = graspbench(&[
        "bench",
        "--task",
        "lab-v1",
        "--epochs",
        "1",
        "--interactions",
        "2",
        "--learner",
        "random",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let (bundle, verifier) = packed_clean(&out);
    let options = VerifyOptions { epochs_per_learner: 2, verifier: verifier.clone() };
    let accepted = verify(&bundle, &options).unwrap().unwrap_or_else(|r| panic!("refused: {r}"));
    assert_eq!(accepted.rerun.len(), 2, "two of the six runs (one per object) re-ran: {:?}", accepted.rerun);

    // A trial of a re-run object edited (its success flipped) is caught by the re-run.
    let task: graspbench::experiment::Task = serde_json::from_str(&bundle.files["task.json"]).unwrap();
    let graspbench::experiment::TaskStudy::Lab { objects, .. } = &task.study else { panic!("a laboratory task") };
    let object = &objects[accepted.rerun[0].1 as usize];
    let mut forged = bundle.clone();
    let csv = forged.files["trials.csv"].clone();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let (c_object, c_success) = (header.iter().position(|h| *h == "object").unwrap(), header.iter().position(|h| *h == "success").unwrap());
    let row = lines.iter().position(|l| l.split(',').nth(c_object) == Some(object.as_str())).unwrap();
    let mut fields: Vec<String> = lines[row].split(',').map(String::from).collect();
    fields[c_success] = if fields[c_success] == "true" { "false".into() } else { "true".into() };
    lines[row] = fields.join(",");
    forged.files.insert("trials.csv".into(), lines.join("\n") + "\n");
    // The sample follows the bundle's hash, which the edit moves: re-run all six runs, so the
    // edited one is among them whatever the sample would have been.
    let every_run = VerifyOptions { epochs_per_learner: 6, verifier };
    let r = verify(&forged, &every_run).unwrap().expect_err("an edited laboratory trial is refused");
    assert_eq!(r.part, "trials.csv", "{r}");
    assert!(r.reason.contains("re-run gives") && r.reason.contains("`random`"), "{r}");
}

#[test]
fn an_exec_learners_script_is_hashed_into_the_bundle_and_a_changed_script_is_refused_by_name() {
    let dir = temp_dir("verify-exec");
    let script = dir.join("learner.py");
    std::fs::copy(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/learners/trivial.py"), &script).unwrap();
    let spec = format!("exec:python3 {}", script.display());
    let out = dir.join("run");
    let args = [
        "bench",
        "--task",
        "sim-kinematic-v1",
        "--epochs",
        "1",
        "--interactions",
        "10",
        "--learner",
        &spec,
        "--out",
        out.to_str().unwrap(),
    ];
    let o = graspbench(&args);
    assert!(o.status.success(), "{:?}", text(&o));
    let (bundle, verifier) = packed_clean(&out);
    let script_name = script.display().to_string();
    let hash = blake3::hash(&std::fs::read(&script).unwrap()).to_hex().to_string();
    assert_eq!(bundle.learners[0].files.get(&script_name), Some(&hash), "the script's blake3 is in the bundle: {:?}", bundle.learners);
    let options = VerifyOptions { epochs_per_learner: 1, verifier };
    verify(&bundle, &options).unwrap().unwrap_or_else(|r| panic!("refused: {r}"));

    // The bundle's identity covers the script: a different script is a different bundle.
    let mut other = bundle.clone();
    other.learners[0].files.insert(script_name.clone(), "0".repeat(64));
    assert_ne!(other.hash(), bundle.hash());

    // The script changed after submission: verification fails naming the file.
    std::fs::write(&script, std::fs::read_to_string(&script).unwrap() + "# changed\n").unwrap();
    let r = verify(&bundle, &options).unwrap().expect_err("a changed learner script is refused");
    assert_eq!(r.part, format!("learner {}", bundle.learners[0].key), "{r}");
    assert!(r.reason.contains(&script_name) && r.reason.contains("not the one submitted"), "{r}");
}
