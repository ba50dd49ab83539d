//! The same seed gives bit-identical results on 1 or 2 threads, and twice in a row.

use graspbench::experiment::{summarize, SimStudy};

fn small() -> SimStudy {
    SimStudy { epochs: 8, interactions: 120, classification_window: 100, seed: 42, ..SimStudy::default() }
}

fn run_on(threads: usize, study: &SimStudy) -> Vec<graspbench::experiment::EpochResult> {
    graspbench::run::thread_pool(threads).unwrap().install(|| study.run(&|| {}).unwrap())
}

/// Every float of every record, as bits.
fn fingerprint(results: &[graspbench::experiment::EpochResult]) -> Vec<u64> {
    results
        .iter()
        .flat_map(|e| &e.records)
        .flat_map(|r| {
            r.percept
                .0
                .iter()
                .chain(&r.action.0)
                .chain([&r.predicted, &r.closing_extent_mm])
                .map(|v| v.to_bits())
                .chain([u64::from(r.success)])
        })
        .collect()
}

#[test]
fn thread_count_does_not_change_results() {
    let study = small();
    let one = run_on(1, &study);
    let two = run_on(2, &study);
    assert_eq!(fingerprint(&one), fingerprint(&two));
    assert_eq!(one, two);
    assert_eq!(summarize(&study, &one), summarize(&study, &two));
}

#[test]
fn same_seed_same_results_other_seed_other_results() {
    let study = small();
    assert_eq!(fingerprint(&run_on(2, &study)), fingerprint(&run_on(2, &study)));
    let other = SimStudy { seed: 43, ..small() };
    assert_ne!(fingerprint(&run_on(2, &study)), fingerprint(&run_on(2, &other)));
}

#[test]
fn learners_meet_the_same_first_object_in_an_epoch() {
    let results = run_on(2, &small());
    for epoch in 0..8 {
        let firsts: Vec<_> = results.iter().filter(|r| r.epoch == epoch).map(|r| r.records[0].dims).collect();
        assert!(firsts.windows(2).all(|w| w[0] == w[1]), "epoch {epoch}: {firsts:?}");
    }
}
