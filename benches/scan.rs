//! A whole scan (sweep, ray casts for the laser and the camera, noise), its range processing
//! and the superquadric fit, against bare parry ray casts on the same shape the scanner sees:
//! a box primitive and the stapler's triangle mesh.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use graspbench::objects::{LoadOptions, MeshObject};
use graspbench::scan::{perceive, process, scan};
use graspbench::scene::HIDDEN_FROM_SCANNER;
use graspbench::scene::{ObjectGeometry, Placement, Primitive, Scene, SceneSpec};
use graspbench::seed::{Purpose, SeedStream};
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
    group.bench_function("whole_scan_and_fit", |b| b.iter(|| perceive(&scene, spec, &mut rng).unwrap().fit.map(|f| f.hwl)));
    // The scanner's own ray geometry with parry alone: for every sample of the sweep a laser
    // ray from the head to the table, the nearest hit among the shapes the scanner sees (a
    // mesh object's triangle mesh, the pad, the table), and for a hit the camera's ray back to
    // it. What the scanner adds on top is its own work: the arm's kinematics, the query
    // pipeline, noise and the image.
    let shapes: Vec<(SharedShape, Pose)> = scene
        .world
        .colliders
        .iter()
        .filter(|(_, co)| co.user_data & HIDDEN_FROM_SCANNER == 0)
        .map(|(_, co)| (co.shared_shape().clone(), *co.position()))
        .collect();
    let nearest = |ray: &Ray, max: f32| shapes.iter().filter_map(|(s, p)| s.cast_ray(p, ray, max, true)).min_by(f32::total_cmp);
    let (n_x, n_y) = (
        (2.0 * sc.half_window_m[0] / sc.resolution_m).round() as usize + 1,
        (2.0 * sc.half_window_m[1] / sc.resolution_m).round() as usize + 1,
    );
    let height = sc.height_m as f32;
    let bare = || {
        let mut rays = 0usize;
        for iy in 0..n_y {
            let y = (-sc.half_window_m[1] + iy as f64 * sc.resolution_m) as f32;
            let (laser, camera) = (Vector::new(0.0, y, height), Vector::new(0.0, y - sc.baseline_m as f32, height));
            for ix in 0..n_x {
                let x = (-sc.half_window_m[0] + ix as f64 * sc.resolution_m) as f32;
                let dir = (Vector::new(x, y, 0.0) - laser).normalize();
                rays += 1;
                let Some(toi) = nearest(&Ray::new(laser, dir), 10.0) else { continue };
                let to_hit = laser + dir * toi - camera;
                let dist = to_hit.length();
                rays += 1;
                std::hint::black_box(nearest(&Ray::new(camera, to_hit / dist), dist - 1e-4));
            }
        }
        rays
    };
    let bare_rays = bare() as u64;
    group.throughput(Throughput::Elements(bare_rays));
    group.bench_function("bare_parry_rays", |b| b.iter(bare));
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
