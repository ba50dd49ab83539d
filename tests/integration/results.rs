//! Run folders are complete or absent.

use super::util::temp_dir;
use graspbench::report::RunDir;

#[test]
fn an_uncommitted_run_leaves_nothing() {
    let dir = temp_dir("rundir-drop");
    let target = dir.join("run");
    {
        let run = RunDir::create(&target).unwrap();
        run.write_text("half.txt", "half").unwrap();
        assert!(!target.exists());
    }
    assert!(!target.exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn a_commit_replaces_the_previous_run_whole() {
    let dir = temp_dir("rundir-commit");
    let target = dir.join("run");
    let first = RunDir::create(&target).unwrap();
    first.write_text("a.txt", "1").unwrap();
    first.write_text("old-only.txt", "1").unwrap();
    first.commit().unwrap();
    let second = RunDir::create(&target).unwrap();
    second.write_text("a.txt", "2").unwrap();
    second.commit().unwrap();
    assert_eq!(std::fs::read_to_string(target.join("a.txt")).unwrap(), "2");
    assert!(!target.join("old-only.txt").exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
}

#[test]
fn stale_partials_of_killed_runs_are_cleared() {
    let dir = temp_dir("rundir-stale");
    std::fs::create_dir_all(dir.join(".run.partial-99999999")).unwrap();
    let run = RunDir::create(&dir.join("run")).unwrap();
    run.commit().unwrap();
    let names: Vec<String> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["run"]);
}
