//! Rebuilding the ID3 tree (grow + C4.5 prune) from n exemplars of 5 attributes drawn from
//! the section 3.4 task: (h, w, l) of a random box, (θ, φ) uniform, labelled by the
//! kinematic oracle. IE-ID3 rebuilds after every trial, so this is its inner cost.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use graspbench::learn::{Dataset, Id3Params};
use graspbench::objects::{ObjectSource, RandomBoxes};
use graspbench::oracle::{GraspOracle, KinematicOracle};
use graspbench::seed::{Purpose, SeedStream};

fn task_data(n: usize) -> Dataset {
    let oracle = KinematicOracle::default();
    let objects = RandomBoxes::default();
    let space = oracle.action_space();
    let mut rng = SeedStream::new(0).stream(0, Purpose::Objects);
    let names: Vec<String> = oracle.percept_names().into_iter().chain(space.names.clone()).collect();
    let mut data = Dataset::new(names);
    for _ in 0..n {
        let o = objects.next_object(&mut rng);
        let a = space.sample(&mut rng);
        let p = oracle.perceive(&o, &mut rng);
        let success = oracle.attempt(&o, &p, &a, &mut rng).outcome.is_success();
        let row: Vec<f64> = p.percept.0.iter().chain(&a.0).copied().collect();
        data.push(&row, success).expect("finite rows");
    }
    data
}

fn tree_build(c: &mut Criterion) {
    let mut group = c.benchmark_group("tree_build");
    for n in [300usize, 3_000, 30_000] {
        let data = task_data(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("pruned", n), &data, |b, d| b.iter(|| Id3Params::default().fit(d)));
        let unpruned = Id3Params { prune_confidence: None, ..Id3Params::default() };
        group.bench_with_input(BenchmarkId::new("unpruned", n), &data, |b, d| b.iter(|| unpruned.fit(d)));
    }
    group.finish();
}

criterion_group!(benches, tree_build);
criterion_main!(benches);
