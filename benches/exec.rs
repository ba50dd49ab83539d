//! The JSON-lines protocol's own cost: one request–answer round trip (`predict`) with a
//! trivial child learner, process start excluded. The target is at most 50 µs.

use criterion::{criterion_group, criterion_main, Criterion};
use graspbench::experiment::SimStudy;
use graspbench::learn::{Action, LearnerContext, LearnerParams, LearnerSpec, Percept};

fn round_trip(c: &mut Criterion) {
    let study = SimStudy::default();
    let space = study.oracle.build().action_space();
    let names = study.oracle.build().percept_names();
    let params = LearnerParams::default();
    let fields = graspbench::learn::scalar_fields(&names);
    let ctx = LearnerContext::of_epoch(&names, &fields, &space, &params, 1, 0);
    let spec = LearnerSpec::parse(&format!("exec:python3 {}/tests/fixtures/learners/trivial.py", env!("CARGO_MANIFEST_DIR")))
        .expect("a valid spec");
    let mut learner = spec.build(&ctx).expect("python3 runs the trivial learner");
    let (percept, action) = (Percept(vec![50.0, 40.0, 80.0]), Action(vec![10.0, 20.0]));
    c.bench_function("exec_round_trip_predict", |b| b.iter(|| learner.predict(&percept, &action).expect("a valid answer")));
    learner.end().expect("the learner exits");
}

criterion_group!(benches, round_trip);
criterion_main!(benches);
