//! The command line as a user meets it: help, the tree command and its bad input, a small
//! simulation run and redrawing its figures.

use super::util::{graspbench, temp_dir, text};
use std::fs;

#[test]
fn help_is_available_at_every_level() {
    for args in [vec!["--help"], vec!["paper", "--help"], vec!["paper", "sim", "--help"], vec!["tree", "--help"], vec!["figures", "--help"]]
    {
        let o = graspbench(&args);
        assert!(o.status.success(), "{args:?}");
        assert!(text(&o).0.contains("Usage"), "{args:?}");
    }
}

#[test]
fn tree_fits_and_scores_a_csv() {
    let dir = temp_dir("tree-ok");
    let train = dir.join("train.csv");
    let test = dir.join("test.csv");
    let rows: String = (0..40).map(|i| format!("{},{},{}\n", i, (i * 7) % 5, u8::from(i >= 20))).collect();
    fs::write(&train, format!("x,noise,y\n{rows}")).unwrap();
    fs::write(&test, "x,noise,y\n1,0,0\n30,1,1\n").unwrap();
    let o = graspbench(&["tree", "--train", train.to_str().unwrap(), "--label", "y", "--test", test.to_str().unwrap(), "--json"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["n_leaves"], 2);
    assert_eq!(v["depth"], 1);
    assert_eq!(v["train_accuracy"], 1.0);
    assert_eq!(v["test_accuracy"], 1.0);
    assert_eq!(v["tree"]["attribute"], "x");
    assert_eq!(v["tree"]["threshold"], 19.5);
    assert_eq!(v["tree"]["left"]["intervals"]["x"], serde_json::json!([null, 19.5]));

    let o = graspbench(&["tree", "--train", train.to_str().unwrap(), "--label", "y"]);
    assert!(o.status.success());
    assert!(text(&o).0.contains("x <= 19.5"), "{}", text(&o).0);
}

#[test]
fn tree_bad_input_is_one_clear_line() {
    let dir = temp_dir("tree-bad");
    let cases = [
        ("nolabel.csv", "a,b\n1,2\n", "nolabel.csv: line 1, column 'y': no such column"),
        ("text.csv", "a,y\n1,0\nabc,1\n", "text.csv: line 3, column 'a': 'abc' is not a number"),
        ("empty.csv", "", "empty.csv: empty file"),
        ("nan.csv", "a,y\n1,0\nNaN,1\n", "nan.csv: line 3, column 'a': 'NaN' is not a finite number"),
        ("label.csv", "a,y\n1,0\n2,7\n", "label.csv: line 3, column 'y': label '7' is not 0 or 1"),
        ("ragged.csv", "a,y\n1,0\n2\n", "ragged.csv: line 3: 1 fields where the header has 2"),
    ];
    for (name, body, expected) in cases {
        let path = dir.join(name);
        fs::write(&path, body).unwrap();
        let o = graspbench(&["tree", "--train", path.to_str().unwrap(), "--label", "y"]);
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: one line: {err}");
        assert!(err.contains(expected), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    let missing = dir.join("missing.csv");
    let o = graspbench(&["tree", "--train", missing.to_str().unwrap(), "--label", "y"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("missing.csv"));
}

#[test]
fn small_sim_run_writes_a_complete_folder_and_redraws() {
    let dir = temp_dir("sim");
    let out = dir.join("run");
    let o = graspbench(&[
        "paper",
        "sim",
        "--epochs",
        "4",
        "--interactions",
        "60",
        "--classification-window",
        "50",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (stdout, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(stdout.contains("IE-ID3 / open loop mean hit rate"), "{stdout}");
    for f in ["trials.csv", "summary.json", "manifest.json", "REPORT.md", "fig12_hit_rate.svg", "fig16_classification.png"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let summary: serde_json::Value = serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for learner in ["ie_id3", "open_loop", "random"] {
        assert!(summary[learner]["mean_hit_rate"].is_f64(), "{learner}");
        assert_eq!(summary[learner]["hit_rate"].as_array().unwrap().len(), 60);
        assert_eq!(summary[learner]["cumulative_successes"].as_array().unwrap().len(), 60);
    }
    for key in ["classification", "classification_independent"] {
        assert!(summary[key]["mean_ie_id3"].is_f64() && summary[key]["mean_open_loop"].is_f64(), "{key}");
        assert_eq!(summary[key]["ci99"].as_array().unwrap().len(), 2);
    }
    assert_eq!(summary["oracle_reading"], "rz-rx-w");
    assert!(summary["wall_s"].as_f64().unwrap() > 0.0);
    let manifest: serde_json::Value = serde_json::from_str(&fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["seed"], 1);
    assert_eq!(manifest["config"]["epochs"], 4);
    assert!(manifest["crate_version"].is_string());
    // No partial folders left beside the run.
    let leftovers: Vec<_> = fs::read_dir(&dir).unwrap().flatten().filter(|e| e.file_name().to_string_lossy().starts_with('.')).collect();
    assert!(leftovers.is_empty());
    // The trial log is valid input to `tree`.
    let o = graspbench(&[
        "tree",
        "--train",
        out.join("trials.csv").to_str().unwrap(),
        "--label",
        "success",
        "--filter",
        "learner=ie_id3",
        "--filter",
        "role=learn",
        "--features",
        "h_mm,w_mm,l_mm,theta_deg,phi_deg",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o).1);
    // Figures regenerate from the files alone.
    fs::remove_file(out.join("fig12_hit_rate.svg")).unwrap();
    let o = graspbench(&["figures", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o).1);
    assert!(out.join("fig12_hit_rate.svg").is_file());
}

#[test]
fn a_sim_report_of_any_learners_has_each_in_every_table_and_no_nan() {
    let dir = temp_dir("sim-any-learners");
    let out = dir.join("run");
    let args = ["paper", "sim", "--learners", "ie_id3,kernel_beta,random", "--epochs", "3", "--interactions", "40", "--out"];
    let o = graspbench(&[&args[..], &[out.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", text(&o).1);
    let md = fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(!md.contains("NaN") && !md.contains("open loop |") && !md.contains("IE-ID3 > open loop > random"), "{md}");
    let header = md.lines().find(|l| l.starts_with("| interaction |")).expect("a cumulative table");
    assert_eq!(header, "| interaction | IE-ID3 | random | kernel_beta |");
    for name in ["IE-ID3", "random", "kernel_beta"] {
        assert!(md.lines().any(|l| l.starts_with(&format!("| {name} mean hit rate |"))), "{name} has no hit-rate row:\n{md}");
        let test_row =
            md.lines().find(|l| l.starts_with(&format!("| {name} | "))).unwrap_or_else(|| panic!("{name} has no test row:\n{md}"));
        assert_eq!(test_row.matches(" [").count(), 3, "{test_row}");
    }
    assert!(md.contains("open loop did not run here"), "{md}");
    // A folder without its trials (as the committed references are) gets its report back.
    fs::remove_file(out.join("trials.csv")).unwrap();
    fs::write(out.join("REPORT.md"), "stale").unwrap();
    let o = graspbench(&["figures", "--report-only", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o).1);
    assert_eq!(fs::read_to_string(out.join("REPORT.md")).unwrap(), md);
}

#[test]
fn bad_sim_parameters_are_refused() {
    let dir = temp_dir("sim-bad");
    let out = dir.join("run");
    let o = graspbench(&["paper", "sim", "--epochs", "0", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("epochs"), "{}", text(&o).1);
    assert!(!out.exists());
    let o = graspbench(&["paper", "sim", "--ie-alpha", "1.5", "--epochs", "1", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("ie_alpha"));
}

#[test]
fn trial_prints_the_interface_fields() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml");
    let o = graspbench(&["trial", "--scene", scene, "--object", "box:40x60x100", "--theta", "0", "--phi", "0", "--json", "--repeat", "2"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["outcome"], "Success");
    assert_eq!(v["finger_forces_n"].as_array().unwrap().len(), 2);
    for key in ["lift_m", "slip_m", "sim_s", "wall_ms", "median_wall_ms", "trials_per_s"] {
        assert!(v[key].is_f64(), "{key}: {v}");
    }
    let o = graspbench(&["trial", "--scene", scene, "--object", "box:40x60x100", "--theta", "90"]);
    assert!(o.status.success());
    assert!(text(&o).0.contains("ApproachCollision"), "{}", text(&o).0);
}

#[test]
fn trial_bad_input_is_one_clear_line() {
    let dir = temp_dir("trial-bad");
    let bad = dir.join("typo.toml");
    let text_ok = fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml")).unwrap();
    fs::write(&bad, text_ok.replace("lift_height_m", "lift_hieght_m")).unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["trial", "--scene", bad.to_str().unwrap()], "typo.toml: line"),
        (vec!["trial", "--scene", "no/such/scene.toml"], "no/such/scene.toml"),
        (vec!["trial", "--scene", scene, "--object", "no_such_object"], "--object: object 'no_such_object': not a primitive"),
        (vec!["trial", "--scene", scene, "--object", "cube:40"], "--object: object 'cube:40': unknown primitive 'cube'"),
        (vec!["trial", "--scene", scene, "--object", "no/such/mesh.stl"], "no such file (no/such/mesh.stl)"),
        (vec!["trial", "--scene", scene, "--object", "box:40x60"], "has 2 sizes"),
    ];
    for (args, expected) in cases {
        let o = graspbench(&args);
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

/// The shared flag groups (src/cli/flags.rs) appear in every command that takes them, with
/// one name, one default and one help text.
#[test]
fn shared_flag_groups_read_the_same_in_every_command() {
    let help = |args: &[&str]| {
        let o = graspbench(&[args, &["--help"]].concat());
        assert!(o.status.success(), "{args:?}");
        text(&o).0
    };
    for cmd in [&["paper"][..], &["paper", "sim"], &["paper", "lab"], &["crosscheck"]] {
        let h = help(cmd);
        for flag in
            ["--seed <SEED>", "Master seed of every random stream", "[default: 1]", "--threads <THREADS>", "Results do not depend on it"]
        {
            assert!(h.contains(flag), "{cmd:?} lacks {flag}:\n{h}");
        }
    }
    for cmd in [&["paper", "sim"][..], &["paper", "lab"], &["crosscheck"], &["trial"], &["scan"]] {
        let h = help(cmd);
        assert!(h.contains("--scene <SCENE>") && h.contains("else the copy built into graspbench"), "{cmd:?}:\n{h}");
    }
    for cmd in [&["trial"][..], &["scan"]] {
        let h = help(cmd);
        for flag in ["--object <OBJECT>", "--objects <DIR>", "a primitive box:HxWxL"] {
            assert!(h.contains(flag), "{cmd:?} lacks {flag}:\n{h}");
        }
    }
}

#[test]
fn a_recording_without_rerun_sdk_says_what_to_install_and_keeps_the_json() {
    // An interpreter that cannot exist stands for a machine without Python or rerun-sdk:
    // the replay's JSON and strip are written, the recording is refused in one clear line.
    let dir = temp_dir("rrd-no-python");
    let rrd = dir.join("t.rrd");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_graspbench"))
        .args(["trial", "--object", "box:40x60x100", "--replay", rrd.to_str().unwrap()])
        .env("GRASPBENCH_PYTHON", "/nonexistent/python3")
        .output()
        .unwrap();
    let (_, err) = text(&out);
    assert!(!out.status.success());
    assert!(err.contains(&format!("recording {}: cannot run the Python interpreter '/nonexistent/python3'", rrd.display())), "{err}");
    assert!(err.contains("pip install rerun-sdk==0.36.3"), "{err}");
    assert!(dir.join("t.json").is_file() && dir.join("t.svg").is_file() && !rrd.exists());
    let replay: serde_json::Value = serde_json::from_str(&fs::read_to_string(dir.join("t.json")).unwrap()).unwrap();
    assert_eq!(replay["kind"], "trial");
    assert_eq!(replay["report"]["outcome"], "Success");
    assert!(replay["frames"].as_array().unwrap().len() > 50 && !replay["meshes"].as_array().unwrap().is_empty());
}

#[test]
fn a_task_scene_exports_as_the_scene_file_the_task_runs_in() {
    use graspbench::experiment::Task;
    use graspbench::scene::SceneSpec;
    for id in ["sim-physics-v1", "lab-v1"] {
        let o = graspbench(&["scene", "export", "--task", id]);
        let (out, err) = text(&o);
        assert!(o.status.success(), "{id}: {err}");
        let parsed = SceneSpec::parse(&out, std::path::Path::new("exported.toml")).unwrap();
        assert_eq!(Some(&parsed), Task::find(id).unwrap().scene(), "{id}");
    }
    let o = graspbench(&["scene", "export", "--task", "sim-kinematic-v1"]);
    assert!(!o.status.success());
    assert!(text(&o).1.contains("kinematic"), "{}", text(&o).1);
    let o = graspbench(&["scene", "export", "--task", "no-such-task"]);
    assert!(!o.status.success());
    assert!(text(&o).1.contains("no-such-task"), "{}", text(&o).1);
}
