//! `graspbench bench` and `graspbench leaderboard` through the binary: the canonical score
//! file, a crashing learner that leaves the others complete, the refusal to rank different
//! task definitions, `--list`, and the paper's numbers unchanged through the benchmark path.

use super::util::{graspbench, temp_dir, text};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// The fixture learner that misbehaves on cue (see its docstring).
fn misbehave(args: &str) -> String {
    format!("exec:python3 {}/tests/fixtures/learners/misbehave.py {args}", env!("CARGO_MANIFEST_DIR"))
}

/// Runs `bench --task sim-kinematic-v1 --epochs 2 --interactions 40` with `learners` into `out`.
fn bench(out: &Path, epochs: &str, learners: &[&str]) -> std::process::Output {
    let mut args = vec!["bench", "--task", "sim-kinematic-v1", "--epochs", epochs, "--interactions", "40", "--out", out.to_str().unwrap()];
    for l in learners {
        args.extend(["--learner", l]);
    }
    if learners.iter().any(|l| l.contains("misbehave.py")) {
        // The fixture picks its epoch from hello's `epoch`, which only a learner run without
        // isolation is told (tests/integration/isolation.rs tests the isolation itself).
        args.extend(["--learner-isolation", "none"]);
    }
    graspbench(&args)
}

fn summary(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn bench_writes_the_canonical_score_of_every_learner() {
    let dir = temp_dir("bench-scores");
    let o = bench(&dir.join("run"), "2", &["ie_id3", "random", "clairvoyant"]);
    assert!(o.status.success(), "{:?}", text(&o));
    let s = summary(&dir.join("run"));
    assert_eq!(s["task"], "sim-kinematic-v1");
    assert_eq!(s["task_hash"].as_str().unwrap().len(), 64);
    for name in ["ie_id3", "random", "clairvoyant"] {
        let l = &s["learners"][name];
        let mean = l["mean_hit_rate"].as_f64().unwrap();
        let ci: Vec<f64> = l["hit_rate_ci95"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert!(ci[0] <= mean && mean <= ci[1], "{name}: {mean} outside {ci:?}");
        // Checkpoints at or below 40 interactions are reported; the task's others are not.
        assert!(l["cumulative_successes"].as_array().unwrap().is_empty(), "{name}: {}", l["cumulative_successes"]);
        assert!(l["normalized_score"].is_number(), "{name}");
        assert_eq!(l["failed_epochs"], 0, "{name}");
    }
    assert_eq!(s["learners"]["random"]["normalized_score"].as_f64().unwrap(), 0.0);
    assert_eq!(s["learners"]["clairvoyant"]["normalized_score"].as_f64().unwrap(), 1.0);
}

#[test]
fn a_crashing_exec_learner_fails_the_run_and_leaves_the_others_complete() {
    let dir = temp_dir("bench-crash");
    let crashing = misbehave("crash 2 1");
    let o = bench(&dir.join("run"), "2", &["random", &crashing]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    // An exec: learner is keyed by the name its hello answer gives (the fixture's: misbehave).
    let line = "learner misbehave, epoch 1: op select: the learner crashed (exit status: 1)";
    assert!(err.contains(&format!("1 epochs failed (the first: {line})")), "{err}");
    let s = summary(&dir.join("run"));
    assert_eq!(s["learners"]["random"]["failed_epochs"], 0);
    assert!(s["learners"]["random"]["per_epoch_hit_rate"].as_array().unwrap().iter().all(Value::is_number));
    let failed = &s["learners"]["misbehave"];
    assert_eq!(failed["failed_epochs"], 1);
    assert_eq!(failed["failures"][0]["error"], line);
    assert!(failed["per_epoch_hit_rate"][0].is_number() && failed["per_epoch_hit_rate"][1].is_null());
    // The failed epoch counts, every interaction a failure: the mean is half the completed one's.
    let completed = failed["per_epoch_hit_rate"][0].as_f64().unwrap();
    assert_eq!(failed["mean_hit_rate"].as_f64().unwrap(), completed / 2.0);
    // The leaderboard names the failed epoch beside the score.
    let board = graspbench(&["leaderboard", dir.join("run").to_str().unwrap()]);
    assert!(text(&board).0.contains("1 of 2 epochs failed (scored 0)"), "{:?}", text(&board));
}

#[test]
fn a_one_epoch_run_gives_no_interval_and_no_verdict() {
    let dir = temp_dir("bench-one-epoch");
    assert!(bench(&dir.join("run"), "1", &["ie_id3", "random"]).status.success());
    let o = graspbench(&["leaderboard", dir.join("run").to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    let md = text(&o).0;
    assert!(md.contains("(one epoch: no interval)"), "{md}");
    assert!(md.contains("1 paired epochs: no interval and no verdict below two"), "{md}");
    for verdict in ["beats", "is behind", "not distinguishable"] {
        assert!(!md.contains(verdict), "{verdict}: {md}");
    }
}

#[test]
fn verdicts_rest_on_simultaneous_intervals_with_the_detectable_difference() {
    let dir = temp_dir("bench-simultaneous");
    assert!(bench(&dir.join("run"), "4", &["ie_id3", "random", "open_loop"]).status.success());
    let md = dir.join("board.md");
    assert!(graspbench(&["leaderboard", dir.join("run").to_str().unwrap(), "--out", md.to_str().unwrap()]).status.success());
    let json: Value = serde_json::from_str(&std::fs::read_to_string(md.with_extension("json")).unwrap()).unwrap();
    assert_eq!(json["comparisons"], 2);
    for row in json["rows"].as_array().unwrap().iter().filter(|r| r["learner"] != "ie_id3") {
        let plain: Vec<f64> = row["versus_ie_id3"][1].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let wide: Vec<f64> = row["versus_ie_id3_simultaneous"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert!(wide[0] < plain[0] && wide[1] > plain[1], "{row}");
    }
    let board = std::fs::read_to_string(&md).unwrap();
    assert!(board.contains("simultaneous 95% intervals over the 2 comparisons"), "{board}");
    assert!(board.contains("; detectable 0."), "{board}");
}

#[test]
fn leaderboard_refuses_runs_of_different_task_definitions() {
    let dir = temp_dir("bench-hashes");
    assert!(bench(&dir.join("a"), "2", &["random"]).status.success());
    assert!(bench(&dir.join("b"), "3", &["random"]).status.success());
    let (a, b) = (summary(&dir.join("a")), summary(&dir.join("b")));
    assert_ne!(a["task_hash"], b["task_hash"]);
    let o = graspbench(&["leaderboard", dir.join("a").to_str().unwrap(), dir.join("b").to_str().unwrap()]);
    assert!(!o.status.success());
    let (_, err) = text(&o);
    let expected = format!(
        "task sim-kinematic-v1 (hash {}) is not the task of the first run, sim-kinematic-v1 (hash {}); scores of different definitions are never ranked together",
        b["task_hash"].as_str().unwrap(),
        a["task_hash"].as_str().unwrap()
    );
    assert!(err.contains(&expected), "{err}");
    // One definition ranks fine.
    let o = graspbench(&["leaderboard", dir.join("a").to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    assert!(text(&o).0.contains("| 1 | `random` |"), "{:?}", text(&o));
}

/// A summary whose scores do not follow from its own per-epoch hit rates (a mean edited by
/// hand) is not ranked: the leaderboard names the file and the learner.
#[test]
fn leaderboard_refuses_a_summary_whose_scores_do_not_follow_from_its_epochs() {
    let dir = temp_dir("bench-forged");
    let run = dir.join("run");
    assert!(bench(&run, "2", &["random"]).status.success());
    let mut forged = summary(&run);
    forged["learners"]["random"]["mean_hit_rate"] = 0.99.into();
    std::fs::write(run.join("summary.json"), serde_json::to_string_pretty(&forged).unwrap()).unwrap();
    let o = graspbench(&["leaderboard", run.to_str().unwrap()]);
    assert!(!o.status.success());
    let (_, err) = text(&o);
    assert!(err.contains("summary.json") && err.contains("learner `random`: mean hit rate 0.99 is not the mean"), "{err}");
    assert!(err.contains("not ranked"), "{err}");
}

#[test]
fn bench_list_prints_the_tasks_and_the_built_ins() {
    let o = graspbench(&["bench", "--list"]);
    assert!(o.status.success());
    let (out, _) = text(&o);
    for name in ["sim-kinematic-v1", "sim-physics-v1", "sim-physics-v2", "objects-procedural-v2", "objects-pybullet-v2", "lab-v1", "ie_id3"]
    {
        assert!(out.contains(name), "{name} missing from:\n{out}");
    }
    assert!(out.contains("thompson_tree") && out.contains("clairvoyant"), "{out}");
}

#[test]
fn a_shipped_suite_task_without_its_folder_says_how_to_build_it() {
    // The suites' meshes are not committed: where the folder is missing, the exact command.
    let dir = temp_dir("bench-no-suite");
    for (task, script) in [("objects-procedural-v2", "scripts/procedural-suite"), ("objects-pybullet-v2", "scripts/pybullet-suite")] {
        let out = dir.join(task);
        let o = Command::new(env!("CARGO_BIN_EXE_graspbench"))
            .args(["bench", "--task", task, "--learner", "random", "--epochs", "1", "--interactions", "2", "--out", out.to_str().unwrap()])
            .current_dir(&dir)
            .output()
            .unwrap();
        let (_, err) = text(&o);
        assert!(!o.status.success(), "{task} ran without its suite");
        assert!(err.contains(&format!("build it with `{script}`")) && err.contains("objects.folder"), "{task}: {err}");
    }
}

#[test]
fn bench_reproduces_paper_sim_hit_rates_exactly() {
    let dir = temp_dir("bench-paper");
    let o = graspbench(&["paper", "sim", "--epochs", "3", "--out", dir.join("paper").to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    let out = dir.join("bench");
    let args = ["bench", "--task", "sim-kinematic-v1", "--epochs", "3", "--out", out.to_str().unwrap()];
    let o = graspbench(&[&args[..], &["--learner", "ie_id3", "--learner", "open_loop", "--learner", "random"]].concat());
    assert!(o.status.success(), "{:?}", text(&o));
    let (paper, bench) = (summary(&dir.join("paper")), summary(&out));
    for name in ["ie_id3", "open_loop", "random"] {
        let p = paper[name]["mean_hit_rate"].as_f64().unwrap();
        let b = bench["learners"][name]["mean_hit_rate"].as_f64().unwrap();
        assert_eq!(p.to_bits(), b.to_bits(), "{name}: paper sim {p}, bench {b}");
    }
}

#[test]
fn lab_v1_runs_any_learner_on_the_six_objects() {
    let dir = temp_dir("bench-lab");
    let out = dir.join("run");
    let args = ["bench", "--task", "lab-v1", "--epochs", "1", "--interactions", "3", "--learner", "random", "--out", out.to_str().unwrap()];
    let o = graspbench(&args);
    assert!(o.status.success(), "{:?}", text(&o));
    let s = summary(&out);
    assert_eq!((s["task"].as_str(), s["epochs"].as_u64()), (Some("lab-v1"), Some(6)));
    let random = &s["learners"]["random"];
    assert_eq!(random["per_epoch_hit_rate"].as_array().unwrap().len(), 6);
    assert_eq!(random["failed_epochs"], 0);
    // One row per trial: 6 objects × 1 run × 3 trials, each object's name in its rows.
    let trials = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    assert_eq!(trials.lines().count(), 1 + 18, "{trials}");
    for name in ["balsa_block", "eraser", "flashlight", "spool", "screwdriver", "stapler"] {
        assert_eq!(trials.lines().filter(|l| l.starts_with(&format!("{name},"))).count(), 3, "{name}");
    }
}

#[test]
fn resume_reruns_only_the_epochs_that_failed() {
    let dir = temp_dir("bench-resume");
    let out = dir.join("run");
    let marker = dir.join("crashed-once");
    let flaky = misbehave("crash_once 2 1");
    // Without isolation: the fixture's marker lives outside any sandboxed working folder.
    let args = [
        "bench",
        "--task",
        "sim-kinematic-v1",
        "--epochs",
        "2",
        "--interactions",
        "40",
        "--learner-isolation",
        "none",
        "--out",
        out.to_str().unwrap(),
    ];
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_graspbench"))
            .args(args)
            .args(["--learner", "random", "--learner", &flaky])
            .args(extra)
            .env("MISBEHAVE_MARKER", &marker)
            .output()
            .unwrap()
    };
    let first = run(&[]);
    assert!(!first.status.success());
    assert!(text(&first).1.contains("rerun the same command with --resume to run only those"), "{:?}", text(&first));
    let before = summary(&out);
    assert_eq!(before["learners"]["misbehave"]["failed_epochs"], 1);

    let second = run(&["--resume"]);
    assert!(second.status.success(), "{:?}", text(&second));
    assert!(text(&second).0.contains("3 epochs resumed from the checkpoint"), "{:?}", text(&second));
    let after = summary(&out);
    assert_eq!(after["resumed_epochs"], 3);
    assert_eq!(after["learners"]["misbehave"]["failed_epochs"], 0);
    // The random learner's own results are unchanged (what is derived from the other
    // learner's, the probability of improvement over it, follows that learner's scores).
    for field in ["per_epoch_hit_rate", "mean_hit_rate", "hit_rate_ci95"] {
        assert_eq!(after["learners"]["random"][field], before["learners"]["random"][field], "{field}");
    }
    // The completed run leaves no checkpoint behind; a changed configuration is refused.
    assert!(!dir.join(".run.resume").exists());
    let fresh = graspbench(&[&args[..], &["--learner", "random", "--resume"]].concat());
    assert!(fresh.status.success(), "{:?}", text(&fresh));
}

#[test]
fn resume_refuses_a_checkpoint_of_another_configuration() {
    let dir = temp_dir("bench-resume-other");
    let out = dir.join("run");
    let o = bench(&out, "2", &["random", &misbehave("crash 2 1")]);
    assert!(!o.status.success());
    let mut args = vec!["bench", "--task", "sim-kinematic-v1", "--epochs", "3", "--interactions", "40", "--out", out.to_str().unwrap()];
    args.extend(["--learner", "random", "--resume"]);
    let o = graspbench(&args);
    assert!(!o.status.success());
    assert!(
        text(&o).1.contains("the checkpoint was made with another configuration (task definition, learners or graspbench version); run without --resume to start over"),
        "{:?}",
        text(&o)
    );
}

#[test]
fn leaderboard_writes_markdown_json_and_a_figure() {
    let dir = temp_dir("bench-board");
    assert!(bench(&dir.join("run"), "3", &["ie_id3", "open_loop", "random"]).status.success());
    let md = dir.join("board").join("LEADERBOARD.md");
    let o = graspbench(&["leaderboard", dir.join("run").to_str().unwrap(), "--out", md.to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    let table = std::fs::read_to_string(&md).unwrap();
    assert!(table.starts_with("# Leaderboard: sim-kinematic-v1"), "{table}");
    let json: Value = serde_json::from_str(&std::fs::read_to_string(md.with_extension("json")).unwrap()).unwrap();
    assert_eq!(json["task"], "sim-kinematic-v1");
    assert_eq!(json["rows"].as_array().unwrap().len(), 3);
    assert!(json["rows"][1]["versus_ie_id3"].is_array() || json["rows"][0]["versus_ie_id3"].is_array());
    for ext in ["svg", "png"] {
        assert!(std::fs::metadata(md.with_extension(ext)).unwrap().len() > 1000, "{ext}");
    }
}

/// A summary without its timing fields, which no two runs share.
fn untimed(mut s: Value) -> Value {
    for k in ["wall_s", "attempts_per_s", "resumed_epochs", "merged_shards"] {
        s.as_object_mut().unwrap().remove(k);
    }
    s
}

#[test]
fn shards_merge_into_exactly_the_unsharded_run() {
    let dir = temp_dir("bench-shards");
    let learners = ["ie_id3", "random"];
    assert!(bench(&dir.join("whole"), "3", &learners).status.success());
    let shard = |i: usize, out: &str| {
        let mut args = vec!["bench", "--task", "sim-kinematic-v1", "--epochs", "3", "--interactions", "40", "--threads", "1"];
        let (spec, path) = (format!("{i}/4"), dir.join(out));
        args.extend(["--shard", &spec, "--out", path.to_str().unwrap(), "--learner", "ie_id3", "--learner", "random"]);
        let o = graspbench(&args);
        assert!(o.status.success(), "{:?}", text(&o));
        path
    };
    let shards: Vec<_> = (0..4).map(|i| shard(i, &format!("s{i}"))).collect();
    let merged = dir.join("merged");
    let mut args = vec!["merge".to_string()];
    args.extend(shards.iter().rev().map(|p| p.to_str().unwrap().to_string()));
    args.extend(["--out".into(), merged.to_str().unwrap().into()]);
    let o = graspbench(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{:?}", text(&o));
    assert_eq!(untimed(summary(&merged)), untimed(summary(&dir.join("whole"))));
    // The merge says its wall time is summed over 4 shards; one process says nothing.
    assert_eq!((summary(&merged)["merged_shards"].as_u64(), summary(&dir.join("whole")).get("merged_shards")), (Some(4), None));
    let csv = |d: &Path| std::fs::read_to_string(d.join("trials.csv")).unwrap();
    assert_eq!(csv(&merged), csv(&dir.join("whole")));

    let merge = |dirs: &[&Path]| {
        let mut args: Vec<&str> = vec!["merge"];
        args.extend(dirs.iter().map(|d| d.to_str().unwrap()));
        let out = dir.join("bad");
        args.extend(["--out", out.to_str().unwrap()]);
        let o = graspbench(&args);
        assert!(!o.status.success());
        text(&o).1
    };
    let err = merge(&[&shards[0], &shards[1], &shards[3]]);
    assert!(err.contains("shard 2/4 is missing from the merge"), "{err}");
    let err = merge(&[&shards[0], &shards[1], &shards[1], &shards[2], &shards[3]]);
    assert!(err.contains("shard 1/4 is given twice"), "{err}");
    let foreign = dir.join("foreign");
    let mut args = vec!["bench", "--task", "sim-kinematic-v1", "--epochs", "2", "--interactions", "40", "--shard", "3/4"];
    args.extend(["--out", foreign.to_str().unwrap(), "--learner", "ie_id3", "--learner", "random"]);
    assert!(graspbench(&args).status.success());
    let err = merge(&[&shards[0], &shards[1], &shards[2], &foreign]);
    assert!(err.contains("is of another run than"), "{err}");
    // Job l1-e2 is the sixth of the list (learner-major), so shard 5 mod 4 = 1 holds it.
    std::fs::remove_file(shards[1].join("jobs").join("l1-e2.toml")).unwrap();
    let err = merge(&[&shards[0], &shards[1], &shards[2], &shards[3]]);
    assert!(err.contains("shard 1/4 lacks job l1-e2"), "{err}");
}

#[test]
fn a_resized_run_describes_its_own_size_and_says_it_cannot_rank_beside_the_reference() {
    let dir = temp_dir("bench-resized");
    let o = bench(&dir.join("run"), "2", &["random"]);
    assert!(o.status.success(), "{:?}", text(&o));
    let task: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("run").join("task.json")).unwrap()).unwrap();
    let description = task["description"].as_str().unwrap();
    assert_eq!(description, "the section 3.4 study: random boxes, the kinematic oracle, 2 epochs × 40 interactions");
    let (_, err) = text(&o);
    assert!(err.contains("is not the shipped definition (200 epochs × 300 interactions"), "{err}");
    assert!(err.contains("never beside the reference results of sim-kinematic-v1"), "{err}");
}

#[test]
fn leaderboard_of_two_folders_merges_a_learner_and_pairs_across_them() {
    let dir = temp_dir("bench-two-folders");
    let (a, b) = (dir.join("a"), dir.join("b"));
    assert!(bench(&a, "3", &["ie_id3", "random"]).status.success());
    assert!(bench(&b, "3", &["ie_id3", "open_loop"]).status.success());
    for (first, second) in [(&a, &b), (&b, &a)] {
        let md = dir.join(format!("board-{}.md", first.file_name().unwrap().to_str().unwrap()));
        let o = graspbench(&["leaderboard", first.to_str().unwrap(), second.to_str().unwrap(), "--out", md.to_str().unwrap()]);
        assert!(o.status.success(), "{:?}", text(&o));
        let json: Value = serde_json::from_str(&std::fs::read_to_string(md.with_extension("json")).unwrap()).unwrap();
        let rows = json["rows"].as_array().unwrap();
        let names: Vec<&str> = rows.iter().map(|r| r["learner"].as_str().unwrap()).collect();
        // IE-ID3 ran in both folders with the same results: one row, both folders named.
        assert_eq!(names.iter().filter(|n| **n == "ie_id3").count(), 1, "{names:?}");
        assert_eq!(names.len(), 3, "{names:?}");
        let row = |k: &str| rows.iter().find(|r| r["learner"] == k).unwrap();
        assert_eq!(row("ie_id3")["runs"].as_array().unwrap().len(), 2);
        // Each other learner is paired with IE-ID3 whichever folder either came from.
        for k in ["random", "open_loop"] {
            assert!(row(k)["versus_ie_id3"].is_array(), "{k}: {}", row(k));
        }
        // Every "—" of the ranking carries a footnote saying why (the aggregates' table below
        // it is issue 35's and not yet footnoted).
        let board = std::fs::read_to_string(&md).unwrap();
        let table = board.split("## Aggregates").next().unwrap().to_string();
        assert!(!table.contains("| — |"), "{table}");
        assert!(table.contains("— [1]") && table.contains("[1] no `clairvoyant` in these runs, so no range to normalise by."), "{table}");
        assert!(table.contains("the reference itself"), "{table}");
    }
}
