//! The rapier grasp trial: the must-show cases, force readouts, determinism and bad
//! scene files.

use graspbench::scene::Mount;
use graspbench::scene::{Placement, Primitive, Scene, SceneSpec};
use graspbench::trial::{run_trial, MeshRole, Replay, TrialReport};
use std::path::Path;

fn lab() -> SceneSpec {
    SceneSpec::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml"))).expect("the default scene loads")
}

fn trial(shape: &str, theta: f64, phi: f64, mount: Mount) -> TrialReport {
    let object = Primitive::parse(shape).unwrap();
    run_trial(&lab(), &object, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 }, theta, phi, mount, None)
}

#[test]
fn box_across_w_from_above_succeeds() {
    for mount in [Mount::Arm, Mount::Free] {
        let r = trial("box:40x60x100", 0.0, 0.0, mount);
        assert_eq!(r.outcome.name(), "Success", "{mount:?}: {r:?}");
        assert!(r.lift_m > 0.09, "{r:?}");
        assert!(r.slip_m < 0.002, "{r:?}");
        // The pads close on the 60 mm width.
        assert!((r.final_gap_m - 0.060).abs() < 0.002, "{r:?}");
    }
}

#[test]
fn box_across_l_fails_honestly() {
    let r = trial("box:40x60x100", 90.0, 0.0, Mount::Arm);
    assert!(!r.outcome.is_success(), "{r:?}");
    assert_eq!(r.outcome.name(), "ApproachCollision", "the 70 mm fingers land on the 100 mm length: {r:?}");
    assert!(r.lift_m.abs() < 0.005);
}

#[test]
fn sphere_succeeds_and_large_cube_fails() {
    let sphere = trial("sphere:50", 0.0, 0.0, Mount::Arm);
    assert_eq!(sphere.outcome.name(), "Success", "{sphere:?}");
    let cube = trial("box:100x100x100", 0.0, 0.0, Mount::Arm);
    assert!(!cube.outcome.is_success(), "{cube:?}");
}

#[test]
fn grip_force_reads_the_commanded_force_within_5_percent() {
    let spec = lab();
    let r = trial("box:40x60x100", 0.0, 0.0, Mount::Free);
    for f in r.finger_forces_n {
        assert!((f - spec.gripper.grip_force_n).abs() < 0.05 * spec.gripper.grip_force_n, "{f} N vs {} N", spec.gripper.grip_force_n);
    }
}

#[test]
fn a_resting_box_reads_its_weight_within_2_percent() {
    let spec = lab();
    let object = Primitive::parse("box:40x60x100").unwrap();
    let mut scene = Scene::build(&spec, &object, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 });
    for _ in 0..500 {
        scene.world.step();
    }
    let dt = f64::from(scene.world.integration_parameters.dt);
    let force =
        scene.world.narrow_phase.contact_pair(scene.object.1, scene.foam.1).map_or(0.0, |p| f64::from(p.total_impulse_magnitude()) / dt);
    let weight = spec.object.mass_kg * 9.81;
    assert!((force - weight).abs() < 0.02 * weight, "{force} N vs m·g = {weight} N");
}

#[test]
fn an_unreachable_approach_is_reported_as_such() {
    // The object on the far edge of the table, beyond the reach of an arm standing on the
    // near side.
    let object = Primitive::parse("sphere:50").unwrap();
    let placement = Placement { xy_m: [0.0, 0.40], yaw_rad: 0.0 };
    let r = run_trial(&lab(), &object, &placement, 0.0, 75.0, Mount::Arm, None);
    assert_eq!(r.outcome.name(), "Unreachable", "{r:?}");
    // The same approach with a free gripper is physically fine.
    let free = run_trial(&lab(), &object, &placement, 0.0, 75.0, Mount::Free, None);
    assert_ne!(free.outcome.name(), "Unreachable");
}

#[test]
fn the_same_trial_is_bit_identical_twice_and_on_other_threads() {
    let key = |r: &TrialReport| (r.outcome.name(), r.finger_forces_n.map(f64::to_bits), r.lift_m.to_bits(), r.slip_m.to_bits(), r.steps);
    let a = trial("box:40x60x100", 10.0, 20.0, Mount::Arm);
    let b = trial("box:40x60x100", 10.0, 20.0, Mount::Arm);
    assert_eq!(key(&a), key(&b));
    let pool = |n| graspbench::run::thread_pool(n).unwrap();
    let on = |n: usize| {
        pool(n).install(|| {
            use rayon::prelude::*;
            (0..4).into_par_iter().map(|i| key(&trial("box:40x60x100", 10.0 * f64::from(i), 20.0, Mount::Arm))).collect::<Vec<_>>()
        })
    };
    assert_eq!(on(1), on(2));
}

#[test]
fn bad_scene_files_name_the_file_and_field() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml")).unwrap();
    let cases = [
        (text.replace("mass_kg = 0.2", "mass_kg = 0.2\ncolour = 3"), "unknown field `colour`"),
        (text.replace("mass_kg = 0.2", "mass_kg = -0.2"), "object.mass_kg"),
        (text.replace("min_opening_mm = 5.0", "min_opening_mm = 80.0"), "gripper.min_opening_mm"),
        (text.replace("check_n = 1.0", "check_n = nan"), "guards.check_n"),
        (text.replace("shape = \"box:40x60x100\"", "shape = \"cube:40\""), "object.shape"),
        (text.replace("dt_s = 0.002", "dt_s = \"fast\""), "dt_s"),
    ];
    for (body, expected) in cases {
        let e = SceneSpec::parse(&body, Path::new("scenes/bad.toml")).unwrap_err().to_string();
        assert!(e.starts_with("scenes/bad.toml"), "{e}");
        assert!(e.contains(expected), "{expected}: {e}");
    }
    let e = SceneSpec::load(Path::new("scenes/missing.toml")).unwrap_err().to_string();
    assert!(e.contains("scenes/missing.toml"), "{e}");
}

#[test]
fn the_protocol_loop_runs_on_the_physics_oracle() {
    use graspbench::experiment::{run_epoch, SimStudy};
    use graspbench::learn::LearnerSpec;
    use graspbench::objects::RandomBoxes;
    use graspbench::oracle::{GraspOracle, KinematicOracle, Perception, PhysicsOracle};
    let study = SimStudy { interactions: 6, classification_window: 6, ..SimStudy::default() }.protocol();
    let physics = PhysicsOracle::new(lab(), Mount::Free, Perception::Truth);
    let boxes = RandomBoxes::default();
    let ie_id3 = LearnerSpec::parse("ie_id3").unwrap();
    let on_physics = run_epoch(&study, &ie_id3, 0, &physics, &boxes).unwrap();
    let on_kinematic = run_epoch(&study, &ie_id3, 0, &KinematicOracle::default(), &boxes).unwrap();
    assert_eq!(on_physics.hit.len(), 6);
    assert_eq!(on_physics.records.len(), on_kinematic.records.len());
    // The same first object and first (uninformed) action on either oracle.
    assert_eq!(on_physics.records[0].dims, on_kinematic.records[0].dims);
    assert_eq!(on_physics.records[0].action, on_kinematic.records[0].action);
    assert_eq!(physics.percept_names(), KinematicOracle::default().percept_names());
    // With scanned perception the record keeps the true extents beside the fitted ones.
    let scanned = PhysicsOracle { perception: Perception::Scan, ..physics };
    let epoch = run_epoch(&study, &ie_id3, 0, &scanned, &boxes).unwrap();
    // Every attempt grasped the object exactly as it was scanned (the rebuilt scene settled
    // bit for bit where the scanned one did), and the fitted frame was close to the truth.
    for r in &epoch.records {
        assert_ne!(&*r.mode, "PhysicsInvalid", "{r:?}");
        assert!(r.centroid_error_mm.unwrap() < 5.0 && r.yaw_error_deg.unwrap() < 3.0, "{r:?}");
    }
    let first = &epoch.records[0];
    let truth = [first.dims.h_mm, first.dims.w_mm, first.dims.l_mm];
    // The canonical form orders the horizontal extents w ≤ l. A tall box casts long
    // triangulation shadows, so allow a few millimetres of fitting error.
    let canonical = [truth[0], truth[1].min(truth[2]), truth[1].max(truth[2])];
    for (p, t) in first.percept.0.iter().zip(canonical) {
        assert!((p - t).abs() < 6.0, "fitted {:?} vs true (h, w ≤ l) {canonical:?}", first.percept.0);
    }
}

/// An object the scanner cannot see (a 2 mm bead under a 1.5 mm stripe, erased by the mask's
/// opening): no percept, no grasp aimed at the true pose, nothing learned from it.
#[test]
fn an_object_the_scanner_cannot_see_is_a_perception_failure_never_the_truth() {
    use graspbench::experiment::{run_epoch, SimStudy};
    use graspbench::learn::LearnerSpec;
    use graspbench::objects::{ObjectSource, TableObject};
    use graspbench::oracle::{GraspOracle, Perception, PhysicsOracle, PERCEPTION_FAILED};
    use graspbench::seed::{ExpRng, Purpose, SeedStream};
    use std::sync::Arc;
    struct Bead;
    impl ObjectSource for Bead {
        fn next_object(&self, _rng: &mut ExpRng) -> TableObject {
            TableObject::shaped("bead", Arc::new(Primitive::parse("sphere:2").unwrap()))
        }
    }
    let oracle = PhysicsOracle::new(lab(), Mount::Free, Perception::Scan);
    let mut rng = SeedStream::new(1).stream(0, Purpose::Oracle);
    let sight = oracle.perceive(&Bead.next_object(&mut rng), &mut rng);
    let why = sight.failure.clone().expect("a 2 mm bead is not seen");
    // Named with its size (issue 14), not "0 points".
    assert!(why.starts_with("sphere:2 (2.0 × 2.0 × 2.0 mm) is too small for the scanner: 0 object points"), "{why}");
    assert!(sight.percept.0.iter().all(|v| v.is_nan()) && sight.frame.is_none(), "{sight:?}");
    let protocol = SimStudy { interactions: 3, classification_window: 3, ..SimStudy::default() }.protocol();
    let epoch = run_epoch(&protocol, &LearnerSpec::parse("ie_id3").unwrap(), 0, &oracle, &Bead).unwrap();
    assert!(!epoch.records.is_empty());
    for r in &epoch.records {
        assert_eq!(&*r.mode, PERCEPTION_FAILED, "{r:?}");
        assert!(!r.success && r.action.0.iter().all(|v| v.is_nan()) && r.predicted.is_nan(), "{r:?}");
    }
    assert!(epoch.hit.iter().all(|&h| h == 0.0));
}

#[test]
fn a_replay_records_the_trial_without_changing_it() {
    // The box grasped across w from above, with and without a replay: the same trial
    // (recording reads the world, never steps or changes it), and a replay that tells it.
    let object = Primitive::parse("box:40x60x100").unwrap();
    let at = Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 };
    let mut replay = Replay::default();
    let recorded = run_trial(&lab(), &object, &at, 0.0, 0.0, Mount::Arm, Some(&mut replay));
    let plain = run_trial(&lab(), &object, &at, 0.0, 0.0, Mount::Arm, None);
    assert_eq!(TrialReport { wall_ms: 0.0, ..recorded.clone() }, TrialReport { wall_ms: 0.0, ..plain });
    assert!(replay.record_s > 0.0 && replay.record_s * 1e3 < recorded.wall_ms);

    // Every fifth step is a frame, and the phases come in order.
    assert_eq!(replay.frames.len(), recorded.force_trace.len());
    let order = ["transit", "approach", "close", "lift", "hold"];
    let ranks: Vec<usize> = replay.frames.iter().map(|f| order.iter().position(|p| *p == f.phase).unwrap()).collect();
    assert!(ranks.windows(2).all(|w| w[0] <= w[1]) && ranks[0] == 0 && *ranks.last().unwrap() == 4, "{ranks:?}");

    // Meshes: the box and the gripper as cuboids (8 vertices), the arm's six links, the
    // table and the pedestal fixed in the world.
    let meshes = |body: &str| replay.meshes.iter().filter(|m| m.body == body).collect::<Vec<_>>();
    for body in ["object", "foam", "palm", "finger_left", "finger_right", "table"] {
        let m = meshes(body);
        assert_eq!(m.len(), 1, "{body}");
        assert_eq!((m[0].mesh.vertices.len(), m[0].role), (8, MeshRole::Collision), "{body}");
    }
    assert!((1..=6).all(|k| meshes(&format!("link_{k}")).len() == 1));
    assert!(meshes("table")[0].fixed && meshes("pedestal")[0].fixed && !meshes("object")[0].fixed);

    // At the end of the hold the contact forces of each finger on the box add up to the
    // frame's finger force (~10 N, the grip force), at points on the box's ±x faces.
    let last = replay.frames.last().unwrap();
    assert!((last.lift_m - recorded.lift_m).abs() < 0.002 && last.slip_m < 0.002, "{last:?}");
    let object_z = last.bodies[0].1[2];
    for (i, finger) in ["finger_left", "finger_right"].iter().enumerate() {
        let on: Vec<_> =
            last.contacts.iter().filter(|c| c.between.contains(&finger.to_string()) && c.between.contains(&"object".to_string())).collect();
        let total: f64 = on.iter().map(|c| c.force_n).sum();
        assert!((total - last.finger_forces_n[i]).abs() < 1e-6 * total.max(1.0), "{finger}: {total} vs {:?}", last.finger_forces_n);
        assert!(total > 5.0, "{finger}: {total} N");
        for c in on {
            assert!((c.point_m[0].abs() - 0.030).abs() < 0.002 && (c.point_m[2] - object_z).abs() < 0.021, "{c:?}");
            assert!(c.normal[0].abs() > 0.99, "{c:?}");
        }
    }
}

#[test]
fn the_free_space_glide_skips_steps_and_keeps_the_grasp() {
    let object = Primitive::parse("box:40x60x100").unwrap();
    let at = Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 };
    let glide = lab();
    assert!(glide.integration.glide_clearance_m > 0.0, "scenes/lab.toml glides");
    let mut stepped = lab();
    stepped.integration.glide_clearance_m = 0.0;
    for (mount, free_ticks) in [(Mount::Arm, 300), (Mount::Free, 101)] {
        let g = run_trial(&glide, &object, &at, 0.0, 0.0, mount, None);
        let s = run_trial(&stepped, &object, &at, 0.0, 0.0, mount, None);
        assert_eq!(s.glided_steps, 0, "{mount:?}: clearance 0 steps every tick");
        // The open fingers pass 5 mm beside the 60 mm box: the whole transit (200 ticks with
        // the arm, 1 without) and the 100-tick approach glide, and the close is stepped.
        assert_eq!(g.glided_steps, free_ticks, "{mount:?}: {g:?}");
        assert_eq!((g.steps, g.outcome.name()), (s.steps, s.outcome.name()), "{mount:?}");
        for (a, b) in g.finger_forces_n.iter().zip(s.finger_forces_n) {
            assert!((a - b).abs() < 0.002 * b, "{mount:?}: {a} N glided, {b} N stepped");
        }
        // The slip in the grasp is under a millimetre either way (the held phases' 6 ms
        // step lets the box creep about half a millimetre): the glide may move it by a fraction.
        assert!((g.lift_m - s.lift_m).abs() < 1e-4 && (g.slip_m - s.slip_m).abs() < 5e-4, "{mount:?}: {g:?} vs {s:?}");
    }
    // Across the 100 mm length the fingers land on the box: the glide ends before they
    // touch, and the stepped rest of the approach still trips the guard.
    let across = run_trial(&glide, &object, &at, 90.0, 0.0, Mount::Arm, None);
    assert_eq!(across.outcome.name(), "ApproachCollision", "{across:?}");
    assert!(across.approach_stopped_early, "{across:?}");
    assert!(across.glided_steps > 200 && across.glided_steps < 300, "{across:?}");
}

#[test]
fn the_held_phases_longer_step_keeps_the_grasp_and_its_time() {
    let object = Primitive::parse("box:40x60x100").unwrap();
    let at = Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 };
    let held = lab();
    assert_eq!(held.integration.held_dt(), 3.0 * held.integration.dt_s, "scenes/lab.toml: a 6 ms step once held");
    let mut one_step = lab();
    one_step.integration.held_dt_s = None;
    for mount in [Mount::Arm, Mount::Free] {
        let h = run_trial(&held, &object, &at, 0.0, 0.0, mount, None);
        let o = run_trial(&one_step, &object, &at, 0.0, 0.0, mount, None);
        assert_eq!((h.outcome.name(), o.outcome.name()), ("Success", "Success"), "{mount:?}");
        // The grip's 0.1 s settling, the 0.45 s lift and the 0.2 s hold: 375 steps of 2 ms,
        // 126 of 6 ms (17 + 75 + 34, the settling and the hold rounded up to whole steps),
        // over the same simulated time to within those roundings.
        assert_eq!(o.steps - h.steps, 249, "{mount:?}: {} vs {} steps", h.steps, o.steps);
        assert!((h.sim_s - o.sim_s).abs() < 0.0065, "{mount:?}: {} vs {} s", h.sim_s, o.sim_s);
        for (a, b) in h.finger_forces_n.iter().zip(o.finger_forces_n) {
            assert!((a - 10.0).abs() < 0.02 && (b - 10.0).abs() < 0.02, "{mount:?}: {a} N, {b} N against the 10 N grip");
        }
        assert!((h.lift_m - o.lift_m).abs() < 1e-4 && h.slip_m < 1e-3, "{mount:?}: {h:?} vs {o:?}");
        assert!((h.force_trace.last().unwrap()[0] - h.sim_s).abs() < 0.021, "{mount:?}: the trace keeps simulated time");
    }
}

#[test]
fn the_pad_sleeps_once_unloaded_and_wakes_under_a_falling_object() {
    let spec = lab();
    let object = Primitive::parse("box:40x60x100").unwrap();
    let mut scene = Scene::build(&spec, &object, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 });
    let steps = |seconds: f64| (seconds / spec.integration.dt_s).round() as usize;
    scene.settle(steps(0.5));
    let (pad, box_body) = (scene.foam.0, scene.object.0);
    assert!(!scene.world.bodies[pad].is_sleeping(), "an object rests on the pad: their island stays awake");
    let rest_z = scene.object_pose().translation.z;
    // Lift the box 5 cm clear: the pad, alone, falls asleep.
    let lifted = scene.world.bodies[box_body].translation() + rapier3d::prelude::Vector::new(0.0, 0.0, 0.05);
    scene.world.bodies[box_body].set_body_type(rapier3d::prelude::RigidBodyType::KinematicPositionBased, true);
    scene.world.bodies[box_body].set_next_kinematic_translation(lifted);
    scene.settle(steps(0.3));
    assert!(scene.world.bodies[pad].is_sleeping(), "nothing on the pad: it sleeps");
    // Let it fall back: it wakes the pad and comes to rest where it rested before.
    scene.world.bodies[box_body].set_body_type(rapier3d::prelude::RigidBodyType::Dynamic, true);
    scene.settle(steps(0.6));
    assert!(!scene.world.bodies[pad].is_sleeping(), "the landing woke the pad");
    let z = scene.object_pose().translation.z;
    assert!((z - rest_z).abs() < 2e-4, "the box rests at {z} m against {rest_z} m before");
}

#[test]
fn a_scene_that_would_take_forever_is_refused_by_the_cli_before_any_work() {
    // dt_s = 1e-12 once passed validation and `trial` ran until killed; a settle of a
    // million seconds is within every field's own bound but over the trial's step cap.
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml")).unwrap();
    let dir = super::util::temp_dir("forever-scene");
    for (from, to, field) in [("dt_s = 0.002", "dt_s = 1e-12", "integration.dt_s"), ("settle_s = 0.1", "settle_s = 1e6", "trial.settle_s")]
    {
        let path = dir.join("forever.toml");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let out = super::util::graspbench(&["trial", "--scene", path.to_str().unwrap(), "--object", "box:40x60x100", "--json"]);
        let (stdout, stderr) = super::util::text(&out);
        assert!(!out.status.success() && stdout.is_empty(), "{to}: {stdout}");
        assert!(stderr.contains("forever.toml") && stderr.contains(&format!("field `{field}`")), "{to}: {stderr}");
    }
}
