//! A whole scan (sweep, ray casts for the laser and the camera, noise) and its range
//! processing, against bare parry ray casts on the same object shape.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use graspbench::scan::{process, scan};
use graspbench::scene::{Placement, Primitive, Scene, SceneSpec};
use graspbench::seed::{Purpose, SeedStream};
use rapier3d::parry::query::Ray;
use rapier3d::prelude::*;
use std::path::Path;

fn bench_scan(c: &mut Criterion) {
    let spec = SceneSpec::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml"))).unwrap();
    let object = Primitive::parse("box:40x60x100").unwrap();
    let mut scene = Scene::build(&spec, &object, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.5 });
    for _ in 0..20 {
        scene.world.step();
    }
    let mut rng = SeedStream::new(1).stream(0, Purpose::Oracle);
    let rays = scan(&scene.world, &spec.scan_arm, &spec.scanner, &[], &mut rng).unwrap().rays as u64;
    let mut group = c.benchmark_group("scan");
    group.throughput(Throughput::Elements(rays));
    group.bench_function("sweep", |b| b.iter(|| scan(&scene.world, &spec.scan_arm, &spec.scanner, &[], &mut rng).unwrap()));
    let image = scan(&scene.world, &spec.scan_arm, &spec.scanner, &[], &mut rng).unwrap().image;
    let sc = &spec.scanner;
    group.bench_function("process", |b| {
        b.iter(|| process(&image, scene.foam_top_z, sc.background_tolerance_m, sc.erosion_radius, sc.target_points))
    });
    // The same number of rays cast straight at the object's own shape with parry.
    let co = &scene.world.colliders[scene.object.1];
    let (shape, pose) = (co.shared_shape().clone(), *co.position());
    let origins: Vec<Ray> = (0..rays as usize)
        .map(|i| {
            let x = -0.1 + 0.2 * ((i % 133) as f32 / 133.0);
            let y = -0.1 + 0.2 * ((i / 133 % 133) as f32 / 133.0);
            Ray::new(Vector::new(0.0, y, 0.37), Vector::new(x, 0.0, -0.37).normalize())
        })
        .collect();
    group.bench_function("bare_parry_rays", |b| {
        b.iter(|| origins.iter().filter(|r| shape.cast_ray(&pose, r, 10.0, true).is_some()).count())
    });
    group.finish();
}

criterion_group!(benches, bench_scan);
criterion_main!(benches);
