//! A whole scan (sweep, ray casts for the laser and the camera, noise), its range processing
//! and the superquadric fit, against bare parry ray casts on the same shape the scanner sees:
//! a box primitive and the stapler's triangle mesh.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use graspbench::objects::{LoadOptions, MeshObject};
use graspbench::scan::{process, scan};
use graspbench::scene::{ObjectGeometry, Placement, Primitive, Scene, SceneSpec};
use graspbench::seed::{Purpose, SeedStream};
use graspbench::shape::{fit_superquadric, FitOptions};
use rapier3d::parry::query::Ray;
use rapier3d::prelude::*;
use std::path::Path;

fn root(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Benchmarks scanning `object` (called `name`) on the pad of `spec`.
fn bench_object(c: &mut Criterion, spec: &SceneSpec, name: &str, object: &dyn ObjectGeometry) {
    let mut scene = Scene::build(spec, object, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.5 });
    scene.settle(20);
    let mut rng = SeedStream::new(1).stream(0, Purpose::Oracle);
    let rays = scan(&scene.world, &spec.scan_arm, &spec.scanner, &[], &mut rng).unwrap().rays as u64;
    let sc = &spec.scanner;
    let mut group = c.benchmark_group(format!("scan_{name}"));
    group.throughput(Throughput::Elements(rays));
    group.bench_function("sweep", |b| b.iter(|| scan(&scene.world, &spec.scan_arm, sc, &[], &mut rng).unwrap()));
    let image = scan(&scene.world, &spec.scan_arm, sc, &[], &mut rng).unwrap().image;
    group.bench_function("process", |b| {
        b.iter(|| process(&image, scene.foam_top_z, sc.background_tolerance_m, sc.erosion_radius, sc.target_points))
    });
    // Sweep, processing and fit: what one percept costs.
    let on_table = FitOptions::on_table(scene.foam_top_z);
    group.bench_function("whole_scan_and_fit", |b| {
        b.iter(|| {
            let image = scan(&scene.world, &spec.scan_arm, sc, &[], &mut rng).unwrap().image;
            let points = process(&image, scene.foam_top_z, sc.background_tolerance_m, sc.erosion_radius, sc.target_points);
            fit_superquadric(&points.subsampled, &on_table).map(|f| f.hwl)
        })
    });
    // The same number of rays cast straight at the shape the scanner sees (a mesh object's
    // triangle mesh, a primitive's own shape), with parry alone.
    let seen = scene.object_visual.unwrap_or(scene.object.1);
    let co = &scene.world.colliders[seen];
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

fn bench_scan(c: &mut Criterion) {
    let spec = SceneSpec::load(&root("scenes/lab.toml")).unwrap();
    bench_object(c, &spec, "box", &Primitive::parse("box:40x60x100").unwrap());
    let cache = std::env::temp_dir().join("graspbench-bench-cache");
    let options = LoadOptions { cache_dir: Some(cache), ..LoadOptions::default() };
    let stapler = MeshObject::from_sidecar(&root("objects/stapler.toml"), &options).unwrap();
    bench_object(c, &spec, "stapler", &stapler);
}

criterion_group!(benches, bench_scan);
criterion_main!(benches);
