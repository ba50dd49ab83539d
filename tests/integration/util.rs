//! Helpers shared by the integration tests.

use std::path::PathBuf;
use std::process::{Command, Output};

/// A fresh empty folder under the system temp dir, unique to this test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("graspbench-it-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the graspbench binary with `args`.
pub fn graspbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_graspbench")).args(args).output().expect("the binary runs")
}

/// Stdout and stderr as text.
pub fn text(o: &Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}
