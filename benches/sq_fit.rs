//! One superquadric fit (Solina–Bajcsy cost, MPFIT, moment starts, Cauchy reweighting) of a
//! 2,000-point cloud: the noisy 1 mm top view of a box-like object resting on a table, as the
//! scanner delivers it for every grasp trial.

use criterion::{criterion_group, criterion_main, Criterion};
use graspbench::seed::{Purpose, SeedStream};
use graspbench::shape::{fit_superquadric, Axis, FitOptions, Superquadric, TopViewGrid};
use nalgebra::Point3;
use rand_distr::{Distribution, Normal};

/// A 44 × 46 mm footprint, 30 mm high, yawed 0.4 rad: 2,000 points after trimming to size.
fn cloud() -> Vec<Point3<f64>> {
    let sq = Superquadric::resting([0.022, 0.023, 0.015], [0.1, 0.1], Axis::Z, 0.4, 0.0, 0.0003, 0.0007).expect("valid");
    let mut rng = SeedStream::new(0).stream(0, Purpose::Oracle);
    let noise = Normal::new(0.0, 0.0005).expect("valid sigma");
    let mut points: Vec<Point3<f64>> = sq
        .top_view(&TopViewGrid::covering(&sq, 0.001))
        .points()
        .into_iter()
        .map(|p| Point3::new(p.x, p.y, p.z + noise.sample(&mut rng)))
        .collect();
    assert!(points.len() >= 2000, "{} points", points.len());
    let stride = points.len() as f64 / 2000.0;
    points = (0..2000).map(|k| points[(k as f64 * stride) as usize]).collect();
    points
}

fn sq_fit(c: &mut Criterion) {
    let points = cloud();
    let options = FitOptions::on_table(0.0);
    let mut group = c.benchmark_group("sq_fit");
    group.bench_function("top_view_2000", |b| b.iter(|| fit_superquadric(&points, &options).expect("fits")));
    group.finish();
}

criterion_group!(benches, sq_fit);
criterion_main!(benches);
