//! graspbench outside the repository: the built-in scene and objects, error texts, the output
//! lock, and third-party meshes at another scale.

use super::util::{temp_dir, text};
use graspbench::report::RunDir;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A user cache that outlives the test run, so the built-in objects are decomposed once per
/// build folder rather than once per test run.
fn user_cache() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("user-cache")
}

/// Runs the binary in `dir` with a private user cache.
fn graspbench_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_graspbench"))
        .args(args)
        .current_dir(dir)
        .env("XDG_CACHE_HOME", user_cache())
        .output()
        .expect("the binary runs")
}

#[test]
fn an_empty_folder_runs_on_the_built_in_scene_and_objects() {
    let dir = temp_dir("anywhere");
    let o = graspbench_in(&dir, &["trial", "--object", "stapler", "--theta", "0", "--phi", "0", "--json"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["outcome"].is_string(), "{v}");
    let o = graspbench_in(&dir, &["paper", "lab", "--object", "stapler", "--runs", "1", "--trials", "10", "--out", "lab"]);
    assert!(o.status.success(), "{}", text(&o).1);
    let manifest: serde_json::Value = serde_json::from_str(&fs::read_to_string(dir.join("lab/manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["inputs"], serde_json::json!({"scene": "embedded", "objects": "embedded"}));
    assert!(manifest["dirty"].is_boolean(), "built inside the repository, the build knows: {manifest}");
    let o = graspbench_in(&dir, &["paper", "sim", "--epochs", "2", "--interactions", "30", "--out", "sim"]);
    assert!(o.status.success(), "{}", text(&o).1);
    assert!(dir.join("sim/summary.json").is_file());
    // Nothing but the two run folders was written into the working directory.
    let mut left: Vec<String> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    left.sort();
    assert_eq!(left, ["lab", "sim"]);
}

#[test]
fn the_default_scene_exports_and_a_missing_file_names_the_os_error_once() {
    let dir = temp_dir("scene-export");
    let o = graspbench_in(&dir, &["scene", "export", "--out", "mine/lab.toml"]);
    assert!(o.status.success(), "{}", text(&o).1);
    let committed = fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml")).unwrap();
    assert_eq!(fs::read_to_string(dir.join("mine/lab.toml")).unwrap(), committed);
    let o = graspbench_in(&dir, &["scene", "export", "--out", "mine/lab.toml"]);
    assert_eq!(text(&o).1, "error: mine/lab.toml exists: choose another --out, or --force to replace it\n");
    let o = graspbench_in(&dir, &["scene", "check", "mine/lab.toml"]);
    assert_eq!(text(&o).0, "mine/lab.toml: ok\n");
    let o = graspbench_in(&dir, &["trial", "--scene", "missing.toml", "--object", "box:40x60x100"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(text(&o).1, "error: missing.toml: No such file or directory (os error 2)\n");
}

#[test]
fn a_second_run_into_the_same_folder_fails_at_once_naming_the_first() {
    let dir = temp_dir("locked");
    let target = dir.join("run");
    let first = RunDir::create(&target).unwrap();
    let e = RunDir::create(&target).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "another graspbench run (pid {}) is writing {}; its lock is {}",
            std::process::id(),
            target.display(),
            dir.join(".run.lock").display()
        )
    );
    // The first run's partial folder survived the attempt.
    assert!(first.path().is_dir());
    first.write_text("a.txt", "a").unwrap();
    let path = first.commit().unwrap();
    assert_eq!(fs::read_to_string(path.join("a.txt")).unwrap(), "a");
    assert!(!dir.join(".run.lock").exists());
    drop(RunDir::create(&target).unwrap());
}

/// A unitless cube one unit across, as many public meshes are.
fn unit_cube(dir: &Path) -> PathBuf {
    let path = dir.join("unit_cube.obj");
    let mut obj = String::new();
    for v in 0..8 {
        obj.push_str(&format!("v {} {} {}\n", v & 1, (v >> 1) & 1, (v >> 2) & 1));
    }
    for f in ["1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6"] {
        obj.push_str(&format!("f {f}\n"));
    }
    fs::write(&path, obj).unwrap();
    path
}

#[test]
fn third_party_meshes_take_a_scale() {
    let dir = temp_dir("scale");
    let cube = unit_cube(&dir);
    let cube_arg = cube.to_str().unwrap();
    let o = graspbench_in(&dir, &["objects", "check", cube_arg, "--no-cache"]);
    let (out, _) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        out.contains(
            "1 units across, read as mm: largest extent 1.000 mm, implausibly small for a 70 mm gripper; if it is unitless or in \
             other units, pass --scale S (its coordinates times S are read as mm; scale = S in a sidecar): --scale 50 makes it about 50 mm across"
        ),
        "{out}"
    );
    let o = graspbench_in(&dir, &["objects", "check", cube_arg, "--no-cache", "--scale", "50"]);
    assert!(o.status.success() && text(&o).0.contains("unit_cube: 50.0 x 50.0 x 50.0 mm"), "{:?}", text(&o));
    let objects = dir.join("objects");
    let o = graspbench_in(
        &dir,
        &["objects", "add", cube_arg, "--name", "cube", "--units", "m", "--scale", "0.04", "--dir", objects.to_str().unwrap()],
    );
    assert!(o.status.success(), "{:?}", text(&o));
    let sidecar = fs::read_to_string(objects.join("cube.toml")).unwrap();
    assert!(sidecar.contains("\nscale = 0.04\n"), "{sidecar}");
    // Loaded later through its sidecar, the object has the added size.
    let o = graspbench_in(&dir, &["objects", "check", objects.to_str().unwrap()]);
    assert!(o.status.success() && text(&o).0.contains("cube: 40.0 x 40.0 x 40.0 mm"), "{:?}", text(&o));
    let o = graspbench_in(&dir, &["objects", "check", cube_arg, "--scale", "nan"]);
    assert!(text(&o).1.contains("scale NaN: expected a positive factor"), "{:?}", text(&o));
}

#[test]
fn a_scale_per_axis_is_taken_by_check_and_add_and_recorded_in_the_sidecar() {
    let dir = temp_dir("scale-xyz");
    let cube = unit_cube(&dir);
    let cube_arg = cube.to_str().unwrap();
    // h is along z, w ≤ l horizontal: 30 mm in x, 50 in y, 20 in z.
    let o = graspbench_in(&dir, &["objects", "check", cube_arg, "--no-cache", "--scale", "30,50,20"]);
    assert!(o.status.success() && text(&o).0.contains("unit_cube: 20.0 x 30.0 x 50.0 mm"), "{:?}", text(&o));
    let objects = dir.join("objects");
    let add = |scale: &str| {
        graspbench_in(
            &dir,
            &[
                "objects",
                "add",
                cube_arg,
                "--name",
                "brick",
                "--units",
                "mm",
                "--scale",
                scale,
                "--dir",
                objects.to_str().unwrap(),
                "--force",
            ],
        )
    };
    let o = add("30,50,20");
    assert!(o.status.success(), "{:?}", text(&o));
    let sidecar = fs::read_to_string(objects.join("brick.toml")).unwrap();
    assert!(sidecar.contains("\nscale = [30.0, 50.0, 20.0]\n"), "{sidecar}");
    let o = graspbench_in(&dir, &["objects", "check", objects.to_str().unwrap()]);
    assert!(o.status.success() && text(&o).0.contains("brick: 20.0 x 30.0 x 50.0 mm"), "{:?}", text(&o));
    // One factor is still one number in the sidecar.
    assert!(add("40").status.success());
    assert!(fs::read_to_string(objects.join("brick.toml")).unwrap().contains("\nscale = 40.0\n"));
    for (bad, expected) in [
        ("1,2", "'1,2': expected one factor (S) or three (X,Y,Z), got 2"),
        ("0,1,1", "'0,1,1': x: scale 0: expected a positive factor"),
        ("1,1,1e9", "'1,1,1e9': z: scale 1000000000: expected a positive factor"),
        ("1;2;3", "'1;2;3': '1;2;3' is not a number"),
    ] {
        for o in [add(bad), graspbench_in(&dir, &["objects", "check", cube_arg, "--no-cache", "--scale", bad])] {
            assert_eq!(o.status.code(), Some(2), "{bad}: {:?}", text(&o));
            assert!(text(&o).1.contains(expected), "{bad}: {:?}", text(&o));
        }
    }
}
