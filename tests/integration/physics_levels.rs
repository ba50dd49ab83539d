//! The percept and action levels on the rapier trial (issue 34): the paper's action runs the
//! trial it always did, a grasp point and a preshape change what the trial does, a scan shows
//! a box as a range image, points and a superquadric that agree with the box, and the two
//! physics level tasks run the same on one thread as on two.

use graspbench::learn::{values_len, Action, Percept};
use graspbench::objects::TableObject;
use graspbench::oracle::{GraspOracle, Perception, PhysicsOracle, Sight};
use graspbench::scene::{Mount, Placement, Primitive, SceneSpec};
use graspbench::seed::{Purpose, SeedStream};
use graspbench::shape::{ActionLevel, GraspAction, PerceptLevel, GRID_CELLS, POINT_COUNT};
use graspbench::trial::{run_trial, PreparedTrial, TrialReport};
use std::sync::Arc;

/// The box of these tests: 60 mm high, 40 mm wide (x), 100 mm long (y).
const BOX: &str = "box:60x40x100";

fn untimed(report: TrialReport) -> TrialReport {
    TrialReport { wall_ms: 0.0, ..report }
}

fn at_origin() -> Placement {
    Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 }
}

/// The trial of `action` on the box at the origin, aimed in its true frame.
fn trial_of(spec: &SceneSpec, action: &GraspAction) -> TrialReport {
    let object = Primitive::parse(BOX).unwrap();
    let prepared = PreparedTrial::new(spec, &object, &at_origin());
    let frame = prepared.true_frame();
    untimed(prepared.grasp_action(action, &frame, Mount::Free, None))
}

#[test]
fn the_paper_action_runs_the_trial_it_always_did() {
    let spec = SceneSpec::embedded();
    let object = Primitive::parse(BOX).unwrap();
    let plain = untimed(run_trial(&spec, &object, &at_origin(), 20.0, 10.0, Mount::Free, None));
    // A preshape that names the scene's own gripper, and a grasp point at the centre.
    let g = &spec.gripper;
    let same = GraspAction { opening_mm: Some(g.max_opening_mm), grip_force_n: Some(g.grip_force_n), ..GraspAction::approach(20.0, 10.0) };
    assert_eq!(trial_of(&spec, &same), plain);
    // The oracle at each action level, with the paper's action read at that level.
    let table = TableObject::shaped(BOX, Arc::new(object));
    let sight = Sight { placement: at_origin(), ..Sight::of_percept(Percept(Vec::new())) };
    let paper = PhysicsOracle::new(spec.clone(), Mount::Free, Perception::Truth);
    assert_eq!(untimed(paper.trial(&table, &sight, &Action(vec![20.0, 10.0]))), plain);
    let pointed = PhysicsOracle { action: ActionLevel::ApproachPoint { offset_max_mm: 45.0 }, ..paper.clone() };
    assert_eq!(untimed(pointed.trial(&table, &sight, &Action(vec![20.0, 10.0, 0.0]))), plain);
}

#[test]
fn a_grasp_point_and_a_preshape_change_the_trial() {
    let spec = SceneSpec::embedded();
    let across_w = GraspAction::approach(0.0, 0.0);
    let centre = trial_of(&spec, &across_w);
    assert!(centre.outcome.is_success(), "{:?}", centre.outcome);
    // 30 mm along the 100 mm box: still on it, the fingers close across w as at the centre.
    let off = trial_of(&spec, &GraspAction { offset_mm: 30.0, ..across_w });
    assert!(off.outcome.is_success(), "{:?}", off.outcome);
    assert_ne!(off, centre);
    // 70 mm along it: past its end (50 mm), the fingers close on nothing.
    let past = trial_of(&spec, &GraspAction { offset_mm: 70.0, ..across_w });
    assert!(!past.outcome.is_success(), "{:?}", past.outcome);
    // Opened to 30 mm, narrower than the 40 mm box: the fingers land on its top.
    let narrow = trial_of(&spec, &GraspAction { opening_mm: Some(30.0), ..across_w });
    assert!(!narrow.outcome.is_success(), "{:?}", narrow.outcome);
    // A weaker grip still holds the 0.2 kg box and squeezes it less.
    let gentle = trial_of(&spec, &GraspAction { grip_force_n: Some(5.0), ..across_w });
    assert!(gentle.outcome.is_success(), "{:?}", gentle.outcome);
    assert!(gentle.finger_forces_n[0] < centre.finger_forces_n[0], "{:?} vs {:?}", gentle.finger_forces_n, centre.finger_forces_n);
}

/// The oracle at `level`, scanning (or not) the box, and what it saw.
fn sight_at(level: PerceptLevel, perception: Perception) -> Sight {
    let oracle = PhysicsOracle { percept: level, ..PhysicsOracle::new(SceneSpec::embedded(), Mount::Free, perception) };
    let table = TableObject::shaped(BOX, Arc::new(Primitive::parse(BOX).unwrap()));
    let sight = oracle.perceive(&table, &mut SeedStream::new(7).stream(0, Purpose::Oracle));
    assert!(sight.failure.is_none(), "{:?}", sight.failure);
    assert_eq!(sight.percept.0.len(), values_len(&oracle.percept_fields()), "{}", level.key());
    assert_eq!(oracle.percept_fields(), level.fields());
    sight
}

#[test]
fn a_scanned_box_shows_its_shape_its_range_image_and_its_points() {
    for perception in [Perception::Scan, Perception::Truth] {
        let shape = sight_at(PerceptLevel::Shape, perception).percept.0;
        // a1 along w (40 mm), a2 along l (100 mm), a3 vertical (60 mm), flat exponents.
        for (got, half) in shape.iter().zip([20.0, 50.0, 30.0]) {
            assert!((got - half).abs() < 4.0, "{perception:?}: {shape:?}");
        }
        assert!(shape[3] < 0.5 && shape[4] < 0.5, "{perception:?}: {shape:?}");

        let image = sight_at(PerceptLevel::RangeImage, perception).percept.0;
        let cells = GRID_CELLS * GRID_CELLS;
        let valid: Vec<usize> = (0..cells).filter(|&k| image[cells + k] == 1.0).collect();
        // The footprint is 40 × 100 mm: about 13 × 33 cells of 3 mm, seen from above.
        assert!((13 * 30..=15 * 35).contains(&valid.len()), "{perception:?}: {} cells", valid.len());
        let top = valid.iter().map(|&k| image[k]).fold(0.0, f64::max);
        assert!((top - 60.0).abs() < 2.0, "{perception:?}: top {top}");
        assert!((0..cells).all(|k| image[cells + k] == 1.0 || image[k] == 0.0));

        let points = sight_at(PerceptLevel::Points, perception).percept.0;
        assert_eq!(points.len(), 3 * POINT_COUNT);
        for p in points.chunks(3) {
            assert!(p[0].abs() < 23.0 && p[1].abs() < 53.0 && p[2] > 0.0 && p[2] < 62.0, "{perception:?}: {p:?}");
        }
    }
}

/// A bench of `task` on `threads` threads, tiny: its trials.csv.
fn tiny_bench(dir: &std::path::Path, task: &str, threads: &str) -> String {
    let out = dir.join(format!("{task}-t{threads}"));
    let args = ["bench", "--task", task, "--epochs", "2", "--interactions", "3", "--learner", "random", "--threads", threads];
    let o = crate::util::graspbench(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{task}: {:?}", crate::util::text(&o));
    std::fs::read_to_string(out.join("trials.csv")).unwrap()
}

/// The oracle of `task` grading random boxes in a tiny study with `random`, on `threads`.
fn tiny_study(task: &str, threads: usize) -> Vec<graspbench::experiment::EpochResult> {
    use graspbench::experiment::{SimStudy, Task, TaskStudy};
    let TaskStudy::Sim { oracle, .. } = Task::find(task).unwrap().study else { panic!("{task} is a simulation task") };
    let learners = vec![graspbench::learn::LearnerSpec::parse("random").unwrap()];
    let study = SimStudy { epochs: 2, interactions: 3, classification_window: 3, learners, oracle, ..SimStudy::default() };
    graspbench::run::thread_pool(threads).unwrap().install(|| study.run(&|| {}).unwrap())
}

#[test]
fn the_physics_level_tasks_run_the_same_on_one_thread_as_on_two() {
    // The range task's oracle (the scan, the range image, the grasp point) on random boxes,
    // since its suite's meshes are built, not committed; the preshape task as it ships.
    let one = tiny_study("objects-procedural-range-v2", 1);
    assert!(one.iter().all(|e| e.records.len() >= 3), "{one:?}");
    assert!(one.iter().flat_map(|e| &e.records).all(|r| r.action.0.len() == 3));
    // Debug prints every float exactly (shortest round trip), and NaN (the physics oracle's
    // closing extent) as itself, which `==` would not.
    assert_eq!(format!("{one:?}"), format!("{:?}", tiny_study("objects-procedural-range-v2", 2)));
    let dir = crate::util::temp_dir("physics-levels");
    let task = "sim-physics-preshape-v2";
    let csv = tiny_bench(&dir, task, "1");
    assert!(csv.lines().count() > 6 && csv.lines().next().unwrap().contains("grip_force_n"), "{csv}");
    assert_eq!(csv, tiny_bench(&dir, task, "2"));
}
