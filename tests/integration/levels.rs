//! Percept and action levels (issue 34): every level runs an epoch with `knn_ci`, protocol 2
//! carries range images to a child learner as base64 float32, a protocol-1 learner is told
//! clearly why it cannot see one, and the tasks that were there before keep their hashes.

use graspbench::bench::Task;
use graspbench::experiment::{run_epoch, SimStudy};
use graspbench::learn::{HostSettings, LearnerSpec};
use graspbench::oracle::{GraspOracle, KinematicOracle};
use graspbench::scene::SceneSpec;
use graspbench::shape::{ActionLevel, PerceptLevel};

fn fixture(name: &str) -> String {
    format!("exec:python3 {}/tests/fixtures/learners/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The study of task `id` cut to `interactions` interactions (also the quality tests').
pub(crate) fn study(id: &str, interactions: usize) -> SimStudy {
    let s = Task::find(id).unwrap().sim_study().unwrap();
    SimStudy { interactions, classification_window: interactions, ..s }
}

#[test]
fn the_tasks_that_were_there_keep_their_hashes() {
    // `graspbench bench --list` before the levels existed (main at cfad343).
    for (id, hash) in [
        ("sim-kinematic-v1", "6f3b199e4111"),
        ("sim-kinematic-v2", "a988c7cc357e"),
        ("sim-physics-v1", "984e3fffa298"),
        ("lab-v1", "d3af09bbde83"),
        ("lab-shape-v1", "11fb3d4a6bc7"),
    ] {
        assert_eq!(&Task::find(id).unwrap().hash()[..12], hash, "{id}");
    }
}

#[test]
fn knn_ci_runs_on_every_percept_level_and_the_richest_action() {
    let scene = SceneSpec::embedded();
    let preshape = ActionLevel::Preshape { offset_max_mm: 45.0, opening_mm: [5.0, 70.0], grip_force_n: [0.5, 15.0] };
    let s = study("sim-kinematic-v1", 30);
    let spec = LearnerSpec::parse("knn_ci").unwrap();
    for level in PerceptLevel::ALL {
        let oracle = KinematicOracle::default().with_levels(&scene, level, preshape);
        let result = run_epoch(&s.protocol(), &spec, 0, &oracle, &s.objects).unwrap();
        assert_eq!(result.hit.len(), 30, "{}", level.key());
        let first = &result.records[0];
        assert_eq!(first.action.0.len(), 5);
        // The log keeps the scalar fields only: a range image or points are not written.
        let logged = if matches!(level, PerceptLevel::RangeImage | PerceptLevel::Points) { 0 } else { oracle.percept_names().len() };
        assert_eq!(first.percept.0.len(), logged, "{}", level.key());
    }
}

#[test]
fn protocol_2_carries_a_range_image_and_a_protocol_1_learner_is_told_why_not() {
    let s = study("sim-kinematic-range-v1", 4);
    let oracle = s.oracle.build();
    let v2 = LearnerSpec::parse(&fixture("v2_arrays.py")).unwrap().with_settings(HostSettings::default());
    let result = run_epoch(&s.protocol(), &v2, 0, oracle.as_ref(), &s.objects).unwrap();
    assert_eq!(result.hit.len(), 4);
    assert_eq!(result.records[0].action.0, [22.5, 22.5, -22.5], "a quarter up each range, as the fixture answers");

    let v1 = LearnerSpec::parse(&fixture("trivial.py")).unwrap();
    let error = run_epoch(&s.protocol(), &v1, 0, oracle.as_ref(), &s.objects).unwrap_err().to_string();
    assert!(
        error.contains("op hello: the learner speaks protocol 1")
            && error.contains("(height_mm 64×64 mm, valid 64×64 1) that only protocol 2 carries"),
        "{error}"
    );
    // The same protocol-1 learner still runs on the tasks it understands.
    let v1_task = study("sim-kinematic-v1", 4);
    run_epoch(&v1_task.protocol(), &v1, 0, v1_task.oracle.build().as_ref(), &v1_task.objects).unwrap();
}
