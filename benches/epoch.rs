//! One epoch of the section 3.4 study (300 interactions with probes and independent cases)
//! per learner: the unit of work the paper-scale run repeats 200 times per learner.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use graspbench::experiment::{run_epoch, SimStudy};
use graspbench::learn::LearnerSpec;

fn epoch(c: &mut Criterion) {
    let study = SimStudy::default();
    let oracle = study.oracle.build();
    let mut group = c.benchmark_group("epoch");
    group.sample_size(20);
    for kind in LearnerSpec::paper() {
        group.bench_with_input(BenchmarkId::from_parameter(kind.key()), &kind, |b, k| {
            let mut e = 0u32;
            b.iter(|| {
                e = e.wrapping_add(1);
                run_epoch(&study.protocol(), k, e % 200, oracle.as_ref(), &study.objects).expect("built-in learners do not fail")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, epoch);
criterion_main!(benches);
