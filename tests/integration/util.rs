//! Helpers shared by the integration tests.

use std::ops::Deref;
use std::path::Path;
use std::process::{Command, Output};

/// A fresh empty folder under the system temp dir, unique to this test, that is deleted
/// (with everything in it) when the guard is dropped, whether the test passes or panics.
///
/// It dereferences to its [`Path`], so `dir.join("run")` and `&dir` work as with a path;
/// keep the guard itself alive as long as the folder is used (bind it to a variable: a
/// `temp_dir("x").join("run")` would delete the folder at the end of the statement).
pub struct TestDir(tempfile::TempDir);

impl Deref for TestDir {
    type Target = Path;

    fn deref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<Path> for TestDir {
    fn as_ref(&self) -> &Path {
        self.0.path()
    }
}

/// A [`TestDir`] named `graspbench-it-<name>-<random>`, so a folder a killed test leaves
/// behind says which test it came from.
pub fn temp_dir(name: &str) -> TestDir {
    let dir = tempfile::Builder::new().prefix(&format!("graspbench-it-{name}-")).tempdir().expect("a temporary folder");
    TestDir(dir)
}

/// Runs the graspbench binary with `args`.
pub fn graspbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_graspbench")).args(args).output().expect("the binary runs")
}

/// Stdout and stderr as text.
pub fn text(o: &Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}
