//! The laser-stripe scanner: shadows, noise from the seed, and the percept it yields.

use graspbench::scan::perceive;
use graspbench::scene::{Placement, Primitive, Scene, SceneSpec};
use graspbench::seed::{Purpose, SeedStream};
use std::path::Path;

fn lab() -> SceneSpec {
    SceneSpec::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml"))).unwrap()
}

fn scanned_hwl(shape: &str, yaw_deg: f64, seed: u64) -> ([f64; 3], usize) {
    let spec = lab();
    let object = Primitive::parse(shape).unwrap();
    let mut scene = Scene::build(&spec, &object, &Placement { xy_m: [0.0, 0.0], yaw_rad: yaw_deg.to_radians() });
    scene.settle(20);
    let mut rng = SeedStream::new(seed).stream(0, Purpose::Oracle);
    let seen = perceive(&scene, &spec, &mut rng).unwrap();
    (seen.fit.unwrap().hwl, seen.scan.shadowed)
}

#[test]
fn a_scanned_box_gives_its_extents_within_a_few_millimetres() {
    for yaw in [0.0, 30.0, 75.0] {
        let (hwl, shadowed) = scanned_hwl("box:40x60x100", yaw, 1);
        let truth = [0.040, 0.060, 0.100];
        for (f, t) in hwl.iter().zip(truth) {
            assert!((f - t).abs() < 0.003, "yaw {yaw}: fitted {hwl:?} vs {truth:?}");
        }
        assert!(shadowed > 0, "a 40 mm box casts a triangulation shadow");
    }
}

#[test]
fn the_scan_is_deterministic_in_its_seed() {
    assert_eq!(scanned_hwl("sphere:50", 0.0, 7).0.map(f64::to_bits), scanned_hwl("sphere:50", 0.0, 7).0.map(f64::to_bits));
    assert_ne!(scanned_hwl("sphere:50", 0.0, 7).0, scanned_hwl("sphere:50", 0.0, 8).0);
}
