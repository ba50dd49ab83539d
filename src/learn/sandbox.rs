//! How much an `exec:` learner is kept apart from the run, without privileges: a fresh empty
//! working folder per epoch (its `HOME` and `TMPDIR` too, deleted when the epoch ends), a
//! minimal environment (`PATH`, `HOME`, `TMPDIR`, `LANG`, the thread variables, nothing
//! else), and on Linux kernels with Landlock (5.13 and later, where enabled) file-system
//! rules applied in the child before it executes the command: it may read and execute the
//! system's folders (`/usr`, `/bin`, `/lib`…, `/etc`), its own command's files and their
//! folders, and read and write its working folder; everything else, the run's folders and
//! the graspbench binary among it, is out of reach. Which of these held is reported
//! ([`IsolationReport`]) and written into the run's summary. `docs/PROTOCOL.md` says what
//! holds and what does not.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Whether a run isolates its `exec:` learners (`--learner-isolation`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Isolation {
    /// Fresh folder, minimal environment, Landlock where the kernel has it (the default).
    #[default]
    Sandboxed,
    /// The child inherits graspbench's environment, working folder and file system, and
    /// `hello` also carries the master seed and the epoch: for developing a learner, never
    /// for a score (the leaderboard says so).
    None,
}

/// Which isolation held for a run's `exec:` learners.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IsolationReport {
    /// `sandboxed` or `none` (`--learner-isolation`).
    pub mode: Isolation,
    /// Landlock: `full` (every rule enforced), `partial` (the kernel's ABI enforces only
    /// some of the access rights), `unsupported` (no Landlock here), or `off` (mode `none`).
    pub landlock: String,
    /// The kernel's Landlock ABI version, where it has one.
    pub landlock_abi: Option<i32>,
    /// Whether each child starts in a fresh, empty working folder (also its `HOME`).
    pub fresh_working_folder: bool,
    /// Whether each child gets the minimal environment instead of graspbench's.
    pub minimal_environment: bool,
    /// Protected paths (the run's folder, the graspbench binary) the rules could not keep
    /// out of reach because a folder the child may read holds them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reachable: Vec<PathBuf>,
}

/// The folders a sandboxed child may read and execute (those that exist).
const SYSTEM_DIRS: [&str; 9] = ["/usr", "/bin", "/sbin", "/lib", "/lib32", "/lib64", "/etc", "/opt", "/proc"];
/// The device files it may read and write.
const DEVICES: [&str; 4] = ["/dev/null", "/dev/zero", "/dev/urandom", "/dev/random"];

/// The file `program` runs: itself when it names a path, else the first match on `PATH`.
pub fn resolve_program(program: &str) -> Option<PathBuf> {
    if program.contains('/') {
        return Some(PathBuf::from(program)).filter(|p| p.is_file());
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|d| d.join(program)).find(|p| p.is_file())
}

/// The folders and files a child running `argv` may read and execute beside the system's:
/// each file of its command (the program resolved on `PATH`, each argument naming a file)
/// with its folder, or only the file itself where the folder holds a protected path.
fn command_paths(argv: &[String], protected: &[PathBuf]) -> Vec<PathBuf> {
    let program = argv.first().and_then(|p| resolve_program(p));
    let files = program.into_iter().chain(argv.iter().skip(1).map(PathBuf::from).filter(|p| p.is_file()));
    let mut out = Vec::new();
    for file in files {
        let file = file.canonicalize().unwrap_or(file);
        if protected.iter().any(|p| file.starts_with(p)) {
            continue; // never granted, even when named on the command line
        }
        match file.parent() {
            Some(dir) if !protected.iter().any(|p| p.starts_with(dir)) => out.push(dir.to_path_buf()),
            _ => out.push(file),
        }
    }
    out
}

/// The build of an `exec:` learner: its key and a blake3 hash over its command line and the
/// bytes of every file the command names (the program as resolved on `PATH`, each argument
/// naming a file), `key:hash`; `None` for a built-in or custom learner (the graspbench build,
/// recorded beside it, fixes those). Files a learner imports are not covered.
pub fn learner_build(spec: &super::LearnerSpec) -> Option<String> {
    let argv = spec.exec_argv()?;
    let mut hasher = blake3::Hasher::new();
    let program = argv.first().and_then(|p| resolve_program(p));
    for (i, arg) in argv.iter().enumerate() {
        hasher.update(arg.as_bytes()).update(&[0]);
        let file = if i == 0 { program.clone() } else { Some(PathBuf::from(arg)).filter(|p| p.is_file()) };
        if let Some(bytes) = file.and_then(|f| std::fs::read(f).ok()) {
            hasher.update(&(bytes.len() as u64).to_le_bytes()).update(&bytes);
        }
    }
    Some(format!("{}:{}", spec.key(), &hasher.finalize().to_hex()[..16]))
}

/// The paths a child must not reach: the run's folder (and the folder it is written in,
/// which holds its hidden partial copy and the checkpoint) and the running graspbench binary.
pub fn protected_paths(run_folder: Option<&Path>) -> Vec<PathBuf> {
    let canonical = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    let mut out: Vec<PathBuf> = std::env::current_exe().ok().iter().map(|p| canonical(p)).collect();
    if let Some(run) = run_folder {
        let parent = run.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        out.push(canonical(parent).join(run.file_name().unwrap_or_default()));
    }
    out
}

/// The protected paths a sandboxed child could still read: those beneath a system folder.
fn reachable(protected: &[PathBuf]) -> Vec<PathBuf> {
    protected.iter().filter(|p| SYSTEM_DIRS.iter().any(|d| p.starts_with(d))).cloned().collect()
}

/// The minimal environment of a sandboxed child whose working folder is `home`.
pub fn minimal_environment(home: &Path, threads: &[(&'static str, String)]) -> Vec<(String, std::ffi::OsString)> {
    let mut env: Vec<(String, std::ffi::OsString)> = vec![
        ("PATH".into(), std::env::var_os("PATH").unwrap_or_else(|| "/usr/local/bin:/usr/bin:/bin".into())),
        ("HOME".into(), home.into()),
        ("TMPDIR".into(), home.into()),
        ("LANG".into(), std::env::var_os("LANG").unwrap_or_else(|| "C.UTF-8".into())),
    ];
    for v in super::child_env::THREAD_VARIABLES {
        if let Some(value) = std::env::var_os(v) {
            env.push((v.into(), value));
        }
    }
    env.extend(threads.iter().map(|(k, v)| (k.to_string(), v.into())));
    env
}

/// Sets `command` up for a sandboxed child of `argv` working in `home`: the minimal
/// environment, `home` as its working folder and, on Linux, the Landlock rules applied in the
/// child before it executes (a failure to apply them fails the start, never runs it loose).
pub fn sandbox(command: &mut Command, argv: &[String], home: &Path, protected: &[PathBuf], threads: &[(&'static str, String)]) {
    command.env_clear().envs(minimal_environment(home, threads)).current_dir(home);
    #[cfg(target_os = "linux")]
    landlock_rules::apply(command, &command_paths(argv, protected), home);
    #[cfg(not(target_os = "linux"))]
    let _ = (argv, protected);
}

/// What isolation a run with `mode` gives its children, protecting `protected`.
pub fn report(mode: Isolation, protected: &[PathBuf]) -> IsolationReport {
    if mode == Isolation::None {
        return IsolationReport {
            mode,
            landlock: "off".into(),
            landlock_abi: None,
            fresh_working_folder: false,
            minimal_environment: false,
            reachable: protected.to_vec(),
        };
    }
    #[cfg(target_os = "linux")]
    let (landlock, landlock_abi) = landlock_rules::probe();
    #[cfg(not(target_os = "linux"))]
    let (landlock, landlock_abi) = ("unsupported".to_string(), None);
    let reachable = if landlock == "unsupported" { protected.to_vec() } else { reachable(protected) };
    IsolationReport { mode, landlock, landlock_abi, fresh_working_folder: true, minimal_environment: true, reachable }
}

#[cfg(target_os = "linux")]
mod landlock_rules {
    use landlock::{
        path_beneath_rules, Access, AccessFs, CompatLevel, Compatible, RestrictionStatus, Ruleset, RulesetAttr, RulesetCreated,
        RulesetCreatedAttr, RulesetError, RulesetStatus, ABI,
    };
    use std::os::unix::process::CommandExt;
    use std::path::{Path, PathBuf};
    use std::process::Command;
    use std::sync::{Mutex, OnceLock};

    /// The newest ABI these rules ask for (refer, truncate and ioctl included); older kernels
    /// enforce what they have (best effort), which [`probe`] reports as `partial`.
    const ABI_ASKED: ABI = ABI::V5;

    /// The ruleset: read and execute the system's folders and `allowed`, read and write
    /// `home` and the device files.
    fn ruleset(allowed: &[PathBuf], home: &Path) -> Result<RulesetCreated, RulesetError> {
        let all = AccessFs::from_all(ABI_ASKED);
        let read = AccessFs::from_read(ABI_ASKED);
        let system = super::SYSTEM_DIRS.iter().map(Path::new).filter(|p| p.exists());
        let devices = super::DEVICES.iter().map(Path::new).filter(|p| p.exists());
        Ruleset::default()
            .set_compatibility(CompatLevel::BestEffort)
            .handle_access(all)?
            .create()?
            .add_rules(path_beneath_rules(system.chain(allowed.iter().map(PathBuf::as_path)), read))?
            .add_rules(path_beneath_rules(devices, AccessFs::from_file(ABI_ASKED)))?
            .add_rules(path_beneath_rules([home], all))
    }

    /// Applies the rules in the child between fork and exec.
    pub(super) fn apply(command: &mut Command, allowed: &[PathBuf], home: &Path) {
        // Built in the parent (opening the paths), only enforced in the child.
        let built = Mutex::new(Some(ruleset(allowed, home)));
        // SAFETY: the closure runs in the forked child before exec; it only takes a value out
        // of a mutex no other thread of the child can hold and makes the prctl and landlock
        // system calls.
        unsafe {
            command.pre_exec(move || {
                let taken = built.lock().ok().and_then(|mut b| b.take());
                match taken {
                    Some(Ok(ruleset)) => ruleset.restrict_self().map(drop).map_err(std::io::Error::other),
                    Some(Err(e)) => Err(std::io::Error::other(e)),
                    None => Err(std::io::Error::other("the Landlock rules were already applied")),
                }
            });
        }
    }

    /// How far this kernel enforces the rules: tried once on a thread of its own (Landlock
    /// restricts the calling thread only), cached for the process.
    pub(super) fn probe() -> (String, Option<i32>) {
        static PROBED: OnceLock<(String, Option<i32>)> = OnceLock::new();
        PROBED
            .get_or_init(|| {
                let tried = std::thread::spawn(|| -> Option<RestrictionStatus> {
                    let home = std::env::temp_dir();
                    ruleset(&[], &home).ok()?.restrict_self().ok()
                })
                .join()
                .ok()
                .flatten();
                let abi = kernel_abi();
                let status = match tried.map(|s| s.ruleset) {
                    Some(RulesetStatus::FullyEnforced) => "full",
                    Some(RulesetStatus::PartiallyEnforced) => "partial",
                    _ => "unsupported",
                };
                (status.to_string(), abi)
            })
            .clone()
    }

    /// The kernel's Landlock ABI version (`landlock_create_ruleset` with the version flag).
    fn kernel_abi() -> Option<i32> {
        // SAFETY: the documented version query: no ruleset pointer, size 0, flag 1.
        let v = unsafe { libc::syscall(libc::SYS_landlock_create_ruleset, std::ptr::null::<libc::c_void>(), 0usize, 1u32) };
        (v > 0).then_some(v as i32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_file_beside_a_protected_path_is_allowed_alone() {
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("learner.py");
        std::fs::write(&script, "").unwrap();
        let script = script.canonicalize().unwrap();
        let argv = vec!["sh".to_string(), script.display().to_string()];
        let folder = script.parent().unwrap().to_path_buf();
        assert!(command_paths(&argv, &[]).contains(&folder));
        let protected = vec![folder.join("run")];
        let paths = command_paths(&argv, &protected);
        assert!(paths.contains(&script) && !paths.contains(&folder), "{paths:?}");
    }

    #[test]
    fn the_minimal_environment_holds_only_its_variables() {
        let home = Path::new("/tmp/x");
        let env = minimal_environment(home, &[("OMP_NUM_THREADS", "1".into())]);
        let names: Vec<&str> = env.iter().map(|(k, _)| k.as_str()).collect();
        assert!(names
            .iter()
            .all(|n| ["PATH", "HOME", "TMPDIR", "LANG"].contains(n) || super::super::child_env::THREAD_VARIABLES.contains(n)));
        assert!(env.contains(&("HOME".to_string(), home.into())));
        assert_eq!(report(Isolation::None, &[]).landlock, "off");
    }
}
