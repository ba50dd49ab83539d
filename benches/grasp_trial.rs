//! One whole grasp trial (world construction, settle, arm move, guarded approach and close,
//! lift, hold, check) against a bare step loop of the same world, on one thread.

use criterion::{criterion_group, criterion_main, Criterion};
use graspbench::objects::{LoadOptions, MeshObject};
use graspbench::scene::Mount;
use graspbench::scene::{Gripper, ObjectGeometry, Placement, Primitive, Scene, SceneSpec};
use graspbench::trial::{run_trial, Replay};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::path::Path;

fn spec() -> SceneSpec {
    SceneSpec::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml"))).expect("scene")
}

fn grasp_trial(c: &mut Criterion) {
    graspbench::math::flush_denormals();
    let spec = spec();
    let object = Primitive::parse("box:40x60x100").unwrap();
    let at = Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 };
    // The physics steps the trial takes (its glided ticks take none).
    let steps = {
        let r = run_trial(&spec, &object, &at, 0.0, 0.0, Mount::Arm, None);
        r.steps - r.glided_steps
    };
    let mut group = c.benchmark_group("grasp_trial");
    group.sample_size(30);
    group.bench_function("arm_box_top_down_success", |b| b.iter(|| run_trial(&spec, &object, &at, 0.0, 0.0, Mount::Arm, None)));
    group.bench_function("free_gripper_box_top_down_success", |b| b.iter(|| run_trial(&spec, &object, &at, 0.0, 0.0, Mount::Free, None)));
    group.bench_function("arm_box_across_l_failure", |b| b.iter(|| run_trial(&spec, &object, &at, 90.0, 0.0, Mount::Arm, None)));
    // The replay's cost (issue 16: at most 20 % of a trial): the same trials recording every
    // body's meshes once and poses, contacts and measurements every fifth step.
    let replayed = |object: &dyn ObjectGeometry| {
        let mut replay = Replay::default();
        run_trial(&spec, object, &at, 0.0, 0.0, Mount::Arm, Some(&mut replay));
        replay
    };
    group.bench_function("arm_box_top_down_success_with_replay", |b| b.iter(|| replayed(&object)));
    let stapler_obj = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/objects/stapler.obj"));
    let stapler = MeshObject::load(stapler_obj, &LoadOptions::default()).expect("the stapler loads");
    group.bench_function("arm_stapler_top_down_success", |b| b.iter(|| run_trial(&spec, &stapler, &at, 0.0, 0.0, Mount::Arm, None)));
    group.bench_function("arm_stapler_top_down_success_with_replay", |b| b.iter(|| replayed(&stapler)));
    // The same world (table, pad, object, gripper) stepped as often as the trial takes physics
    // steps, with no trial logic: the ratio of the two is the trial logic's overhead.
    group.bench_function(format!("bare_step_loop_{steps}_steps"), |b| {
        b.iter(|| {
            let mut scene = Scene::build(&spec, &object, &at);
            let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
            let pose = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.2), down);
            let _gripper = Gripper::build(&mut scene.world, &spec.gripper, &spec.physics, &pose);
            for _ in 0..steps {
                scene.world.step();
            }
            scene
        })
    });
    group.finish();
}

criterion_group!(benches, grasp_trial);
criterion_main!(benches);
