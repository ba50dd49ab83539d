//! Object suites: `objects procedural` builds one (generated, measured, binned and split), and
//! `objects suite check` verifies its hash against the objects' bytes.

use crate::util::{graspbench, temp_dir, text};
use graspbench::objects::suite::{Split, SuiteFile};

/// `objects procedural` of 12 objects (seed 5, 3 free-gripper trials each, a 2 x 2 grid with
/// one cell held out) into `dir`, on `threads` threads.
fn procedural_12(dir: &str, threads: &str) -> std::process::Output {
    graspbench(&[
        "objects",
        "procedural",
        "--count",
        "12",
        "--trials",
        "3",
        "--seed",
        "5",
        "--dir",
        dir,
        "--mount",
        "free",
        "--grid",
        "2x2",
        "--novel-cells",
        "1",
        "--threads",
        threads,
    ])
}

#[test]
fn a_procedural_suite_is_built_split_and_verified() {
    let root = temp_dir("procedural-suite");
    let dir = root.join("suite");
    let d = dir.to_str().unwrap();
    let o = procedural_12(d, "2");
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("12 objects (0 left out)"), "{out}");
    let suite = SuiteFile::load(&dir).unwrap();
    assert_eq!(suite.objects.len(), 12);
    assert_eq!(suite.suite.novel_cells.len(), 1);
    for o in &suite.objects {
        assert_eq!(o.split == Split::TestNovel, suite.suite.novel_cells.contains(&o.cell), "{}", o.name);
        assert!((o.difficulty + o.random_success - 1.0).abs() < 1e-9 && (0.0..1.0).contains(&o.complexity), "{o:?}");
        assert!(dir.join(&o.mesh).is_file());
    }
    assert!(suite.split(Split::Train).count() > 0);
    let families: std::collections::BTreeSet<&str> = suite.objects.iter().map(|o| o.family.split('/').next().unwrap()).collect();
    assert!(families.len() >= 2, "{families:?}");

    // The folder is also a plain objects folder, and the suite checks.
    let o = graspbench(&["objects", "check", d]);
    assert!(o.status.success(), "{:?}", text(&o));
    let o = graspbench(&["objects", "suite", "check", d]);
    assert!(o.status.success(), "{:?}", text(&o));
    assert!(text(&o).0.contains(&suite.suite.hash));

    // The same command again gives the same suite, byte for byte.
    let again = root.join("again");
    let o = procedural_12(again.to_str().unwrap(), "1");
    assert!(o.status.success(), "{:?}", text(&o));
    let strip = |t: String| t.lines().filter(|l| !l.starts_with("source")).collect::<Vec<_>>().join("\n");
    let read = |p: &std::path::Path| strip(std::fs::read_to_string(p.join("suite.toml")).unwrap());
    assert_eq!(read(&dir), read(&again), "one or two threads, the same suite");

    // A changed sidecar no longer matches the hash, and the check says which field.
    let first = &suite.objects[0];
    let sidecar = dir.join(first.mesh.replace(".obj", ".toml"));
    let mut t = std::fs::read_to_string(&sidecar).unwrap();
    t.push_str("# edited\n");
    std::fs::write(&sidecar, t).unwrap();
    let o = graspbench(&["objects", "suite", "check", d]);
    let (_, err) = text(&o);
    assert!(!o.status.success() && err.contains("suite.hash") && err.contains("changed"), "{err}");
}

#[test]
fn bad_suite_options_are_refused_by_name_before_any_work() {
    let root = temp_dir("procedural-bad");
    let dir = root.join("s");
    let d = dir.to_str().unwrap();
    for (args, needle) in [
        (vec!["--count", "0"], "count"),
        (vec!["--grid", "4"], "grid"),
        (vec!["--grid", "4x4", "--novel-cells", "5"], "novel-cells"),
        (vec!["--trials", "0"], "trials"),
    ] {
        let mut all = vec!["objects", "procedural", "--dir", d];
        all.extend(args.iter());
        let o = graspbench(&all);
        let (_, err) = text(&o);
        assert!(!o.status.success() && err.contains(needle), "{args:?}: {err}");
        assert!(!dir.exists(), "{args:?}: nothing written");
    }
}

#[test]
fn trials_csv_names_each_object_and_how_each_attempt_ended() {
    let root = temp_dir("trials-object-mode");
    let dir = root.join("sim");
    let o = graspbench(&["paper", "sim", "--epochs", "1", "--interactions", "20", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    let mut reader = csv::Reader::from_path(dir.join("trials.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}: {header:?}"));
    let (name, mode, success) = (col("object_name"), col("mode"), col("success"));
    let mut modes = std::collections::BTreeSet::new();
    for row in reader.records() {
        let row = row.unwrap();
        assert_eq!(&row[name], "box");
        assert_eq!(&row[mode] == "Success", &row[success] == "1", "{row:?}");
        modes.insert(row[mode].to_string());
    }
    assert!(modes.len() >= 2, "{modes:?}");
}

/// A one-link URDF in PyBullet's form around `geometry`.
fn urdf(name: &str, geometry: &str) -> String {
    format!(
        r#"<robot name="{name}"><link name="body"><contact><lateral_friction value="0.7"/></contact>
        <inertial><mass value="0.12"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="0"/></inertial>
        <collision><geometry>{geometry}</geometry></collision></link></robot>"#
    )
}

#[test]
fn urdf_objects_are_imported_with_the_rest_listed_and_made_a_suite() {
    let root = temp_dir("urdf-import");
    let set = root.join("set");
    let cube = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/meshes/block_m.obj");
    for i in 0..5 {
        let folder = set.join(format!("{i:03}"));
        std::fs::create_dir_all(&folder).unwrap();
        // The fixtures' 50 mm cube (in metres) scaled per axis: 25 x 50 x 30..50 mm (w, l, h).
        std::fs::copy(&cube, folder.join("part.obj")).unwrap();
        let mesh = format!(r#"<mesh filename="part.obj" scale="0.5 1 {}"/>"#, 0.6 + 0.1 * f64::from(i));
        std::fs::write(folder.join("part.urdf"), urdf(&format!("Block {i}"), &mesh)).unwrap();
    }
    std::fs::write(set.join("ball.urdf"), urdf("ball", r#"<sphere radius="0.02"/>"#)).unwrap();
    std::fs::write(set.join("lost.urdf"), urdf("lost", r#"<mesh filename="nowhere.obj"/>"#)).unwrap();
    let dir = root.join("objects");
    let d = dir.to_str().unwrap();
    let o = graspbench(&["objects", "import-urdf", set.to_str().unwrap(), "--dir", d, "--license", "CC0-1.0", "--threads", "2"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(out.contains("imported 5 of 7 URDFs"), "{out}");
    assert!(err.contains("ball.urdf: the collision geometry is a primitive (sphere), not a mesh"), "{err}");
    assert!(err.contains("lost.urdf: its mesh 'nowhere.obj' is not at"), "{err}");
    let record: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("import.json")).unwrap()).unwrap();
    assert_eq!((record["imported"].as_array().unwrap().len(), record["rejected"].as_array().unwrap().len()), (5, 2));
    let sidecar = std::fs::read_to_string(dir.join("block_0.toml")).unwrap();
    for line in
        ["units = \"m\"", "scale = [0.5, 1.0, 0.6]", "mass_kg = 0.12", "friction = 0.7", "license = \"CC0-1.0\"", "set/000/part.urdf"]
    {
        assert!(sidecar.contains(line), "{line} not in\n{sidecar}");
    }
    let o = graspbench(&["objects", "list", "--dir", d]);
    assert!(text(&o).0.contains("block_4") && text(&o).0.contains("50.0 x 25.0 x 50.0"), "{:?}", text(&o));

    // The folder as it is becomes a suite, which checks.
    let args = ["objects", "suite", "create", d, "--name", "blocks", "--trials", "2", "--grid", "2x2", "--novel-cells", "1"];
    let o = graspbench(&[&args[..], &["--mount", "free", "--threads", "2"]].concat());
    assert!(o.status.success(), "{:?}", text(&o));
    assert!(text(&o).0.contains("5 objects (0 left out)"), "{:?}", text(&o));
    let suite = SuiteFile::load(&dir).unwrap();
    assert_eq!((suite.suite.name.as_str(), suite.objects.len()), ("blocks", 5));
    assert!(suite.objects.iter().all(|o| o.family == "folder"));
    let o = graspbench(&["objects", "suite", "check", d]);
    assert!(o.status.success(), "{:?}", text(&o));
}
