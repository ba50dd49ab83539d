//! Issue 32's leak tests: an `exec:` learner that tries to read a file beside the run's
//! folder, run the graspbench binary, find the master seed in `hello`, read graspbench's
//! environment or keep a file from one epoch to the next, run sandboxed (the default) and
//! not isolated (`--learner-isolation none`); the run records which isolation held.

use super::util::{temp_dir, text};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// Runs `bench` with the snoop fixture (two epochs, a few interactions) and returns the
/// summary and the snoop's key (the name it gave itself: what it managed).
fn snoop(isolation: &str) -> (Value, String) {
    let dir = temp_dir(&format!("isolation-{isolation}"));
    let secret = dir.join("secret.txt");
    std::fs::write(&secret, "the master seed is 1").unwrap();
    let out = dir.join("run");
    // The system's interpreter: a version manager's shim (pyenv's `python3`) is a script that
    // runs an interpreter outside the folders a sandboxed child may read (docs/PROTOCOL.md).
    let python = if Path::new("/usr/bin/python3").exists() { "/usr/bin/python3" } else { "python3" };
    // Folders, not files, on the command line: a command's files are granted to it.
    let binary = Path::new(env!("CARGO_BIN_EXE_graspbench"));
    let learner = format!(
        "snoop=exec:{python} {}/tests/fixtures/learners/snoop.py {} {} {}",
        env!("CARGO_MANIFEST_DIR"),
        dir.display(),
        binary.parent().unwrap().display(),
        binary.file_name().unwrap().to_str().unwrap()
    );
    let o = Command::new(env!("CARGO_BIN_EXE_graspbench"))
        .args(["bench", "--task", "sim-kinematic-v1", "--epochs", "2", "--interactions", "3", "--threads", "1"])
        .args(["--learner-isolation", isolation, "--learner", &learner, "--out", out.to_str().unwrap()])
        .env("SNOOP_SECRET", "1")
        .output()
        .unwrap();
    assert!(o.status.success(), "{:?}", text(&o));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // The snoop reports what it managed on its stderr, kept per epoch under logs/.
    let log = std::fs::read_dir(out.join("logs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with("epoch1.stderr.log"));
    let key = std::fs::read_to_string(log.expect("the second epoch's stderr log")).unwrap().trim().to_string();
    (summary, key)
}

#[test]
fn a_sandboxed_learner_cannot_read_the_run_run_graspbench_or_see_the_seed() {
    let (summary, key) = snoop("sandboxed");
    let isolation = &summary["isolation"];
    assert_eq!(isolation["mode"], "sandboxed");
    assert_eq!(isolation["fresh_working_folder"], true);
    assert_eq!(isolation["minimal_environment"], true);
    // What holds everywhere: no seed, no inherited environment, a fresh folder per epoch.
    assert!(key.contains("_noseed_noenv_fresh"), "{key}");
    match isolation["landlock"].as_str().unwrap() {
        // Where Landlock holds, neither the file beside the run nor the binary is reachable.
        "full" | "partial" => assert!(key.starts_with("snoop_noread_noexec"), "{key}: {isolation}"),
        // Without it the run says so, and the file system is the user's.
        other => assert_eq!(other, "unsupported", "{isolation}"),
    }
}

#[test]
fn a_learner_run_without_isolation_sees_everything_and_the_run_says_so() {
    let (summary, key) = snoop("none");
    assert_eq!(summary["isolation"]["mode"], "none");
    assert_eq!(summary["isolation"]["landlock"], "off");
    assert!(key.starts_with("snoop_read_exec_seed_env"), "{key}");
}
