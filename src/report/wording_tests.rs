//! Unit tests of the shared wording: the sentences follow the numbers they are given.

use super::*;

#[test]
fn a_claim_only_where_the_interval_excludes_zero_on_its_side() {
    let say = |ci| claim_or_not_shown(ci, "up", "down", "neither");
    assert_eq!(say([0.01, 0.09]), "up (95% interval [+0.01, +0.09], above zero)");
    assert_eq!(say([-0.09, -0.01]), "down (95% interval [-0.09, -0.01], below zero)");
    assert_eq!(say([-0.04, 0.10]), "neither (95% interval [-0.04, +0.10] includes zero)");
    // An interval touching zero includes it.
    assert_eq!(say([0.0, 0.10]), "neither (95% interval [+0.00, +0.10] includes zero)");
    assert_eq!(say([f64::NAN, f64::NAN]), "neither (no interval: too few samples)");
}

#[test]
fn the_lab_pairing_names_the_index_match_and_the_number_of_differences() {
    let s = lab_pairing("learning", "random", 17);
    assert!(s.starts_with("Run i of learning and run i of random are paired, matched on the run index"), "{s}");
    assert!(s.contains("the Student-t interval of the 17 per-run differences (learning − random), not a two-sample interval"), "{s}");
}

#[test]
fn the_bench_pairing_says_what_is_shared_and_what_is_not() {
    assert!(BENCH_PAIRING.contains("per-epoch differences (learner − IE-ID3, a failed epoch scored 0)"));
    assert!(BENCH_PAIRING.contains("What is shared is the object sequence, not the object met at each interaction"));
}
