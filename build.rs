//! Records the git commit the binary is built from, and whether the working tree had
//! uncommitted changes, for run manifests.
use std::process::Command;

/// The trimmed output of `git <args>`, if git ran and succeeded.
fn git(args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

/// What the binary is built from: `dirty` looks at these paths only (the embedded scene and
/// objects, the shipped suite tasks' manifests and the recording script the binary embeds,
/// included).
const SOURCES: [&str; 8] = ["src", "Cargo.toml", "Cargo.lock", "build.rs", "scenes", "objects", "tasks", "python/graspbench/recording.py"];

fn main() {
    // The real paths of HEAD, the branch refs and the index (in a worktree `.git` is a file),
    // and the tracked inputs of the build, so that both values stay fresh.
    for name in ["HEAD", "refs/heads", "index"] {
        let path = git(&["rev-parse", "--git-path", name]).unwrap_or_else(|| format!(".git/{name}"));
        println!("cargo:rerun-if-changed={path}");
    }
    for input in ["src", "Cargo.toml", "Cargo.lock", "build.rs", "scenes", "tasks", "python/graspbench/recording.py"] {
        println!("cargo:rerun-if-changed={input}");
    }
    // The committed objects one by one: their `.cache` folder changes with every test run.
    for entry in std::fs::read_dir("objects").into_iter().flatten().flatten() {
        if entry.path().is_file() {
            println!("cargo:rerun-if-changed={}", entry.path().display());
        }
    }
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_default();
    println!("cargo:rustc-env=GRASPBENCH_GIT_COMMIT={commit}");
    // Uncommitted changes to the tracked files the binary is built from (not results, docs
    // or scripts: a run's own output never makes the next build dirty); empty when git or the
    // repository is missing.
    let mut status = vec!["status", "--porcelain", "--untracked-files=no", "--"];
    status.extend(SOURCES);
    let dirty = match git(&status) {
        Some(status) if !commit.is_empty() => (!status.is_empty()).to_string(),
        _ => String::new(),
    };
    println!("cargo:rustc-env=GRASPBENCH_GIT_DIRTY={dirty}");
}
