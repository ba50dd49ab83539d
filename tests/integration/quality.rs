//! The graded outcome (issue 34): the physics trial's load-ramp quality, the kinematic
//! model's hold margin, the quality in the records and in protocol 2's `observe`, and
//! `ie_regtree` on every percept level.

use crate::levels::study;
use graspbench::experiment::run_epoch;
use graspbench::learn::{Action, LearnerSpec};
use graspbench::objects::{resolve_object, LoadOptions};
use graspbench::oracle::KinematicOracle;
use graspbench::scene::{Mount, Placement, SceneSpec};
use graspbench::shape::{ActionLevel, PerceptLevel};
use graspbench::trial::run_trial;

fn fixture(args: &str) -> String {
    format!("exec:python3 {}/tests/fixtures/learners/quality_check.py {args}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn a_physics_grasp_is_graded_after_its_verdict() {
    let place = Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 };
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let stapler = resolve_object("stapler", &root.join("objects"), &LoadOptions::default()).unwrap();
    for scene in [SceneSpec::embedded(), SceneSpec::load(&root.join("scenes/lab-v2.toml")).unwrap()] {
        // Across the stapler's middle the grip carries its Coulomb prediction; 30° off it
        // turns in the pads before that.
        let centred = run_trial(&scene, &stapler, &place, 0.0, 0.0, Mount::Arm, None);
        let turned = run_trial(&scene, &stapler, &place, 30.0, 0.0, Mount::Arm, None);
        assert!(centred.outcome.is_success() && turned.outcome.is_success(), "{:?} {:?}", centred.outcome, turned.outcome);
        assert_eq!(centred.quality, 1.0);
        assert!(turned.quality > 0.3 && turned.quality < 0.95, "{}", turned.quality);
        // A failure has quality 0.
        let failed = run_trial(&scene, &stapler, &place, 90.0, 0.0, Mount::Arm, None);
        assert!(!failed.outcome.is_success());
        assert_eq!(failed.quality, 0.0);
    }
}

#[test]
fn the_kinematic_preshape_quality_is_the_hold_margin_and_protocol_2_carries_it() {
    let s = study("sim-kinematic-preshape-v1", 40);
    let oracle = s.oracle.build();
    let result = run_epoch(&s.protocol(), &LearnerSpec::parse("ie_regtree").unwrap(), 0, oracle.as_ref(), &s.objects).unwrap();
    let scene = SceneSpec::embedded();
    let g = &scene.gripper;
    let preshape =
        ActionLevel::Preshape { offset_max_mm: 45.0, opening_mm: [g.min_opening_mm, g.max_opening_mm], grip_force_n: [0.5, 15.0] };
    let model = KinematicOracle::default().with_levels(&scene, PerceptLevel::Extents, preshape);
    let mut graded = 0;
    for r in &result.records {
        let expected = if r.success { model.hold_margin(&Action(r.action.0.clone())) } else { 0.0 };
        assert!((r.quality - expected).abs() < 1e-12, "{r:?}");
        graded += usize::from(r.quality > 0.0 && r.quality < 1.0);
    }
    assert!(graded > 0, "some successes are graded below 1");
    for version in ["1", "2"] {
        let spec = LearnerSpec::parse(&fixture(version)).unwrap();
        run_epoch(&study("sim-kinematic-preshape-v1", 6).protocol(), &spec, 0, oracle.as_ref(), &s.objects).unwrap();
    }
}

#[test]
fn ie_regtree_runs_on_every_percept_level() {
    let scene = SceneSpec::embedded();
    let preshape = ActionLevel::Preshape { offset_max_mm: 45.0, opening_mm: [5.0, 70.0], grip_force_n: [0.5, 15.0] };
    let s = study("sim-kinematic-v1", 30);
    let spec = LearnerSpec::parse("ie_regtree").unwrap();
    for level in PerceptLevel::ALL {
        let oracle = KinematicOracle::default().with_levels(&scene, level, preshape);
        let result = run_epoch(&s.protocol(), &spec, 0, &oracle, &s.objects).unwrap();
        assert_eq!(result.hit.len(), 30, "{}", level.key());
        assert!(result.records.iter().all(|r| (0.0..=1.0).contains(&r.quality)), "{}", level.key());
    }
}
