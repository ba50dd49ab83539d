//! The `arm` command as a user meets it: forward kinematics at Corke's qz, negative angles,
//! an fk → ik round trip, an unreachable target and bad input.

use super::util::{graspbench, text};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use serde_json::Value;

/// Runs `graspbench args`, checks it succeeded and parses its stdout as JSON.
fn json(args: &[&str]) -> Value {
    let o = graspbench(args);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

/// `a − b` wrapped into (−π, π].
fn angle_diff(a: f64, b: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    PI - (PI - (a - b)).rem_euclid(TAU)
}

#[test]
fn fk_at_qz_is_corkes_pose() {
    let v = json(&["arm", "fk", "0", "0", "0", "0", "0", "0", "--json"]);
    assert_eq!(v.as_object().unwrap().len(), 1, "{v}");
    let pose = numbers(&v["pose"]);
    // Corke: fkine(qz) = [1 0 0 0.4521; 0 1 0 −0.15005; 0 0 1 0.4318; 0 0 0 1].
    let want = [1.0, 0.0, 0.0, 0.4521, 0.0, 1.0, 0.0, -0.15005, 0.0, 0.0, 1.0, 0.4318, 0.0, 0.0, 0.0, 1.0];
    assert_eq!(pose.len(), 16);
    for (i, (g, w)) in pose.iter().zip(want).enumerate() {
        assert!((g - w).abs() < 1e-12, "entry {i}: {g} vs {w}");
    }
}

#[test]
fn fk_accepts_negative_angles_and_prints_a_table() {
    let o = graspbench(&["arm", "fk", "0", "-90", "90", "0", "45", "0"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("4x4") && out.contains("position (m)"), "{out}");
    // q2 = −90°, q3 = 90°: upper arm down, forearm forward; wrist at (a3, −d3, 0).
    assert!(out.contains("x 0.020300, y -0.150050, z 0.000000"), "{out}");
    // −90° is outside joint 2's range [−45°, 225°], and the table says so.
    assert!(out.contains("q2 outside [-45, 225] deg"), "{out}");
    let v = json(&["arm", "fk", "0", "-1.5707963267948966", "1.5707963267948966", "0", "0.7853981633974483", "0", "--radians", "--json"]);
    assert!((numbers(&v["pose"])[3] - 0.0203).abs() < 1e-12);
}

#[test]
fn ik_of_an_fk_pose_reproduces_the_joint_angles() {
    let q_deg = [25.0, 40.0, -150.0, 30.0, 50.0, -60.0];
    let q_args: Vec<String> = q_deg.iter().map(f64::to_string).collect();
    let mut args = vec!["arm", "fk"];
    args.extend(q_args.iter().map(String::as_str));
    args.push("--json");
    let m = numbers(&json(&args)["pose"]);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Matrix3::new(
        m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10],
    )));
    let pose: Vec<String> = [m[3], m[7], m[11], rotation.w, rotation.i, rotation.j, rotation.k].iter().map(f64::to_string).collect();
    let mut args = vec!["arm", "ik"];
    args.extend(pose.iter().map(String::as_str));
    args.push("--json");
    let v = json(&args);
    assert_eq!(v["reachable"], true);
    let branches = v["branches"].as_array().unwrap();
    assert_eq!(branches.len(), 8);
    let names: Vec<&str> = branches.iter().map(|b| b["name"].as_str().unwrap()).collect();
    assert!(names.contains(&"left-up-noflip") && names.contains(&"right-down-flip"), "{names:?}");
    let hit = branches.iter().find(|b| {
        let q = numbers(&b["q"]);
        q.len() == 6 && q.iter().zip(q_deg).all(|(got, want)| angle_diff(*got, want.to_radians()).abs() < 1e-6)
    });
    let hit = hit.unwrap_or_else(|| panic!("no branch reproduces {q_deg:?}: {v}"));
    assert_eq!(hit["within_limits"], true);

    // The table lists every branch in degrees.
    let o = graspbench(&args[..args.len() - 1]);
    let (out, _) = text(&o);
    assert!(o.status.success());
    assert!(out.contains("left-up-noflip") && out.contains("reachable: yes") && out.contains("-150.000"), "{out}");
}

#[test]
fn an_unreachable_target_is_reported_not_an_error() {
    let v = json(&["arm", "ik", "5", "0", "0", "1", "0", "0", "0", "--json"]);
    assert_eq!(v["reachable"], false);
    assert_eq!(v["branches"], serde_json::json!([]));
    let o = graspbench(&["arm", "ik", "5", "0", "0", "1", "0", "0", "0"]);
    assert!(o.status.success());
    assert!(text(&o).0.contains("reachable: no"));
}

#[test]
fn bad_arm_input_is_refused_clearly() {
    for (args, expected) in [
        (&["arm", "ik", "0.5", "0", "0", "0", "0", "0", "0"][..], "expected a unit quaternion"),
        (&["arm", "ik", "0.5", "0", "0", "2", "0", "0", "0"][..], "norm 2"),
        (&["arm", "ik", "nan", "0", "0", "1", "0", "0", "0"][..], "invalid X = NaN"),
        (&["arm", "fk", "0", "0", "inf", "0", "0", "0"][..], "invalid Q3 = inf"),
    ] {
        let o = graspbench(args);
        let (_, err) = text(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: one line: {err}");
        assert!(err.starts_with("error: ") && err.contains(expected), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let o = graspbench(&["arm", "fk", "1", "2", "3"]);
    assert!(!o.status.success());
    assert!(text(&o).1.contains("6 values required"), "{}", text(&o).1);
    assert!(!text(&o).1.contains("panicked"));
}

#[test]
fn arm_help_names_the_model_frame_and_units() {
    for args in [&["arm", "--help"][..], &["arm", "fk", "--help"][..], &["arm", "ik", "--help"][..]] {
        let o = graspbench(args);
        let (out, _) = text(&o);
        assert!(o.status.success(), "{args:?}");
        assert!(out.contains("Usage") && out.contains("mdl_puma560") && out.contains("base frame"), "{args:?}: {out}");
    }
}
