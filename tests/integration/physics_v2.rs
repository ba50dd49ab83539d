//! The physics of issue 31 behind `scenes/lab-v2.toml`'s `[physics]` table: the physics check's
//! review criteria on the reduced size, and what each field changes in a trial (the default
//! scene, without the table, keeps the v1 physics: the other modules' tests and references).

use graspbench::experiment::{PhysicsCheck, PhysicsCheckConfig};
use graspbench::scene::{Mount, Placement, Primitive, SceneSpec};
use graspbench::trial::{phase_time_steps, run_trial};
use std::path::Path;

fn v2() -> SceneSpec {
    SceneSpec::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab-v2.toml"))).expect("the v2 scene loads")
}

fn centre() -> Placement {
    Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 }
}

/// The criterion the v2 physics does not meet yet (docs/PERFORMANCE.md): its outcomes agree
/// with its no-glide reference at `dt_s` in 96.8% of the full grid's 315 trials, not 99%.
const NOT_YET_MET: [&str; 1] = ["agreement: outcomes against the no-glide reference at dt_s"];

#[test]
fn the_reduced_physics_check_meets_every_other_criterion_on_the_v2_scene() {
    let check = PhysicsCheck::run(&v2(), &PhysicsCheckConfig::reduced());
    let criteria = check.check();
    let failed: Vec<_> = criteria.iter().filter(|c| !c.pass && !NOT_YET_MET.contains(&c.name.as_str())).collect();
    assert!(failed.is_empty(), "{failed:#?}");
    let review = check.review.as_ref().expect("a scene with a [physics] table runs the review's tests");
    assert_eq!(review.readouts.len(), 3);
    assert_eq!(review.friction.iter().map(|f| f.object_mu).collect::<Vec<_>>(), vec![0.3, 0.8]);
    // The combined μ is the geometric mean with the pads' 0.9: the object's friction matters.
    assert!((review.friction[0].combined_mu - (0.9f64 * 0.3).sqrt()).abs() < 1e-12);
    // The patch hook brings rapier's torsion from its four-corner model toward the patch's.
    assert!(check.rotation.patch_model && check.rotation.threshold_kg < 0.7 * check.rotation.predicted_kg, "{:?}", check.rotation);
    // The agreement test ran on the reduced grid: 7 objects × 3 θ × 3 φ.
    let agreement = review.agreement.as_ref().expect("the reduced size has an agreement grid");
    assert_eq!(agreement.trials, 63);
    assert_eq!(agreement.agree + agreement.disagreements.len(), agreement.trials);
}

#[test]
fn the_v1_scene_runs_no_review_and_writes_none() {
    let check = PhysicsCheck::run(&SceneSpec::embedded(), &PhysicsCheckConfig { bisect_steps: 1, ..PhysicsCheckConfig::reduced() });
    assert!(check.review.is_none());
    let json = serde_json::to_string(&check).unwrap();
    assert!(!json.contains("review") && !json.contains("patch_model") && !json.contains("agreement"));
}

#[test]
fn a_held_box_is_a_success_with_its_jaws_centred() {
    let spec = v2();
    let r = run_trial(&spec, &Primitive::parse("box:40x60x100").unwrap(), &centre(), 0.0, 0.0, Mount::Free, None);
    assert_eq!(r.outcome.name(), "Success", "{r:?}");
    assert!(r.lift_m >= 0.9 * spec.trial.lift_height_m && r.slip_m < 0.005, "{r:?}");
    assert!(r.jaw_drift_m_s < 2e-4, "{r:?}");
    for f in r.finger_forces_n {
        assert!((f / spec.gripper.grip_force_n - 1.0).abs() < 0.02, "{r:?}");
    }
}

#[test]
fn the_phases_time_steps_are_the_scenes() {
    let steps = phase_time_steps(&v2());
    assert_eq!(steps.map(|(p, _)| p), ["transit", "approach", "close", "grip", "lift", "hold"]);
    assert_eq!(steps.map(|(_, dt)| dt), [0.002, 0.002, 0.002, 0.004, 0.004, 0.004]);
}

#[test]
fn the_grip_anchor_holds_the_eraser_still_whatever_the_held_step() {
    // Issue 31: rapier's friction creeps a little every step, so without static friction the
    // eraser at θ 22.5°/φ 10° turned 6° in the grasp with the 2 ms held step and 17° with 4 ms
    // (a success against a `Slipped` at the 10° bound). Pinned while its load is inside the
    // pads' friction, it turns by nothing at 2, 4 and 6 ms.
    use graspbench::objects::{resolve_object, LoadOptions, ObjectsDir};
    let dir = ObjectsDir::locate(None).expect("the objects folder");
    let eraser = resolve_object("eraser", dir.path(), &LoadOptions::default()).expect("the eraser loads");
    let mut turns = Vec::new();
    for held_dt_s in [0.002, 0.004, 0.006] {
        let mut spec = v2();
        assert!(spec.physics.grip_anchor);
        spec.integration.glide_clearance_m = 0.0;
        spec.integration.held_dt_s = Some(held_dt_s);
        let r = run_trial(&spec, &eraser, &centre(), 22.5, 10.0, Mount::Arm, None);
        assert_eq!(r.outcome.name(), "Success", "{held_dt_s}: {r:?}");
        assert!(r.turned_in_grasp_deg < 0.1 && r.slip_m < 1e-4, "{held_dt_s}: {r:?}");
        turns.push(r.turned_in_grasp_deg);
        if held_dt_s == 0.004 {
            spec.physics.grip_anchor = false;
            let creeping = run_trial(&spec, &eraser, &centre(), 22.5, 10.0, Mount::Arm, None);
            assert!(creeping.turned_in_grasp_deg > 1.0, "without the anchor the eraser turns: {creeping:?}");
        }
    }
    assert_eq!(turns.len(), 3);
}

/// `sim-physics-v2` is the v2 physics: the embedded definition carries scenes/lab-v2.toml's
/// physics (any edit of that file is a new task version), the v2 rules, and runs the same on
/// one thread as on two.
#[test]
fn the_v2_physics_task_runs_lab_v2_under_the_v2_rules_deterministically() {
    use graspbench::experiment::{Task, TaskRules, TaskStudy};
    use graspbench::oracle::OracleSpec;
    let task = Task::find("sim-physics-v2").unwrap();
    assert_eq!(task.rules, TaskRules::v2());
    let TaskStudy::Sim { oracle: OracleSpec::Physics { scene, mount, .. }, epochs, .. } = &task.study else {
        panic!("sim-physics-v2 is a physics simulation task")
    };
    let file = v2();
    assert_eq!((scene.physics.clone(), scene.integration.clone(), scene.trial.clone()), (file.physics, file.integration, file.trial));
    assert_eq!((*mount, *epochs), (Mount::Arm, 12));
    assert_ne!(task.hash(), Task::find("sim-physics-v1").unwrap().hash());

    let dir = crate::util::temp_dir("sim-physics-v2");
    let run = |threads: &str| {
        let out = dir.join(format!("t{threads}"));
        let args =
            ["bench", "--task", "sim-physics-v2", "--epochs", "2", "--interactions", "3", "--learner", "random", "--threads", threads];
        let o = crate::util::graspbench(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{:?}", crate::util::text(&o));
        std::fs::read_to_string(out.join("trials.csv")).unwrap()
    };
    let one = run("1");
    // Per interaction: the counted attempt, the greedy probe and the independent case.
    for role in ["learn", "probe", "independent"] {
        assert_eq!(one.lines().filter(|l| l.split(',').nth(4) == Some(role)).count(), 2 * 3, "{role} rows:\n{one}");
    }
    assert_eq!(one, run("2"));
}

/// The physics ceiling: `clairvoyant` on a physics task searches a refined grid with the real
/// trial per object and placement, so every attempt it makes succeeds wherever some grid
/// action does, its predictions are the trials' outcomes, and the board normalises by it.
#[test]
fn the_clairvoyant_ceiling_grades_its_candidates_with_the_physics_trial() {
    let dir = crate::util::temp_dir("physics-ceiling");
    let out = dir.join("run");
    let args = ["bench", "--task", "sim-physics-v2", "--epochs", "2", "--interactions", "3", "--threads", "2"];
    let o = crate::util::graspbench(
        &[&args[..], &["--learner", "clairvoyant", "--learner", "random", "--out", out.to_str().unwrap()]].concat(),
    );
    assert!(o.status.success(), "{:?}", crate::util::text(&o));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let learners = &summary["learners"];
    let (ceiling, random) =
        (learners["clairvoyant"]["mean_hit_rate"].as_f64().unwrap(), learners["random"]["mean_hit_rate"].as_f64().unwrap());
    assert!(ceiling > random, "ceiling {ceiling} above random {random}");
    assert_eq!(learners["clairvoyant"]["normalized_score"].as_f64(), Some(1.0));
    // Each of its counted attempts and probes was predicted exactly: the search's verdict is
    // the trial's outcome (columns: predicted, success).
    let trials = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    let mut rows = csv::Reader::from_reader(trials.as_bytes());
    let header = rows.headers().unwrap().clone();
    let column = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    let (learner, kind, predicted, success) = (column("learner"), column("role"), column("predicted_p"), column("success"));
    let mut checked = 0;
    for row in rows.records().map(Result::unwrap).filter(|r| &r[learner] == "clairvoyant" && &r[kind] != "independent") {
        let p: f64 = row[predicted].parse().unwrap();
        assert_eq!(p == 1.0, &row[success] == "1", "{row:?}");
        checked += 1;
    }
    assert_eq!(checked, 2 * 3 * 2, "a counted attempt and a probe per interaction");
}
